//! The ensemble BIP filter (eBIP): an ensemble Kalman filter whose members are the
//! demonstrations' weights.
//!
//! Contract: member j starts at phase 0 (plus N(0, `phase_variance`) noise), the phase velocity
//! of demonstration j and its weights; a filter built by [`BipEnkf::from_members`] takes any
//! members instead. Between observations every member's phase advances by its velocity, with
//! process noise drawn from the filter's generator (seeded at reset). An update predicts each
//! member's observations (sample i at phase `p - v (t - t_i)`), forms the ensemble
//! cross-covariance and innovation covariance (plus the observation noise), and moves every
//! member with perturbed observations `y + e_j`, `e_j ~ N(0, R)`; phases are clipped to [0, 1].
//! The estimate is the ensemble mean. With N members the covariance has rank at most N - 1 (the
//! reference's pitfall): a handful of demonstrations constrain only their span.

use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::primitive::{FilterConfig, Primitive};
use super::{BipError, PhaseFilter, Sample, check_chunk};

/// The filter.
#[derive(Debug, Clone)]
pub struct BipEnkf {
    prim: Primitive,
    cfg: FilterConfig,
    noise: Vec<f64>,
    start: DMatrix<f64>,
    x: DMatrix<f64>,
    rng: ChaCha8Rng,
    seed: u64,
    t: f64,
}

impl BipEnkf {
    /// A filter of `prim` with the demonstrations as members, generator seeded with `seed`.
    pub fn new(prim: Primitive, cfg: FilterConfig, seed: u64) -> Result<Self, BipError> {
        let nw = prim.mean.len();
        let mut m = DMatrix::zeros(2 + nw, prim.demo_weights.len());
        for (j, (w, v)) in prim
            .demo_weights
            .iter()
            .zip(&prim.demo_velocities)
            .enumerate()
        {
            m[(1, j)] = *v;
            m.view_mut((2, j), (nw, 1)).copy_from(w);
        }
        Self::from_members(prim, cfg, m, seed)
    }

    /// A filter whose members are the columns of `members` ([phase, velocity, weights] each).
    pub fn from_members(
        prim: Primitive,
        cfg: FilterConfig,
        members: DMatrix<f64>,
        seed: u64,
    ) -> Result<Self, BipError> {
        cfg.validate("filter")?;
        if members.nrows() != 2 + prim.mean.len() || members.ncols() < 2 {
            return Err(BipError::bad(
                "ensemble",
                format!(
                    "{}x{}: expected {} rows and at least 2 members",
                    members.nrows(),
                    members.ncols(),
                    2 + prim.mean.len()
                ),
            ));
        }
        let noise = prim.observation_noise(&cfg);
        let mut f = Self {
            prim,
            cfg,
            noise,
            x: members.clone(),
            start: members,
            rng: ChaCha8Rng::seed_from_u64(seed),
            seed,
            t: 0.0,
        };
        f.reset(0.0);
        Ok(f)
    }

    /// Members (columns).
    pub fn members(&self) -> &DMatrix<f64> {
        &self.x
    }

    fn normal(&mut self) -> f64 {
        StandardNormal.sample(&mut self.rng)
    }
}

impl PhaseFilter for BipEnkf {
    fn reset(&mut self, t0: f64) {
        self.rng = ChaCha8Rng::seed_from_u64(self.seed);
        self.x.copy_from(&self.start);
        let sd = self.cfg.phase_variance.sqrt();
        for j in 0..self.x.ncols() {
            let e = sd * self.normal();
            self.x[(0, j)] = (self.start[(0, j)] + e).clamp(0.0, 1.0);
        }
        self.t = t0;
    }

    fn advance(&mut self, t: f64) {
        let dt = t - self.t;
        if dt <= 0.0 {
            return;
        }
        self.t = t;
        let (sp, sv) = (
            (self.cfg.phase_noise * dt).sqrt(),
            (self.cfg.velocity_noise * dt).sqrt(),
        );
        for j in 0..self.x.ncols() {
            let (ep, ev) = (self.normal(), self.normal());
            self.x[(0, j)] = (self.x[(0, j)] + self.x[(1, j)] * dt + sp * ep).clamp(0.0, 1.0);
            self.x[(1, j)] += sv * ev;
        }
    }

