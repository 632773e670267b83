//! Learning a primitive from demonstrations, and the settings of the filters that condition it.
//!
//! Contract: [`Primitive::fit`] takes at least two [`Demo`]s with the same DoFs, each at least
//! three samples long with strictly increasing times and finite values (an error names the demo,
//! the sample and the DoF otherwise). A demo's phase runs linearly from 0 at its first sample to
//! 1 at its last. Its weights per DoF solve the ridge least-squares problem
//! `(B^T B + ridge * T * I) w = B^T y`; the prior is the mean and covariance over demos (plus
//! `FilterConfig::prior_jitter` times each DoF's mean weight variance on the diagonal, since
//! N demos span at most N - 1 directions); the phase-velocity prior is the mean and variance of
//! 1 / duration; a DoF's observation noise is the mean squared fit residual (floored at
//! `FilterConfig::noise_floor` and scaled by `FilterConfig::noise_scale` when a filter is built).

use nalgebra::{DMatrix, DVector};

use super::BipError;
use super::basis::{Basis, BasisConfig};

/// One demonstration: samples of every DoF over time.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Demo {
    /// Sample times (s), strictly increasing.
    pub times: Vec<f64>,
    /// One row of DoF values per sample.
    pub values: Vec<Vec<f64>>,
}

impl Demo {
    /// Duration (s).
    pub fn duration(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0) - self.times.first().copied().unwrap_or(0.0)
    }

    /// Phase of sample `i`.
    pub fn phase(&self, i: usize) -> f64 {
        (self.times[i] - self.times[0]) / self.duration()
    }
}

/// Settings of the filters (both variants), each documented and defaulted after the reference.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FilterConfig {
    /// Observations per update (the reference updates in chunks of ~8 samples).
    pub chunk: usize,
    /// Phase look-ahead of the robot's command (the reference's ~0.15).
    pub lookahead: f64,
    /// Variance of the initial phase (the onset is detected, not known).
    pub phase_variance: f64,
    /// Process noise of the phase (variance per second).
    pub phase_noise: f64,
    /// Process noise of the phase velocity (variance per second, 1/s^2 units).
    pub velocity_noise: f64,
    /// Multiplier on the fit-residual observation noise.
    pub noise_scale: f64,
    /// Smallest observation-noise variance of a DoF.
    pub noise_floor: f64,
    /// Diagonal added to the weight prior, relative to each DoF's mean weight variance.
    pub prior_jitter: f64,
}

impl Default for FilterConfig {
    fn default() -> Self {
        Self {
            chunk: 8,
            lookahead: 0.15,
            phase_variance: 1e-3,
            phase_noise: 1e-4,
            velocity_noise: 1e-3,
            noise_scale: 4.0,
            noise_floor: 1e-6,
            prior_jitter: 1e-6,
        }
    }
}

impl FilterConfig {
    /// Checks ranges; errors name the field under `section`.
    pub fn validate(&self, section: &str) -> Result<(), BipError> {
        let bad = |f: &str, m: String| Err(BipError::bad(format!("{section}.{f}"), m));
        if !(1..=256).contains(&self.chunk) {
            return bad("chunk", format!("{}: expected 1..=256", self.chunk));
        }
        if !(0.0..=1.0).contains(&self.lookahead) {
            return bad("lookahead", format!("{}: expected 0..=1", self.lookahead));
        }
        for (f, v) in [
            ("phase_variance", self.phase_variance),
            ("phase_noise", self.phase_noise),
            ("velocity_noise", self.velocity_noise),
            ("prior_jitter", self.prior_jitter),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return bad(f, format!("{v}: expected a finite value >= 0"));
            }
        }
        for (f, v) in [
            ("noise_scale", self.noise_scale),
            ("noise_floor", self.noise_floor),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return bad(f, format!("{v}: expected a positive finite value"));
            }
        }
        Ok(())
    }
}

/// A learned primitive.
#[derive(Debug, Clone, PartialEq)]
pub struct Primitive {
    /// The basis settings.
    pub basis_cfg: BasisConfig,
    /// The basis.
    pub basis: Basis,
    /// DoF names.
    pub dofs: Vec<String>,
    /// Indices of the DoFs the filters observe (the human's).
    pub observed: Vec<usize>,
    /// Prior mean of the stacked weights (DoF-major).
    pub mean: DVector<f64>,
    /// Prior covariance of the stacked weights.
    pub cov: DMatrix<f64>,
    /// Phase-velocity prior: mean and variance (1/s, 1/s^2).
    pub velocity: [f64; 2],
    /// Fit-residual variance per DoF.
    pub noise: Vec<f64>,
    /// Each demonstration's weights (the ensemble of the ensemble filter).
    pub demo_weights: Vec<DVector<f64>>,
    /// Each demonstration's phase velocity (1 / duration).
    pub demo_velocities: Vec<f64>,
}

