//! A particle filter over position, velocity and acceleration.
//!
//! Contract: `particles` (1000-3000) states (p, v, a) per axis, initialised around the second
//! observation. Two motion models:
//! - kinematic (`destinations` empty): velocity from the first difference; the acceleration
//!   takes a bounded random walk (s.d. `accel_noise` per sqrt(s), clamped to
//!   `max_acceleration`) and is integrated;
//! - goal-directed (`destinations` given, the pedestrian social-force model of Helbing and
//!   Molnar, 1995): each particle also carries a destination (an even share each) and a desired
//!   speed (uniform over `speed_prior`), starts near rest, and its acceleration relaxes its
//!   velocity towards the desired one, pointed at its destination and slowing over the last
//!   `arrival_distance` (gait termination), within `relaxation_time`, plus a random force
//!   (velocity diffusion `accel_noise` per sqrt(s)); the desired speed diffuses (`speed_noise`)
//!   and a particle draws a new destination at `goal_switch_rate`, so no hypothesis dies for
//!   good. With `line_lookahead` above 0 a particle steers not at its destination but at the
//!   point that far ahead on the straight line from where its walk started (its initial
//!   position, kept through resampling and goal switches) to its destination, so where the
//!   walker is relative to each start-destination line, not only where it heads now, weighs
//!   the destinations. The filter needs no training data, only the room's destinations.
//!
//! Settings out of range are an error of the first `observe` ([`ParticleConfig::check`] names
//! the field), never clamped silently.
//!
//! Weights are the Gaussian likelihood of each observation (s.d. `r`), or, with
//! `outlier_probability` above 0, a mixture with a gross-error component (s.d. `outlier_sd`), so
//! one outlier cannot empty the particle set the way it drags a Gaussian update; with it a share
//! `outlier_probability` of the particles also starts spread by `outlier_sd`, in case the first
//! detections are gross errors. Systematic resampling whenever the effective sample size falls
//! under half the particles. The goal distribution, mixed with a small floor so no goal has zero
//! probability: kinematic, the share of particles whose own stop point ([`super::stop_point`])
//! lies nearest each goal; goal-directed, the particles' weight on the destination nearest each
//! goal (evidence accumulated over the whole path, not only the last heading), its endpoint the
//! most probable destination. With `forecast_steps` k above 0 the kinematic vote goes instead
//! to the goal nearest each particle's forecast k mean sample intervals ahead under its own
//! constant acceleration, its endpoint the mean state's forecast: [target-pred]'s filter, which
//! knows nothing of the destinations or the path shape. Seeded: the same seed gives the same
//! estimates.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use super::{
    GoalScoring, PredictError, Prediction, Predictor, check_obs, nearest_goal, stop_point,
};

/// Settings of [`ParticleFilter`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ParticleConfig {
    /// Number of particles ([target-pred] used 1000-3000).
    pub particles: usize,
    /// Observation noise s.d. (m).
    pub r: f64,
    /// Share of observations modelled as gross errors (0: a plain Gaussian likelihood).
    pub outlier_probability: f64,
    /// S.d. of the gross-error component (m, per axis).
    pub outlier_sd: f64,
    /// Acceleration random walk s.d. (m/s^2 per sqrt(s)).
    pub accel_noise: f64,
    /// Bound on each acceleration component (m/s^2): people do not accelerate without limit, and
    /// an unbounded random walk lets a few particles run away.
    pub max_acceleration: f64,
    /// Initial velocity s.d. around the first difference (m/s).
    pub init_velocity_sd: f64,
    /// Initial acceleration s.d. (m/s^2).
    pub init_acceleration_sd: f64,
    /// Destinations of the goal-directed motion model (each of the data's dimension); empty: the
    /// kinematic model.
    pub destinations: Vec<Vec<f64>>,
    /// Goal-directed: time within which the velocity relaxes to the desired one (s; Helbing and
    /// Molnar's pedestrians: 0.5).
    pub relaxation_time: f64,
    /// Goal-directed: range of the desired walking speeds drawn at the start (m/s).
    pub speed_prior: [f64; 2],
    /// Goal-directed: diffusion of each particle's desired speed (m/s per sqrt(s)).
    pub speed_noise: f64,
    /// Goal-directed: distance from its destination over which a walker slows to rest (m).
    pub arrival_distance: f64,
    /// Goal-directed: rate at which a particle draws a new destination (per s): a new
    /// hypothesis of where the same walk, from the same start, is going.
    pub goal_switch_rate: f64,
    /// Goal-directed: 0 steers each particle straight at its destination from wherever it is;
    /// above 0 it follows the straight line from where its walk started to its destination,
    /// steering at the point this far (m) ahead of its projection on that line (pure pursuit),
    /// so a walker drifting off a destination's line counts against that destination instead
    /// of only re-aiming it.
    pub line_lookahead: f64,
    /// Kinematic: how a particle votes for a goal. 0: the goal nearest its own stop point; `k`
    /// above 0: the goal nearest its state forecast `k` sample intervals ahead (the mean
    /// interval observed so far) under its constant acceleration, [target-pred]'s "destination
    /// nearest a 10-step forecast of the filtered state".
    pub forecast_steps: usize,
    /// Observations needed before predicting.
    pub min_observations: usize,
    /// Forecast horizon (s).
    pub horizon: f64,
    /// Probability floor mixed into the goal distribution.
    pub floor: f64,
    /// Which goal a particle votes for: the nearest to its stop point, or to its path (the
    /// segment from its position to its stop point).
    pub goal_scoring: GoalScoring,
    /// Seed of the filter's generator.
    pub seed: u64,
}

