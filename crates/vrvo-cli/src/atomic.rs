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
    let io_error = |source| OutputError::Io {
        path: path.to_owned(),
        source,
    };
    let (temp_path, file) = create_temporary(path).map_err(io_error)?;
    let result = (|| {
        let mut writer = BufWriter::new(file);
        produce(&mut writer)?;
        writer.flush()?;
        let file = writer.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        fs::rename(&temp_path, path)?;
        Ok(())
    })();
    result.map_err(|failure: Failure| {
        // The temporary file is ours and useless now; if removing it fails too, the first error
        // is the one to report.
        let _ = fs::remove_file(&temp_path);
        failure.at(path.to_owned())
    })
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
