//! One writer per run directory: an advisory lock on `DIR/.polydem-lock` held for the whole
//! life of whatever writes the run (`shear`, `resume`, a branch, `study task`, each run of
//! `study run`).
//!
//! The lock is the kernel's (`flock`, through [`std::fs::File::try_lock`]): it is released on
//! any death of the holder, SIGKILL included, so a stale lock file never blocks. The file's
//! text names the holder (pid, host, command line, since when, UTC), for the message a second
//! process gets: [`Held`]. Within one process the lock is shared: acquiring a directory this
//! process already holds returns another handle to the same lock (the command line takes it
//! before it writes anything, the run keeps it), and it is released when the last handle
//! drops.

use std::collections::HashMap;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock, Weak};

/// The lock file's name inside a run directory.
pub const LOCK_FILE: &str = ".polydem-lock";

/// A held lock on a run directory (released when the last handle of this process drops).
#[derive(Clone, Debug)]
pub struct RunLock {
    _inner: Arc<Inner>,
}

#[derive(Debug)]
struct Inner {
    _file: File,
}

/// The directory is held by another process: who, as its lock file says.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "{dir} is in use by another polydem process ({holder}); one process at a time writes a run directory: wait for \
     it to end, or stop it (kill -TERM <pid> writes its checkpoint)",
    dir = .dir.display()
)]
pub struct Held {
    /// The run directory.
    pub dir: PathBuf,
    /// The holder's line from the lock file (pid, host, command, since), or a note that it
    /// could not be read.
    pub holder: String,
}

/// Why a lock could not be taken.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another process holds it.
    #[error("{0}")]
    Held(Held),
    /// The lock file could not be opened or locked.
    #[error("{}: {source}", path.display())]
    Io {
        /// The lock file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

fn registry() -> &'static Mutex<HashMap<PathBuf, Weak<Inner>>> {
    static R: OnceLock<Mutex<HashMap<PathBuf, Weak<Inner>>>> = OnceLock::new();
    R.get_or_init(Default::default)
}

/// The key of `dir` in the registry (canonical when it exists).
fn key(dir: &Path) -> PathBuf {
    dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf())
}

/// Take the lock of `dir` (created if missing), or say who holds it.
pub fn acquire(dir: &Path) -> Result<RunLock, LockError> {
    let path = dir.join(LOCK_FILE);
    let io = |source| LockError::Io { path: path.clone(), source };
    std::fs::create_dir_all(dir).map_err(io)?;
    let mut reg = registry().lock().unwrap_or_else(|e| e.into_inner());
    let k = key(dir);
    if let Some(inner) = reg.get(&k).and_then(Weak::upgrade) {
        return Ok(RunLock { _inner: inner });
    }
    let mut file = OpenOptions::new().read(true).write(true).create(true).truncate(false).open(&path).map_err(io)?;
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            return Err(LockError::Held(Held { dir: dir.to_path_buf(), holder: read_holder(&mut file) }));
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(io(e)),
    }
    file.set_len(0).map_err(io)?;
    file.rewind().map_err(io)?;
    writeln!(file, "{}", holder_line()).map_err(io)?;
    file.flush().map_err(io)?;
    let inner = Arc::new(Inner { _file: file });
    reg.insert(k, Arc::downgrade(&inner));
    Ok(RunLock { _inner: inner })
}

/// Who holds `dir`'s lock, if another process does (`None`: free, or held by this process).
pub fn holder(dir: &Path) -> Option<Held> {
    if registry().lock().unwrap_or_else(|e| e.into_inner()).get(&key(dir)).and_then(Weak::upgrade).is_some() {
        return None;
    }
    let mut file = File::open(dir.join(LOCK_FILE)).ok()?;
    match file.try_lock_shared() {
        Ok(()) => None,
        Err(std::fs::TryLockError::WouldBlock) => Some(Held { dir: dir.to_path_buf(), holder: read_holder(&mut file) }),
        Err(std::fs::TryLockError::Error(_)) => None,
    }
}

fn read_holder(file: &mut File) -> String {
    let mut text = String::new();
    match file.read_to_string(&mut text) {
        Ok(_) if !text.trim().is_empty() => text.trim().to_string(),
        _ => "holder not recorded yet".into(),
    }
}

/// `pid P on host H, since YYYY-MM-DD HH:MM:SS UTC: COMMAND`.
fn holder_line() -> String {
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").map(|h| h.trim().to_string());
    let command: Vec<String> = std::env::args().collect();
    format!(
        "pid {} on host {}, since {}: {}",
        std::process::id(),
        host.unwrap_or_else(|_| "?".into()),
        utc_now(),
        command.join(" ")
    )
}

/// The current UTC time as `YYYY-MM-DD HH:MM:SS UTC` (civil-from-days, proleptic Gregorian).
fn utc_now() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02} UTC", rem / 3600, rem % 3600 / 60, rem % 60)
}