impl Default for ParticleConfig {
    fn default() -> Self {
        Self {
            particles: 2000,
            r: 0.05,
            outlier_probability: 0.0,
            outlier_sd: 0.5,
            accel_noise: 1.0,
            max_acceleration: 3.0,
            init_velocity_sd: 0.3,
            init_acceleration_sd: 0.3,
            destinations: Vec::new(),
            relaxation_time: 0.5,
            speed_prior: [0.3, 1.5],
            speed_noise: 0.05,
            arrival_distance: 0.6,
            goal_switch_rate: 0.05,
            line_lookahead: 0.0,
            forecast_steps: 0,
            min_observations: 3,
            horizon: 3.0,
            floor: 0.01,
            goal_scoring: GoalScoring::Endpoint,
            seed: 0,
        }
    }
}

impl ParticleConfig {
    /// `Ok` when every field is in its range, or the first that is not, by name (`particle.r`)
    /// with the range it needs and the value it has.
    pub fn check(&self) -> Result<(), String> {
        let bad = |field: &str, need: &str, got: String| {
            Err(format!("particle.{field} must be {need}, got {got}"))
        };
        // (field, value, whether 0 is allowed): every one finite, above 0 or at least 0.
        let ranges = [
            ("r", self.r, false),
            ("outlier_sd", self.outlier_sd, false),
            ("max_acceleration", self.max_acceleration, false),
            ("relaxation_time", self.relaxation_time, false),
            ("arrival_distance", self.arrival_distance, false),
            ("horizon", self.horizon, false),
            ("accel_noise", self.accel_noise, true),
            ("init_velocity_sd", self.init_velocity_sd, true),
            ("init_acceleration_sd", self.init_acceleration_sd, true),
            ("speed_noise", self.speed_noise, true),
            ("goal_switch_rate", self.goal_switch_rate, true),
            ("line_lookahead", self.line_lookahead, true),
        ];
        for (field, v, zero) in ranges {
            if !(v.is_finite() && (v > 0.0 || zero && v == 0.0)) {
                let need = if zero {
                    "finite and at least 0"
                } else {
                    "finite and above 0"
                };
                return bad(field, need, v.to_string());
            }
        }
        if self.particles == 0 {
            return bad("particles", "at least 1", "0".into());
        }
        if !(0.0..1.0).contains(&self.outlier_probability) {
            let got = self.outlier_probability.to_string();
            return bad("outlier_probability", "in [0, 1)", got);
        }
        if !(0.0..=1.0).contains(&self.floor) {
            return bad("floor", "in [0, 1]", self.floor.to_string());
        }
        let [lo, hi] = self.speed_prior;
        if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo <= hi) {
            return bad(
                "speed_prior",
                "[low, high] with 0 <= low <= high",
                format!("[{lo}, {hi}]"),
            );
        }
        if let Some(j) = (self.destinations.iter()).position(|g| g.iter().any(|v| !v.is_finite())) {
            return bad(
                &format!("destinations[{j}]"),
                "finite",
                format!("{:?}", self.destinations[j]),
            );
        }
        Ok(())
    }
}

/// Axis `k` of a state (p, v, a; `d` values each) under acceleration `a` for `dt`: both motion
/// models integrate the same way.
fn accelerate(s: &mut [f64], d: usize, k: usize, a: f64, dt: f64) {
    s[2 * d + k] = a;
    s[k] += s[d + k] * dt + 0.5 * a * dt * dt;
    s[d + k] += a * dt;
}

