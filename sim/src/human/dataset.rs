//! Synthetic datasets in the layout of the source studies.
//!
//! Contract: [`generate`] writes a dataset folder atomically (into a temporary sibling that is
//! renamed at the end; an existing non-empty output folder is an error). Grasp and handover data:
//! one OpenPose-layout CSV per movement in `movements/` (sequence number, timestamp, then
//! probability, x, y for each of the 22 keypoints, with a header naming them), `manifest.csv`
//! (file, participant, object size, goal, seed), per movement a ground-truth CSV in metres in
//! `truth/` (3-D wrist, aperture, phase per frame) and `truth/summary.csv` (movement time, MGA and
//! its time, contact time, index of difficulty), and per movement a gaze CSV in `gaze/` (one row
//! per camera frame: the true point of regard and fixated goal, then the eye tracker's
//! observation; columns in [`GAZE_HEADER`]; datasets written before gaze existed have no `gaze/`
//! and still load). Walking data: `paths/` CSVs of (t, x, y)
//! detections and a manifest with the destination. The resolved config is saved as `config.toml`.
//! Movement `m` draws only from its own generator stream `(seed, m)` (its gaze from a second
//! stream, [`gaze_rng`], so adding gaze left the movement files unchanged), so the files are
//! byte-identical for a seed whatever the thread count.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::traits::ModelType;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::camera::{CameraConfig, Frame, SensorCamera, observe};
use super::gaze::{GazeConfig, GazePlan, Tracker, track};
use super::grasp::{GraspMovement, GraspTruth};
use super::hand::HumanHand;
use super::handover::HandoverMotion;
use super::layout::{GraspLayout, HandoverLayout};
use super::participant::Population;
use super::state::Motion;
use super::walk::{WalkLayout, walk};
use crate::error::{SimError, SimResult, bad_input};
use crate::math::rotate;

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

/// What to generate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DatasetKind {
    /// Reach-to-grasp of cubes on the table ([infogail-thesis]'s study).
    Grasp,
    /// Handover reaches carrying a cube to a location in front of the robot.
    Handover,
    /// Walking approaches to 9 destinations ([target-pred]'s study).
    Walk,
}

/// Dataset generation settings (saved as `config.toml` beside the data).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DatasetConfig {
    /// Kind of dataset.
    pub kind: DatasetKind,
    /// Participants (default 8 for grasping; use 14 for walking as in [target-pred]).
    pub participants: usize,
    /// Movements per participant, goal and (for grasping) cube size.
    pub per_goal: usize,
    /// Master seed.
    pub seed: u64,
    /// Cube edges (m): small, medium, large.
    pub sizes: Vec<f64>,
    /// The population of participants.
    pub population: Population,
    /// Grasp layout.
    pub grasp: GraspLayout,
    /// Handover layout.
    pub handover: HandoverLayout,
    /// Walking layout.
    pub walk: WalkLayout,
    /// Camera and detector.
    pub camera: CameraConfig,
    /// Gaze and eye tracker (grasp and handover data).
    pub gaze: GazeConfig,
    /// Scene file providing the human hand and the sensor camera.
    pub scene: PathBuf,
}

impl Default for DatasetConfig {
    fn default() -> Self {
        Self {
            kind: DatasetKind::Grasp,
            participants: 8,
            per_goal: 10,
            seed: 0,
            sizes: vec![0.025, 0.055, 0.075],
            population: Population::default(),
            grasp: GraspLayout::default(),
            handover: HandoverLayout::default(),
            walk: WalkLayout::default(),
            camera: CameraConfig::default(),
            gaze: GazeConfig::default(),
            scene: PathBuf::from(crate::DEFAULT_SCENE),
        }
    }
}

/// One movement to generate.
#[derive(Debug, Clone, Copy)]
struct Job {
    index: usize,
    participant: usize,
    size_index: usize,
    goal: usize,
    rep: usize,
}

/// Size label used in file names.
pub fn size_label(i: usize) -> &'static str {
    ["S", "M", "L", "XL"].get(i).copied().unwrap_or("X")
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> SimError {
    SimError::BadInput {
        what: "dataset output",
        message: format!("{}: {e}", path.display()),
    }
}

/// What [`generate`] wrote.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DatasetSummary {
    /// Output folder.
    pub dir: PathBuf,
    /// Movements (or paths) written.
    pub movements: usize,
    /// Camera frames (or detections) written.
    pub frames: usize,
}

