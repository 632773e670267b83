//! The extended Kalman filter over the primitive's weights ([target-pred]'s "EKF with state
//! vector as the weights of the basis function").
//!
//! Contract: the state is the stacked weights, starting at one prior component's mean and
//! covariance; the weights are constant (no process noise). An update takes the features of a
//! chunk of samples ([`FeatureObs`]), stacks the primitive's predicted features and their
//! Jacobian (the magnitudes are nonlinear in the weights, hence the extended filter), adds each
//! feature's noise on the diagonal and applies the standard EKF update with a symmetrised
//! covariance. It also accumulates the log-likelihood of its innovations, ln N(y - h; 0, S),
//! which weighs the components of a mixture prior.

use nalgebra::{DMatrix, DVector};

use super::features::FeatureObs;
use super::primitive::{Component, FeaturePrimitive};
use crate::predict::PredictError;

/// The filter of one prior component.
#[derive(Debug, Clone)]
pub struct WeightEkf {
    x: DVector<f64>,
    p: DMatrix<f64>,
    log_lik: f64,
}

impl WeightEkf {
    /// A filter at the prior `c`.
    pub fn new(c: &Component) -> Self {
        Self {
            x: c.mean.clone(),
            p: c.cov.clone(),
            log_lik: 0.0,
        }
    }

    /// The weights' mean.
    pub fn weights(&self) -> &DVector<f64> {
        &self.x
    }

    /// The weights' covariance.
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.p
    }

    /// ln p(every observation so far | this component).
    pub fn log_likelihood(&self) -> f64 {
        self.log_lik
    }

    /// Conditions on `obs`, features of `prim`.
    pub fn update(
        &mut self,
        prim: &FeaturePrimitive,
        obs: &[FeatureObs],
    ) -> Result<(), PredictError> {
        let m: usize = obs.iter().map(|o| o.y.len()).sum();
        if m == 0 {
            return Ok(());
        }
        let n = self.x.len();
        let mut h = DVector::zeros(m);
        let mut y = DVector::zeros(m);
        let mut r = vec![0.0; m];
        let mut jac = DMatrix::zeros(m, n);
        let mut row = 0;
        for o in obs {
            let (v, rows) = o.model(&prim.basis, self.x.as_slice(), prim.dim);
            let noise = prim.noise_of(o.feature);
            for (j, (vj, rj)) in v.iter().zip(rows).enumerate() {
                h[row] = *vj;
                y[row] = o.y[j];
                r[row] = noise;
                for (c, x) in rj.into_iter().enumerate() {
                    jac[(row, c)] = x;
                }
                row += 1;
            }
        }
        let ph = &jac * &self.p;
        let mut s = &ph * jac.transpose();
        for (i, ri) in r.iter().enumerate() {
            s[(i, i)] += ri;
        }
        let chol = s.cholesky().ok_or_else(|| {
            PredictError::Bad("fbip: the innovation covariance is not positive".into())
        })?;
        let nu = y - h;
        let s_inv_nu = chol.solve(&nu);
        let log_det: f64 = chol.l().diagonal().iter().map(|d| 2.0 * d.ln()).sum();
        self.log_lik +=
            -0.5 * (nu.dot(&s_inv_nu) + log_det + m as f64 * (2.0 * std::f64::consts::PI).ln());
        // K = P H^T S^-1 = (S^-1 H P)^T.
        let kt = chol.solve(&ph);
        self.x += kt.transpose() * nu;
        self.p -= kt.transpose() * ph;
        let pt = self.p.transpose();
        self.p = (&self.p + pt) * 0.5;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fbip::features::Feature;
    use crate::fbip::primitive::tests::toy_reaches;
    use crate::fbip::primitive::{PrimitiveConfig, Prior, Reach};

    fn observations(d: &Reach, upto: usize, f: &[Feature]) -> Vec<FeatureObs> {
        (0..upto)
            .flat_map(|k| f.iter().filter_map(move |&feat| d.feature_at(k, feat)))
            .collect()
    }

    #[test]
    fn conditioning_on_a_demonstration_reproduces_it() {
        let demos = toy_reaches();
        let prim = FeaturePrimitive::fit(&demos, &PrimitiveConfig::default()).unwrap();
        let d = &demos[5];
        let mut f = WeightEkf::new(&prim.components[0]);
        for c in observations(d, d.times.len(), &prim.features).chunks(16) {
            f.update(&prim, c).unwrap();
        }
        for (t, x) in d.times.iter().zip(&d.disp) {
            let v = prim.displacement(f.weights(), *t);
            assert!(
                (v[0] - x[0]).abs() < 5e-3 && (v[1] - x[1]).abs() < 5e-3,
                "t {t}: {v:?} vs {x:?}"
            );
        }
    }

    #[test]
    fn the_right_goal_gains_likelihood_from_a_partial_reach() {
        let demos = toy_reaches();
        let cfg = PrimitiveConfig {
            prior: Prior::PerGoal,
            ..Default::default()
        };
        let train: Vec<_> = demos
            .iter()
            .enumerate()
            .filter(|(i, _)| i % 4 != 1)
            .map(|(_, d)| d.clone())
            .collect();
        let prim = FeaturePrimitive::fit(&train, &cfg).unwrap();
        for held in [1, 5, 9] {
            let d = &demos[held];
            let obs = observations(d, d.times.len() / 2, &prim.features);
            let ll: Vec<f64> = prim
                .components
                .iter()
                .map(|c| {
                    let mut f = WeightEkf::new(c);
                    f.update(&prim, &obs).unwrap();
                    f.log_likelihood() + c.log_weight
                })
                .collect();
            let best = (0..ll.len())
                .max_by(|a, b| ll[*a].total_cmp(&ll[*b]))
                .unwrap();
            assert_eq!(prim.components[best].goal, Some(d.goal), "{ll:?}");
        }
    }
}
