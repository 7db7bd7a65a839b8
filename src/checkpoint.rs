//! Checkpoint files: any serde value written **atomically** and read back **exactly**.
//!
//! Layout: the 8 bytes `POLYDEM\0`, the kind (one line of text, e.g. `shear`), the format
//! version (u32, little endian), the body length (u64, little endian), the body (CBOR, which
//! keeps every `f64` bit for bit, NaN and infinities included), and an FNV-1a checksum of the
//! body (u64, little endian). A truncated or damaged file is refused by name.
//!
//! **Versions.** A [`Format`] names the version this build writes and the migrations that
//! bring each earlier version it knows up to it: a file of an earlier version is read as a
//! CBOR tree, migrated step by step (version `k` to `k + 1`), then decoded, so a build keeps
//! reading the checkpoints of the builds before it; a file of a later version, or of one
//! older than the oldest known, is refused with the versions this build reads. Fields added
//! with a default (`#[serde(default)]`) need no new version: the older files still decode.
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
    /// Written in a version of the format this build does not read.
    #[error(
        "{path}: checkpoint format version {found}, this build reads versions {oldest} to {newest}{hint}",
        path = .path.display(),
        hint = if .found > .newest { " (it was written by a newer polydem)" } else { "" }
    )]
    Version {
        /// The file.
        path: PathBuf,
        /// Its version.
        found: u32,
        /// The oldest version this build reads.
        oldest: u32,
        /// The version this build writes.
        newest: u32,
    },
}

/// One migration: turns the body of version `k` (as a CBOR tree) into that of `k + 1`, or
/// says why it cannot.
pub type Migration = fn(&mut ciborium::Value) -> Result<(), String>;

/// A checkpoint format (module docs).
#[derive(Clone, Copy, Debug)]
pub struct Format {
    /// The kind line, e.g. `shear`.
    pub kind: &'static str,
    /// The oldest version this build reads.
    pub oldest: u32,
    /// `migrations[k]` turns version `oldest + k` into `oldest + k + 1`; the version this
    /// build writes is `oldest + migrations.len()`.
    pub migrations: &'static [Migration],
}

impl Format {
    /// The version this build writes.
    pub fn version(&self) -> u32 {
        self.oldest + self.migrations.len() as u32
    }
}

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x100_0000_01b3);
    }
    h
}

/// Encode `value` as a checkpoint of `format`, in the version this build writes.
pub fn encode<T: Serialize>(format: &Format, value: &T) -> Vec<u8> {
    let mut body = Vec::new();
    ciborium::into_writer(value, &mut body).expect("serialising to memory cannot fail");
    frame(format, &body)
}

/// The checkpoint file around an encoded `body`: header, body, checksum (the fuzz targets
/// frame arbitrary bodies with it).
pub fn frame(format: &Format, body: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(body.len() + 64);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(format.kind.as_bytes());
    out.push(b'\n');
    out.extend_from_slice(&format.version().to_le_bytes());
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(body);
    out.extend_from_slice(&fnv1a(body).to_le_bytes());
    out
}

/// The version and the body of a checkpoint of `kind`, header and checksum checked.
fn open<'b>(path: &Path, bytes: &'b [u8], kind: &str) -> Result<(u32, &'b [u8]), CheckpointError> {
    let bad = |s: String| CheckpointError::Format(path.to_path_buf(), s);
    let rest = bytes.strip_prefix(MAGIC.as_slice()).ok_or_else(|| bad("it does not start with POLYDEM".into()))?;
    let nl = rest.iter().take(64).position(|b| *b == b'\n').ok_or_else(|| bad("no kind line".into()))?;
    let found = String::from_utf8_lossy(&rest[..nl]);
    if found != kind {
        return Err(bad(format!("it is a `{found}` checkpoint, not `{kind}`")));
    }
    let rest = &rest[nl + 1..];
    if rest.len() < 12 {
        return Err(bad("truncated header".into()));
    }
    let version = u32::from_le_bytes(rest[..4].try_into().unwrap());
    let len = u64::from_le_bytes(rest[4..12].try_into().unwrap());
    let rest = &rest[12..];
    if rest.len() as u64 != len.saturating_add(8) {
        return Err(bad(format!(
            "truncated or padded: body of {} bytes, header says {len}",
            rest.len().saturating_sub(8)
        )));
    }
    let (body, sum) = rest.split_at(len as usize);
    if fnv1a(body) != u64::from_le_bytes(sum.try_into().unwrap()) {
        return Err(bad("checksum mismatch (the file is damaged)".into()));
    }
    Ok((version, body))
}

/// The format version of the checkpoint in `bytes` (header and checksum checked).
pub fn version_of(path: &Path, bytes: &[u8], format: &Format) -> Result<u32, CheckpointError> {
    open(path, bytes, format.kind).map(|(v, _)| v)
}

