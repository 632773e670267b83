//! What a dataset is made of: its kind and every setting, range-checked.
//!
//! Contract: [`DatasetConfig`] loads from TOML with unknown fields refused, every field
//! documented and defaulted; [`validate`] names the first field out of range by its full path.

use std::path::PathBuf;

use crate::error::{SimResult, bad_input};
use crate::human::camera::CameraConfig;
use crate::human::detector::Detector3dConfig;
use crate::human::gaze::GazeConfig;
use crate::human::layout::{GraspLayout, HandoverLayout};
use crate::human::level::Level;
use crate::human::participant::Population;
use crate::human::variation::ReachVariability;
use crate::human::walk::WalkLayout;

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
    /// Difficulty level: picks the defaults of every other field ([`Level`]).
    pub level: Level,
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
    /// How reaches depart from the plain transport (grasp data; all off at `easy`).
    pub reach: ReachVariability,
    /// Handover layout.
    pub handover: HandoverLayout,
    /// Walking layout.
    pub walk: WalkLayout,
    /// Camera and detector.
    pub camera: CameraConfig,
    /// The 3-D wrist detector whose detections reach predictors read (off at `easy`).
    pub detector: Detector3dConfig,
    /// Gaze and eye tracker (grasp and handover data).
    pub gaze: GazeConfig,
    /// Scene file providing the human hand and the sensor camera.
    pub scene: PathBuf,
}

impl Default for DatasetConfig {
    fn default() -> Self {
        Self {
            kind: DatasetKind::Grasp,
            level: Level::Easy,
            participants: 8,
            per_goal: 10,
            seed: 0,
            sizes: vec![0.025, 0.055, 0.075],
            population: Population::default(),
            grasp: GraspLayout::default(),
            reach: ReachVariability::default(),
            handover: HandoverLayout::default(),
            walk: WalkLayout::default(),
            camera: CameraConfig::default(),
            detector: Detector3dConfig::default(),
            gaze: GazeConfig::default(),
            scene: PathBuf::from(crate::DEFAULT_SCENE),
        }
    }
}

/// Size label used in file names.
pub fn size_label(i: usize) -> &'static str {
    ["S", "M", "L", "XL"].get(i).copied().unwrap_or("X")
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
    cfg.reach.validate()?;
    cfg.detector.validate()?;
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
    for o in &w.obstacles {
        all_finite("walk.obstacles", o)?;
        in_range("walk.obstacles (radius)", o[2], 0.0, 20.0)?;
    }
    probability_below_one("walk.stop_probability", w.stop_probability)?;
    in_range("walk.stop_duration", w.stop_duration, 0.0, 30.0)?;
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
    in_range("gaze.late_probability", z.late_probability, 0.0, 1.0)?;
    in_range("gaze.late_delay", z.late_delay, 0.0, 5.0)?;
    Ok(())
}
