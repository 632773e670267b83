//! The state of the human hand at one instant, and sampled trajectories of it.
//!
//! Contract: plain data shared by every motion model, the playback and the camera model.

/// What a motion model says about the hand at one time.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HandState {
    /// Time (s) from the start of the recording.
    pub t: f64,
    /// Wrist position (m, world frame).
    pub wrist: [f64; 3],
    /// Wrist orientation (w, x, y, z).
    pub quat: [f64; 4],
    /// Thumb-index aperture (m).
    pub aperture: f64,
    /// Movement phase: 0 before onset, rising to 1 at contact (or at the end of transport).
    pub phase: f64,
}

/// A motion that can be evaluated at any time.
pub trait Motion {
    /// The hand at time `t`.
    fn at(&self, t: f64) -> HandState;
    /// Time at which the recorded part of the motion ends (s).
    fn end_time(&self) -> f64;

    /// Samples the motion every `dt` seconds from 0 to [`Motion::end_time`] inclusive.
    fn sample(&self, dt: f64) -> Vec<HandState> {
        let n = (self.end_time() / dt).floor() as usize;
        (0..=n).map(|i| self.at(i as f64 * dt)).collect()
    }
}

/// A motion given by samples, linearly interpolated between them (positions, aperture, phase)
/// and held at the ends; orientations are taken from the nearest earlier sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledMotion {
    /// The samples, by increasing time (at least one).
    pub states: Vec<HandState>,
}

impl Motion for SampledMotion {
    fn at(&self, t: f64) -> HandState {
        let s = &self.states;
        let k = s.partition_point(|x| x.t <= t);
        if k == 0 {
            return s[0];
        }
        if k >= s.len() {
            return s[s.len() - 1];
        }
        let (a, b) = (&s[k - 1], &s[k]);
        let w = if b.t > a.t {
            (t - a.t) / (b.t - a.t)
        } else {
            0.0
        };
        let lerp = |x: f64, y: f64| x + w * (y - x);
        HandState {
            t,
            wrist: [0, 1, 2].map(|i| lerp(a.wrist[i], b.wrist[i])),
            quat: a.quat,
            aperture: lerp(a.aperture, b.aperture),
            phase: lerp(a.phase, b.phase),
        }
    }

    fn end_time(&self) -> f64 {
        self.states.last().map_or(0.0, |s| s.t)
    }
}
