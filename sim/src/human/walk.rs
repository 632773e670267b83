//! Walking approach: 2-D paths from a source to one of 9 destinations, as camera detections.
//!
//! Contract: [`walk`] is a pure function of (participant, layout, destination, seed). As in seed
//! 000's study, the nine destinations lie in a room at different headings and distances (2.4 to
//! 6.6 m: 4, 6, 8 and 11 steps of `step_length`), paths are mostly straight with a minor turn (a
//! smooth lateral deviation), gait initiation and termination take the first and last `ramp`
//! steps (speed rising from and falling to rest), the body sways laterally once per two steps,
//! and detections carry noise, at the layout's camera rate (7-8 Hz: 80-100 detections on the
//! longest path at the default walking speed). Detections are what a person detector on a fixed
//! camera gives: Gaussian jitter of `detection_noise` on every one and, with probability
//! `outlier_probability`, a gross error (the box put on a limb, a second person or the
//! background: displaced by `outlier_sd` per axis). The outlier draws are made for every
//! detection whatever the probability, so one seed gives the same path with and without them.
//! Layouts may set obstacles, which a path crossing one walks around (its minor turn replaced by
//! the detour, peaking where the path passes the obstacle), and stops, where the speed falls
//! smoothly to zero and rises again at a random point of the path (both drawn from a generator
//! of their own, [`WalkLayout::has_extras`]).

use rand::{Rng, SeedableRng};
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
    /// Share of detections that are gross errors of the detector (0 to below 1).
    pub outlier_probability: f64,
    /// Displacement of a gross error (m, standard deviation per axis).
    pub outlier_sd: f64,
    /// Standard deviation of the minor turn's lateral deviation (m).
    pub turn_sd: f64,
    /// Step length (m): the step rate is the walking speed over it.
    pub step_length: f64,
    /// Steps of gait initiation and of termination (speed ramps from and to rest).
    pub ramp: f64,
    /// Obstacles (x, y, radius; m) that a path crossing them walks around, passing the centre at
    /// radius + [`OBSTACLE_CLEARANCE`] on the side away from it.
    pub obstacles: Vec<[f64; 3]>,
    /// Share of walks with a stop on the way (0 to below 1).
    pub stop_probability: f64,
    /// Time a stop costs (s): the speed falls smoothly to zero and rises again.
    pub stop_duration: f64,
    /// Legacy: the sway frequency of datasets made before `step_length` (Hz); read so that
    /// their `config.toml` still loads, never used or written.
    #[serde(skip_serializing)]
    pub step_frequency: Option<f64>,
}

impl Default for WalkLayout {
    fn default() -> Self {
        // Nine headings 12 degrees apart; distances of 4, 6, 8 and 11 steps of 0.6 m, mixed so
        // that neither heading nor distance alone orders them.
        let placed = [
            (-48.0f64, 2.4),
            (-36.0, 4.8),
            (-24.0, 6.6),
            (-12.0, 3.6),
            (0.0, 6.6),
            (12.0, 2.4),
            (24.0, 4.8),
            (36.0, 6.6),
            (48.0, 3.6),
        ];
        let destinations = placed
            .iter()
            .map(|(a, d)| [d * a.to_radians().cos(), d * a.to_radians().sin()])
            .collect();
        Self {
            source: [0.0, 0.0],
            source_spread: 0.15,
            destinations,
            rate_hz: 7.5,
            detection_noise: 0.04,
            outlier_probability: 0.05,
            outlier_sd: 0.5,
            turn_sd: 0.12,
            step_length: 0.6,
            ramp: 1.0,
            obstacles: Vec::new(),
            stop_probability: 0.0,
            stop_duration: 1.0,
            step_frequency: None,
        }
    }
}

/// How far a walker keeps from an obstacle's edge (m): half a shoulder width plus a margin
/// (an assumption: pedestrians keep ~0.4 m from walls and furniture).
pub const OBSTACLE_CLEARANCE: f64 = 0.4;

