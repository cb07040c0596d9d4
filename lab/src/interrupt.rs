//! What a signal leaves behind: nothing of vkao's own.
//!
//! Every temporary file and staging folder the output code creates is registered here
//! ([`create_tracked`]) until it is renamed into place or removed ([`untrack`]). The binary
//! calls [`install`] first thing: SIGINT, SIGTERM, SIGHUP, SIGALRM, SIGUSR1, SIGUSR2 and
//! SIGVTALRM (those not already ignored, as under `nohup`) are then blocked in every
//! thread and taken by one thread of ours, which removes whatever is registered and ends
//! the process by the same signal (so a shell still sees "killed by SIGINT"). SIGXFSZ (a
//! file-size limit, `ulimit -f`) is ignored instead, so the write that crosses the limit
//! fails with `EFBIG` and the run ends with one `error:` line and its usual clean-up.
//!
//! Registration takes the same lock as the clean-up, around the creation itself: a path
//! is either registered before it exists or never created, so the clean-up cannot miss
//! one. [`without_interruption`] holds the lock across a sequence that must not be cut
//! in the middle (an output set's final moves).

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// The temporaries and staging folders that exist now and are vkao's.
static TRACKED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn tracked() -> MutexGuard<'static, Vec<PathBuf>> {
    // A panic elsewhere while holding the lock leaves the list as valid as before.
    TRACKED
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Creates `path` with `create` and registers it for removal on a signal, both under the
/// clean-up's lock. Nothing is registered when `create` fails.
pub fn create_tracked<T>(
    path: &Path,
    create: impl FnOnce(&Path) -> std::io::Result<T>,
) -> std::io::Result<T> {
    let mut list = tracked();
    let created = create(path)?;
    list.push(path.to_path_buf());
    Ok(created)
}

/// Forgets `path`: it was renamed into place, or removed.
pub fn untrack(path: &Path) {
    tracked().retain(|p| p != path);
}

/// Runs `work` with the clean-up held off until it returns.
pub fn without_interruption<T>(work: impl FnOnce() -> T) -> T {
    let _held = tracked();
    work()
}

/// Removes every registered path (a file, or a folder with what is in it).
fn remove_tracked(list: &[PathBuf]) {
    for path in list {
        let is_dir = path.symlink_metadata().is_ok_and(|m| m.is_dir());
        let _ = if is_dir {
            std::fs::remove_dir_all(path)
        } else {
            std::fs::remove_file(path)
        };
    }
}

/// The signals whose default action ends the process without a core dump and that a
/// user, a shell or a batch system sends to stop a run: interrupts, hang-ups and timers.
/// (SIGXCPU keeps its default: it dumps core.)
#[cfg(unix)]
const STOPPING: [libc::c_int; 7] = [
    libc::SIGINT,
    libc::SIGTERM,
    libc::SIGHUP,
    libc::SIGALRM,
    libc::SIGUSR1,
    libc::SIGUSR2,
    libc::SIGVTALRM,
];

/// Takes over the [`STOPPING`] signals and ignores SIGXFSZ (see the module). Call it
/// before any other thread starts, so that every thread inherits the blocked mask.
#[cfg(unix)]
pub fn install() {
    // SAFETY: sigset_t and sigaction are plain data (zeroed, then initialised by the calls);
    // every call gets valid pointers to locals; SIG_IGN is a valid disposition for SIGXFSZ.
    let set = unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        for signal in STOPPING {
            // A signal the parent made the process ignore (`nohup`, a background job's
            // SIGINT) stays ignored: blocked, it would be queued and end the run.
            let mut current: libc::sigaction = std::mem::zeroed();
            let ignored = libc::sigaction(signal, std::ptr::null(), &mut current) == 0
                && current.sa_sigaction == libc::SIG_IGN;
            if !ignored {
                libc::sigaddset(&mut set, signal);
            }
        }
        if libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut()) != 0 {
            return;
        }
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
        set
    };
    let waiter = std::thread::Builder::new()
        .name("signals".to_string())
        .spawn(move || loop {
            let mut signal: libc::c_int = 0;
            // SAFETY: `set` is an initialised signal set and `signal` a valid out-pointer.
            if unsafe { libc::sigwait(&set, &mut signal) } != 0 {
                continue;
            }
            // The lock is never released: whatever would create a path now waits until
            // the process ends.
            let list = tracked();
            remove_tracked(&list);
            end_by(signal);
        });
    if waiter.is_err() {
        // No thread for it: the signals keep their default action.
        // SAFETY: as above; unblocking the same set in this thread.
        unsafe {
            libc::pthread_sigmask(libc::SIG_UNBLOCK, &set, std::ptr::null_mut());
        }
    }
}

/// Ends the process by `signal` with its default action.
#[cfg(unix)]
fn end_by(signal: libc::c_int) -> ! {
    // SAFETY: restoring the default disposition and unblocking `signal` in this thread,
    // then raising it there, which ends the process; `_exit` is the fallback should it
    // not, and runs no destructor another thread might be using.
    unsafe {
        libc::signal(signal, libc::SIG_DFL);
        let mut only: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut only);
        libc::sigaddset(&mut only, signal);
        libc::pthread_sigmask(libc::SIG_UNBLOCK, &only, std::ptr::null_mut());
        libc::raise(signal);
        libc::_exit(128 + signal)
    }
}

/// Elsewhere, signals keep their default action.
#[cfg(not(unix))]
pub fn install() {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tracked_paths_are_removed_and_forgotten_ones_are_not() {
        let dir = std::env::temp_dir().join(format!("vkao-interrupt-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("file.tmp");
        let folder = dir.join("folder.tmp");
        let kept = dir.join("kept");
        create_tracked(&file, |p| std::fs::write(p, b"x")).unwrap();
        create_tracked(&folder, |p| std::fs::create_dir(p)).unwrap();
        std::fs::write(folder.join("inside"), b"y").unwrap();
        create_tracked(&kept, |p| std::fs::write(p, b"z")).unwrap();
        untrack(&kept);
        // A failed creation registers nothing.
        assert!(create_tracked(&dir.join("no/such/folder"), |p| std::fs::create_dir(p)).is_err());
        let list: Vec<PathBuf> = tracked()
            .iter()
            .filter(|p| p.starts_with(&dir))
            .cloned()
            .collect();
        assert_eq!(list, vec![file.clone(), folder.clone()]);
        remove_tracked(&list);
        assert!(!file.exists() && !folder.exists() && kept.exists());
        for path in &list {
            untrack(path);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