/// The observation log-likelihood of a particle (up to a constant), by its squared distance.
struct Likelihood {
    inv: f64,
    /// Outlier mixture: (log weight of the inlier component, log weight of the outlier
    /// component including its density ratio, its 1 / (2 s^2)); `None` for a plain Gaussian.
    mixture: Option<(f64, f64, f64)>,
}

impl Likelihood {
    fn new(cfg: &ParticleConfig, dim: usize) -> Self {
        let inv = 1.0 / (2.0 * cfg.r * cfg.r);
        let eps = cfg.outlier_probability.clamp(0.0, 1.0);
        let mixture = (eps > 0.0 && cfg.outlier_sd > 0.0).then(|| {
            // Both components normalised: the outlier's density carries (r / s)^dim.
            let ratio = dim as f64 * (cfg.r / cfg.outlier_sd).ln();
            (
                (1.0 - eps).ln(),
                eps.ln() + ratio,
                1.0 / (2.0 * cfg.outlier_sd * cfg.outlier_sd),
            )
        });
        Self { inv, mixture }
    }

    fn log(&self, d2: f64) -> f64 {
        let inlier = -d2 * self.inv;
        match self.mixture {
            None => inlier,
            Some((li, lo, inv_o)) => {
                let (a, b) = (li + inlier, lo - d2 * inv_o);
                let m = a.max(b);
                m + ((a - m).exp() + (b - m).exp()).ln()
            }
        }
    }
}

/// A bootstrap particle filter.
#[derive(Debug, Clone)]
pub struct ParticleFilter {
    cfg: ParticleConfig,
    dim: usize,
    /// Particle states, 3 * dim each: p, v, a.
    states: Vec<f64>,
    weights: Vec<f64>,
    /// Goal-directed: each particle's destination and desired speed.
    goal: Vec<usize>,
    speed: Vec<f64>,
    origin: Vec<f64>,
    rng: ChaCha8Rng,
    first: Option<(f64, Vec<f64>)>,
    last_t: Option<f64>,
    n: usize,
}

impl ParticleFilter {
    /// A filter for `dim`-dimensional positions.
    pub fn new(dim: usize, cfg: ParticleConfig) -> Self {
        let rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        Self {
            cfg,
            dim,
            states: Vec::new(),
            weights: Vec::new(),
            goal: Vec::new(),
            speed: Vec::new(),
            origin: Vec::new(),
            rng,
            first: None,
            last_t: None,
            n: 0,
        }
    }

    fn init(&mut self, t: f64, z: &[f64]) {
        let (t0, z0) = self.first.clone().expect("first observation kept");
        let dt = (t - t0).max(1e-6);
        let d = self.dim;
        let n = self.cfg.particles.max(1);
        let std = Normal::new(0.0, 1.0).expect("finite");
        let eps = self.cfg.outlier_probability;
        let directed = !self.cfg.destinations.is_empty();
        self.states = Vec::with_capacity(3 * d * n);
        for _ in 0..n {
            // With an outlier model a share `eps` starts spread as widely as a gross error, so a
            // first detection that is one does not leave the filter without a particle near the
            // walker.
            let spread = if eps > 0.0 && self.rng.random::<f64>() < eps {
                self.cfg.outlier_sd
            } else {
                self.cfg.r
            };
            for zk in z {
                self.states.push(zk + spread * std.sample(&mut self.rng));
            }
            for (zk, z0k) in z.iter().zip(&z0) {
                // Goal-directed: the social force sets the velocity within `relaxation_time`, so
                // the first difference (two detections, the noisiest estimate) is not used.
                let v0 = if directed { 0.0 } else { (zk - z0k) / dt };
                self.states
                    .push(v0 + self.cfg.init_velocity_sd * std.sample(&mut self.rng));
            }
            for _ in 0..d {
                self.states
                    .push(self.cfg.init_acceleration_sd * std.sample(&mut self.rng));
            }
        }
        self.weights = vec![1.0 / n as f64; n];
        let k = self.cfg.destinations.len();
        if k > 0 {
            // Destinations in turn (an even share each), desired speeds uniform over the prior.
            let [lo, hi] = self.cfg.speed_prior;
            self.goal = (0..n).map(|i| i % k).collect();
            // Each particle's walk starts where it starts.
            self.origin = (0..n)
                .flat_map(|i| self.states[3 * d * i..3 * d * i + d].iter().copied())
                .collect();
            self.speed = (0..n)
                .map(|_| lo + (hi - lo) * self.rng.random::<f64>())
                .collect();
        }
    }