fn check_demos(demos: &[Demo], dofs: usize, min_len: usize) -> Result<(), BipError> {
    if demos.len() < 2 {
        return Err(BipError::bad(
            "demonstrations",
            format!("{} given: expected at least 2", demos.len()),
        ));
    }
    for (i, d) in demos.iter().enumerate() {
        if d.times.len() != d.values.len() || d.times.len() < min_len {
            return Err(BipError::bad(
                format!("demonstration {i}"),
                format!(
                    "{} times and {} rows: expected as many of each, at least {min_len}",
                    d.times.len(),
                    d.values.len()
                ),
            ));
        }
        for (j, (t, row)) in d.times.iter().zip(&d.values).enumerate() {
            if row.len() != dofs {
                return Err(BipError::bad(
                    format!("demonstration {i} sample {j}"),
                    format!("{} values: expected {dofs} DoFs", row.len()),
                ));
            }
            if let Some(k) = row.iter().position(|v| !v.is_finite()) {
                return Err(BipError::bad(
                    format!("demonstration {i} sample {j} DoF {k}"),
                    format!("{}: expected a finite value", row[k]),
                ));
            }
            if !t.is_finite() || (j > 0 && *t <= d.times[j - 1]) {
                return Err(BipError::bad(
                    format!("demonstration {i} sample {j}"),
                    format!("time {t}: expected finite, strictly increasing times"),
                ));
            }
        }
    }
    Ok(())
}

impl Primitive {
    /// Learns a primitive over DoFs `dofs` (of which `observed` are the observed ones) from
    /// `demos`; see the module docs.
    pub fn fit(
        demos: &[Demo],
        dofs: Vec<String>,
        observed: Vec<usize>,
        basis_cfg: &BasisConfig,
        filter: &FilterConfig,
    ) -> Result<Self, BipError> {
        basis_cfg.validate("basis")?;
        filter.validate("filter")?;
        let nd = dofs.len();
        if let Some(&o) = observed.iter().find(|&&o| o >= nd) {
            return Err(BipError::bad(
                "observed",
                format!("DoF index {o}: only {nd} DoFs"),
            ));
        }
        check_demos(demos, nd, 3)?;
        let basis = Basis::new(basis_cfg);
        let nb = basis.len();
        let mut sq = vec![0.0; nd];
        let mut count = 0usize;
        let mut weights = Vec::with_capacity(demos.len());
        let mut row = vec![0.0; nb];
        for (i, d) in demos.iter().enumerate() {
            let t = d.times.len();
            let mut phi = DMatrix::zeros(t, nb);
            for s in 0..t {
                basis.eval(d.phase(s), &mut row);
                for k in 0..nb {
                    phi[(s, k)] = row[k];
                }
            }
            let mut a = phi.transpose() * &phi;
            for k in 0..nb {
                a[(k, k)] += basis_cfg.ridge * t as f64 + 1e-12;
            }
            let chol = a.cholesky().ok_or_else(|| {
                BipError::bad(
                    format!("demonstration {i}"),
                    "the least-squares system is singular: raise basis.ridge",
                )
            })?;
            let mut w = DVector::zeros(nd * nb);
            for dof in 0..nd {
                let y = DVector::from_iterator(t, d.values.iter().map(|r| r[dof]));
                let wd = chol.solve(&(phi.transpose() * &y));
                let res = &y - &phi * &wd;
                sq[dof] += res.norm_squared();
                w.rows_mut(dof * nb, nb).copy_from(&wd);
            }
            count += t;
            weights.push(w);
        }
        let n = weights.len() as f64;
        let dim = nd * nb;
        let mean = weights.iter().fold(DVector::zeros(dim), |a, w| a + w) / n;
        let mut cov = DMatrix::zeros(dim, dim);
        for w in &weights {
            let c = w - &mean;
            cov += &c * c.transpose();
        }
        cov /= n - 1.0;
        for dof in 0..nd {
            let avg: f64 = (0..nb)
                .map(|k| cov[(dof * nb + k, dof * nb + k)])
                .sum::<f64>()
                / nb as f64;
            for k in 0..nb {
                let j = dof * nb + k;
                cov[(j, j)] += filter.prior_jitter * avg + 1e-12;
            }
        }
        let vel: Vec<f64> = demos.iter().map(|d| 1.0 / d.duration()).collect();
        let vm = vel.iter().sum::<f64>() / n;
        let vv = vel.iter().map(|v| (v - vm).powi(2)).sum::<f64>() / (n - 1.0);
        Ok(Self {
            basis_cfg: *basis_cfg,
            basis,
            dofs,
            observed,
            mean,
            cov,
            velocity: [vm, vv],
            noise: sq.iter().map(|s| s / count as f64).collect(),
            demo_weights: weights,
            demo_velocities: vel,
        })
    }

