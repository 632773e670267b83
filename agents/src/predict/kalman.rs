//! Kalman filters with constant-velocity and constant-acceleration motion models.
//!
//! Contract: each axis follows the same linear model (white-noise acceleration for CV, white-noise
//! jerk for CA, spectral density `q`), observed in position with noise s.d. `r`; the axes share
//! one covariance (identical models and noises make that exact). The endpoint is the model's stop
//! point within the horizon ([`super::stop_point`]): CV never stops, CA stops where it
//! decelerates to rest.

use nalgebra::{DMatrix, DVector};

use super::{GoalScoring, PredictError, Prediction, Predictor, check_obs, score_goals, stop_point};

/// Motion model of a Kalman filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum KalmanModel {
    /// Constant velocity (state: position, velocity).
    ConstantVelocity,
    /// Constant acceleration (state: position, velocity, acceleration).
    ConstantAcceleration,
}

/// Settings of [`KalmanFilter`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KalmanConfig {
    /// Motion model.
    pub model: KalmanModel,
    /// Process noise spectral density (m^2/s^3 for CV, m^2/s^5 for CA).
    pub q: f64,
    /// Observation noise standard deviation (m).
    pub r: f64,
    /// Initial velocity standard deviation (m/s).
    pub init_velocity_sd: f64,
    /// Initial acceleration standard deviation (m/s^2).
    pub init_acceleration_sd: f64,
    /// Observations needed before predicting.
    pub min_observations: usize,
    /// Forecast horizon (s).
    pub horizon: f64,
    /// Goal scoring scale (m).
    pub goal_scale: f64,
    /// How the forecast scores goals.
    pub goal_scoring: GoalScoring,
}

impl Default for KalmanConfig {
    fn default() -> Self {
        Self {
            model: KalmanModel::ConstantAcceleration,
            q: 0.5,
            r: 0.04,
            init_velocity_sd: 1.0,
            init_acceleration_sd: 1.0,
            min_observations: 3,
            horizon: 3.0,
            goal_scale: 0.5,
            goal_scoring: GoalScoring::Endpoint,
        }
    }
}

/// A Kalman filter over `dim` independent axes.
#[derive(Debug, Clone)]
pub struct KalmanFilter {
    cfg: KalmanConfig,
    dim: usize,
    /// Per-axis state (k values each).
    x: Vec<DVector<f64>>,
    p: DMatrix<f64>,
    last_t: Option<f64>,
    n: usize,
}

impl KalmanFilter {
    /// A filter for `dim`-dimensional positions.
    pub fn new(dim: usize, cfg: KalmanConfig) -> Self {
        let k = Self::order(cfg.model);
        Self {
            cfg,
            dim,
            x: vec![DVector::zeros(k); dim],
            p: DMatrix::zeros(k, k),
            last_t: None,
            n: 0,
        }
    }

    fn order(model: KalmanModel) -> usize {
        match model {
            KalmanModel::ConstantVelocity => 2,
            KalmanModel::ConstantAcceleration => 3,
        }
    }

    fn transition(&self, dt: f64) -> (DMatrix<f64>, DMatrix<f64>) {
        let q = self.cfg.q;
        match self.cfg.model {
            KalmanModel::ConstantVelocity => (
                DMatrix::from_row_slice(2, 2, &[1.0, dt, 0.0, 1.0]),
                DMatrix::from_row_slice(
                    2,
                    2,
                    &[dt.powi(3) / 3.0, dt * dt / 2.0, dt * dt / 2.0, dt],
                ) * q,
            ),
            KalmanModel::ConstantAcceleration => (
                DMatrix::from_row_slice(
                    3,
                    3,
                    &[1.0, dt, dt * dt / 2.0, 0.0, 1.0, dt, 0.0, 0.0, 1.0],
                ),
                DMatrix::from_row_slice(
                    3,
                    3,
                    &[
                        dt.powi(5) / 20.0,
                        dt.powi(4) / 8.0,
                        dt.powi(3) / 6.0,
                        dt.powi(4) / 8.0,
                        dt.powi(3) / 3.0,
                        dt * dt / 2.0,
                        dt.powi(3) / 6.0,
                        dt * dt / 2.0,
                        dt,
                    ],
                ) * q,
            ),
        }
    }

    /// Current position, velocity and acceleration estimates.
    pub fn state(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let k = Self::order(self.cfg.model);
        let get = |i: usize| {
            self.x
                .iter()
                .map(|x| if i < k { x[i] } else { 0.0 })
                .collect::<Vec<f64>>()
        };
        (get(0), get(1), get(2))
    }
}

