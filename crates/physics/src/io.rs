//! Atomic file output: write to a temporary file in the same directory, flush,
//! then rename over the target, so a reader (or a crash) never sees a
//! half-written file.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// The file a path names: symbolic links followed (also a dangling one, to
/// the file it would create), at most 40 levels.
fn resolve(path: &Path) -> io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let target = fs::read_link(&p)?;
                p = match p.parent() {
                    Some(d) if target.is_relative() => d.join(target),
                    _ => target,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(io::Error::other(format!(
        "{}: too many levels of symbolic links",
        path.display()
    )))
}

/// Write `bytes` to `path` atomically (temp file + `fsync` + rename).
///
/// The parent directory is created if missing. A symbolic link is written
/// through: its target is replaced and the link stays. An existing target
/// that is not a regular file (a device, directory, FIFO or socket) is
/// refused with [`io::ErrorKind::InvalidInput`], never replaced.
pub fn atomic_write(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let resolved = resolve(path)?;
    let path = resolved.as_path();
    if let Ok(m) = fs::metadata(path) {
        if !m.is_file() {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("{} exists and is not a regular file", path.display()),
            ));
        }
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    fs::create_dir_all(dir)?;
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "path has no file name"))?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    fs::rename(&tmp, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_and_replaces() {
        let dir = std::env::temp_dir().join(format!("roughbed-io-{}", std::process::id()));
        let p = dir.join("sub").join("a.txt");
        atomic_write(&p, b"one").unwrap();
        atomic_write(&p, b"two").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        // no temp files left behind
        let n = fs::read_dir(p.parent().unwrap()).unwrap().count();
        assert_eq!(n, 1);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn writes_through_symlinks_and_refuses_non_regular_targets() {
        let dir = std::env::temp_dir().join(format!("roughbed-io-ln-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(dir.join("real")).unwrap();
        let target = dir.join("real").join("t.csv");
        fs::write(&target, "old").unwrap();
        let link = dir.join("link.csv");
        std::os::unix::fs::symlink("real/t.csv", &link).unwrap();
        atomic_write(&link, b"new").unwrap();
        assert!(fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(fs::read(&target).unwrap(), b"new");
        // a dangling link creates its target
        let dangling = dir.join("d.csv");
        std::os::unix::fs::symlink("real/new.csv", &dangling).unwrap();
        atomic_write(&dangling, b"x").unwrap();
        assert_eq!(fs::read(dir.join("real").join("new.csv")).unwrap(), b"x");
        // a directory is not replaced
        let e = atomic_write(&dir.join("real"), b"x").unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        assert!(dir.join("real").is_dir());
        fs::remove_dir_all(&dir).unwrap();
    }
}
