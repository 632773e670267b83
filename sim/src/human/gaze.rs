//! Gaze: fixations that reach the intended goal before the hand does, and an eye tracker that
//! observes them.
//!
//! Contract: a [`GazePlan`] is a pure function of (participant-independent config, goals, goal,
//! hand onset, generator). The eyes fixate the hand's start, may glance at a distractor goal, then
//! saccade (`saccade` s) to the intended goal `lead` seconds before the hand's onset and stay
//! there; a share of plans (`late_probability`) instead look at another goal when the hand starts
//! and reach the intended one only after onset. The plan's times may be negative (the eyes moved before the recording began).
//! [`GazePlan::at`] is the noise-free point of regard; [`GazePlan::sample`] adds the eyes'
//! angular fixation noise (the ground truth of a dataset); [`track`] turns a true point of regard
//! into what an eye tracker reports: a unit gaze direction from the eye with angular noise that
//! grows as the sample's confidence falls, and dropouts (bursts of frames with confidence 0 and no
//! direction). [`gaze_trajectory`] samples a whole plan at the config's rate. Used for the gaze
//! prior p(G) of the target predictors ([target-pred]).

use rand::Rng;
use rand_distr::{Distribution, Normal};

use crate::math::{dist3, lerp3};

/// Gaze model and eye-tracker settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GazeConfig {
    /// Eye position (m).
    pub eye: [f64; 3],
    /// Mean time by which the gaze's arrival at the goal leads the hand's onset (s).
    pub lead_mean: f64,
    /// Standard deviation of that lead (s).
    pub lead_sd: f64,
    /// Probability of a glance at another goal first.
    pub distractor_probability: f64,
    /// Fixation noise (degrees, standard deviation).
    pub fixation_noise_deg: f64,
    /// Saccade duration (s).
    pub saccade: f64,
    /// Sample rate of [`gaze_trajectory`] (Hz); datasets sample gaze at every camera frame.
    pub rate_hz: f64,
    /// Eye-tracker angular noise at confidence 1 (degrees, standard deviation); it scales as
    /// 1 / confidence.
    pub tracker_noise_deg: f64,
    /// Standard deviation of the tracker's confidence below 1 (|N(0, sd)| is subtracted, the
    /// result clamped to [0.2, 1]).
    pub confidence_sd: f64,
    /// Probability per frame that a dropout (blink, lost pupil) begins.
    pub dropout_probability: f64,
    /// Mean length of a dropout (frames, geometric).
    pub dropout_frames: f64,
    /// Share of reaches whose gaze is still on another goal (a look-ahead to the next part)
    /// when the hand starts, arriving at the intended goal only `late_delay` later (0 to 1).
    pub late_probability: f64,
    /// Mean delay after the hand's onset of a late gaze's arrival (s; uniform over 0.5-1.5x).
    pub late_delay: f64,
}

impl Default for GazeConfig {
    fn default() -> Self {
        Self {
            eye: [0.75, -0.05, 1.25],
            lead_mean: 0.3,
            lead_sd: 0.08,
            distractor_probability: 0.3,
            fixation_noise_deg: 1.0,
            saccade: 0.04,
            rate_hz: 60.0,
            tracker_noise_deg: 0.7,
            confidence_sd: 0.15,
            dropout_probability: 0.01,
            dropout_frames: 6.0,
            late_probability: 0.0,
            late_delay: 0.25,
        }
    }
}

/// One gaze sample (ground truth).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GazeSample {
    /// Time (s).
    pub t: f64,
    /// Point of regard (m).
    pub point: [f64; 3],
    /// The goal being fixated, if any (None at the start point and during saccades).
    pub target: Option<usize>,
}

/// What an eye tracker reports at one frame.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrackerSample {
    /// Time (s).
    pub t: f64,
    /// Unit gaze direction from the eye (None during a dropout).
    pub direction: Option<[f64; 3]>,
    /// Confidence in [0, 1] (0 during a dropout).
    pub confidence: f64,
}

/// The fixation plan of one reach.
#[derive(Debug, Clone, PartialEq)]
pub struct GazePlan {
    /// (time the saccade to it starts, point, goal) in time order; the first holds from -inf.
    fixations: Vec<(f64, [f64; 3], Option<usize>)>,
    saccade: f64,
    eye: [f64; 3],
    noise: f64,
}

