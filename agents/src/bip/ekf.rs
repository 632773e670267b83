//! The BIP extended Kalman filter over [phase, phase velocity, weights].
//!
//! Contract: the state starts at phase 0 (variance `phase_variance`), the phase-velocity prior
//! and the weight prior; between observations the phase advances by velocity * dt with process
//! noise `phase_noise * dt` and `velocity_noise * dt` (the weights are constant). An update takes
//! a chunk of samples: sample i (at time t_i <= t, the chunk's last time) is predicted at phase
//! `p - v (t - t_i)`, so its Jacobian row for DoF d is `[b'(p_i)^T w_d, -(t - t_i) b'(p_i)^T
//! w_d, b(p_i)^T on w_d's block]`; the update is the standard EKF one with the observed DoFs'
//! noise on the diagonal, the covariance kept symmetric, and the phase clipped to [0, 1].
//! [`BipEkf::observation`] exposes the observation model and its Jacobian for tests.

use nalgebra::{DMatrix, DVector};

use super::primitive::{FilterConfig, Primitive};
use super::{BipError, PhaseFilter, Sample, check_chunk};

/// The filter.
#[derive(Debug, Clone)]
pub struct BipEkf {
    prim: Primitive,
    cfg: FilterConfig,
    noise: Vec<f64>,
    x: DVector<f64>,
    p: DMatrix<f64>,
    t: f64,
}

impl BipEkf {
    /// A filter of `prim` (validated settings `cfg`), reset at time 0.
    pub fn new(prim: Primitive, cfg: FilterConfig) -> Result<Self, BipError> {
        cfg.validate("filter")?;
        let n = 2 + prim.mean.len();
        let noise = prim.observation_noise(&cfg);
        let mut f = Self {
            prim,
            cfg,
            noise,
            x: DVector::zeros(n),
            p: DMatrix::zeros(n, n),
            t: 0.0,
        };
        f.reset(0.0);
        Ok(f)
    }

    /// State size (2 + DoFs x bases).
    pub fn state_len(&self) -> usize {
        self.x.len()
    }

    /// The state mean and covariance.
    pub fn state(&self) -> (&DVector<f64>, &DMatrix<f64>) {
        (&self.x, &self.p)
    }

    /// Sets the state (for tests).
    pub fn set_state(&mut self, x: DVector<f64>, p: DMatrix<f64>) {
        self.x = x;
        self.p = p;
    }

    /// The predicted observations of samples at `times` (the filter's time is the last one's)
    /// for state `x`, stacked sample-major, and their Jacobian with respect to `x`.
    pub fn observation(&self, x: &DVector<f64>, times: &[f64]) -> (DVector<f64>, DMatrix<f64>) {
        let nb = self.prim.bases();
        let obs = &self.prim.observed;
        let m = times.len() * obs.len();
        let t_end = times.last().copied().unwrap_or(self.t);
        let mut h = DVector::zeros(m);
        let mut jac = DMatrix::zeros(m, x.len());
        let (mut b, mut db) = (vec![0.0; nb], vec![0.0; nb]);
        for (i, &ti) in times.iter().enumerate() {
            let lag = t_end - ti;
            let pi = x[0] - x[1] * lag;
            self.prim.basis.eval(pi, &mut b);
            self.prim.basis.derivative(pi, &mut db);
            for (j, &d) in obs.iter().enumerate() {
                let r = i * obs.len() + j;
                let w = x.rows(2 + d * nb, nb);
                let (mut v, mut dv) = (0.0, 0.0);
                for k in 0..nb {
                    v += b[k] * w[k];
                    dv += db[k] * w[k];
                    jac[(r, 2 + d * nb + k)] = b[k];
                }
                h[r] = v;
                jac[(r, 0)] = dv;
                jac[(r, 1)] = -lag * dv;
            }
        }
        (h, jac)
    }
}

impl PhaseFilter for BipEkf {
    fn reset(&mut self, t0: f64) {
        let nw = self.prim.mean.len();
        self.x.fill(0.0);
        self.x[1] = self.prim.velocity[0];
        self.x.rows_mut(2, nw).copy_from(&self.prim.mean);
        self.p.fill(0.0);
        self.p[(0, 0)] = self.cfg.phase_variance;
        self.p[(1, 1)] = self.prim.velocity[1].max(1e-12);
        self.p.view_mut((2, 2), (nw, nw)).copy_from(&self.prim.cov);
        self.t = t0;
    }

