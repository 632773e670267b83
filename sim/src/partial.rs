//! Partial outputs: the temporary files and folders a command writes before renaming them into
//! place, and their cleanup.
//!
//! Contract: a partial of target `dir/name` is `dir/.name.partial-<pid><ext>`, so the owning
//! process is known from the name. [`register`] records a partial of this process and
//! [`unregister`] forgets it once renamed or removed; [`remove_registered`] deletes every one
//! still recorded (the command line's Ctrl-C handler calls it before exiting). A process killed
//! outright (`kill -9`) cannot clean up: [`sweep_stale`], called before a new partial of the
//! same target is made, removes the partials of processes that no longer exist and says so on
//! standard error.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

static REGISTERED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn file_name(target: &Path) -> String {
    target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into())
}

/// The partial of `target` for this process, ending in `ext` (`""` for folders).
pub fn partial_path(target: &Path, ext: &str) -> PathBuf {
    target.with_file_name(format!(
        ".{}.partial-{}{ext}",
        file_name(target),
        std::process::id()
    ))
}

/// Records a partial of this process.
pub fn register(path: &Path) {
    if let Ok(mut v) = REGISTERED.lock() {
        v.push(path.to_path_buf());
    }
}

/// Forgets a partial (renamed into place or removed).
pub fn unregister(path: &Path) {
    if let Ok(mut v) = REGISTERED.lock() {
        v.retain(|p| p != path);
    }
}

fn remove(path: &Path) {
    if path.is_dir() {
        // Other threads may still be writing into the folder (an interrupt does not stop
        // them), and a file made during the walk fails the removal: try again a few times.
        for _ in 0..20 {
            if std::fs::remove_dir_all(path).is_ok() || !path.exists() {
                break;
            }
        }
    } else {
        let _ = std::fs::remove_file(path);
    }
}

/// Deletes every partial this process still has (for interrupt handlers).
pub fn remove_registered() {
    // try_lock: a handler must not wait on a lock the interrupted thread may hold.
    if let Ok(mut v) = REGISTERED.try_lock() {
        for p in v.drain(..) {
            remove(&p);
        }
    }
}

fn alive(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
}

/// Removes partials of `target` left by processes that no longer exist; returns them.
pub fn sweep_stale(target: &Path) -> Vec<PathBuf> {
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let prefix = format!(".{}.partial-", file_name(target));
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return Vec::new();
    };
    let mut removed = Vec::new();
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = name.strip_prefix(&prefix) else {
            continue;
        };
        let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
        let Ok(pid) = digits.parse::<u32>() else {
            continue;
        };
        if pid != std::process::id() && !alive(pid) {
            let p = e.path();
            remove(&p);
            eprintln!(
                "removed {}: a partial output left by process {pid}, which no longer runs",
                p.display()
            );
            removed.push(p);
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweeps_partials_of_dead_processes_only() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("v.mp4");
        // A pid that cannot exist (above the kernel's pid_max), and our own.
        let dead = dir.path().join(".v.mp4.partial-4294967290.mp4");
        let mine = partial_path(&target, ".mp4");
        let other = dir.path().join(".w.mp4.partial-4294967290.mp4");
        for p in [&dead, &mine, &other] {
            std::fs::write(p, b"x").unwrap();
        }
        std::fs::create_dir(dir.path().join(".v.mp4.partial-4294967291")).unwrap();
        let removed = sweep_stale(&target);
        assert_eq!(removed.len(), 2);
        assert!(!dead.exists() && mine.exists() && other.exists());
        register(&mine);
        remove_registered();
        assert!(!mine.exists());
    }
}