    /// Goal-directed motion of particle `i` over `dt`: the social force towards its destination
    /// plus a random force (`noise`: one standard normal draw per axis, or none for a forecast).
    fn social_step(&self, i: usize, s: &mut [f64], dt: f64, noise: Option<&[f64]>) {
        let d = self.dim;
        let g = &self.cfg.destinations[self.goal[i]];
        let dist = (0..d).map(|k| (g[k] - s[k]).powi(2)).sum::<f64>().sqrt();
        let slow = (dist / self.cfg.arrival_distance.max(1e-9)).min(1.0);
        // The point steered at: the destination itself, or with `line_lookahead` the point that
        // far ahead of the particle's projection on the line from its walk's start to its
        // destination (pure pursuit), which draws a particle that drifted off back to the line.
        let o = &self.origin[d * i..d * (i + 1)];
        let len2: f64 = (0..d).map(|k| (g[k] - o[k]).powi(2)).sum();
        let on_line = (self.cfg.line_lookahead > 0.0 && len2 > 1e-12).then(|| {
            let along = (0..d).map(|k| (s[k] - o[k]) * (g[k] - o[k])).sum::<f64>() / len2;
            (along + self.cfg.line_lookahead / len2.sqrt()).clamp(0.0, 1.0)
        });
        let aim = |k: usize| on_line.map_or(g[k], |u| o[k] + u * (g[k] - o[k]));
        let to_aim = (0..d).map(|k| (aim(k) - s[k]).powi(2)).sum::<f64>().sqrt();
        let tau = self.cfg.relaxation_time.max(1e-3);
        let amax = self.cfg.max_acceleration;
        for k in 0..d {
            let desired = if to_aim > 1e-9 {
                self.speed[i] * slow * (aim(k) - s[k]) / to_aim
            } else {
                0.0
            };
            let kick = noise.map_or(0.0, |z| self.cfg.accel_noise * z[k] / dt.sqrt());
            let a = ((desired - s[d + k]) / tau + kick).clamp(-amax, amax);
            accelerate(s, d, k, a, dt);
        }
    }

    fn propagate_and_weigh(&mut self, dt: f64, z: &[f64]) {
        let d = self.dim;
        let std = Normal::new(0.0, 1.0).expect("finite");
        let sa = self.cfg.accel_noise * dt.sqrt();
        let like = Likelihood::new(&self.cfg, d);
        let mut log_w = Vec::with_capacity(self.weights.len());
        let k_goals = self.cfg.destinations.len();
        let switch = 1.0 - (-self.cfg.goal_switch_rate.max(0.0) * dt).exp();
        let mut states = std::mem::take(&mut self.states);
        for (i, w) in self.weights.iter().enumerate() {
            let s = &mut states[3 * d * i..3 * d * (i + 1)];
            if k_goals > 0 {
                let kicks: Vec<f64> = (0..d).map(|_| std.sample(&mut self.rng)).collect();
                let (u, pick): (f64, usize) =
                    (self.rng.random(), self.rng.random_range(0..k_goals));
                let ds = self.cfg.speed_noise * dt.sqrt() * std.sample(&mut self.rng);
                if u < switch {
                    self.goal[i] = pick;
                }
                let [lo, hi] = self.cfg.speed_prior;
                self.speed[i] = (self.speed[i] + ds).clamp(lo.min(hi), hi.max(lo));
                self.social_step(i, s, dt, Some(&kicks));
            } else {
                for k in 0..d {
                    let amax = self.cfg.max_acceleration;
                    let a = (s[2 * d + k] + sa * std.sample(&mut self.rng)).clamp(-amax, amax);
                    accelerate(s, d, k, a, dt);
                }
            }
            let d2: f64 = (0..d).map(|k| (s[k] - z[k]).powi(2)).sum();
            log_w.push(w.ln() + like.log(d2));
        }
        self.states = states;
        let m = log_w.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let mut sum = 0.0;
        for (w, l) in self.weights.iter_mut().zip(&log_w) {
            *w = (l - m).exp();
            sum += *w;
        }
        self.weights.iter_mut().for_each(|w| *w /= sum);
        let ess = 1.0 / self.weights.iter().map(|w| w * w).sum::<f64>();
        if ess < 0.5 * self.weights.len() as f64 {
            self.resample();
        }
    }