    fn update(&mut self, chunk: &[Sample]) -> Result<(), BipError> {
        let Some(last) = chunk.last() else {
            return Ok(());
        };
        let obs = self.prim.observed.clone();
        let no = obs.len();
        check_chunk(chunk, no)?;
        self.advance(last.t);
        let nb = self.prim.bases();
        let (n, m) = (self.x.ncols(), chunk.len() * no);
        let mut hx = DMatrix::zeros(m, n);
        let mut b = vec![0.0; nb];
        for j in 0..n {
            for (i, s) in chunk.iter().enumerate() {
                let pi = self.x[(0, j)] - self.x[(1, j)] * (last.t - s.t);
                self.prim.basis.eval(pi, &mut b);
                for (o, &d) in obs.iter().enumerate() {
                    hx[(i * no + o, j)] = (0..nb).map(|k| b[k] * self.x[(2 + d * nb + k, j)]).sum();
                }
            }
        }
        let xm = self.x.column_mean();
        let hm = hx.column_mean();
        let mut a = self.x.clone();
        let mut ha = hx.clone();
        for j in 0..n {
            a.column_mut(j).axpy(-1.0, &xm, 1.0);
            ha.column_mut(j).axpy(-1.0, &hm, 1.0);
        }
        let scale = 1.0 / (n as f64 - 1.0);
        let mut s = &ha * ha.transpose() * scale;
        for r in 0..m {
            s[(r, r)] += self.noise[r % no];
        }
        let chol = s
            .cholesky()
            .ok_or_else(|| BipError::bad("enkf", "innovation covariance is not positive"))?;
        let y = DVector::from_iterator(m, chunk.iter().flat_map(|s| s.y.iter().copied()));
        // Innovations with perturbed observations, one column per member.
        let mut innov = DMatrix::zeros(m, n);
        for j in 0..n {
            for r in 0..m {
                let e = self.noise[r % no].sqrt() * self.normal();
                innov[(r, j)] = y[r] + e - hx[(r, j)];
            }
        }
        // X += C_xh S^-1 innov, C_xh = A HA^T / (N - 1).
        let sol = chol.solve(&innov);
        self.x += &a * (ha.transpose() * sol) * scale;
        for j in 0..n {
            self.x[(0, j)] = self.x[(0, j)].clamp(0.0, 1.0);
        }
        Ok(())
    }

    fn phase(&self) -> (f64, f64) {
        let m = self.x.column_mean();
        (m[0], m[1])
    }

    fn weights(&self) -> DVector<f64> {
        let m = self.x.column_mean();
        m.rows(2, self.prim.mean.len()).into_owned()
    }

    fn primitive(&self) -> &Primitive {
        &self.prim
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bip::ekf::BipEkf;
    use crate::bip::primitive::tests::toy_primitive;

    #[test]
    fn enkf_matches_the_ekf_on_a_linear_case() {
        // Phase known and still (velocity 0, no process noise): the observation is linear in
        // the weights, so the EKF is the exact Kalman filter; a large ensemble drawn from the
        // same Gaussian prior must land on the same posterior mean.
        let prim = toy_primitive();
        let cfg = FilterConfig {
            phase_variance: 0.0,
            phase_noise: 0.0,
            velocity_noise: 0.0,
            ..FilterConfig::default()
        };
        let nw = prim.mean.len();
        let n = 2 + nw;
        let mut ekf = BipEkf::new(prim.clone(), cfg).unwrap();
        let mut x0 = DVector::zeros(n);
        x0[0] = 0.5;
        x0.rows_mut(2, nw).copy_from(&prim.mean);
        let mut p0 = DMatrix::zeros(n, n);
        p0.view_mut((2, 2), (nw, nw)).copy_from(&prim.cov);
        ekf.set_state(x0.clone(), p0);
        let chol = prim.cov.clone().cholesky().unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let members = 20_000;
        let mut m = DMatrix::zeros(n, members);
        for j in 0..members {
            let z = DVector::from_fn(nw, |_, _| StandardNormal.sample(&mut rng));
            let w = &prim.mean + chol.l() * z;
            m[(0, j)] = 0.5;
            m.view_mut((2, j), (nw, 1)).copy_from(&w);
        }
        let mut enkf = BipEnkf::from_members(prim.clone(), cfg, m, 9).unwrap();
        // from_members resets with phase noise 0: phases stay 0.5.
        let obs = [Sample {
            t: 0.0,
            y: vec![1.2],
        }];
        ekf.update(&obs).unwrap();
        enkf.update(&obs).unwrap();
        let (we, wn) = (ekf.weights(), enkf.weights());
        let (ye, yn) = (prim.values(&we, 0.5), prim.values(&wn, 0.5));
        let (ze, zn) = (prim.values(&we, 1.0)[1], prim.values(&wn, 1.0)[1]);
        assert!(
            (ye[0] - yn[0]).abs() < 0.01,
            "observed DoF {} vs {}",
            ye[0],
            yn[0]
        );
        assert!((ze - zn).abs() < 0.02, "unobserved DoF {ze} vs {zn}");
        assert!(
            (ze - prim.values(&prim.mean, 1.0)[1]).abs() > 0.1,
            "the update moved z"
        );
    }

    #[test]
    fn same_seed_same_estimate() {
        let run = || {
            let mut f = BipEnkf::new(toy_primitive(), FilterConfig::default(), 5).unwrap();
            f.reset(0.0);
            f.update(&[
                Sample {
                    t: 0.1,
                    y: vec![0.3],
                },
                Sample {
                    t: 0.12,
                    y: vec![0.32],
                },
            ])
            .unwrap();
            f.predict(0.7)
        };
        assert_eq!(run(), run());
    }
}
