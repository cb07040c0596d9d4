//! Standard output and standard error that never panic.
//!
//! `println!` panics when stdout is a closed pipe (`vkao render | true`) or a full device
//! (`>/dev/full`). Here a closed pipe ends the printing, not the run: the run goes on, writes
//! its files and exits as it would have, printing nothing more (a reader that has gone away
//! wanted no more lines). Any other failure to write stdout, such as a full disk, is kept and
//! reported by [`finish`] as the run's one error line. Writes to stderr that fail are dropped:
//! there is nowhere left to say so.

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// Stdout is a closed pipe: print nothing more.
static CLOSED: AtomicBool = AtomicBool::new(false);
/// The first failure to write stdout other than a closed pipe.
static FAILURE: Mutex<Option<String>> = Mutex::new(None);

fn record(error: std::io::Error) {
    if error.kind() == std::io::ErrorKind::BrokenPipe {
        CLOSED.store(true, Ordering::Relaxed);
    } else if let Ok(mut failure) = FAILURE.lock() {
        failure.get_or_insert_with(|| error.to_string());
    }
}

fn stopped() -> bool {
    CLOSED.load(Ordering::Relaxed) || FAILURE.lock().map_or(true, |f| f.is_some())
}

/// Writes one line to stdout (see the module's notes on failures).
pub fn out_line(args: std::fmt::Arguments) {
    if stopped() {
        return;
    }
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout
        .write_fmt(args)
        .and_then(|()| stdout.write_all(b"\n"))
    {
        record(e);
    }
}

/// Writes one line to stderr; a failure is dropped.
pub fn err_line(args: std::fmt::Arguments) {
    let mut stderr = std::io::stderr().lock();
    let _ = stderr
        .write_fmt(args)
        .and_then(|()| stderr.write_all(b"\n"));
}

/// Flushes stdout; returns the failure to write it, if there was one other than a closed
/// pipe, as the text of an error line.
pub fn finish() -> Option<String> {
    if !stopped() {
        if let Err(e) = std::io::stdout().lock().flush() {
            record(e);
        }
    }
    let failure = FAILURE.lock().ok()?.clone()?;
    Some(format!("cannot write to standard output: {failure}"))
}
