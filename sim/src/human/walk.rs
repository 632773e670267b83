//! Walking approach: 2-D paths from a source to one of 9 destinations, as camera detections.
//!
//! Contract: [`walk`] is a pure function of (participant, layout, destination, seed). Paths are
//! up to 6.6 m, mostly straight with a minor turn (a smooth lateral deviation), with a smooth
//! start and stop, lateral gait sway at the step frequency, and detection noise, sampled at the
//! layout's camera rate (7-8 Hz in seed 000's study).

use rand::Rng;
use rand_distr::{Distribution, Normal};

use super::participant::Participant;
use super::profile::min_jerk;

/// Layout of the walking study.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WalkLayout {
    /// Centre of the source area (m).
    pub source: [f64; 2],
    /// Spread (standard deviation, m) of the start point around the source.
    pub source_spread: f64,
    /// The 9 destinations (m).
    pub destinations: Vec<[f64; 2]>,
    /// Detection rate (Hz).
    pub rate_hz: f64,
    /// Detection noise (m, standard deviation).
    pub detection_noise: f64,
    /// Standard deviation of the minor turn's lateral deviation (m).
    pub turn_sd: f64,
    /// Step frequency (Hz).
    pub step_frequency: f64,
    /// Time to speed up and to slow down (s).
    pub ramp: f64,
}

impl Default for WalkLayout {
    fn default() -> Self {
        let mut destinations = Vec::new();
        for d in [4.4, 5.4, 6.3] {
            for a in [-22f64, 0.0, 22.0] {
                let a = a.to_radians();
                destinations.push([d * a.cos(), d * a.sin()]);
            }
        }
        Self {
            source: [0.0, 0.0],
            source_spread: 0.15,
            destinations,
            rate_hz: 7.5,
            detection_noise: 0.04,
            turn_sd: 0.18,
            step_frequency: 1.8,
            ramp: 1.2,
        }
    }
}

/// One walked path.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WalkPath {
    /// Destination index.
    pub destination: usize,
    /// Detections: (t, x, y).
    pub samples: Vec<[f64; 3]>,
    /// True path length (m).
    pub length: f64,
    /// Walking time (s).
    pub duration: f64,
}

/// Draws a walk of `participant` to destination `dest`.
pub fn walk(
    participant: &Participant,
    layout: &WalkLayout,
    dest: usize,
    rng: &mut impl Rng,
) -> WalkPath {
    let std = Normal::new(0.0, 1.0).expect("finite");
    let start = [
        layout.source[0] + layout.source_spread * std.sample(rng),
        layout.source[1] + layout.source_spread * std.sample(rng),
    ];
    let end = layout.destinations[dest];
    let (dx, dy) = (end[0] - start[0], end[1] - start[1]);
    let length = (dx * dx + dy * dy).sqrt();
    let (ux, uy) = (dx / length, dy / length);
    let (nx, ny) = (-uy, ux);
    let turn = layout.turn_sd * std.sample(rng);
    let turn_at = rng.random_range(0.3..0.7);
    let speed = participant.walk_speed * (1.0 + 0.05 * std.sample(rng));
    // Trapezoid-like speed profile: cruise at `speed`, smooth ramps at both ends.
    let duration = length / speed + layout.ramp;
    let progress = |t: f64| {
        let r = layout.ramp;
        let cruise = duration - 2.0 * r;
        let v = speed;
        let d = if t < r {
            v * (t * t / (2.0 * r))
        } else if t < r + cruise {
            v * (r / 2.0 + (t - r))
        } else {
            let tt = (t - r - cruise).min(r);
            v * (r / 2.0 + cruise + tt - tt * tt / (2.0 * r))
        };
        (d / length).clamp(0.0, 1.0)
    };
    let phase0 = rng.random_range(0.0..std::f64::consts::TAU);
    let n = (duration * layout.rate_hz).floor() as usize;
    let samples = (0..=n)
        .map(|i| {
            let t = i as f64 / layout.rate_hz;
            let s = progress(t);
            // The minor turn: a smooth bump that peaks at `turn_at` and vanishes at both ends.
            let bump = if s < turn_at {
                min_jerk(s / turn_at)
            } else {
                1.0 - min_jerk((s - turn_at) / (1.0 - turn_at))
            };
            let moving = (s * (1.0 - s) * 4.0).min(1.0);
            let sway = participant.walk_sway
                * moving
                * (std::f64::consts::PI * layout.step_frequency * t + phase0).sin();
            let lat = turn * bump + sway;
            [
                t,
                start[0] + s * dx + lat * nx + layout.detection_noise * std.sample(rng),
                start[1] + s * dy + lat * ny + layout.detection_noise * std.sample(rng),
            ]
        })
        .collect();
    WalkPath {
        destination: dest,
        samples,
        length,
        duration,
    }
}
