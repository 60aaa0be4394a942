//! One writer per output directory. Every command that writes a run, sweep, calibration
//! or paper directory holds an advisory lock on `DIR/.colony.lock` for its whole life
//! (the standard library's `File::try_lock`, an `flock` on Unix: the kernel releases it
//! when the process ends, however it ends). The holder records its pid, host, command
//! line and start time in the file, so a second writer is refused at once with a message
//! naming them; a record left by a process that died is taken over with a warning.
//!
//! Within one process the lock is re-entrant on the thread that holds it (the command
//! line locks before `--force` clears a directory, then [`crate::run::run`] locks again),
//! and refused to other threads.
//!
//! ```
//! let dir = tempfile::tempdir().unwrap();
//! let held = colony_core::lock::lock_dir(dir.path()).unwrap();
//! // The same thread may lock again (nested); the record names this process.
//! let again = colony_core::lock::lock_dir(dir.path()).unwrap();
//! drop(again);
//! let rec = colony_core::lock::holder(dir.path()).unwrap();
//! assert_eq!(rec.pid, std::process::id());
//! drop(held);
//! assert!(colony_core::lock::holder(dir.path()).is_none());
//! ```

use crate::error::{ColonyError, Result};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::fs::File;
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::thread::ThreadId;

/// The lock file inside a locked directory.
pub const LOCK_FILE: &str = ".colony.lock";

/// Who holds a directory (the content of its lock file).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Holder {
    pub pid: u32,
    pub host: String,
    /// The holder's command line.
    pub command: String,
    pub started_unix: f64,
    /// The start time in UTC, `YYYY-MM-DD HH:MM:SS`.
    pub started: String,
}

/// Held for as long as it lives; dropping it clears the record and releases the lock.
#[derive(Debug)]
pub struct DirLock {
    key: PathBuf,
    /// The file holding the kernel lock (`None` for a nested lock of the same thread).
    file: Option<File>,
    /// Whether taking the lock made the directory (removed again if nothing else is put
    /// in it, so a command that fails leaves no empty directory behind).
    created: bool,
}

/// Directories this process holds: (thread, nesting depth).
fn held() -> &'static Mutex<HashMap<PathBuf, (ThreadId, usize)>> {
    static HELD: std::sync::OnceLock<Mutex<HashMap<PathBuf, (ThreadId, usize)>>> =
        std::sync::OnceLock::new();
    HELD.get_or_init(Default::default)
}

/// This machine's name, to tell a lock held here from one held on another node.
pub fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .ok()
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown".into())
}

/// `YYYY-MM-DD HH:MM:SS` (UTC) of a Unix time (civil-from-days, H. Hinnant).
fn utc(t: f64) -> String {
    let s = t.max(0.0) as i64;
    let (days, sec) = (s.div_euclid(86_400), s.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02}",
        sec / 3600,
        sec / 60 % 60,
        sec % 60
    )
}

/// Whether `pid` runs on this host (`None`: cannot tell here).
fn alive(pid: u32) -> Option<bool> {
    if cfg!(target_os = "linux") {
        Some(Path::new(&format!("/proc/{pid}")).exists())
    } else {
        None
    }
}

impl Holder {
    fn me() -> Holder {
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64());
        Holder {
            pid: std::process::id(),
            host: hostname(),
            command: std::env::args().collect::<Vec<_>>().join(" "),
            started_unix: now,
            started: utc(now),
        }
    }

    fn describe(&self) -> String {
        format!(
            "pid {} on {} (`{}`, since {} UTC)",
            self.pid, self.host, self.command, self.started
        )
    }
}

/// The recorded holder of `dir`, if its lock file holds a record (a live holder, or a
/// dead one that did not clear it).
pub fn holder(dir: &Path) -> Option<Holder> {
    let text = std::fs::read_to_string(dir.join(LOCK_FILE)).ok()?;
    serde_json::from_str(&text).ok()
}

/// Takes the lock of `dir` (created when missing) for writing, or says who holds it.
pub fn lock_dir(dir: &Path) -> Result<DirLock> {
    lock(dir, true)
}

/// Takes `dir`'s lock shared: any number of shared holders (a sweep's runners) at once,
/// but no exclusive one (a `sweep plan` rewriting it). Shared holders write no record.
pub fn lock_dir_shared(dir: &Path) -> Result<DirLock> {
    lock(dir, false)
}

