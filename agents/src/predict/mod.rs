//! Target and trajectory predictors with one interface, and the way each turns its forecast into
//! a distribution over candidate goals.
//!
//! Contract: a [`Predictor`] observes one timestamped position at a time (of a fixed dimension,
//! 2 for walking, 3 for reaching); at any time it may make a prediction ([`Predictor::predict`]):
//! a forecast endpoint (where the motion will stop, within a horizon) and a distribution over the
//! goals, or `None` when it has too little to go on (that is what availability counts). Goal
//! distributions from a single endpoint are [`goal_distribution`]: p(G) proportional to
//! exp(-d(G)^2 / (2 s^2)), d the distance of the goal to the endpoint, s a documented scale.
//! Eye-tracker samples arrive through [`Predictor::observe_gaze`], each before the first position
//! of a later time.
//! Every random draw comes from a generator seeded through the predictor's config.

pub mod kalman;
pub mod linear;
pub mod particle;

/// Errors of the predictors.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PredictError {
    /// An observation of the wrong dimension.
    #[error("observation has {got} values, the predictor expects {expected}")]
    Dimension {
        /// Configured dimension.
        expected: usize,
        /// Received.
        got: usize,
    },
    /// A non-finite observation or time, or time going backwards.
    #[error("bad observation: {0}")]
    Bad(String),
    /// A setting out of its range, named by its field.
    #[error("bad setting: {0}")]
    Config(String),
}

/// A prediction made at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// Forecast endpoint (where the motion stops, or its position at the horizon).
    pub endpoint: Vec<f64>,
    /// Probability of each goal (sums to 1).
    pub goals: Vec<f64>,
}

impl Prediction {
    /// The most probable goal.
    pub fn best(&self) -> usize {
        (0..self.goals.len())
            .max_by(|a, b| self.goals[*a].total_cmp(&self.goals[*b]))
            .unwrap_or(0)
    }
}

/// The predictor interface.
pub trait Predictor {
    /// Short method name for reports.
    fn name(&self) -> &str;
    /// Forgets everything (a new trajectory starts).
    fn reset(&mut self);
    /// Takes one observation at time `t` (s).
    fn observe(&mut self, t: f64, z: &[f64]) -> Result<(), PredictError>;
    /// The current prediction over `goals`, or `None` if none can be made yet.
    fn predict(&self, goals: &[Vec<f64>]) -> Option<Prediction>;
    /// Forecast position `h` seconds after the last observation, if available.
    fn forecast(&self, h: f64) -> Option<Vec<f64>>;
    /// Takes one eye-tracker sample (methods without a gaze model ignore it).
    fn observe_gaze(&mut self, _gaze: &crate::trial::GazeObs) {}
}

/// How a forecast is turned into goal probabilities.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GoalScoring {
    /// By each goal's distance to the forecast endpoint ([`goal_distribution`]).
    #[default]
    Endpoint,
    /// By each goal's distance to the forecast path, the segment from the current position to
    /// the endpoint ([`goal_distance2`]): a goal the motion passes through scores as
    /// well as one it stops at, so overshooting a near goal does not favour a farther one.
    Path,
}

/// Squared distance of `goal` to the forecast from `from` to `endpoint` under `scoring`.
pub fn goal_distance2(scoring: GoalScoring, from: &[f64], endpoint: &[f64], goal: &[f64]) -> f64 {
    match scoring {
        GoalScoring::Endpoint => goal
            .iter()
            .zip(endpoint)
            .map(|(a, b)| (a - b).powi(2))
            .sum(),
        GoalScoring::Path => {
            let seg: Vec<f64> = endpoint.iter().zip(from).map(|(a, b)| a - b).collect();
            let len2: f64 = seg.iter().map(|v| v * v).sum();
            let rel: Vec<f64> = goal.iter().zip(from).map(|(a, b)| a - b).collect();
            let u = if len2 > 0.0 {
                (rel.iter().zip(&seg).map(|(a, b)| a * b).sum::<f64>() / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            rel.iter().zip(&seg).map(|(r, s)| (r - u * s).powi(2)).sum()
        }
    }
}

/// The goal nearest the forecast under `scoring`.
pub fn nearest_goal(
    scoring: GoalScoring,
    from: &[f64],
    endpoint: &[f64],
    goals: &[Vec<f64>],
) -> usize {
    (0..goals.len())
        .min_by(|a, b| {
            goal_distance2(scoring, from, endpoint, &goals[*a])
                .total_cmp(&goal_distance2(scoring, from, endpoint, &goals[*b]))
        })
        .unwrap_or(0)
}

/// Goal probabilities of a forecast from `from` to `endpoint` under `scoring`:
/// p(G) proportional to exp(-d(G)^2 / (2 s^2)), d from [`goal_distance2`].
pub fn score_goals(
    scoring: GoalScoring,
    from: &[f64],
    endpoint: &[f64],
    goals: &[Vec<f64>],
    scale: f64,
) -> Vec<f64> {
    let logits: Vec<f64> = goals
        .iter()
        .map(|g| -goal_distance2(scoring, from, endpoint, g) / (2.0 * scale * scale))
        .collect();
    softmax(&logits)
}

/// Gaussian goal scoring of an endpoint; see the module docs.
pub fn goal_distribution(endpoint: &[f64], goals: &[Vec<f64>], scale: f64) -> Vec<f64> {
    score_goals(GoalScoring::Endpoint, endpoint, endpoint, goals, scale)
}

/// Numerically stable softmax.
pub fn softmax(logits: &[f64]) -> Vec<f64> {
    let m = logits.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let e: Vec<f64> = logits.iter().map(|l| (l - m).exp()).collect();
    let s: f64 = e.iter().sum();
    e.into_iter().map(|v| v / s).collect()
}

/// Where a point with position `p`, velocity `v` and acceleration `a` stops within `horizon`
/// seconds: if it decelerates along its velocity, at t = |v| / -a_par (capped at the horizon);
/// otherwise it keeps its velocity to the horizon.
pub fn stop_point(p: &[f64], v: &[f64], a: &[f64], horizon: f64) -> Vec<f64> {
    let speed = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if speed < 1e-9 {
        return p.to_vec();
    }
    let a_par = a.iter().zip(v).map(|(x, y)| x * y).sum::<f64>() / speed;
    if a_par < 0.0 {
        let t = (speed / -a_par).min(horizon);
        // Decelerate along the path only: the lateral part of the acceleration is noise here.
        p.iter()
            .zip(v)
            .map(|(p, v)| p + v * t - 0.5 * (v / speed) * (-a_par) * t * t)
            .collect()
    } else {
        p.iter().zip(v).map(|(p, v)| p + v * horizon).collect()
    }
}

/// Euclidean distance between two points.
pub(crate) fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

pub(crate) fn check_obs(
    dim: usize,
    last_t: Option<f64>,
    t: f64,
    z: &[f64],
) -> Result<(), PredictError> {
    if z.len() != dim {
        return Err(PredictError::Dimension {
            expected: dim,
            got: z.len(),
        });
    }
    if !t.is_finite() || z.iter().any(|v| !v.is_finite()) {
        return Err(PredictError::Bad(format!("non-finite value at t = {t}")));
    }
    if let Some(l) = last_t.filter(|l| t <= *l) {
        return Err(PredictError::Bad(format!("time {t} does not follow {l}")));
    }
    Ok(())
}
