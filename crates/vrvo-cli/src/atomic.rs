//! Writing a file so that readers see either the old file or the whole new one.

use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

use crate::error::{Failure, OutputError};

/// Writes `path` through `produce`: the content goes to a new temporary file in the same
/// directory (`.<name>.<random>.tmp`), which is flushed, synced and then renamed over `path`.
/// Renaming within a directory is atomic, so an interrupted run leaves either no file, the old
/// file or the new one, never half of it. On failure the temporary file is removed.
///
/// The directory must exist.
pub(crate) fn write_atomically(
    path: &Path,
    produce: impl FnOnce(&mut BufWriter<NamedTempFile>) -> Result<(), Failure>,
) -> Result<(), OutputError> {
    let mut file = AtomicFile::create(path)?;
    match produce(file.writer()) {
        Ok(()) => file.commit(),
        Err(failure) => Err(failure.at(path.to_owned())),
    }
}

/// A file being written atomically over a longer time (a streamed output): the content goes to a
/// temporary file beside `path` ([`tempfile::NamedTempFile`]), which [`AtomicFile::commit`]
/// flushes, syncs and renames over `path`. Dropped without a commit (an error on the way, or
/// Ctrl-C before the end), it removes the temporary file and leaves `path` as it was.
pub(crate) struct AtomicFile {
    path: PathBuf,
    writer: BufWriter<NamedTempFile>,
}

impl AtomicFile {
    /// Creates the temporary file for `path`; the directory must exist.
    pub(crate) fn create(path: &Path) -> Result<Self, OutputError> {
        let io_error = |source| OutputError::Io {
            path: path.to_owned(),
            source,
        };
        let name = path.file_name().ok_or_else(|| {
            io_error(io::Error::new(
                io::ErrorKind::InvalidInput,
                "the path does not name a file",
            ))
        })?;
        let dir = match path.parent() {
            Some(dir) if !dir.as_os_str().is_empty() => dir,
            _ => Path::new("."),
        };
        let prefix = format!(".{}.", name.to_string_lossy());
        let temp = tempfile::Builder::new()
            .prefix(&prefix)
            .suffix(".tmp")
            .tempfile_in(dir)
            .map_err(io_error)?;
        Ok(AtomicFile {
            path: path.to_owned(),
            writer: BufWriter::with_capacity(1 << 16, temp),
        })
    }

    /// The final path.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// The buffered writer of the temporary file.
    pub(crate) fn writer(&mut self) -> &mut BufWriter<NamedTempFile> {
        &mut self.writer
    }

    /// Flushes and syncs the temporary file and renames it over the final path. On failure the
    /// temporary file is removed and the final path is left as it was.
    pub(crate) fn commit(self) -> Result<(), OutputError> {
        let io_error = |source| OutputError::Io {
            path: self.path.clone(),
            source,
        };
        let temp = self
            .writer
            .into_inner()
            .map_err(|e| io_error(e.into_error()))?;
        temp.as_file().sync_all().map_err(io_error)?;
        temp.persist(&self.path).map_err(|e| io_error(e.error))?;
        Ok(())
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer.write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.writer.write_all(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.writer.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use std::fs;

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn successful_write_replaces_the_file_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.txt");
        fs::write(&path, "old").unwrap();
        write_atomically(&path, |w| Ok(w.write_all(b"new")?)).unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "new");
        assert_eq!(entries(dir.path()), vec!["out.txt".to_string()]);
    }

    #[test]
    fn failed_write_keeps_the_old_file_and_removes_the_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.txt");
        fs::write(&path, "old").unwrap();
        let err = write_atomically(&path, |w| {
            w.write_all(b"half of the new")?;
            Err(Failure::Plot("interrupted".into()))
        })
        .unwrap_err();
        assert!(matches!(err, OutputError::Plot { .. }), "{err:?}");
        assert!(err.to_string().contains("out.txt"), "{err}");
        assert_eq!(fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(entries(dir.path()), vec!["out.txt".to_string()]);
    }

    #[test]
    fn missing_directory_is_an_io_error_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no-such-dir").join("out.txt");
        let err = write_atomically(&path, |w| Ok(w.write_all(b"x")?)).unwrap_err();
        assert!(matches!(err, OutputError::Io { .. }), "{err:?}");
        assert!(err.to_string().contains("no-such-dir"), "{err}");
    }

    #[test]
    fn path_without_a_file_name_is_rejected() {
        let err = write_atomically(Path::new("/"), |_| Ok(())).unwrap_err();
        assert!(matches!(err, OutputError::Io { .. }), "{err:?}");
    }
}
