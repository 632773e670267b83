//! The files of a grasp or handover dataset: the movement CSV in [infogail-thesis]'s OpenPose
//! layout, the ground-truth CSV and the gaze CSV.
//!
//! Contract: [`KEYPOINT_LABELS`] and [`movement_header`] are the movement CSV's schema (the grasp
//! study's readers check it), [`GAZE_HEADER`] the gaze CSV's; the writers write one file each
//! and name the file on an I/O error.

use std::path::Path;

use rand_chacha::ChaCha8Rng;

use crate::error::{SimError, SimResult};
use crate::human::camera::Frame;
use crate::human::gaze::{GazeConfig, GazePlan, Tracker, track};
use crate::human::state::Motion;

/// The 22 keypoint labels of [infogail-thesis]'s Table 4.1, in column order.
pub const KEYPOINT_LABELS: [&str; 22] = [
    "RWrist",
    "RPalmBase",
    "RThumb1CMC",
    "RThumb2Knuckles",
    "RThumb3IP",
    "RThumb4FingerTip",
    "RIndex1Knuckles",
    "RIndex2PIP",
    "RIndex3DIP",
    "RIndex4FingerTip",
    "RMiddle1Knuckles",
    "RMiddle2PIP",
    "RMiddle3DIP",
    "RMiddle4FingerTip",
    "RRing1Knuckles",
    "RRing2PIP",
    "RRing3DIP",
    "RRing4FingerTip",
    "RPinky1Knuckles",
    "RPinky2PIP",
    "RPinky3DIP",
    "RPinky4FingerTip",
];

/// The header of a movement CSV: `sequence,timestamp,` then `<label>_p,<label>_x,<label>_y`.
pub fn movement_header() -> Vec<String> {
    let mut h = vec!["sequence".to_string(), "timestamp".to_string()];
    for l in KEYPOINT_LABELS {
        h.extend([format!("{l}_p"), format!("{l}_x"), format!("{l}_y")]);
    }
    h
}

pub(super) fn io_err(path: &Path, e: impl std::fmt::Display) -> SimError {
    SimError::BadInput {
        what: "dataset output",
        message: format!("{}: {e}", path.display()),
    }
}

/// Columns of a gaze CSV: sequence and timestamp of the camera frame; ground truth: the point of
/// regard (m) and the goal fixated (-1: none, during saccades and on the start point); the eye
/// tracker's observation: the eye position (m), the unit gaze direction and the confidence in
/// [0, 1] (a dropout has confidence 0 and direction 0, 0, 0).
pub const GAZE_HEADER: [&str; 13] = [
    "sequence",
    "timestamp",
    "true_x",
    "true_y",
    "true_z",
    "true_target",
    "eye_x",
    "eye_y",
    "eye_z",
    "gaze_dx",
    "gaze_dy",
    "gaze_dz",
    "confidence",
];

pub(super) fn write_gaze_csv(
    path: &Path,
    frames: &[Frame],
    cfg: &GazeConfig,
    plan: &GazePlan,
    rng: &mut ChaCha8Rng,
) -> SimResult<()> {
    let mut w = csv::Writer::from_path(path).map_err(|e| io_err(path, e))?;
    w.write_record(GAZE_HEADER).map_err(|e| io_err(path, e))?;
    let mut tracker = Tracker::default();
    for f in frames {
        let truth = plan.sample(f.t, rng);
        let obs = track(cfg, &mut tracker, &truth, rng);
        let d = obs.direction.unwrap_or([0.0; 3]);
        let target = truth.target.map_or(-1, |g| g as i64);
        w.write_record([
            f.seq.to_string(),
            format!("{:.6}", f.t),
            format!("{:.6}", truth.point[0]),
            format!("{:.6}", truth.point[1]),
            format!("{:.6}", truth.point[2]),
            target.to_string(),
            format!("{:.6}", cfg.eye[0]),
            format!("{:.6}", cfg.eye[1]),
            format!("{:.6}", cfg.eye[2]),
            format!("{:.6}", d[0]),
            format!("{:.6}", d[1]),
            format!("{:.6}", d[2]),
            format!("{:.4}", obs.confidence),
        ])
        .map_err(|e| io_err(path, e))?;
    }
    w.flush().map_err(|e| io_err(path, e))
}

pub(super) fn write_movement_csv(path: &Path, frames: &[Frame]) -> SimResult<()> {
    let mut w = csv::Writer::from_path(path).map_err(|e| io_err(path, e))?;
    w.write_record(movement_header())
        .map_err(|e| io_err(path, e))?;
    for f in frames {
        let mut rec = vec![f.seq.to_string(), format!("{:.6}", f.t)];
        for p in &f.points {
            rec.extend([
                format!("{:.4}", p[0]),
                format!("{:.3}", p[1]),
                format!("{:.3}", p[2]),
            ]);
        }
        w.write_record(&rec).map_err(|e| io_err(path, e))?;
    }
    w.flush().map_err(|e| io_err(path, e))
}

pub(super) fn write_truth_csv(
    path: &Path,
    frames: &[Frame],
    motion: &impl Motion,
) -> SimResult<()> {
    let mut w = csv::Writer::from_path(path).map_err(|e| io_err(path, e))?;
    w.write_record([
        "sequence",
        "timestamp",
        "wrist_x",
        "wrist_y",
        "wrist_z",
        "aperture",
        "phase",
    ])
    .map_err(|e| io_err(path, e))?;
    for f in frames {
        let s = motion.at(f.t.min(motion.end_time()));
        w.write_record([
            f.seq.to_string(),
            format!("{:.6}", f.t),
            format!("{:.6}", s.wrist[0]),
            format!("{:.6}", s.wrist[1]),
            format!("{:.6}", s.wrist[2]),
            format!("{:.6}", s.aperture),
            format!("{:.6}", s.phase),
        ])
        .map_err(|e| io_err(path, e))?;
    }
    w.flush().map_err(|e| io_err(path, e))
}

/// Columns of `truth/variation.csv`: the movement's file, whether it switched goal (1/0), the
/// goal it started toward (-1 without a switch), when the switch was perceived (fraction of the
/// first reach's movement time, NaN without), whether it hesitated, the hesitation's centre
/// (fraction of movement time, NaN without), the start and endpoint offsets (m).
pub const VARIATION_HEADER: [&str; 12] = [
    "file",
    "switched",
    "first_goal",
    "switch_at",
    "hesitated",
    "hesitation_at",
    "start_dx",
    "start_dy",
    "start_dz",
    "end_dx",
    "end_dy",
    "end_dz",
];

/// One row of `truth/variation.csv` ([`VARIATION_HEADER`]).
pub fn variation_record(file: &str, v: &crate::human::variation::ReachVariation) -> [String; 12] {
    let f = |x: f64| format!("{x:.6}");
    [
        file.to_string(),
        u8::from(v.switch.is_some()).to_string(),
        v.switch.map_or("-1".into(), |s| s.first_goal.to_string()),
        v.switch.map_or("NaN".into(), |s| f(s.at_fraction)),
        u8::from(v.hesitation.is_some()).to_string(),
        v.hesitation.map_or("NaN".into(), |h| f(h.at_fraction)),
        f(v.start[0]),
        f(v.start[1]),
        f(v.start[2]),
        f(v.endpoint[0]),
        f(v.endpoint[1]),
        f(v.endpoint[2]),
    ]
}
