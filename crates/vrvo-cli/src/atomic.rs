//! Writing a file so that readers see either the old file or the whole new one.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Failure, OutputError};

/// Distinguishes the temporary files of concurrent writers in one process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `path` through `produce`: the content goes to a new temporary file in the same
/// directory (`.<name>.<pid>.<n>.tmp`), which is flushed, synced and then renamed over `path`.
/// Renaming within a directory is atomic, so an interrupted run leaves either no file, the old
/// file or the new one, never half of it. On failure the temporary file is removed.
///
/// The directory must exist.
pub(crate) fn write_atomically(
    path: &Path,
    produce: impl FnOnce(&mut BufWriter<File>) -> Result<(), Failure>,
) -> Result<(), OutputError> {
    let mut file = AtomicFile::create(path)?;
    match produce(file.writer()) {
        Ok(()) => file.commit(),
        Err(failure) => Err(failure.at(path.to_owned())),
    }
}

/// A file being written atomically over a longer time (a streamed output): the content goes to a
/// temporary file beside `path`, which [`AtomicFile::commit`] flushes, syncs and renames over
/// `path`. Dropped without a commit (an error on the way), it removes the temporary file and
/// leaves `path` as it was.
pub(crate) struct AtomicFile {
    path: PathBuf,
    temp_path: PathBuf,
    writer: BufWriter<File>,
    /// Set once renamed into place, so that dropping does not remove anything.
    committed: bool,
}

impl AtomicFile {
    /// Creates the temporary file for `path`; the directory must exist.
    pub(crate) fn create(path: &Path) -> Result<Self, OutputError> {
        let (temp_path, file) = create_temporary(path).map_err(|source| OutputError::Io {
            path: path.to_owned(),
            source,
        })?;
        Ok(AtomicFile {
            path: path.to_owned(),
            temp_path,
            writer: BufWriter::with_capacity(1 << 16, file),
            committed: false,
        })
    }

    /// The final path.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// The buffered writer of the temporary file.
    pub(crate) fn writer(&mut self) -> &mut BufWriter<File> {
        &mut self.writer
    }

    /// Flushes and syncs the temporary file and renames it over the final path. On failure the
    /// temporary file is removed (when `self` is dropped) and the final path is left as it was.
    pub(crate) fn commit(mut self) -> Result<(), OutputError> {
        let result = self
            .writer
            .flush()
            .and_then(|()| self.writer.get_ref().sync_all())
            .and_then(|()| fs::rename(&self.temp_path, &self.path));
        match result {
            Ok(()) => {
                self.committed = true;
                Ok(())
            }
            Err(source) => Err(OutputError::Io {
                path: self.path.clone(),
                source,
            }),
        }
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

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.committed {
            // The temporary file is ours and useless now; if removing it fails, the error that
            // led here is the one to report.
            let _ = fs::remove_file(&self.temp_path);
        }
    }
}

/// Creates a fresh temporary file beside `path`.
fn create_temporary(path: &Path) -> io::Result<(PathBuf, File)> {
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(io::ErrorKind::InvalidInput, "the path does not name a file")
    })?;
    let dir = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    let pid = std::process::id();
    let mut last_error = None;
    // A leftover file of a killed run with the same pid and counter is possible, so try a few.
    for _ in 0..16 {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let temp = dir.join(format!(".{}.{pid}.{n}.tmp", name.to_string_lossy()));
        match OpenOptions::new().write(true).create_new(true).open(&temp) {
            Ok(file) => return Ok((temp, file)),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => last_error = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last_error.unwrap_or_else(|| io::Error::other("no free temporary file name")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fresh_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "vrvo-cli-atomic-{name}-{}-{}",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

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
        let dir = fresh_dir("ok");
        let path = dir.join("out.txt");
        fs::write(&path, "old").unwrap();
        write_atomically(&path, |w| Ok(w.write_all(b"new")?)).unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "new");
        assert_eq!(entries(&dir), vec!["out.txt".to_string()]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn failed_write_keeps_the_old_file_and_removes_the_temporary() {
        let dir = fresh_dir("fail");
        let path = dir.join("out.txt");
        fs::write(&path, "old").unwrap();
        let err = write_atomically(&path, |w| {
            w.write_all(b"half of the new")?;
            Err(Failure::Plot("interrupted".into()))
        })
        .unwrap_err();
        assert!(matches!(err, OutputError::Plot { .. }), "{err:?}");
        assert!(err.to_string().contains("out.txt"), "{err}");
        assert_eq!(fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(entries(&dir), vec!["out.txt".to_string()]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn missing_directory_is_an_io_error_naming_the_file() {
        let dir = fresh_dir("missing");
        let path = dir.join("no-such-dir").join("out.txt");
        let err = write_atomically(&path, |w| Ok(w.write_all(b"x")?)).unwrap_err();
        assert!(matches!(err, OutputError::Io { .. }), "{err:?}");
        assert!(err.to_string().contains("no-such-dir"), "{err}");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn path_without_a_file_name_is_rejected() {
        let err = write_atomically(Path::new("/"), |_| Ok(())).unwrap_err();
        assert!(matches!(err, OutputError::Io { .. }), "{err:?}");
    }
}
