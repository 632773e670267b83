//! A particle filter over position, velocity and acceleration.
//!
//! Contract: `particles` (1000-3000) states (p, v, a) per axis, initialised around the first
//! observation (velocity from the second); the motion model integrates the acceleration, which
//! takes a bounded random walk (s.d. `accel_noise` per sqrt(s), clamped to `max_acceleration`); weights are the Gaussian likelihood of
//! each observation (s.d. `r`); systematic resampling whenever the effective sample size falls
//! under half the particles. The goal distribution is the share of particles whose own stop
//! point ([`super::stop_point`]) lies nearest each goal, mixed with a small floor so no goal has
//! zero probability. Seeded: the same seed gives the same estimates.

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
    /// Number of particles (the seed used 1000-3000).
    pub particles: usize,
    /// Observation noise s.d. (m).
    pub r: f64,
    /// Acceleration random walk s.d. (m/s^2 per sqrt(s)).
    pub accel_noise: f64,
    /// Bound on each acceleration component (m/s^2): people do not accelerate without limit, and
    /// an unbounded random walk lets a few particles run away.
    pub max_acceleration: f64,
    /// Initial velocity s.d. around the first difference (m/s).
    pub init_velocity_sd: f64,
    /// Initial acceleration s.d. (m/s^2).
    pub init_acceleration_sd: f64,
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
            accel_noise: 1.0,
            max_acceleration: 3.0,
            init_velocity_sd: 0.3,
            init_acceleration_sd: 0.3,
            min_observations: 3,
            horizon: 3.0,
            floor: 0.01,
            goal_scoring: GoalScoring::Endpoint,
            seed: 0,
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
        self.states = Vec::with_capacity(3 * d * n);
        for _ in 0..n {
            for zk in z {
                self.states
                    .push(zk + self.cfg.r * std.sample(&mut self.rng));
            }
            for (zk, z0k) in z.iter().zip(&z0) {
                self.states
                    .push((zk - z0k) / dt + self.cfg.init_velocity_sd * std.sample(&mut self.rng));
            }
            for _ in 0..d {
                self.states
                    .push(self.cfg.init_acceleration_sd * std.sample(&mut self.rng));
            }
        }
        self.weights = vec![1.0 / n as f64; n];
    }

    fn propagate_and_weigh(&mut self, dt: f64, z: &[f64]) {
        let d = self.dim;
        let std = Normal::new(0.0, 1.0).expect("finite");
        let sa = self.cfg.accel_noise * dt.sqrt();
        let inv = 1.0 / (2.0 * self.cfg.r * self.cfg.r);
        let mut log_w = Vec::with_capacity(self.weights.len());
        for (i, w) in self.weights.iter().enumerate() {
            let s = &mut self.states[3 * d * i..3 * d * (i + 1)];
            let mut d2 = 0.0;
            for k in 0..d {
                let amax = self.cfg.max_acceleration;
                s[2 * d + k] = (s[2 * d + k] + sa * std.sample(&mut self.rng)).clamp(-amax, amax);
                let a = s[2 * d + k];
                s[k] += s[d + k] * dt + 0.5 * a * dt * dt;
                s[d + k] += a * dt;
                d2 += (s[k] - z[k]).powi(2);
            }
            log_w.push(w.ln() - d2 * inv);
        }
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
        let (mut c, mut i) = (self.weights[0], 0);
        for j in 0..n {
            let u = u0 + j as f64 / n as f64;
            while u > c && i < n - 1 {
                i += 1;
                c += self.weights[i];
            }
            out.extend_from_slice(&self.states[d3 * i..d3 * (i + 1)]);
        }
        self.states = out;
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
        "particle"
    }

    fn reset(&mut self) {
        *self = Self::new(self.dim, self.cfg.clone());
    }

    fn observe(&mut self, t: f64, z: &[f64]) -> Result<(), PredictError> {
        check_obs(self.dim, self.last_t, t, z)?;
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
        for (i, w) in self.weights.iter().enumerate() {
            let s = &self.states[3 * d * i..3 * d * (i + 1)];
            let e = stop_point(&s[..d], &s[d..2 * d], &s[2 * d..], self.cfg.horizon);
            mass[nearest_goal(self.cfg.goal_scoring, &s[..d], &e, goals)] += w;
        }
        let floor = self.cfg.floor.clamp(0.0, 1.0);
        let k = goals.len() as f64;
        let probs: Vec<f64> = mass.iter().map(|m| (1.0 - floor) * m + floor / k).collect();
        let (p, v, a) = self.mean()?;
        Some(Prediction {
            endpoint: stop_point(&p, &v, &a, self.cfg.horizon),
            goals: probs,
        })
    }

    fn forecast(&self, h: f64) -> Option<Vec<f64>> {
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
}
