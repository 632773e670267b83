//! One writer per run folder.
//!
//! Contract: [`RunLock::take`] holds an exclusive lock on `RUN/.lock` (the operating system's
//! advisory file lock, released when the process ends, however it ends) for as long as the value
//! lives, and writes the holder's process id into the file; a second writer, in this process or
//! another, is refused with an error that names the holder's pid. Two `train --resume RUN` at once
//! would otherwise both succeed and interleave their checkpoints and metrics.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::Path;

use crate::error::Error;

/// The lock of one run folder, held while the value lives.
#[derive(Debug)]
pub struct RunLock {
    _file: File,
}

impl RunLock {
    /// Takes the lock of run folder `dir` (which must exist), or fails naming its holder.
    pub fn take(dir: &Path) -> Result<Self, Error> {
        let path = dir.join(".lock");
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|e| Error::path(&path, format!("cannot open the run's lock: {e}")))?;
        match file.try_lock() {
            Ok(()) => {
                let pid = std::process::id().to_string();
                let _ = file.set_len(0);
                let _ = file.seek(SeekFrom::Start(0));
                let _ = file.write_all(pid.as_bytes()).and_then(|_| file.flush());
                Ok(Self { _file: file })
            }
            Err(std::fs::TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                let holder = holder.trim();
                Err(Error::path(
                    dir,
                    format!(
                        "is being written by another hrigym process (pid {}); wait for it to end or stop it",
                        if holder.is_empty() { "unknown" } else { holder }
                    ),
                ))
            }
            Err(std::fs::TryLockError::Error(e)) => {
                Err(Error::path(&path, format!("cannot lock the run: {e}")))
            }
        }
    }
}