    fn advance(&mut self, t: f64) {
        let dt = t - self.t;
        if dt <= 0.0 {
            return;
        }
        self.t = t;
        self.x[0] = (self.x[0] + self.x[1] * dt).clamp(0.0, 1.0);
        // P <- F P F^T with F = I + dt e0 e1^T: row 0 += dt row 1, then column 0 += dt column 1.
        let n = self.x.len();
        for j in 0..n {
            let v = self.p[(1, j)];
            self.p[(0, j)] += dt * v;
        }
        for i in 0..n {
            let v = self.p[(i, 1)];
            self.p[(i, 0)] += dt * v;
        }
        self.p[(0, 0)] += self.cfg.phase_noise * dt;
        self.p[(1, 1)] += self.cfg.velocity_noise * dt;
    }

    fn update(&mut self, chunk: &[Sample]) -> Result<(), BipError> {
        let Some(last) = chunk.last() else {
            return Ok(());
        };
        let no = self.prim.observed.len();
        check_chunk(chunk, no)?;
        self.advance(last.t);
        let times: Vec<f64> = chunk.iter().map(|s| s.t).collect();
        let (h, jac) = self.observation(&self.x, &times);
        let y = DVector::from_iterator(h.len(), chunk.iter().flat_map(|s| s.y.iter().copied()));
        let ph = &jac * &self.p; // H P (m x n)
        let mut s = &ph * jac.transpose();
        for r in 0..s.nrows() {
            s[(r, r)] += self.noise[r % no];
        }
        let chol = s
            .cholesky()
            .ok_or_else(|| BipError::bad("ekf", "innovation covariance is not positive"))?;
        // K = P H^T S^-1 = (S^-1 H P)^T.
        let kt = chol.solve(&ph);
        self.x += kt.transpose() * (y - h);
        self.p -= kt.transpose() * ph;
        let pt = self.p.transpose();
        self.p = (&self.p + pt) * 0.5;
        self.x[0] = self.x[0].clamp(0.0, 1.0);
        Ok(())
    }

    fn phase(&self) -> (f64, f64) {
        (self.x[0], self.x[1])
    }

    fn weights(&self) -> DVector<f64> {
        self.x.rows(2, self.prim.mean.len()).into_owned()
    }

    fn primitive(&self) -> &Primitive {
        &self.prim
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bip::primitive::tests::toy_primitive;

    #[test]
    fn jacobian_matches_finite_differences() {
        let f = BipEkf::new(toy_primitive(), FilterConfig::default()).unwrap();
        let mut x = f.state().0.clone();
        x[0] = 0.37;
        x[1] = 0.8;
        let times = [0.9, 0.95, 1.0];
        let (_, jac) = f.observation(&x, &times);
        for c in 0..x.len() {
            let (mut lo, mut hi) = (x.clone(), x.clone());
            lo[c] -= 1e-6;
            hi[c] += 1e-6;
            let fd = (f.observation(&hi, &times).0 - f.observation(&lo, &times).0) / 2e-6;
            for r in 0..fd.len() {
                assert!(
                    (fd[r] - jac[(r, c)]).abs() < 1e-5,
                    "row {r} col {c}: {} vs {}",
                    fd[r],
                    jac[(r, c)]
                );
            }
        }
    }

    #[test]
    fn conditioning_on_a_partial_demo_predicts_its_unobserved_dof() {
        // A held-out demo (amplitude 1.4, between two training ones): 54 % observed.
        let prim = toy_primitive();
        let mut f = BipEkf::new(prim.clone(), FilterConfig::default()).unwrap();
        let a = 1.4;
        let dur = 1.3;
        f.reset(0.0);
        let samples: Vec<Sample> = (1..=35)
            .map(|s| {
                let t = 0.02 * s as f64;
                Sample {
                    t,
                    y: vec![a * (std::f64::consts::PI * t / dur).sin()],
                }
            })
            .collect();
        let prior_z = f.predict(1.0)[1];
        for c in samples.chunks(8) {
            f.update(c).unwrap();
        }
        let z = f.predict(1.0)[1];
        // Amplitude and phase trade off on a rising sine, so half of it pins z to a few per cent.
        assert!(
            (z - (2.0 * a + 0.1)).abs() < 0.15,
            "posterior {z}, prior {prior_z}, truth {}",
            2.0 * a + 0.1
        );
        assert!((prior_z - (2.0 * a + 0.1)).abs() > 0.6);
        let (p, _) = f.phase();
        assert!((p - 0.7 / dur).abs() < 0.08, "phase {p} vs {}", 0.7 / dur);
    }
}
