//! Checkpoint files: any serde value written **atomically** and read back **exactly**.
//!
//! Layout: the 8 bytes `POLYDEM\0`, the kind (one line of text, e.g. `shear`), the format
//! version (u32, little endian), the body length (u64, little endian), the body (CBOR, which
//! keeps every `f64` bit for bit, NaN and infinities included), and an FNV-1a checksum of the
//! body (u64, little endian). A truncated or damaged file is refused by name.
//!
//! Writing goes to `NAME.tmp` in the same directory, is flushed to the disk (`fsync`), then
//! renamed over `NAME` and the directory synced: at any moment, `NAME` is either the
//! previous checkpoint or the new one, whole — also when the process is killed with SIGKILL.

use serde::Serialize;
use serde::de::DeserializeOwned;
use std::io::Write;
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"POLYDEM\0";

/// Why a checkpoint could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The file could not be read or written.
    #[error("{path}: {1}", path = .0.display())]
    Io(PathBuf, std::io::Error),
    /// Not a polydem checkpoint of this kind, or damaged.
    #[error("{path}: not a valid checkpoint: {1}", path = .0.display())]
    Format(PathBuf, String),
    /// Written by another version of the format.
    #[error("{path}: checkpoint format version {1}, this build reads version {2}", path = .0.display())]
    Version(PathBuf, u32, u32),
}

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x100_0000_01b3);
    }
    h
}

/// Encode `value` as a checkpoint of `kind`, format `version`.
pub fn encode<T: Serialize>(kind: &str, version: u32, value: &T) -> Vec<u8> {
    let mut body = Vec::new();
    ciborium::into_writer(value, &mut body).expect("serialising to memory cannot fail");
    let mut out = Vec::with_capacity(body.len() + 64);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(kind.as_bytes());
    out.push(b'\n');
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(&body);
    out.extend_from_slice(&fnv1a(&body).to_le_bytes());
    out
}

/// Decode a checkpoint of `kind`, format `version`, read from `path` (named in errors).
pub fn decode<T: DeserializeOwned>(path: &Path, bytes: &[u8], kind: &str, version: u32) -> Result<T, CheckpointError> {
    let bad = |s: String| CheckpointError::Format(path.to_path_buf(), s);
    let rest = bytes.strip_prefix(MAGIC.as_slice()).ok_or_else(|| bad("it does not start with POLYDEM".into()))?;
    let nl = rest.iter().position(|b| *b == b'\n').ok_or_else(|| bad("no kind line".into()))?;
    let found = String::from_utf8_lossy(&rest[..nl]);
    if found != kind {
        return Err(bad(format!("it is a `{found}` checkpoint, not `{kind}`")));
    }
    let rest = &rest[nl + 1..];
    if rest.len() < 12 {
        return Err(bad("truncated header".into()));
    }
    let found_version = u32::from_le_bytes(rest[..4].try_into().unwrap());
    if found_version != version {
        return Err(CheckpointError::Version(path.to_path_buf(), found_version, version));
    }
    let len = u64::from_le_bytes(rest[4..12].try_into().unwrap()) as usize;
    let rest = &rest[12..];
    if rest.len() != len.saturating_add(8) {
        return Err(bad(format!(
            "truncated or padded: body of {} bytes, header says {len}",
            rest.len().saturating_sub(8)
        )));
    }
    let (body, sum) = rest.split_at(len);
    if fnv1a(body) != u64::from_le_bytes(sum.try_into().unwrap()) {
        return Err(bad("checksum mismatch (the file is damaged)".into()));
    }
    ciborium::from_reader(body).map_err(|e| bad(format!("{e}")))
}

/// Write `bytes` to `path` atomically (module docs).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let written = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = written {
        // A full disk or a file-size limit: leave no partial file behind (the previous
        // `path`, if any, is untouched).
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    if let Some(dir) = path.parent() {
        let dir = if dir.as_os_str().is_empty() { Path::new(".") } else { dir };
        // Makes the rename durable; not every platform can open a directory.
        if let Ok(d) = std::fs::File::open(dir) {
            let _ = d.sync_all();
        }
    }
    Ok(())
}

/// Write `value` as a checkpoint to `path` atomically.
pub fn save<T: Serialize>(path: &Path, kind: &str, version: u32, value: &T) -> Result<(), CheckpointError> {
    write_atomic(path, &encode(kind, version, value)).map_err(|e| CheckpointError::Io(path.to_path_buf(), e))
}

/// Read a checkpoint from `path`.
pub fn load<T: DeserializeOwned>(path: &Path, kind: &str, version: u32) -> Result<T, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|e| CheckpointError::Io(path.to_path_buf(), e))?;
    decode(path, &bytes, kind, version)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_keeps_every_bit_and_refuses_damage() {
        let v: Vec<f64> = vec![0.1, f64::NAN, f64::INFINITY, -0.0, 1e-310, std::f64::consts::PI];
        let bytes = encode("test", 3, &v);
        let p = Path::new("x");
        let back: Vec<f64> = decode(p, &bytes, "test", 3).unwrap();
        assert_eq!(
            v.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            back.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
        assert!(matches!(decode::<Vec<f64>>(p, &bytes, "test", 4), Err(CheckpointError::Version(_, 3, 4))));
        assert!(decode::<Vec<f64>>(p, &bytes, "other", 3).is_err());
        for cut in [3, 10, 20, bytes.len() - 1] {
            assert!(decode::<Vec<f64>>(p, &bytes[..cut], "test", 3).is_err(), "truncated at {cut}");
        }
        let mut flipped = bytes.clone();
        let k = flipped.len() - 12;
        flipped[k] ^= 1;
        assert!(decode::<Vec<f64>>(p, &flipped, "test", 3).is_err());
    }
}