    /// Systematic resampling.
    fn resample(&mut self) {
        let n = self.weights.len();
        let d3 = 3 * self.dim;
        let u0: f64 = self.rng.random_range(0.0..1.0 / n as f64);
        let mut out = Vec::with_capacity(self.states.len());
        let mut picked = Vec::with_capacity(n);
        let (mut c, mut i) = (self.weights[0], 0);
        for j in 0..n {
            let u = u0 + j as f64 / n as f64;
            while u > c && i < n - 1 {
                i += 1;
                c += self.weights[i];
            }
            out.extend_from_slice(&self.states[d3 * i..d3 * (i + 1)]);
            picked.push(i);
        }
        self.states = out;
        if !self.goal.is_empty() {
            self.goal = picked.iter().map(|&i| self.goal[i]).collect();
            self.speed = picked.iter().map(|&i| self.speed[i]).collect();
            let d = self.dim;
            self.origin = picked
                .iter()
                .flat_map(|&i| self.origin[d * i..d * (i + 1)].iter().copied())
                .collect();
        }
        self.weights = vec![1.0 / n as f64; n];
    }

    /// Weighted mean of (p, v, a).
    pub fn mean(&self) -> Option<(Vec<f64>, Vec<f64>, Vec<f64>)> {
        if self.states.is_empty() {
            return None;
        }
        let d = self.dim;
        let mut m = vec![0.0; 3 * d];
        for (i, w) in self.weights.iter().enumerate() {
            for (k, v) in m.iter_mut().enumerate() {
                *v += w * self.states[3 * d * i + k];
            }
        }
        Some((m[..d].to_vec(), m[d..2 * d].to_vec(), m[2 * d..].to_vec()))
    }
}

impl Predictor for ParticleFilter {
    fn name(&self) -> &str {
        // The goal-directed filter knows the destinations: a method of its own, named so.
        if self.cfg.destinations.is_empty() {
            "particle"
        } else {
            "particle-destinations"
        }
    }

    fn reset(&mut self) {
        *self = Self::new(self.dim, self.cfg.clone());
    }

    fn observe(&mut self, t: f64, z: &[f64]) -> Result<(), PredictError> {
        // The settings never change after construction: checked at the first observation
        // only, where an error can be returned, rather than clamped.
        let first = self.last_t.is_none();
        if first {
            self.cfg.check().map_err(PredictError::Config)?;
        }
        check_obs(self.dim, self.last_t, t, z)?;
        let wrong = first
            .then(|| self.cfg.destinations.iter().find(|g| g.len() != self.dim))
            .flatten();
        if let Some(g) = wrong {
            return Err(PredictError::Dimension {
                expected: self.dim,
                got: g.len(),
            });
        }
        match self.last_t {
            None => self.first = Some((t, z.to_vec())),
            Some(last) if self.states.is_empty() => {
                let _ = last;
                self.init(t, z);
            }
            Some(last) => self.propagate_and_weigh(t - last, z),
        }
        self.last_t = Some(t);
        self.n += 1;
        Ok(())
    }

    fn predict(&self, goals: &[Vec<f64>]) -> Option<Prediction> {
        if self.n < self.cfg.min_observations.max(2) || self.states.is_empty() || goals.is_empty() {
            return None;
        }
        let d = self.dim;
        let mut mass = vec![0.0; goals.len()];
        let floor = self.cfg.floor.clamp(0.0, 1.0);
        let k = goals.len() as f64;
        if !self.goal.is_empty() {
            // Each destination's weight goes to the goal nearest it (the same goals: itself).
            let to_goal: Vec<usize> = self
                .cfg
                .destinations
                .iter()
                .map(|g| nearest_goal(GoalScoring::Endpoint, g, g, goals))
                .collect();
            let mut on_dest = vec![0.0; self.cfg.destinations.len()];
            for (w, g) in self.weights.iter().zip(&self.goal) {
                on_dest[*g] += w;
            }
            for (j, m) in on_dest.iter().enumerate() {
                mass[to_goal[j]] += m;
            }
            let probs: Vec<f64> = mass.iter().map(|m| (1.0 - floor) * m + floor / k).collect();
            let best = (0..on_dest.len()).max_by(|a, b| on_dest[*a].total_cmp(&on_dest[*b]))?;
            return Some(Prediction {
                endpoint: self.cfg.destinations[best].clone(),
                goals: probs,
            });
        }
        // The forecast horizon of the k-step rule: k mean sample intervals.
        let ahead = match (self.cfg.forecast_steps, &self.first, self.last_t) {
            (0, _, _) => None,
            (k, Some((t0, _)), Some(t)) => Some(k as f64 * (t - t0) / (self.n - 1).max(1) as f64),
            _ => None,
        };
        let at = |s: &[f64], h: f64| -> Vec<f64> {
            (0..d)
                .map(|j| s[j] + s[d + j] * h + 0.5 * s[2 * d + j] * h * h)
                .collect()
        };
        for (i, w) in self.weights.iter().enumerate() {
            let s = &self.states[3 * d * i..3 * d * (i + 1)];
            let e = match ahead {
                Some(h) => at(s, h),
                None => stop_point(&s[..d], &s[d..2 * d], &s[2 * d..], self.cfg.horizon),
            };
            mass[nearest_goal(self.cfg.goal_scoring, &s[..d], &e, goals)] += w;
        }
        let probs: Vec<f64> = mass.iter().map(|m| (1.0 - floor) * m + floor / k).collect();
        let (p, v, a) = self.mean()?;
        let endpoint = match ahead {
            Some(h) => at(&[p, v, a].concat(), h),
            None => stop_point(&p, &v, &a, self.cfg.horizon),
        };
        Some(Prediction {
            endpoint,
            goals: probs,
        })
    }

