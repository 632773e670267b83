//! How much a dataset will take before it is written: movements and disk bytes, checked against
//! a bound and the free disk.

use std::path::Path;

use crate::error::{SimError, SimResult};
use crate::human::dataset::config::{DatasetConfig, DatasetKind};

/// Disk bytes of one grasp or handover movement (its CSV, its ground truth and its gaze),
/// measured on the default study (24 MB for 720 movements) and rounded up.
pub const BYTES_PER_MOVEMENT: u64 = 36 * 1024;
/// Disk bytes of one walking path, measured on the default set (1.1 MB for 252) and rounded up.
pub const BYTES_PER_PATH: u64 = 5 * 1024;
/// The most movements one dataset may have (about 2 hours of generation here).
pub const MAX_MOVEMENTS: u64 = 10_000_000;

/// How big a dataset would be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DatasetEstimate {
    /// Movements (or paths).
    pub movements: u64,
    /// Estimated bytes on disk.
    pub bytes: u64,
}

/// The size of the dataset `cfg` describes; an overflowing or oversized request is an error
/// that says how much it would need.
pub fn estimate(cfg: &DatasetConfig) -> SimResult<DatasetEstimate> {
    let (goals, sizes, per) = match cfg.kind {
        DatasetKind::Grasp => (cfg.grasp.goals.len(), cfg.sizes.len(), BYTES_PER_MOVEMENT),
        DatasetKind::Handover => (
            cfg.handover.goals.len(),
            cfg.sizes.len(),
            BYTES_PER_MOVEMENT,
        ),
        DatasetKind::Walk => (cfg.walk.destinations.len(), 1, BYTES_PER_PATH),
    };
    let movements = [cfg.participants, sizes, goals, cfg.per_goal]
        .iter()
        .try_fold(1u64, |acc, &n| acc.checked_mul(n as u64))
        .filter(|m| *m <= MAX_MOVEMENTS)
        .ok_or_else(|| {
            SimError::bad(
                "dataset size",
                format!(
                    "{} participants x {sizes} sizes x {goals} goals x {} per goal is more than {MAX_MOVEMENTS} movements",
                    cfg.participants, cfg.per_goal
                ),
            )
        })?;
    Ok(DatasetEstimate {
        movements,
        bytes: movements * per,
    })
}

/// Refuses an output of about `bytes` bytes (`what`: "720 movements") at `out` when the disk it
/// goes to (the nearest existing folder above `out`) has less free, saying how much it would need.
/// Where the free space cannot be read, the write goes ahead (it fails cleanly if the disk fills).
pub fn check_free_space(out: &Path, bytes: u64, what: &str) -> SimResult<()> {
    let probe = out
        .ancestors()
        .skip(1)
        .find(|a| !a.as_os_str().is_empty() && a.exists())
        .unwrap_or(Path::new("."));
    match free_bytes(probe) {
        Some(free) if bytes > free => Err(SimError::bad(
            "dataset size",
            format!(
                "{what} would need about {:.1} GB, but {} has {:.1} GB free",
                bytes as f64 / 1e9,
                probe.display(),
                free as f64 / 1e9
            ),
        )),
        _ => Ok(()),
    }
}

/// Free bytes on the file system holding `dir` (None where it cannot be read).
fn free_bytes(dir: &Path) -> Option<u64> {
    let c = std::ffi::CString::new(dir.as_os_str().as_encoded_bytes()).ok()?;
    let mut st = std::mem::MaybeUninit::<libc::statvfs>::uninit();
    // SAFETY: `c` is a valid NUL-terminated path and `st` a buffer of the right type; statvfs
    // fills it on success and we read it only then.
    let rc = unsafe { libc::statvfs(c.as_ptr(), st.as_mut_ptr()) };
    if rc != 0 {
        return None;
    }
    // SAFETY: statvfs returned 0, so it initialised `st`.
    let st = unsafe { st.assume_init() };
    Some(st.f_bavail.saturating_mul(st.f_frsize))
}