impl GazePlan {
    /// The plan for a reach from `start` toward `goals[goal]` whose hand onset is `onset` (s).
    pub fn new(
        cfg: &GazeConfig,
        start: [f64; 3],
        goals: &[[f64; 3]],
        goal: usize,
        onset: f64,
        rng: &mut impl Rng,
    ) -> Self {
        let std = Normal::new(0.0, 1.0).expect("finite");
        let saccade = cfg.saccade.max(1e-3);
        let arrive = onset - (cfg.lead_mean + cfg.lead_sd * std.sample(rng)).max(0.05);
        let mut fixations: Vec<(f64, [f64; 3], Option<usize>)> =
            vec![(f64::NEG_INFINITY, start, None)];
        if goals.len() > 1 && rng.random_bool(cfg.distractor_probability.clamp(0.0, 1.0)) {
            let mut other = rng.random_range(0..goals.len() - 1);
            if other >= goal {
                other += 1;
            }
            let glance = rng.random_range(0.12..0.25);
            fixations.push((arrive - glance - 2.0 * saccade, goals[other], Some(other)));
        }
        fixations.push((arrive - saccade, goals[goal], Some(goal)));
        // Late gazes draw after everything else, and only when they can happen.
        if cfg.late_probability > 0.0 && goals.len() > 1 {
            let (u, late): (f64, f64) = (rng.random(), rng.random_range(0.5..1.5));
            let mut other = rng.random_range(0..goals.len() - 1);
            if other >= goal {
                other += 1;
            }
            if u < cfg.late_probability {
                let arrive = onset + late * cfg.late_delay;
                fixations.truncate(1);
                fixations.push((arrive - 0.6 - saccade, goals[other], Some(other)));
                fixations.push((arrive - saccade, goals[goal], Some(goal)));
            }
        }
        Self {
            fixations,
            saccade,
            eye: cfg.eye,
            noise: cfg.fixation_noise_deg.to_radians(),
        }
    }

    /// Time the gaze arrives at the intended goal (s; negative if before the recording).
    pub fn arrival(&self) -> f64 {
        self.fixations[self.fixations.len() - 1].0 + self.saccade
    }

    /// The noise-free point of regard at `t` and the goal fixated (None during saccades and on
    /// the start point).
    pub fn at(&self, t: f64) -> ([f64; 3], Option<usize>) {
        let k = self.fixations.iter().rposition(|p| p.0 <= t).unwrap_or(0);
        let (t0, target, id) = self.fixations[k];
        if k == 0 {
            return (target, id);
        }
        let s = ((t - t0) / self.saccade).clamp(0.0, 1.0);
        let p = lerp3(self.fixations[k - 1].1, target, s);
        (p, if s >= 1.0 { id } else { None })
    }

    /// The true point of regard at `t`: [`GazePlan::at`] plus angular fixation noise.
    pub fn sample(&self, t: f64, rng: &mut impl Rng) -> GazeSample {
        let std = Normal::new(0.0, 1.0).expect("finite");
        let (p, target) = self.at(t);
        let r = dist3(self.eye, p) * self.noise;
        let point = [p[0] + r * std.sample(rng), p[1] + r * std.sample(rng), p[2]];
        GazeSample { t, point, target }
    }
}

/// An eye tracker's dropout state between frames.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Tracker {
    dropped: bool,
}

/// What the tracker in `state` reports for the true sample `truth`; see the module docs.
pub fn track(
    cfg: &GazeConfig,
    state: &mut Tracker,
    truth: &GazeSample,
    rng: &mut impl Rng,
) -> TrackerSample {
    let std = Normal::new(0.0, 1.0).expect("finite");
    // Draw the same numbers every frame so a dropout does not shift later frames' noise.
    let start_drop = rng.random_bool(cfg.dropout_probability.clamp(0.0, 1.0));
    let end_drop = rng.random_bool((1.0 / cfg.dropout_frames.max(1.0)).clamp(0.0, 1.0));
    let c = (1.0 - (cfg.confidence_sd * std.sample(rng)).abs()).clamp(0.2, 1.0);
    let (n1, n2) = (std.sample(rng), std.sample(rng));
    state.dropped = if state.dropped { !end_drop } else { start_drop };
    if state.dropped {
        return TrackerSample {
            t: truth.t,
            direction: None,
            confidence: 0.0,
        };
    }
    let d = unit([
        truth.point[0] - cfg.eye[0],
        truth.point[1] - cfg.eye[1],
        truth.point[2] - cfg.eye[2],
    ]);
    // Two unit vectors orthogonal to d for the angular noise.
    let helper = if d[2].abs() < 0.9 {
        [0.0, 0.0, 1.0]
    } else {
        [1.0, 0.0, 0.0]
    };
    let u = unit(cross(d, helper));
    let v = cross(d, u);
    let sd = cfg.tracker_noise_deg.to_radians() / c;
    let (a, b) = (sd * n1, sd * n2);
    TrackerSample {
        t: truth.t,
        direction: Some(unit([
            d[0] + a * u[0] + b * v[0],
            d[1] + a * u[1] + b * v[1],
            d[2] + a * u[2] + b * v[2],
        ])),
        confidence: c,
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt().max(1e-12);
    [a[0] / n, a[1] / n, a[2] / n]
}

/// Gaze from time 0 to `end` for a reach from `start` toward `goals[goal]` with onset `onset`,
/// sampled at `cfg.rate_hz`.
pub fn gaze_trajectory(
    cfg: &GazeConfig,
    start: [f64; 3],
    goals: &[[f64; 3]],
    goal: usize,
    onset: f64,
    end: f64,
    rng: &mut impl Rng,
) -> Vec<GazeSample> {
    let plan = GazePlan::new(cfg, start, goals, goal, onset, rng);
    let n = (end * cfg.rate_hz).floor() as usize;
    (0..=n)
        .map(|i| plan.sample(i as f64 / cfg.rate_hz, rng))
        .collect()
}