fn lock(dir: &Path, exclusive: bool) -> Result<DirLock> {
    if dir.exists() && !dir.is_dir() {
        return Err(ColonyError::Busy(format!(
            "{}: exists and is not a directory",
            dir.display()
        )));
    }
    let created = !dir.exists();
    std::fs::create_dir_all(dir).map_err(|e| ColonyError::io(dir, e))?;
    let key = dir.canonicalize().map_err(|e| ColonyError::io(dir, e))?;
    let path = key.join(LOCK_FILE);
    let me = std::thread::current().id();
    {
        let mut h = held().lock().unwrap_or_else(|p| p.into_inner());
        if let Some((t, n)) = h.get_mut(&key) {
            if *t == me {
                *n += 1;
                return Ok(DirLock {
                    key,
                    file: None,
                    created: false,
                });
            }
            return Err(ColonyError::Busy(format!(
                "{} is in use by another thread of this process (pid {}); one writer per directory",
                dir.display(),
                std::process::id()
            )));
        }
    }
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .read(true)
        .write(true)
        .open(&path)
        .map_err(|e| ColonyError::io(&path, e))?;
    let got = if exclusive {
        f.try_lock()
    } else {
        f.try_lock_shared()
    };
    match got {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            let who = match holder(&key) {
                Some(h) => {
                    let gone = h.host == hostname() && alive(h.pid) == Some(false);
                    format!(
                        "{}{}",
                        h.describe(),
                        if gone {
                            " — that pid no longer runs, so a process it started still holds the lock"
                        } else {
                            ""
                        }
                    )
                }
                None => "another process (a sweep's runners, or a writer still starting)".into(),
            };
            return Err(ColonyError::Busy(format!(
                "{} is in use by {who}: one writer per directory; wait for it to end, stop it, or give another directory (lock file {})",
                dir.display(),
                path.display()
            )));
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(ColonyError::io(&path, e)),
    }
    if exclusive {
        let mut old = String::new();
        let _ = f.read_to_string(&mut old);
        if let Ok(h) = serde_json::from_str::<Holder>(&old) {
            let state = if h.host != hostname() {
                "on another host, which no longer holds the lock"
            } else if alive(h.pid) == Some(true) {
                "whose pid now belongs to another process"
            } else {
                "which is no longer running"
            };
            log::warn!(
                "{}: taking over the stale lock of {} {state}; its writes may have stopped midway",
                dir.display(),
                h.describe()
            );
        }
        let rec = serde_json::to_string_pretty(&Holder::me()).unwrap_or_default();
        let w = f
            .set_len(0)
            .and_then(|_| f.rewind())
            .and_then(|_| f.write_all(rec.as_bytes()))
            .and_then(|_| f.sync_all());
        w.map_err(|e| ColonyError::io(&path, e))?;
    }
    held()
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .insert(key.clone(), (me, 1));
    Ok(DirLock {
        key,
        file: Some(f),
        created,
    })
}

impl DirLock {
    /// The locked directory (canonical).
    pub fn dir(&self) -> &Path {
        &self.key
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        let mut h = held().lock().unwrap_or_else(|p| p.into_inner());
        if let Some((_, n)) = h.get_mut(&self.key) {
            *n -= 1;
            if *n > 0 {
                return;
            }
        }
        h.remove(&self.key);
        if let Some(f) = self.file.take() {
            // A cleared record tells the next holder that this one ended cleanly; the
            // file itself stays (removing it would let two writers lock two inodes).
            let _ = f.set_len(0);
            let only_lock = || {
                std::fs::read_dir(&self.key).is_ok_and(|d| {
                    d.flatten()
                        .all(|e| e.file_name() == std::ffi::OsStr::new(LOCK_FILE))
                })
            };
            // Still locked while removed: nobody else can have taken it meanwhile.
            if self.created && only_lock() {
                let _ = std::fs::remove_file(self.key.join(LOCK_FILE));
                let _ = std::fs::remove_dir(&self.key);
            }
            let _ = f.unlock();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_dates() {
        assert_eq!(utc(0.0), "1970-01-01 00:00:00");
        assert_eq!(utc(951_782_400.0), "2000-02-29 00:00:00");
        assert_eq!(utc(1_798_761_599.0), "2026-12-31 23:59:59");
    }

    #[test]
    fn other_threads_are_refused_and_the_lock_is_released_on_drop() {
        let dir = tempfile::tempdir().unwrap();
        let l = lock_dir(dir.path()).unwrap();
        let d = dir.path().to_path_buf();
        let e = std::thread::spawn(move || lock_dir(&d).map(|_| ()))
            .join()
            .unwrap()
            .unwrap_err();
        assert!(e.to_string().contains("another thread"), "{e}");
        drop(l);
        let d = dir.path().to_path_buf();
        std::thread::spawn(move || lock_dir(&d).map(|_| ()))
            .join()
            .unwrap()
            .unwrap();
    }

    #[test]
    fn a_dead_holders_record_is_taken_over() {
        let dir = tempfile::tempdir().unwrap();
        let dead = Holder {
            pid: u32::MAX - 7,
            host: hostname(),
            command: "colony run --out x".into(),
            started_unix: 0.0,
            started: utc(0.0),
        };
        std::fs::write(
            dir.path().join(LOCK_FILE),
            serde_json::to_string(&dead).unwrap(),
        )
        .unwrap();
        let l = lock_dir(dir.path()).unwrap();
        assert_eq!(holder(dir.path()).unwrap().pid, std::process::id());
        drop(l);
    }

    #[test]
    fn a_directory_made_for_the_lock_alone_is_removed_again() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path().join("new");
        drop(lock_dir(&d).unwrap());
        assert!(!d.exists());
        let l = lock_dir(&d).unwrap();
        std::fs::write(d.join("summary.json"), "{}").unwrap();
        drop(l);
        assert!(d.join("summary.json").exists());
        assert!(holder(&d).is_none());
    }

    #[test]
    fn a_file_is_not_a_directory_to_lock() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("f");
        std::fs::write(&f, "x").unwrap();
        let e = lock_dir(&f).unwrap_err();
        assert!(e.to_string().contains("not a directory"), "{e}");
    }
}
