//! What can go wrong while writing an output file.

use std::io;
use std::path::PathBuf;

use crate::recording::RecordingError;

/// Why an output file could not be written. Each variant names the file; the file is then either
/// absent or as it was before (see [`crate::write_json`] and the other writers).
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// Creating, writing, syncing or renaming the file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file that was being written.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: io::Error,
    },
    /// The CSV encoder failed (in practice, an I/O error while writing).
    #[error("{}: {source}", path.display())]
    Csv {
        /// The file that was being written.
        path: PathBuf,
        /// What the encoder said.
        #[source]
        source: csv::Error,
    },
    /// The value could not be encoded as JSON (for example a map with non-string keys).
    #[error("{}: cannot encode as JSON: {source}", path.display())]
    Json {
        /// The file that was being written.
        path: PathBuf,
        /// What the encoder said.
        #[source]
        source: serde_json::Error,
    },
    /// The Parquet encoder failed (cargo feature `parquet`; in practice an I/O error).
    #[cfg(feature = "parquet")]
    #[cfg_attr(docsrs, doc(cfg(feature = "parquet")))]
    #[error("{}: {source}", path.display())]
    Parquet {
        /// The file that was being written.
        path: PathBuf,
        /// What the encoder said.
        #[source]
        source: parquet::errors::ParquetError,
    },
    /// The plotting library failed to draw.
    #[error("{}: cannot draw the plot: {message}", path.display())]
    Plot {
        /// The file that was being written.
        path: PathBuf,
        /// What the plotting library said.
        message: String,
    },
    /// The recording's parts do not fit together (see [`crate::Recording::validate`]).
    #[error("{}: {source}", path.display())]
    InvalidRecording {
        /// The file that was to be written.
        path: PathBuf,
        /// What does not fit.
        #[source]
        source: RecordingError,
    },
}

/// An error raised while a file's content is produced, before the writer knows the path.
#[derive(Debug)]
pub(crate) enum Failure {
    Io(io::Error),
    Csv(csv::Error),
    Json(serde_json::Error),
    Plot(String),
}

impl Failure {
    /// The error with the file's path attached.
    pub(crate) fn at(self, path: PathBuf) -> OutputError {
        match self {
            Failure::Io(source) => OutputError::Io { path, source },
            Failure::Csv(source) => OutputError::Csv { path, source },
            Failure::Json(source) => OutputError::Json { path, source },
            Failure::Plot(message) => OutputError::Plot { path, message },
        }
    }
}

impl From<io::Error> for Failure {
    fn from(e: io::Error) -> Self {
        Failure::Io(e)
    }
}

impl From<csv::Error> for Failure {
    fn from(e: csv::Error) -> Self {
        Failure::Csv(e)
    }
}

impl From<serde_json::Error> for Failure {
    fn from(e: serde_json::Error) -> Self {
        Failure::Json(e)
    }
}
