//! One run at a time per run directory. While `pcsph run` writes into a directory it holds an
//! operating-system advisory lock (`flock` on Unix) on the directory's `run.lock`, so that a
//! second run or `--resume` into it is refused, and `pcsph check` can tell a run that is still
//! going from one that died (killed, crashed, machine down) with `run.json` still saying
//! `running`. The system releases the lock when the process ends, however it ends, so a dead run
//! leaves no stale lock; the file stays, naming the pid and start time of the last run.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::Write;
use std::path::Path;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use crate::error::{Error, Result};

/// The lock file's name inside a run directory.
pub const LOCK_FILE: &str = "run.lock";

/// The lock of a run directory, held until dropped (or the process ends).
#[derive(Debug)]
pub struct RunLock {
    _file: File,
}

/// The process that holds (or last held) a run directory's lock, as `run.lock` records it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Holder {
    /// Its process id.
    pub pid: Option<u32>,
    /// When it took the lock (seconds since 1970-01-01 UTC).
    pub started_unix: Option<u64>,
}

impl std::fmt::Display for Holder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.pid {
            Some(pid) => write!(f, "pid {pid}")?,
            None => write!(f, "pid unknown")?,
        }
        if let Some(s) = self.started_unix {
            let ago = unix_now().saturating_sub(s);
            write!(f, ", started {ago} s ago")?;
        }
        Ok(())
    }
}

fn unix_now() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

/// What `run.lock` says (fields it cannot read are `None`).
fn read_holder(path: &Path) -> Holder {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let value = |key: &str| {
        text.lines()
            .filter_map(|l| l.split_once('='))
            .find(|(k, _)| k.trim() == key)
            .and_then(|(_, v)| v.trim().parse().ok())
    };
    Holder {
        pid: value("pid").map(|p: u64| p as u32),
        started_unix: value("started_unix"),
    }
}

impl RunLock {
    /// Lock the run directory `dir` (created if missing) for this process, or refuse with an
    /// input error naming the process that holds it.
    pub fn acquire(dir: &Path) -> Result<RunLock> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let path = dir.join(LOCK_FILE);
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|e| Error::io(&path, e))?;
        // A second try a moment later: `pcsph check` takes the lock for an instant to see
        // whether a run holds it.
        let mut taken = file.try_lock();
        if matches!(taken, Err(TryLockError::WouldBlock)) {
            std::thread::sleep(Duration::from_millis(100));
            taken = file.try_lock();
        }
        match taken {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                return Err(Error::input(
                    dir,
                    "",
                    format!(
                        "another pcsph run ({}) is writing into this run directory ({} is locked)",
                        read_holder(&path),
                        LOCK_FILE
                    ),
                    "wait for that run to end or stop it (kill PID), or give another --out",
                ))
            }
            Err(TryLockError::Error(e)) => return Err(Error::io(&path, e)),
        }
        let record = format!(
            "pid = {}\nstarted_unix = {}\n",
            std::process::id(),
            unix_now()
        );
        file.set_len(0)
            .and_then(|()| file.write_all(record.as_bytes()))
            .map_err(|e| Error::io(&path, e))?;
        Ok(RunLock { _file: file })
    }
}

/// The live process holding `dir`'s lock, if any: `None` when no run holds it (none started
/// there, or the last one ended, normally or not).
pub fn live_holder(dir: &Path) -> Result<Option<Holder>> {
    let path = dir.join(LOCK_FILE);
    let file = match File::open(&path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(Error::io(&path, e)),
    };
    match file.try_lock_shared() {
        Ok(()) => {
            file.unlock().map_err(|e| Error::io(&path, e))?;
            Ok(None)
        }
        Err(TryLockError::WouldBlock) => Ok(Some(read_holder(&path))),
        Err(TryLockError::Error(e)) => Err(Error::io(&path, e)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_lock_refuses_a_second_and_frees_on_drop() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(live_holder(dir.path()).unwrap(), None, "no run.lock yet");
        let lock = RunLock::acquire(dir.path()).unwrap();
        let holder = live_holder(dir.path()).unwrap().expect("held");
        assert_eq!(holder.pid, Some(std::process::id()));
        assert!(holder.started_unix.is_some_and(|s| s <= unix_now()));
        let err = RunLock::acquire(dir.path()).unwrap_err().to_string();
        assert!(
            err.contains(&format!("pid {}", std::process::id())) && err.contains("Fix:"),
            "{err}"
        );
        drop(lock);
        assert_eq!(live_holder(dir.path()).unwrap(), None, "released");
        RunLock::acquire(dir.path()).unwrap();
    }
}