    /// Weights per DoF (basis functions).
    pub fn bases(&self) -> usize {
        self.basis.len()
    }

    /// Every DoF's value at `phase` under weights `w`.
    pub fn values(&self, w: &DVector<f64>, phase: f64) -> Vec<f64> {
        let nb = self.bases();
        let mut b = vec![0.0; nb];
        self.basis.eval(phase, &mut b);
        (0..self.dofs.len())
            .map(|d| (0..nb).map(|k| b[k] * w[d * nb + k]).sum())
            .collect()
    }

    /// Observation-noise variance of every observed DoF under `cfg`.
    pub fn observation_noise(&self, cfg: &FilterConfig) -> Vec<f64> {
        self.observed
            .iter()
            .map(|&d| (self.noise[d] * cfg.noise_scale).max(cfg.noise_floor))
            .collect()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Demos of two DoFs: y0 = a sin(pi p) (observed), y1 = 2 a + 0.1 (unobserved), amplitude a
    /// and duration varying.
    pub(crate) fn toy_demos() -> Vec<Demo> {
        (0..12)
            .map(|i| {
                let a = 0.5 + 0.1 * i as f64;
                let dur = 1.0 + 0.05 * i as f64;
                let n = 50;
                Demo {
                    times: (0..n).map(|s| dur * s as f64 / (n - 1) as f64).collect(),
                    values: (0..n)
                        .map(|s| {
                            let p = s as f64 / (n - 1) as f64;
                            vec![a * (std::f64::consts::PI * p).sin(), 2.0 * a + 0.1]
                        })
                        .collect(),
                }
            })
            .collect()
    }

    fn fit_toy(demos: &[Demo]) -> Result<Primitive, BipError> {
        Primitive::fit(
            demos,
            vec!["y".into(), "z".into()],
            vec![0],
            &BasisConfig::default(),
            &FilterConfig::default(),
        )
    }

    pub(crate) fn toy_primitive() -> Primitive {
        fit_toy(&toy_demos()).unwrap()
    }

    #[test]
    fn fit_reproduces_the_demonstrations_and_their_durations() {
        let demos = toy_demos();
        let p = toy_primitive();
        // The default ridge (1e-4 x samples) pulls the ends in by up to ~3 % of the amplitude.
        for (d, w) in demos.iter().zip(&p.demo_weights) {
            for s in [0, 10, 25, 49] {
                let v = p.values(w, d.phase(s));
                assert!(
                    (v[0] - d.values[s][0]).abs() < 0.05,
                    "{v:?} vs {:?}",
                    d.values[s]
                );
                assert!(
                    (v[1] - d.values[s][1]).abs() < 0.05,
                    "{v:?} vs {:?}",
                    d.values[s]
                );
            }
        }
        let want = demos.iter().map(|d| 1.0 / d.duration()).sum::<f64>() / 12.0;
        assert!((p.velocity[0] - want).abs() < 1e-12);
        assert!(
            p.noise.iter().all(|&n| n > 0.0 && n < 1e-3),
            "{:?}",
            p.noise
        );
    }

    #[test]
    fn bad_demonstrations_are_named() {
        let mut demos = toy_demos();
        demos[3].values[7][1] = f64::NAN;
        let e = fit_toy(&demos).unwrap_err().to_string();
        assert!(e.contains("demonstration 3 sample 7 DoF 1"), "{e}");
        let e = fit_toy(&demos[..1]).unwrap_err().to_string();
        assert!(e.contains("at least 2"), "{e}");
    }
}