    fn forecast(&self, h: f64) -> Option<Vec<f64>> {
        if !self.goal.is_empty() {
            // Goal-directed: every particle follows its own social force (no random force) in
            // steps of at most 0.1 s; the forecast is their weighted mean.
            let d = self.dim;
            let steps = (h / 0.1).ceil().max(1.0) as usize;
            let dt = h / steps as f64;
            let mut out = vec![0.0; d];
            let mut s = vec![0.0; 3 * d];
            for (i, w) in self.weights.iter().enumerate() {
                s.copy_from_slice(&self.states[3 * d * i..3 * d * (i + 1)]);
                for _ in 0..steps {
                    self.social_step(i, &mut s, dt, None);
                }
                for k in 0..d {
                    out[k] += w * s[k];
                }
            }
            return Some(out);
        }
        let (p, v, a) = self.mean()?;
        Some(
            (0..self.dim)
                .map(|k| p[k] + v[k] * h + 0.5 * a[k] * h * h)
                .collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn estimate_converges_on_a_noiseless_path() {
        let cfg = ParticleConfig {
            particles: 1500,
            r: 0.01,
            accel_noise: 0.5,
            ..Default::default()
        };
        let mut pf = ParticleFilter::new(2, cfg);
        let path = |t: f64| [0.8 * t, 0.3 * t + 0.05 * t * t];
        for i in 0..40 {
            let t = i as f64 / 7.5;
            pf.observe(t, &path(t)).unwrap();
        }
        let (p, v, _) = pf.mean().unwrap();
        let t = 39.0 / 7.5;
        let truth = path(t);
        let err = ((p[0] - truth[0]).powi(2) + (p[1] - truth[1]).powi(2)).sqrt();
        assert!(err < 0.02, "position error {err}");
        assert!(
            (v[0] - 0.8).abs() < 0.1 && (v[1] - (0.3 + 0.1 * t)).abs() < 0.1,
            "velocity {v:?}"
        );
    }

    #[test]
    fn the_forecast_of_a_noiseless_constant_acceleration_walker_is_its_path() {
        // The study's kinematic filter on a walker at constant acceleration, observed without
        // noise: once the filter has the state, its constant-acceleration forecast is the path.
        let path = |t: f64| [0.6 * t + 0.1 * t * t, 0.2 * t - 0.04 * t * t];
        let cfg = ParticleConfig {
            particles: 3000,
            r: 0.002,
            accel_noise: 0.2,
            init_acceleration_sd: 0.5,
            ..Default::default()
        };
        let mut pf = ParticleFilter::new(2, cfg);
        let dt = 1.0 / 7.5;
        for i in 0..45 {
            pf.observe(i as f64 * dt, &path(i as f64 * dt)).unwrap();
        }
        let t = 44.0 * dt;
        for h in [0.5, 1.0, 2.0] {
            let f = pf.forecast(h).unwrap();
            let truth = path(t + h);
            let err = ((f[0] - truth[0]).powi(2) + (f[1] - truth[1]).powi(2)).sqrt();
            // Error grows with h^2 times the acceleration estimate's error.
            assert!(
                err < 0.008 * (1.0 + h * h),
                "h {h}: {f:?} vs {truth:?} ({err} m)"
            );
        }
    }

    #[test]
    fn the_ten_step_rule_votes_for_the_goal_ahead_of_a_constant_acceleration_walker() {
        // [target-pred]'s filter: the destination nearest the forecast 10 sample intervals
        // ahead. A noiseless walker at constant acceleration; goal A lies where it will be 10
        // steps after the last sample, goal B where it will be 30 steps after, goal C behind.
        let path = |t: f64| [0.5 * t + 0.15 * t * t, 0.2 * t - 0.05 * t * t];
        let dt = 1.0 / 7.5;
        let cfg = ParticleConfig {
            particles: 3000,
            r: 0.005,
            accel_noise: 0.3,
            init_acceleration_sd: 0.5,
            forecast_steps: 10,
            ..Default::default()
        };
        let mut pf = ParticleFilter::new(2, cfg);
        let n = 30;
        for i in 0..n {
            let t = i as f64 * dt;
            pf.observe(t, &path(t)).unwrap();
        }
        let t_end = (n - 1) as f64 * dt;
        let goals: Vec<Vec<f64>> = [10.0, 30.0, -10.0]
            .iter()
            .map(|k| path(t_end + k * dt).to_vec())
            .collect();
        let p = pf.predict(&goals).unwrap();
        assert!(p.goals[0] > 0.9, "{:?}", p.goals);
        // Its endpoint is the mean state's forecast 10 steps ahead: near goal A.
        let e =
            ((p.endpoint[0] - goals[0][0]).powi(2) + (p.endpoint[1] - goals[0][1]).powi(2)).sqrt();
        assert!(e < 0.05, "endpoint {:?} against {:?}", p.endpoint, goals[0]);
        // The forecast of a constant-acceleration walker: within 5 cm 1 s ahead.
        let f = pf.forecast(1.0).unwrap();
        let truth = path(t_end + 1.0);
        let err = ((f[0] - truth[0]).powi(2) + (f[1] - truth[1]).powi(2)).sqrt();
        assert!(err < 0.05, "forecast {f:?} against {truth:?}");
    }

    #[test]
    fn same_seed_same_estimate() {
        let run = || {
            let mut pf = ParticleFilter::new(2, ParticleConfig::default());
            for i in 0..10 {
                let t = i as f64 * 0.1;
                pf.observe(t, &[t, -t]).unwrap();
            }
            pf.mean().unwrap().0
        };
        assert_eq!(run(), run());
    }

    /// Three destinations at headings 20 degrees apart, 3 m away.
    fn fan() -> Vec<Vec<f64>> {
        [-20.0f64, 0.0, 20.0]
            .iter()
            .map(|a| vec![3.0 * a.to_radians().cos(), 3.0 * a.to_radians().sin()])
            .collect()
    }

    fn directed(outliers: bool) -> ParticleConfig {
        ParticleConfig {
            r: 0.1,
            destinations: fan(),
            relaxation_time: 0.3,
            accel_noise: 0.1,
            outlier_probability: if outliers { 0.05 } else { 0.0 },
            ..Default::default()
        }
    }

    /// Detections (7.5 Hz) of a walk at 0.6 m/s from the origin to `goal` over its first
    /// `until` seconds.
    fn walk_to(goal: &[f64], until: f64) -> Vec<(f64, [f64; 2])> {
        let len = goal[0].hypot(goal[1]);
        (0..)
            .map(|i| i as f64 / 7.5)
            .take_while(|t| *t <= until)
            .map(|t| {
                let s = (0.6 * t / len).min(1.0);
                (t, [s * goal[0], s * goal[1]])
            })
            .collect()
    }

    #[test]
    fn the_goal_directed_filter_names_the_destination_a_third_of_the_way_there() {
        let goals = fan();
        for (g, goal) in goals.iter().enumerate() {
            let mut pf = ParticleFilter::new(2, directed(true));
            for (t, z) in walk_to(goal, 1.7) {
                pf.observe(t, &z).unwrap();
            }
            let p = pf.predict(&goals).unwrap();
            assert_eq!(p.best(), g, "walking to {goal:?}: {:?}", p.goals);
            assert!(p.goals[g] > 0.8, "{:?}", p.goals);
            assert_eq!(p.endpoint, *goal);
            // Its forecast keeps walking towards the destination at about the walking speed.
            let (now, later) = (pf.forecast(0.0).unwrap(), pf.forecast(1.0).unwrap());
            let step = (later[0] - now[0]).hypot(later[1] - now[1]);
            assert!((0.3..0.9).contains(&step), "forecast step {step} m in 1 s");
        }
    }

    #[test]
    fn the_outlier_model_shrugs_off_a_gross_detection_error() {
        let goal = &fan()[1];
        let mut path = walk_to(goal, 2.5);
        let k = path.len() - 1;
        path[k].1[1] += 1.0; // the detector jumps 1 m sideways on the last detection
        let lateral = |outliers: bool| {
            let mut pf = ParticleFilter::new(2, directed(outliers));
            for (t, z) in &path {
                pf.observe(*t, z).unwrap();
            }
            pf.mean().unwrap().0[1].abs()
        };
        let (robust, gaussian) = (lateral(true), lateral(false));
        assert!(
            robust < 0.1,
            "with the outlier model the estimate moved {robust} m"
        );
        assert!(
            gaussian > 2.0 * robust,
            "plain Gaussian {gaussian} m vs {robust} m"
        );
    }

    #[test]
    fn destinations_of_another_dimension_are_refused_and_the_same_seed_repeats() {
        let mut pf = ParticleFilter::new(3, directed(true));
        let e = pf.observe(0.0, &[0.0, 0.0, 0.0]).unwrap_err();
        assert_eq!(
            e,
            PredictError::Dimension {
                expected: 3,
                got: 2
            }
        );
        let run = || {
            let mut pf = ParticleFilter::new(2, directed(true));
            for (t, z) in walk_to(&fan()[0], 1.0) {
                pf.observe(t, &z).unwrap();
            }
            (pf.mean().unwrap(), pf.predict(&fan()).unwrap())
        };
        assert_eq!(run(), run());
    }

    #[test]
    fn line_following_draws_a_walker_who_drifted_off_back_to_the_line() {
        // One destination 6 m ahead; the walker drifts 0.25 m to the side over its first 2 s
        // and walks on parallel to the line from its start to the destination.
        let path: Vec<(f64, [f64; 2])> = (0..=22)
            .map(|i| {
                let t = i as f64 / 7.5;
                let drift = 0.25 * (t / 2.0).min(1.0);
                (t, [0.6 * t, drift])
            })
            .collect();
        let ahead = |lookahead: f64| {
            let cfg = ParticleConfig {
                destinations: vec![vec![6.0, 0.0]],
                line_lookahead: lookahead,
                // Tight detections: the start (hence the line) is known to a few cm.
                r: 0.03,
                ..directed(false)
            };
            let mut pf = ParticleFilter::new(2, cfg);
            for (t, z) in &path {
                pf.observe(*t, z).unwrap();
            }
            // How far the forecast comes back towards the line over 1.5 s.
            pf.forecast(0.0).unwrap()[1] - pf.forecast(1.5).unwrap()[1]
        };
        let (line, direct) = (ahead(1.0), ahead(0.0));
        // Steering at the destination 4 m away barely turns (about 0.05 m back); steering at
        // the line 1 m ahead comes back about twice as far (about 0.1 m).
        assert!(direct > 0.0, "direct: {direct} m back");
        assert!(
            line > 1.5 * direct,
            "line {line} m back vs direct {direct} m"
        );
        assert!(line < 0.25, "the line forecast overshoots: {line} m back");
    }

    #[test]
    fn out_of_range_settings_are_refused_by_name() {
        let cases: Vec<(ParticleConfig, &str)> = vec![
            (
                ParticleConfig {
                    r: 0.0,
                    ..Default::default()
                },
                "particle.r",
            ),
            (
                ParticleConfig {
                    particles: 0,
                    ..Default::default()
                },
                "particle.particles",
            ),
            (
                ParticleConfig {
                    relaxation_time: -0.3,
                    ..directed(true)
                },
                "particle.relaxation_time",
            ),
            (
                ParticleConfig {
                    arrival_distance: f64::NAN,
                    ..directed(true)
                },
                "particle.arrival_distance",
            ),
            (
                ParticleConfig {
                    speed_prior: [1.5, 0.3],
                    ..directed(true)
                },
                "particle.speed_prior",
            ),
            (
                ParticleConfig {
                    goal_switch_rate: -1.0,
                    ..directed(true)
                },
                "particle.goal_switch_rate",
            ),
            (
                ParticleConfig {
                    line_lookahead: f64::INFINITY,
                    ..directed(true)
                },
                "particle.line_lookahead",
            ),
            (
                ParticleConfig {
                    outlier_probability: 1.0,
                    ..directed(true)
                },
                "particle.outlier_probability",
            ),
            (
                ParticleConfig {
                    destinations: vec![vec![1.0, f64::NAN]],
                    ..directed(true)
                },
                "particle.destinations[0]",
            ),
        ];
        for (cfg, field) in cases {
            let mut pf = ParticleFilter::new(2, cfg);
            match pf.observe(0.0, &[0.0, 0.0]) {
                Err(PredictError::Config(msg)) => {
                    assert!(msg.starts_with(field), "{field}: {msg}")
                }
                other => panic!("{field}: expected a settings error, got {other:?}"),
            }
        }
        assert_eq!(ParticleConfig::default().check(), Ok(()));
        assert_eq!(directed(true).check(), Ok(()));
    }
}