impl WalkLayout {
    /// Whether obstacles or stops are set: without them no extra draw is made, so datasets
    /// made before they existed are unchanged.
    pub fn has_extras(&self) -> bool {
        !self.obstacles.is_empty() || self.stop_probability > 0.0
    }

    /// The detour a straight walk from `start` to `end` needs around the first obstacle in its
    /// way: (path fraction at the obstacle, lateral offset there along the left normal), if any.
    pub fn detour(&self, start: [f64; 2], end: [f64; 2]) -> Option<(f64, f64)> {
        let (dx, dy) = (end[0] - start[0], end[1] - start[1]);
        let length = (dx * dx + dy * dy).sqrt().max(1e-9);
        let (ux, uy) = (dx / length, dy / length);
        self.obstacles.iter().find_map(|o| {
            let (ox, oy) = (o[0] - start[0], o[1] - start[1]);
            let along = (ox * ux + oy * uy) / length;
            let left = -ox * uy + oy * ux;
            let keep = o[2] + OBSTACLE_CLEARANCE;
            let inside = (0.05..0.95).contains(&along) && left.abs() < keep;
            // Pass on the side away from the centre (right if the centre is left of the line).
            inside.then_some({
                (
                    along,
                    if left >= 0.0 {
                        left - keep
                    } else {
                        left + keep
                    },
                )
            })
        })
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
    let mut turn = layout.turn_sd * std.sample(rng);
    let mut turn_at = rng.random_range(0.3..0.7);
    let speed = participant.walk_speed * (1.0 + 0.05 * std.sample(rng));
    // Obstacles and stops draw from a generator of their own, seeded once from this one only
    // when they are set.
    let mut stop = None;
    if layout.has_extras() {
        let mut extra = rand_chacha::ChaCha8Rng::seed_from_u64(rng.random());
        if let Some((at, offset)) = layout.detour(start, end) {
            turn_at = at;
            turn = offset;
        }
        let (u, at): (f64, f64) = (extra.random(), extra.random_range(0.3..0.7));
        if u < layout.stop_probability && layout.stop_duration > 0.0 {
            stop = Some(at);
        }
    }
    let step_frequency = speed / layout.step_length;
    // Trapezoid-like speed profile: cruise at `speed`, with gait initiation and termination
    // (linear speed ramps) over the first and last `ramp` steps.
    let r = (layout.ramp / step_frequency).min(0.5 * length / speed);
    let walking = length / speed + r;
    // A stop slows the walk's clock around the moment it reaches the stop's path fraction: the
    // clock's rate 1 - (D / W) min_jerk_rate reaches 0 at the centre when W = 1.875 D.
    let stop = stop.map(|at: f64| {
        let width = 1.875 * layout.stop_duration;
        (at * walking - 0.5 * width, width, layout.stop_duration)
    });
    let duration = walking + stop.map_or(0.0, |s| s.2);
    let clock = |t: f64| match stop {
        None => t,
        Some((from, width, delay)) => t - delay * min_jerk((t - from) / width),
    };
    let progress = |t: f64| {
        let duration = walking;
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
            let s = progress(clock(t));
            // The minor turn: a smooth bump that peaks at `turn_at` and vanishes at both ends.
            let bump = if s < turn_at {
                min_jerk(s / turn_at)
            } else {
                1.0 - min_jerk((s - turn_at) / (1.0 - turn_at))
            };
            let moving = (s * (1.0 - s) * 4.0).min(1.0);
            let sway = participant.walk_sway
                * moving
                * (std::f64::consts::PI * step_frequency * t + phase0).sin();
            let lat = turn * bump + sway;
            let jitter = [std.sample(rng), std.sample(rng)];
            let (u, gross): (f64, [f64; 2]) = (rng.random(), [std.sample(rng), std.sample(rng)]);
            let out = if u < layout.outlier_probability {
                layout.outlier_sd
            } else {
                0.0
            };
            [
                t,
                start[0] + s * dx + lat * nx + layout.detection_noise * jitter[0] + out * gross[0],
                start[1] + s * dy + lat * ny + layout.detection_noise * jitter[1] + out * gross[1],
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
