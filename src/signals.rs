//! Stop requests from the operating system: SIGINT (Ctrl-C), SIGTERM and SIGHUP (what a
//! batch scheduler sends at its time limit) set a flag instead of killing the process
//! (`signal-hook`); long runs poll [`stop_requested`] between chunks of steps, write a
//! checkpoint and end cleanly with [`EXIT_INTERRUPTED`].
//!
//! Exit codes of the `polydem` binary:
//! * [`EXIT_OK`] (0): the run completed;
//! * [`EXIT_RUN_ERROR`] (1): a file could not be written while running;
//! * [`EXIT_BAD_INPUT`] (2): bad options, configuration or input files (nothing was run);
//! * [`EXIT_INTERRUPTED`] (3): stopped by a signal; the checkpoint is written and
//!   `polydem resume OUT` continues the run;
//! * [`EXIT_BLOWN_UP`] (4): stopped by the blow-up guard; the last good checkpoint is kept.

use std::sync::Arc;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Exit code: completed.
pub const EXIT_OK: u8 = 0;
/// Exit code: a file could not be written while running.
pub const EXIT_RUN_ERROR: u8 = 1;
/// Exit code: bad input; nothing was run.
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit code: stopped by SIGINT, SIGTERM or SIGHUP after writing the checkpoint.
pub const EXIT_INTERRUPTED: u8 = 3;
/// Exit code: stopped by the blow-up guard.
pub const EXIT_BLOWN_UP: u8 = 4;

fn flag() -> &'static Arc<AtomicUsize> {
    static FLAG: OnceLock<Arc<AtomicUsize>> = OnceLock::new();
    FLAG.get_or_init(|| Arc::new(AtomicUsize::new(0)))
}

/// Make SIGINT, SIGTERM and SIGHUP request a clean stop (idempotent). Returns an error
/// message if a handler could not be installed.
pub fn install() -> Result<(), String> {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        for sig in [SIGINT, SIGTERM, SIGHUP] {
            signal_hook::flag::register_usize(sig, Arc::clone(flag()), sig as usize)
                .map_err(|e| format!("cannot handle signal {sig}: {e}"))?;
        }
    }
    Ok(())
}

/// Run `f` with SIGINT, SIGTERM and SIGHUP requesting a clean stop, as [`install`] makes
/// them, and remove those handlers afterwards: for a host with signal handlers of its own
/// (the Python package), which still run when a signal arrives (they are chained).
pub fn during<T>(f: impl FnOnce() -> T) -> T {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        let ids: Vec<_> = [SIGINT, SIGTERM, SIGHUP]
            .into_iter()
            .filter_map(|sig| signal_hook::flag::register_usize(sig, Arc::clone(flag()), sig as usize).ok())
            .collect();
        let out = f();
        for id in ids {
            signal_hook::low_level::unregister(id);
        }
        out
    }
    #[cfg(not(unix))]
    f()
}

/// The signal that requested a stop, if any.
pub fn stop_requested() -> Option<i32> {
    match flag().load(Ordering::SeqCst) {
        0 => None,
        s => Some(s as i32),
    }
}

/// Request a stop from inside the program (as a signal `sig` would).
pub fn request_stop(sig: i32) {
    flag().store(sig.max(1) as usize, Ordering::SeqCst);
}

/// Forget a stop request (tests that run several runs in one process).
pub fn clear() {
    flag().store(0, Ordering::SeqCst);
}

/// The name of signal `sig`.
pub fn name(sig: i32) -> &'static str {
    match sig {
        1 => "SIGHUP",
        2 => "SIGINT",
        15 => "SIGTERM",
        _ => "a stop request",
    }
}
