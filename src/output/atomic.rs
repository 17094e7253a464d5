//! Atomic file writes: every output file is written under a temporary name in its folder
//! (`<name>.tmp`, or `<stem>.tmp.<ext>` where a writer picks the format from the extension)
//! and then renamed over the final name, so a killed run leaves either the previous complete
//! file or the new complete one, never a truncated one (a rename within a folder is atomic on
//! POSIX file systems).

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The temporary name of `path`: `<name>.tmp` in the same folder.
pub fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".tmp");
    path.with_file_name(name)
}

/// The temporary name of `path` keeping its extension (`<stem>.tmp.<ext>`), for writers that
/// choose the file format from the extension (the PNG encoder).
pub fn tmp_path_keep_ext(path: &Path) -> PathBuf {
    match (path.file_stem(), path.extension()) {
        (Some(stem), Some(ext)) => {
            let mut name = stem.to_os_string();
            name.push(".tmp.");
            name.push(ext);
            path.with_file_name(name)
        }
        _ => tmp_path(path),
    }
}

/// Write `path` atomically through a buffered writer; `durable` also syncs the data to disk
/// before the rename (checkpoints: survives a power cut, not only a kill).
pub fn write_with(
    path: &Path,
    durable: bool,
    fill: impl FnOnce(&mut BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let tmp = tmp_path(path);
    let result = (|| {
        let mut w = BufWriter::new(std::fs::File::create(&tmp)?);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        if durable {
            file.sync_all()?;
        }
        Ok(())
    })();
    match result {
        Ok(()) => std::fs::rename(&tmp, path),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// Write `bytes` to `path` atomically.
pub fn write_bytes(path: &Path, bytes: &[u8], durable: bool) -> std::io::Result<()> {
    write_with(path, durable, |w| w.write_all(bytes))
}

/// Let `draw` write a file at a temporary path (same extension), then rename it to `path`.
pub fn write_via<E>(path: &Path, draw: impl FnOnce(&Path) -> Result<(), E>) -> Result<(), E>
where
    E: From<std::io::Error>,
{
    let tmp = tmp_path_keep_ext(path);
    match draw(&tmp) {
        Ok(()) => Ok(std::fs::rename(&tmp, path)?),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporary_names_stay_in_the_folder() {
        assert_eq!(tmp_path(Path::new("a/b.csv")), Path::new("a/b.csv.tmp"));
        assert_eq!(
            tmp_path_keep_ext(Path::new("a/force.png")),
            Path::new("a/force.tmp.png")
        );
    }

    #[test]
    fn a_failed_write_keeps_the_old_file_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("mps-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("x.txt");
        write_bytes(&f, b"old\n", false).unwrap();
        let r = write_with(&f, false, |w| {
            w.write_all(b"partial")?;
            Err(std::io::Error::other("disk full"))
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read(&f).unwrap(), b"old\n");
        assert!(!tmp_path(&f).exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