/// The generator of movement `index` for a seed (its own stream).
pub fn job_rng(seed: u64, index: usize) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed ^ 0x0da7_a5e7);
    r.set_stream(1000 + index as u64);
    r
}

/// The generator of movement `index`'s gaze for a seed (a stream of its own, apart from
/// [`job_rng`]'s).
pub fn gaze_rng(seed: u64, index: usize) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed ^ 0x6a2e_0001);
    r.set_stream(1_000_000 + index as u64);
    r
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

fn write_gaze_csv(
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

fn write_movement_csv(path: &Path, frames: &[Frame]) -> SimResult<()> {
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

fn write_truth_csv(path: &Path, frames: &[Frame], motion: &impl Motion) -> SimResult<()> {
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

/// A grasp movement of a job (the same function the dataset and the tests use).
pub fn grasp_movement<M: ModelType>(
    cfg: &DatasetConfig,
    hand: &HumanHand,
    data: &mut MjData<M>,
    participant: usize,
    size_index: usize,
    goal: usize,
    rng: &mut ChaCha8Rng,
) -> GraspMovement {
    let p = cfg.population.participant(cfg.seed, participant);
    let size = cfg.sizes[size_index];
    let center = cfg.grasp.cube_center(goal, size);
    let mid = rotate(cfg.grasp.grasp_quat, hand.tip_midpoint(data, size));
    let wrist_goal = [center[0] - mid[0], center[1] - mid[1], center[2] - mid[2]];
    let onset = cfg.camera.still_frames as f64 / cfg.camera.rate_hz;
    GraspMovement::new(
        &p,
        goal,
        cfg.grasp.start,
        wrist_goal,
        cfg.grasp.start_quat,
        cfg.grasp.grasp_quat,
        size,
        onset,
        cfg.grasp.end_before_contact,
        rng,
    )
}

/// Checks every field's range; errors name the field by its full path (`walk.ramp`).
pub fn validate(cfg: &DatasetConfig) -> SimResult<()> {
    use crate::check::{all_finite, finite, in_range, positive, probability_below_one, quaternion};
    if cfg.participants == 0 {
        return bad_input("participants", "must be at least 1");
    }
    if cfg.per_goal == 0 {
        return bad_input("per_goal", "must be at least 1");
    }
    if cfg.sizes.is_empty() || cfg.sizes.iter().any(|s| !(0.005..=0.2).contains(s)) {
        return bad_input(
            "sizes",
            format!("{:?}: expected edges in 0.005..0.2 m", cfg.sizes),
        );
    }
    let goals = match cfg.kind {
        DatasetKind::Grasp => cfg.grasp.goals.len(),
        DatasetKind::Handover => cfg.handover.goals.len(),
        DatasetKind::Walk => cfg.walk.destinations.len(),
    };
    if goals == 0 {
        return bad_input("goals", "the layout has no goals");
    }
    cfg.population.validate()?;
    let g = &cfg.grasp;
    all_finite("grasp.start", &g.start)?;
    all_finite("grasp.goals", &g.goals.concat())?;
    finite("grasp.table_height", g.table_height)?;
    quaternion("grasp.start_quat", &g.start_quat)?;
    quaternion("grasp.grasp_quat", &g.grasp_quat)?;
    in_range("grasp.end_before_contact", g.end_before_contact, 0.0, 1.0)?;
    let h = &cfg.handover;
    all_finite("handover.start", &h.start)?;
    all_finite("handover.goals", &h.goals.concat())?;
    quaternion("handover.quat", &h.quat)?;
    positive("handover.tolerance", h.tolerance, 1.0)?;
    in_range("handover.hold", h.hold, 0.0, 60.0)?;
    let w = &cfg.walk;
    all_finite("walk.source", &w.source)?;
    in_range("walk.source_spread", w.source_spread, 0.0, 10.0)?;
    all_finite("walk.destinations", &w.destinations.concat())?;
    positive("walk.rate_hz", w.rate_hz, 1000.0)?;
    in_range("walk.detection_noise", w.detection_noise, 0.0, 10.0)?;
    probability_below_one("walk.outlier_probability", w.outlier_probability)?;
    in_range("walk.outlier_sd", w.outlier_sd, 0.0, 10.0)?;
    in_range("walk.turn_sd", w.turn_sd, 0.0, std::f64::consts::PI)?;
    positive("walk.step_length", w.step_length, 3.0)?;
    in_range("walk.ramp", w.ramp, 0.0, 10.0)?;
    let c = &cfg.camera;
    if c.width == 0 || c.height == 0 {
        return bad_input(
            "camera.width",
            format!("{}x{}: expected a positive size", c.width, c.height),
        );
    }
    positive("camera.rate_hz", c.rate_hz, 1000.0)?;
    in_range(
        "camera.timestamp_jitter",
        c.timestamp_jitter,
        0.0,
        1.0 / c.rate_hz,
    )?;
    probability_below_one("camera.drop_probability", c.drop_probability)?;
    in_range("camera.confidence_mean", c.confidence_mean, 0.0, 1.0)?;
    in_range(
        "camera.thumb_index_confidence_mean",
        c.thumb_index_confidence_mean,
        0.0,
        1.0,
    )?;
    in_range("camera.confidence_sd", c.confidence_sd, 0.0, 1.0)?;
    in_range(
        "camera.thumb_index_confidence_sd",
        c.thumb_index_confidence_sd,
        0.0,
        1.0,
    )?;
    in_range(
        "camera.confidence_correlation",
        c.confidence_correlation,
        -1.0,
        1.0,
    )?;
    in_range("camera.pixel_noise", c.pixel_noise, 0.0, 1000.0)?;
    in_range(
        "camera.outlier_probability",
        c.outlier_probability,
        0.0,
        1.0,
    )?;
    in_range(
        "camera.occluded_movement_probability",
        c.occluded_movement_probability,
        0.0,
        1.0,
    )?;
    let z = &cfg.gaze;
    all_finite("gaze.eye", &z.eye)?;
    in_range("gaze.lead_mean", z.lead_mean, 0.0, 5.0)?;
    in_range("gaze.lead_sd", z.lead_sd, 0.0, 5.0)?;
    in_range(
        "gaze.distractor_probability",
        z.distractor_probability,
        0.0,
        1.0,
    )?;
    in_range("gaze.fixation_noise_deg", z.fixation_noise_deg, 0.0, 30.0)?;
    positive("gaze.saccade", z.saccade, 1.0)?;
    positive("gaze.rate_hz", z.rate_hz, 10_000.0)?;
    in_range("gaze.tracker_noise_deg", z.tracker_noise_deg, 0.0, 30.0)?;
    in_range("gaze.confidence_sd", z.confidence_sd, 0.0, 1.0)?;
    probability_below_one("gaze.dropout_probability", z.dropout_probability)?;
    in_range("gaze.dropout_frames", z.dropout_frames, 1.0, 10_000.0)?;
    Ok(())
}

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

/// Generates a dataset into `out`; see the module docs.
pub fn generate(cfg: &DatasetConfig, out: &Path) -> SimResult<DatasetSummary> {
    generate_with_progress(cfg, out, &|_| {})
}

/// [`generate`], calling `progress(done)` after each movement (from worker threads). Before
/// anything is written the size is estimated ([`estimate`]) and a dataset that would not fit
/// on the disk is refused, saying how much it would need.
pub fn generate_with_progress(
    cfg: &DatasetConfig,
    out: &Path,
    progress: &(dyn Fn(u64) + Sync),
) -> SimResult<DatasetSummary> {
    validate(cfg)?;
    let est = estimate(cfg)?;
    // The nearest existing folder above `out` is on the disk the dataset will go to.
    let probe = out
        .ancestors()
        .skip(1)
        .find(|a| !a.as_os_str().is_empty() && a.exists())
        .unwrap_or(Path::new("."));
    if let Some(free) = free_bytes(probe)
        && est.bytes > free
    {
        return Err(SimError::bad(
            "dataset size",
            format!(
                "{} movements would need about {:.1} GB, but {} has {:.1} GB free",
                est.movements,
                est.bytes as f64 / 1e9,
                probe.display(),
                free as f64 / 1e9
            ),
        ));
    }
    let (movements, frames) = crate::publish::publish_dir(out, io_err, |tmp| {
        let counts = match cfg.kind {
            DatasetKind::Walk => generate_walk(cfg, tmp, progress),
            DatasetKind::Grasp | DatasetKind::Handover => generate_hand(cfg, tmp, progress),
        }?;
        let toml = toml::to_string_pretty(cfg).map_err(|e| io_err(tmp, e))?;
        fs::write(tmp.join("config.toml"), toml).map_err(|e| io_err(tmp, e))?;
        Ok(counts)
    })?;
    Ok(DatasetSummary {
        dir: out.to_path_buf(),
        movements,
        frames,
    })
}

/// Writes movement `job`'s gaze CSV (`gaze/<file>`) from its own generator stream.
#[allow(clippy::too_many_arguments)]
fn gaze_file(
    cfg: &DatasetConfig,
    dir: &Path,
    file: &str,
    frames: &[Frame],
    start: [f64; 3],
    goals: &[[f64; 3]],
    job: &Job,
    onset: f64,
) -> SimResult<()> {
    let mut rng = gaze_rng(cfg.seed, job.index);
    let plan = GazePlan::new(&cfg.gaze, start, goals, job.goal, onset, &mut rng);
    write_gaze_csv(
        &dir.join("gaze").join(file),
        frames,
        &cfg.gaze,
        &plan,
        &mut rng,
    )
}

fn generate_hand(
    cfg: &DatasetConfig,
    dir: &Path,
    progress: &(dyn Fn(u64) + Sync),
) -> SimResult<(usize, usize)> {
    let model = crate::scene::load_model(&cfg.scene)?;
    let hand = HumanHand::new(&model)?;
    let camera = {
        let mut d = model.make_data();
        d.forward();
        SensorCamera::from_data(&d, &cfg.camera.camera, cfg.camera.width, cfg.camera.height)?
    };
    let (goals, sizes) = match cfg.kind {
        DatasetKind::Grasp => (cfg.grasp.goals.len(), cfg.sizes.len()),
        _ => (cfg.handover.goals.len(), cfg.sizes.len()),
    };
    // Jobs in participant, size, goal, repetition order, decoded from their index (no list of
    // all jobs is held).
    let n = cfg.participants * sizes * goals * cfg.per_goal;
    let job = |index: usize| Job {
        index,
        participant: index / (sizes * goals * cfg.per_goal),
        size_index: index / (goals * cfg.per_goal) % sizes,
        goal: index / cfg.per_goal % goals,
        rep: index % cfg.per_goal,
    };
    let done = std::sync::atomic::AtomicU64::new(0);
    for sub in ["movements", "truth", "gaze"] {
        fs::create_dir_all(dir.join(sub)).map_err(|e| io_err(dir, e))?;
    }
    let results: Vec<SimResult<(String, usize, Option<GraspTruth>)>> = (0..n)
        .into_par_iter()
        .map_init(
            || model.make_data(),
            |data, index| {
                let job = &job(index);
                let mut rng = job_rng(cfg.seed, job.index);
                let file = format!(
                    "p{:02}_{}_g{}_{:03}.csv",
                    job.participant,
                    size_label(job.size_index),
                    job.goal,
                    job.rep
                );
                let (frames, truth) = match cfg.kind {
                    DatasetKind::Grasp => {
                        let m = grasp_movement(
                            cfg,
                            &hand,
                            data,
                            job.participant,
                            job.size_index,
                            job.goal,
                            &mut rng,
                        );
                        let frames = observe(&hand, data, &camera, &m, &cfg.camera, &mut rng);
                        write_truth_csv(&dir.join("truth").join(&file), &frames, &m)?;
                        let size = cfg.sizes[job.size_index];
                        let goals: Vec<[f64; 3]> = (0..cfg.grasp.goals.len())
                            .map(|g| cfg.grasp.cube_center(g, size))
                            .collect();
                        let onset = cfg.camera.still_frames as f64 / cfg.camera.rate_hz;
                        gaze_file(
                            cfg,
                            dir,
                            &file,
                            &frames,
                            cfg.grasp.start,
                            &goals,
                            job,
                            onset,
                        )?;
                        (frames, Some(m.truth))
                    }
                    _ => {
                        let p = cfg.population.participant(cfg.seed, job.participant);
                        let onset = cfg.camera.still_frames as f64 / cfg.camera.rate_hz;
                        let m = HandoverMotion::new(
                            &p,
                            &cfg.handover,
                            job.goal,
                            cfg.sizes[job.size_index],
                            onset,
                            &mut rng,
                        );
                        let frames = observe(&hand, data, &camera, &m, &cfg.camera, &mut rng);
                        write_truth_csv(&dir.join("truth").join(&file), &frames, &m)?;
                        let start = cfg.handover.start;
                        gaze_file(
                            cfg,
                            dir,
                            &file,
                            &frames,
                            start,
                            &cfg.handover.goals,
                            job,
                            onset,
                        )?;
                        (frames, None)
                    }
                };
                write_movement_csv(&dir.join("movements").join(&file), &frames)?;
                progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
                Ok((file, frames.len(), truth))
            },
        )
        .collect();
    let manifest_path = dir.join("manifest.csv");
    let mut manifest =
        csv::Writer::from_path(&manifest_path).map_err(|e| io_err(&manifest_path, e))?;
    manifest
        .write_record(["file", "participant", "object_size", "goal", "seed"])
        .map_err(|e| io_err(&manifest_path, e))?;
    let summary_path = dir.join("truth").join("summary.csv");
    let mut summary =
        csv::Writer::from_path(&summary_path).map_err(|e| io_err(&summary_path, e))?;
    summary
        .write_record([
            "file",
            "movement_time",
            "index_of_difficulty",
            "mga",
            "t_mga",
            "onset",
            "contact_time",
        ])
        .map_err(|e| io_err(&summary_path, e))?;
    let mut frames_total = 0;
    for (index, r) in results.into_iter().enumerate() {
        let job = job(index);
        let (file, n, truth) = r?;
        frames_total += n;
        manifest
            .write_record([
                format!("movements/{file}"),
                job.participant.to_string(),
                format!("{}", cfg.sizes[job.size_index]),
                job.goal.to_string(),
                cfg.seed.to_string(),
            ])
            .map_err(|e| io_err(&manifest_path, e))?;
        if let Some(t) = truth {
            summary
                .write_record([
                    file,
                    format!("{:.6}", t.movement_time),
                    format!("{:.6}", t.index_of_difficulty),
                    format!("{:.6}", t.mga),
                    format!("{:.6}", t.t_mga),
                    format!("{:.6}", t.onset),
                    format!("{:.6}", t.contact_time),
                ])
                .map_err(|e| io_err(&summary_path, e))?;
        }
    }
    manifest.flush().map_err(|e| io_err(&manifest_path, e))?;
    summary.flush().map_err(|e| io_err(&summary_path, e))?;
    Ok((n, frames_total))
}

fn generate_walk(
    cfg: &DatasetConfig,
    dir: &Path,
    progress: &(dyn Fn(u64) + Sync),
) -> SimResult<(usize, usize)> {
    fs::create_dir_all(dir.join("paths")).map_err(|e| io_err(dir, e))?;
    let manifest_path = dir.join("manifest.csv");
    let mut manifest =
        csv::Writer::from_path(&manifest_path).map_err(|e| io_err(&manifest_path, e))?;
    manifest
        .write_record([
            "file",
            "participant",
            "destination",
            "length",
            "duration",
            "seed",
        ])
        .map_err(|e| io_err(&manifest_path, e))?;
    let mut index = 0;
    let mut frames = 0;
    for participant in 0..cfg.participants {
        let p = cfg.population.participant(cfg.seed, participant);
        for dest in 0..cfg.walk.destinations.len() {
            for rep in 0..cfg.per_goal {
                let mut rng = job_rng(cfg.seed, index);
                index += 1;
                let path = walk(&p, &cfg.walk, dest, &mut rng);
                let file = format!("paths/p{participant:02}_d{dest}_{rep:03}.csv");
                let full = dir.join(&file);
                let mut f =
                    std::io::BufWriter::new(fs::File::create(&full).map_err(|e| io_err(&full, e))?);
                writeln!(f, "t,x,y").map_err(|e| io_err(&full, e))?;
                for s in &path.samples {
                    writeln!(f, "{:.4},{:.5},{:.5}", s[0], s[1], s[2])
                        .map_err(|e| io_err(&full, e))?;
                }
                f.flush().map_err(|e| io_err(&full, e))?;
                frames += path.samples.len();
                progress(index as u64);
                manifest
                    .write_record([
                        file,
                        participant.to_string(),
                        dest.to_string(),
                        format!("{:.4}", path.length),
                        format!("{:.4}", path.duration),
                        cfg.seed.to_string(),
                    ])
                    .map_err(|e| io_err(&manifest_path, e))?;
            }
        }
    }
    manifest.flush().map_err(|e| io_err(&manifest_path, e))?;
    Ok((index, frames))
}