impl Predictor for KalmanFilter {
    fn name(&self) -> &str {
        match self.cfg.model {
            KalmanModel::ConstantVelocity => "kalman-cv",
            KalmanModel::ConstantAcceleration => "kalman-ca",
        }
    }

    fn reset(&mut self) {
        *self = Self::new(self.dim, self.cfg.clone());
    }

    fn observe(&mut self, t: f64, z: &[f64]) -> Result<(), PredictError> {
        check_obs(self.dim, self.last_t, t, z)?;
        let k = Self::order(self.cfg.model);
        match self.last_t {
            None => {
                for (x, v) in self.x.iter_mut().zip(z) {
                    x.fill(0.0);
                    x[0] = *v;
                }
                let mut p = DMatrix::zeros(k, k);
                p[(0, 0)] = self.cfg.r * self.cfg.r;
                p[(1, 1)] = self.cfg.init_velocity_sd.powi(2);
                if k == 3 {
                    p[(2, 2)] = self.cfg.init_acceleration_sd.powi(2);
                }
                self.p = p;
            }
            Some(last) => {
                let (f, q) = self.transition(t - last);
                for x in &mut self.x {
                    *x = &f * &*x;
                }
                self.p = &f * &self.p * f.transpose() + q;
                // Scalar position measurement: K = P h / (h' P h + r^2), h = e_0.
                let s = self.p[(0, 0)] + self.cfg.r * self.cfg.r;
                let gain: DVector<f64> = self.p.column(0) / s;
                for (x, v) in self.x.iter_mut().zip(z) {
                    let innovation = v - x[0];
                    *x += &gain * innovation;
                }
                let h_p = self.p.row(0).clone_owned();
                self.p -= &gain * h_p;
            }
        }
        self.last_t = Some(t);
        self.n += 1;
        Ok(())
    }

    fn predict(&self, goals: &[Vec<f64>]) -> Option<Prediction> {
        if self.n < self.cfg.min_observations.max(1) {
            return None;
        }
        let (p, v, a) = self.state();
        let endpoint = stop_point(&p, &v, &a, self.cfg.horizon);
        Some(Prediction {
            goals: score_goals(
                self.cfg.goal_scoring,
                &p,
                &endpoint,
                goals,
                self.cfg.goal_scale,
            ),
            endpoint,
        })
    }

    fn forecast(&self, h: f64) -> Option<Vec<f64>> {
        if self.n < self.cfg.min_observations.max(1) {
            return None;
        }
        let (p, v, a) = self.state();
        Some(
            (0..self.dim)
                .map(|d| p[d] + v[d] * h + 0.5 * a[d] * h * h)
                .collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_velocity_track_is_predicted_exactly() {
        let cfg = KalmanConfig {
            model: KalmanModel::ConstantVelocity,
            q: 1e-12,
            r: 1e-6,
            ..Default::default()
        };
        let mut kf = KalmanFilter::new(2, cfg);
        let (p0, v) = ([1.0, -2.0], [0.7, 0.3]);
        for i in 0..60 {
            let t = i as f64 * 0.1;
            kf.observe(t, &[p0[0] + v[0] * t, p0[1] + v[1] * t])
                .unwrap();
        }
        let f = kf.forecast(2.0).unwrap();
        let t = 5.9 + 2.0;
        assert!((f[0] - (p0[0] + v[0] * t)).abs() < 1e-6, "{f:?}");
        assert!((f[1] - (p0[1] + v[1] * t)).abs() < 1e-6);
    }

    #[test]
    fn constant_acceleration_filter_finds_the_stop_of_a_braking_track() {
        // x(t) = 2 t - 0.5 t^2 stops at t = 2, x = 2.
        let cfg = KalmanConfig {
            q: 1e-10,
            r: 1e-6,
            ..Default::default()
        };
        let mut kf = KalmanFilter::new(1, cfg);
        for i in 0..10 {
            let t = i as f64 * 0.1;
            kf.observe(t, &[2.0 * t - 0.5 * t * t]).unwrap();
        }
        let p = kf.predict(&[vec![2.0], vec![3.0]]).unwrap();
        assert!((p.endpoint[0] - 2.0).abs() < 1e-3, "{:?}", p.endpoint);
        assert_eq!(p.best(), 0);
    }

    #[test]
    fn bad_observations_are_errors() {
        let mut kf = KalmanFilter::new(2, KalmanConfig::default());
        assert_eq!(
            kf.observe(0.0, &[1.0]),
            Err(PredictError::Dimension {
                expected: 2,
                got: 1
            })
        );
        kf.observe(0.0, &[1.0, 2.0]).unwrap();
        assert!(kf.observe(0.0, &[1.0, 2.0]).is_err());
        assert!(kf.observe(1.0, &[f64::NAN, 2.0]).is_err());
    }
}
