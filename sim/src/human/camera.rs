//! An OpenPose-like observation of the hand from the scene's fixed `sensor` camera.
//!
//! Contract: [`SensorCamera`] projects world points with the pinhole model of a named MJCF camera
//! (its pose and `fovy`, square pixels, principal point at the image centre). [`observe`] samples
//! a motion at the camera rate with timestamp jitter and returns frames of 22 keypoints as
//! (probability, x, y) in pixels, as [infogail-thesis]'s recordings have them: confidence about 0.8 on
//! average with temporally correlated dips that take the thumb and index below 0.6 more often
//! than the wrist, pixel noise that grows as confidence falls, occasional outliers, undetected
//! points written as (0, 0, 0), dropped frames (skipped sequence numbers), a sequence counter
//! that does not start at 0, `still_frames` frames before movement onset, and an end just before
//! contact. Every draw comes from the generator passed in.

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::traits::ModelType;
use rand::Rng;
use rand_distr::{Distribution, Normal};

use super::hand::HumanHand;
use super::state::Motion;
use crate::error::{SimError, SimResult};

/// Keypoint groups with their own confidence statistics.
fn is_thumb_or_index(k: usize) -> bool {
    (2..=9).contains(&k)
}

/// Camera and detector settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraConfig {
    /// Name of the MJCF camera.
    pub camera: String,
    /// Image width (px).
    pub width: u32,
    /// Image height (px).
    pub height: u32,
    /// Frame rate (Hz); the study recorded at 60 Hz.
    pub rate_hz: f64,
    /// Standard deviation of the timestamp jitter (s).
    pub timestamp_jitter: f64,
    /// Probability that a frame is dropped (its sequence number is skipped).
    pub drop_probability: f64,
    /// Still frames recorded before movement onset (the study's first 9 frames).
    pub still_frames: usize,
    /// Largest first sequence number (the counter does not start at 0).
    pub max_first_sequence: u64,
    /// Mean confidence of the wrist, palm and other fingers.
    pub confidence_mean: f64,
    /// Mean confidence of thumb and index points.
    pub thumb_index_confidence_mean: f64,
    /// Standard deviation of the slow (AR(1)) confidence fluctuation, wrist and others.
    pub confidence_sd: f64,
    /// Standard deviation of the slow confidence fluctuation of thumb and index points.
    pub thumb_index_confidence_sd: f64,
    /// Frame-to-frame correlation of the confidence fluctuation.
    pub confidence_correlation: f64,
    /// Pixel noise (px) of a fully confident detection; grows as confidence falls.
    pub pixel_noise: f64,
    /// Probability that a point under 0.6 confidence is an outlier of ~15 px.
    pub outlier_probability: f64,
    /// Probability that a whole movement's thumb is occluded (the study lost 2 of 715).
    pub occluded_movement_probability: f64,
}

impl Default for CameraConfig {
    fn default() -> Self {
        Self {
            camera: "sensor".into(),
            width: 640,
            height: 480,
            rate_hz: 60.0,
            timestamp_jitter: 0.0012,
            drop_probability: 0.02,
            still_frames: 9,
            max_first_sequence: 400,
            confidence_mean: 0.83,
            thumb_index_confidence_mean: 0.78,
            confidence_sd: 0.04,
            thumb_index_confidence_sd: 0.09,
            confidence_correlation: 0.85,
            pixel_noise: 0.6,
            outlier_probability: 0.3,
            occluded_movement_probability: 0.003,
        }
    }
}

/// A pinhole camera taken from the model.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorCamera {
    pos: [f64; 3],
    /// Row-major camera-to-world rotation (columns: image right, image up, backward).
    mat: [f64; 9],
    focal: f64,
    width: f64,
    height: f64,
}

impl SensorCamera {
    /// The named camera of `data`'s model, as placed by the last forward kinematics.
    pub fn from_data<M: ModelType>(
        data: &MjData<M>,
        name: &str,
        width: u32,
        height: u32,
    ) -> SimResult<Self> {
        let model = data.model();
        let id = crate::render::camera_id(model, name)?;
        let fovy = model.cam_fovy()[id].to_radians();
        if width == 0 || height == 0 {
            return Err(SimError::BadInput {
                what: "camera size",
                message: format!("{width}x{height}"),
            });
        }
        Ok(Self {
            pos: data.cam_xpos()[id],
            mat: data.cam_xmat()[id],
            focal: 0.5 * f64::from(height) / (0.5 * fovy).tan(),
            width: f64::from(width),
            height: f64::from(height),
        })
    }

    /// Pixel coordinates (x right, y down) of a world point, or `None` behind the camera.
    pub fn project(&self, p: [f64; 3]) -> Option<[f64; 2]> {
        let d = [p[0] - self.pos[0], p[1] - self.pos[1], p[2] - self.pos[2]];
        let m = &self.mat;
        let c = [
            m[0] * d[0] + m[3] * d[1] + m[6] * d[2],
            m[1] * d[0] + m[4] * d[1] + m[7] * d[2],
            m[2] * d[0] + m[5] * d[1] + m[8] * d[2],
        ];
        let depth = -c[2];
        if depth <= 1e-6 {
            return None;
        }
        Some([
            0.5 * self.width + self.focal * c[0] / depth,
            0.5 * self.height - self.focal * c[1] / depth,
        ])
    }