/// Decode a checkpoint of `format` read from `path` (named in errors), migrating an earlier
/// version it knows.
pub fn decode<T: DeserializeOwned>(path: &Path, bytes: &[u8], format: &Format) -> Result<T, CheckpointError> {
    let bad = |s: String| CheckpointError::Format(path.to_path_buf(), s);
    let (found, body) = open(path, bytes, format.kind)?;
    let newest = format.version();
    if found < format.oldest || found > newest {
        return Err(CheckpointError::Version { path: path.to_path_buf(), found, oldest: format.oldest, newest });
    }
    if found == newest {
        return ciborium::from_reader(body).map_err(|e| bad(format!("{e}")));
    }
    let mut tree: ciborium::Value = ciborium::from_reader(body).map_err(|e| bad(format!("{e}")))?;
    for (k, migrate) in format.migrations.iter().enumerate().skip((found - format.oldest) as usize) {
        let from = format.oldest + k as u32;
        migrate(&mut tree).map_err(|e| bad(format!("migrating version {from} to {}: {e}", from + 1)))?;
    }
    tree.deserialized().map_err(|e| bad(format!("after migrating version {found} to {newest}: {e}")))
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

/// Write `value` as a checkpoint of `format` to `path` atomically.
pub fn save<T: Serialize>(path: &Path, format: &Format, value: &T) -> Result<(), CheckpointError> {
    write_atomic(path, &encode(format, value)).map_err(|e| CheckpointError::Io(path.to_path_buf(), e))
}

/// Read a checkpoint of `format` from `path`.
pub fn load<T: DeserializeOwned>(path: &Path, format: &Format) -> Result<T, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|e| CheckpointError::Io(path.to_path_buf(), e))?;
    decode(path, &bytes, format)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    const TEST: Format = Format { kind: "test", oldest: 3, migrations: &[] };

    #[test]
    fn round_trip_keeps_every_bit_and_refuses_damage() {
        let v: Vec<f64> = vec![0.1, f64::NAN, f64::INFINITY, -0.0, 1e-310, std::f64::consts::PI];
        let bytes = encode(&TEST, &v);
        let p = Path::new("x");
        let back: Vec<f64> = decode(p, &bytes, &TEST).unwrap();
        assert_eq!(
            v.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            back.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
        let later = Format { kind: "test", oldest: 4, migrations: &[] };
        let err = decode::<Vec<f64>>(p, &bytes, &later).unwrap_err();
        assert!(matches!(err, CheckpointError::Version { found: 3, oldest: 4, newest: 4, .. }), "{err}");
        let older = Format { kind: "test", oldest: 1, migrations: &[] };
        let err = decode::<Vec<f64>>(p, &bytes, &older).unwrap_err();
        assert!(err.to_string().contains("written by a newer polydem"), "{err}");
        assert!(decode::<Vec<f64>>(p, &bytes, &Format { kind: "other", ..TEST }).is_err());
        for cut in [3, 10, 20, bytes.len() - 1] {
            assert!(decode::<Vec<f64>>(p, &bytes[..cut], &TEST).is_err(), "truncated at {cut}");
        }
        let mut flipped = bytes.clone();
        let k = flipped.len() - 12;
        flipped[k] ^= 1;
        assert!(decode::<Vec<f64>>(p, &flipped, &TEST).is_err());
    }

    #[derive(Serialize)]
    struct V1 {
        length: f64,
    }

    #[derive(Debug, PartialEq, Deserialize)]
    struct V2 {
        length_m: f64,
        unit: String,
    }

    /// Version 1 called the field `length`; version 2 calls it `length_m` and adds `unit`.
    fn rename_length(tree: &mut ciborium::Value) -> Result<(), String> {
        let map = tree.as_map_mut().ok_or("the body is not a map")?;
        let key = map.iter_mut().find(|(k, _)| k.as_text() == Some("length")).ok_or("no field `length`")?;
        key.0 = ciborium::Value::Text("length_m".into());
        map.push((ciborium::Value::Text("unit".into()), ciborium::Value::Text("m".into())));
        Ok(())
    }

    #[test]
    fn an_earlier_version_is_migrated_and_keeps_its_bits() {
        let v1 = Format { kind: "test", oldest: 1, migrations: &[] };
        let v2 = Format { kind: "test", oldest: 1, migrations: &[rename_length] };
        let x = 0.1 + 0.2;
        let bytes = encode(&v1, &V1 { length: x });
        let p = Path::new("x");
        assert_eq!(version_of(p, &bytes, &v2).unwrap(), 1);
        let back: V2 = decode(p, &bytes, &v2).unwrap();
        assert_eq!(back, V2 { length_m: x, unit: "m".into() });
        assert_eq!(back.length_m.to_bits(), x.to_bits());
        let unrelated = encode(&v1, &vec![1.0f64]);
        let err = decode::<V2>(p, &unrelated, &v2).unwrap_err();
        assert!(err.to_string().contains("migrating version 1 to 2: the body is not a map"), "{err}");
    }
}
