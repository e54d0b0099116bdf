//! The trajectory file of `vrvo run`, in the format asked for.

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use crate::error::OutputError;
use crate::recording::Frame;
use crate::tables::TrajectoryCsvWriter;

/// The format of a run's trajectory file: `trajectory.csv` (the default) or `trajectory.parquet`
/// (cargo feature `parquet`). Parsed from and displayed as `csv` and `parquet`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TrajectoryFormat {
    /// `trajectory.csv`, as [`TrajectoryCsvWriter`] writes it.
    #[default]
    Csv,
    /// `trajectory.parquet`, the same columns typed (`TrajectoryParquetWriter`, cargo feature
    /// `parquet`).
    Parquet,
}

impl TrajectoryFormat {
    /// Every format, whether this build writes it or not.
    pub const ALL: [TrajectoryFormat; 2] = [TrajectoryFormat::Csv, TrajectoryFormat::Parquet];

    /// The format's name: `csv` or `parquet`.
    pub fn as_str(self) -> &'static str {
        match self {
            TrajectoryFormat::Csv => "csv",
            TrajectoryFormat::Parquet => "parquet",
        }
    }

    /// The name of the file it writes in a run's directory: `trajectory.csv` or
    /// `trajectory.parquet`.
    pub fn file_name(self) -> &'static str {
        match self {
            TrajectoryFormat::Csv => "trajectory.csv",
            TrajectoryFormat::Parquet => "trajectory.parquet",
        }
    }

    /// Whether this build can write the format (Parquet needs the cargo feature `parquet`).
    pub fn is_available(self) -> bool {
        match self {
            TrajectoryFormat::Csv => true,
            TrajectoryFormat::Parquet => cfg!(feature = "parquet"),
        }
    }
}

impl fmt::Display for TrajectoryFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A name that is not a [`TrajectoryFormat`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown trajectory format `{0}`: expected csv or parquet")]
pub struct UnknownFormat(pub String);

impl FromStr for TrajectoryFormat {
    type Err = UnknownFormat;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        TrajectoryFormat::ALL
            .into_iter()
            .find(|f| f.as_str() == s)
            .ok_or_else(|| UnknownFormat(s.to_owned()))
    }
}

/// The message for a format this build cannot write: what to build instead.
pub(crate) fn unavailable(format: TrajectoryFormat) -> String {
    format!(
        "--format {format} needs vrvo built with the cargo feature `{format}`: \
         cargo build --release -p vrvo-cli --features {format} (or cargo install with --features {format})"
    )
}

/// The trajectory file being written while a run goes, in either format.
pub(crate) enum TrajectoryWriter {
    Csv(TrajectoryCsvWriter),
    #[cfg(feature = "parquet")]
    Parquet(Box<crate::parquet::TrajectoryParquetWriter>),
}

impl TrajectoryWriter {
    /// Starts `format`'s file in `dir`; `Ok(None)` when this build cannot write the format.
    pub(crate) fn create(
        dir: &Path,
        format: TrajectoryFormat,
    ) -> Result<Option<Self>, OutputError> {
        let path = dir.join(format.file_name());
        match format {
            TrajectoryFormat::Csv => TrajectoryCsvWriter::create(path).map(|w| Some(Self::Csv(w))),
            #[cfg(feature = "parquet")]
            TrajectoryFormat::Parquet => crate::parquet::TrajectoryParquetWriter::create(path)
                .map(|w| Some(Self::Parquet(Box::new(w)))),
            #[cfg(not(feature = "parquet"))]
            TrajectoryFormat::Parquet => Ok(None),
        }
    }

    pub(crate) fn write_frame(&mut self, frame: &Frame) -> Result<(), OutputError> {
        match self {
            TrajectoryWriter::Csv(w) => w.write_frame(frame),
            #[cfg(feature = "parquet")]
            TrajectoryWriter::Parquet(w) => w.write_frame(frame),
        }
    }

    pub(crate) fn finish(self) -> Result<(), OutputError> {
        match self {
            TrajectoryWriter::Csv(w) => w.finish(),
            #[cfg(feature = "parquet")]
            TrajectoryWriter::Parquet(w) => w.finish(),
        }
    }
}
