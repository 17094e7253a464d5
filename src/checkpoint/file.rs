//! The checkpoint file: a header (magic, format version, payload length, CRC-32 of the payload)
//! and the payload; the folder `checkpoints/` of a run keeps the last two, and reading takes the
//! newest one that is whole and intact, falling back to the one before.
//!
//! Layout (little-endian): `MPSCHKPT` (8 bytes), format version (u32), payload length (u64),
//! CRC-32 (IEEE) of the payload (u32), payload.

use super::codec::DecodeError;
use crate::output::atomic;
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"MPSCHKPT";
/// Version of the payload layout; a file of another version is refused (2: the neighbour
/// distances in single precision).
pub const FORMAT_VERSION: u32 = 2;
/// Checkpoints kept in a run folder.
pub const KEEP: usize = 2;
const HEADER: usize = 8 + 4 + 8 + 4;

/// The folder of a run's checkpoints.
pub fn folder(run_dir: &Path) -> PathBuf {
    run_dir.join("checkpoints")
}

/// Header and payload as one byte buffer.
pub fn seal(payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(payload).to_le_bytes());
    out.extend_from_slice(payload);
    out
}

/// The payload of a sealed buffer, after checking magic, version, length and checksum.
pub fn unseal(bytes: &[u8]) -> Result<&[u8], DecodeError> {
    if bytes.len() < HEADER || &bytes[..8] != MAGIC {
        return Err(DecodeError("not an mps checkpoint".into()));
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != FORMAT_VERSION {
        return Err(DecodeError(format!(
            "checkpoint format version {version}, this mps reads version {FORMAT_VERSION}"
        )));
    }
    let len = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes"));
    let crc = u32::from_le_bytes(bytes[20..24].try_into().expect("4 bytes"));
    let payload = &bytes[HEADER..];
    if payload.len() as u64 != len {
        return Err(DecodeError(format!(
            "truncated: {} payload bytes, the header says {len}",
            payload.len()
        )));
    }
    if crc32fast::hash(payload) != crc {
        return Err(DecodeError("checksum mismatch (corrupt file)".into()));
    }
    Ok(payload)
}

/// The checkpoint files of a run folder, newest (highest step) first.
pub fn list(run_dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<(usize, PathBuf)> = std::fs::read_dir(folder(run_dir))
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().to_string();
            let step = name
                .strip_prefix("checkpoint_")?
                .strip_suffix(".mpsck")?
                .parse()
                .ok()?;
            Some((step, e.path()))
        })
        .collect();
    files.sort_by_key(|f| std::cmp::Reverse(f.0));
    files.into_iter().map(|f| f.1).collect()
}

/// Write the checkpoint of step `step` (atomically, synced to disk) and delete all but the
/// newest [`KEEP`]. Returns its path.
pub fn store(run_dir: &Path, step: usize, payload: &[u8]) -> std::io::Result<PathBuf> {
    let dir = folder(run_dir);
    std::fs::create_dir_all(&dir)?;
    let path = dir.join(format!("checkpoint_{step:09}.mpsck"));
    atomic::write_bytes(&path, &seal(payload), true)?;
    for old in list(run_dir).into_iter().skip(KEEP) {
        let _ = std::fs::remove_file(old);
    }
    Ok(path)
}

/// The newest intact checkpoint that `accept` decodes: its path, the decoded value, and why
/// each newer file was skipped.
pub fn load_latest<T>(
    run_dir: &Path,
    mut accept: impl FnMut(&[u8]) -> Result<T, DecodeError>,
) -> Result<(PathBuf, T, Vec<String>), Vec<String>> {
    let mut skipped = vec![];
    for path in list(run_dir) {
        let result = std::fs::read(&path)
            .map_err(|e| DecodeError(e.to_string()))
            .and_then(|bytes| unseal(&bytes).and_then(&mut accept));
        match result {
            Ok(v) => return Ok((path, v, skipped)),
            Err(e) => skipped.push(format!("{}: {e}", path.display())),
        }
    }
    Err(skipped)
}

/// Why [`load_latest`] found no checkpoint in `run_dir`, in words, from the files it skipped.
pub fn none_found(run_dir: &Path, skipped: &[String]) -> String {
    if skipped.is_empty() {
        format!("no checkpoint in {}", folder(run_dir).display())
    } else {
        format!("no intact checkpoint: {}", skipped.join("; "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corruption_is_detected() {
        let sealed = seal(b"payload");
        assert_eq!(unseal(&sealed).unwrap(), b"payload");
        let mut bad = sealed.clone();
        *bad.last_mut().unwrap() ^= 1;
        assert!(unseal(&bad).unwrap_err().0.contains("checksum"));
        assert!(unseal(&sealed[..sealed.len() - 1]).is_err());
        let mut other = sealed.clone();
        other[8] = 9;
        assert!(unseal(&other).unwrap_err().0.contains("version"));
        assert!(unseal(b"garbage").is_err());
    }
}