    /// Depth of a world point along the camera's viewing axis (m; negative behind it).
    pub fn depth(&self, p: [f64; 3]) -> f64 {
        let d = [p[0] - self.pos[0], p[1] - self.pos[1], p[2] - self.pos[2]];
        let m = &self.mat;
        -(m[2] * d[0] + m[5] * d[1] + m[8] * d[2])
    }

    /// The world point that projects to pixel `px` at `depth` (the inverse of
    /// [`SensorCamera::project`] on that depth's plane).
    pub fn unproject(&self, px: [f64; 2], depth: f64) -> [f64; 3] {
        let c = [
            (px[0] - 0.5 * self.width) * depth / self.focal,
            -(px[1] - 0.5 * self.height) * depth / self.focal,
            -depth,
        ];
        let m = &self.mat;
        [
            self.pos[0] + m[0] * c[0] + m[1] * c[1] + m[2] * c[2],
            self.pos[1] + m[3] * c[0] + m[4] * c[1] + m[5] * c[2],
            self.pos[2] + m[6] * c[0] + m[7] * c[1] + m[8] * c[2],
        ]
    }

    /// Focal length (px).
    pub fn focal(&self) -> f64 {
        self.focal
    }

    /// Image width and height (px).
    pub fn size(&self) -> [f64; 2] {
        [self.width, self.height]
    }
}

/// One camera frame: sequence number, timestamp and (probability, x, y) per keypoint.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Sequence number (increments by one per captured frame, dropped ones skipped).
    pub seq: u64,
    /// Timestamp (s).
    pub t: f64,
    /// (probability, x, y) for each of the 22 keypoints.
    pub points: [[f64; 3]; 22],
}

/// Observes `motion` through `camera`; see the module docs.
pub fn observe<M: ModelType>(
    hand: &HumanHand,
    data: &mut MjData<M>,
    camera: &SensorCamera,
    motion: &impl Motion,
    cfg: &CameraConfig,
    rng: &mut impl Rng,
) -> Vec<Frame> {
    let std = Normal::new(0.0, 1.0).expect("finite");
    let rho = cfg.confidence_correlation.clamp(0.0, 0.999);
    let innovation = (1.0 - rho * rho).sqrt();
    let occluded = rng.random_bool(cfg.occluded_movement_probability.clamp(0.0, 1.0));
    let mut slow = [0.0f64; 22];
    for (k, s) in slow.iter_mut().enumerate() {
        let sd = if is_thumb_or_index(k) {
            cfg.thumb_index_confidence_sd
        } else {
            cfg.confidence_sd
        };
        *s = sd * std.sample(rng);
    }
    let mut seq = rng.random_range(0..=cfg.max_first_sequence);
    let dt = 1.0 / cfg.rate_hz;
    let end = motion.end_time();
    let mut frames = Vec::new();
    let mut k = 0usize;
    loop {
        let t = (k as f64 * dt + cfg.timestamp_jitter * std.sample(rng)).max(0.0);
        if k as f64 * dt > end + 1e-9 {
            break;
        }
        k += 1;
        for (j, s) in slow.iter_mut().enumerate() {
            let sd = if is_thumb_or_index(j) {
                cfg.thumb_index_confidence_sd
            } else {
                cfg.confidence_sd
            };
            *s = rho * *s + innovation * sd * std.sample(rng);
        }
        let dropped = rng.random_bool(cfg.drop_probability.clamp(0.0, 1.0));
        let state = motion.at(t.min(end));
        let kp = hand.keypoints(data, state.wrist, state.quat, &hand.posture(state.aperture));
        let mut points = [[0.0; 3]; 22];
        for (j, p) in kp.iter().enumerate() {
            let mean = if is_thumb_or_index(j) {
                cfg.thumb_index_confidence_mean
            } else {
                cfg.confidence_mean
            };
            let mut conf = (mean + slow[j] + 0.02 * std.sample(rng)).clamp(0.0, 0.99);
            if occluded && (2..=5).contains(&j) {
                conf = (0.3 + 0.1 * std.sample(rng)).clamp(0.0, 0.55);
            }
            let Some([x, y]) = camera.project(*p) else {
                continue;
            };
            let [w, h] = camera.size();
            if conf < 0.05 || !(0.0..w).contains(&x) || !(0.0..h).contains(&y) {
                continue;
            }
            let sd = cfg.pixel_noise * (1.0 + 4.0 * (1.0 - conf));
            let mut px = [x + sd * std.sample(rng), y + sd * std.sample(rng)];
            if conf < 0.6 && rng.random_bool(cfg.outlier_probability.clamp(0.0, 1.0)) {
                px[0] += 15.0 * std.sample(rng);
                px[1] += 15.0 * std.sample(rng);
            }
            points[j] = [conf, px[0], px[1]];
        }
        if !dropped {
            frames.push(Frame { seq, t, points });
        }
        seq += 1;
    }
    frames
}
