//! Publishing an output folder atomically.
//!
//! Contract: [`publish_dir`] refuses an `out` that exists and is not empty, lets `fill` write into
//! a fresh temporary sibling folder, and renames that folder to `out` only when `fill` succeeded;
//! on any failure the temporary folder is removed. No half-written output is ever visible at
//! `out`; the temporary folder is a registered [`crate::partial`] (removed on Ctrl-C, swept
//! after a kill). Errors are built by the caller's `err(path, message)`, so each crate keeps its own
//! error type.

use std::fs;
use std::path::Path;

/// Why `out` cannot be published to (it exists and is not empty), checked before the work that
/// fills it, so a command refuses its `--out` at once rather than after its run.
pub fn unusable(out: &Path) -> Option<String> {
    let non_empty = out.exists()
        && fs::read_dir(out)
            .map(|mut d| d.next().is_some())
            .unwrap_or(true);
    non_empty.then(|| "exists and is not empty; choose a new folder".to_string())
}

/// Writes a folder atomically; see the module docs.
pub fn publish_dir<T, E>(
    out: &Path,
    err: impl Fn(&Path, String) -> E,
    fill: impl FnOnce(&Path) -> Result<T, E>,
) -> Result<T, E> {
    if let Some(why) = unusable(out) {
        return Err(err(out, why));
    }
    let parent = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    fs::create_dir_all(parent).map_err(|e| err(parent, e.to_string()))?;
    crate::partial::sweep_stale(out);
    let tmp = crate::partial::partial_path(out, "");
    let _ = fs::remove_dir_all(&tmp);
    // Registered before it exists: an interrupt between the two must still find it.
    crate::partial::register(&tmp);
    if let Err(e) = fs::create_dir_all(&tmp) {
        crate::partial::unregister(&tmp);
        return Err(err(&tmp, e.to_string()));
    }
    let result = fill(&tmp).and_then(|value| {
        if out.exists() {
            fs::remove_dir(out).map_err(|e| err(out, e.to_string()))?;
        }
        fs::rename(&tmp, out).map_err(|e| err(out, e.to_string()))?;
        Ok(value)
    });
    if result.is_err() {
        let _ = fs::remove_dir_all(&tmp);
    }
    crate::partial::unregister(&tmp);
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failure_leaves_nothing_and_success_publishes() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("o");
        let r: Result<(), String> = publish_dir(
            &out,
            |_, m| m,
            |tmp| {
                fs::write(tmp.join("a"), "x").unwrap();
                Err("boom".into())
            },
        );
        assert_eq!(r, Err("boom".into()));
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
        publish_dir(
            &out,
            |_, m| m,
            |tmp| fs::write(tmp.join("a"), "x").map_err(|e| e.to_string()),
        )
        .unwrap();
        assert_eq!(fs::read_to_string(out.join("a")).unwrap(), "x");
        let again: Result<(), String> = publish_dir(&out, |_, m| m, |_| Ok(()));
        assert!(again.unwrap_err().contains("not empty"));
    }
}
