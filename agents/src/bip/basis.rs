//! Gaussian radial basis functions of phase.
//!
//! Contract: `bases` Gaussians with centres evenly spaced on [0, 1] (first at 0, last at 1) and
//! one variance `scale` (in phase units squared, the reference's convention),
//! `g_k(p) = exp(-(p - c_k)^2 / (2 scale))`, normalised to sum to one at every phase:
//! `b_k(p) = g_k(p) / sum_j g_j(p)` (as ProMPs do: a constant is represented exactly, and the
//! ridge of the fit no longer pulls the ends of a path toward zero, which unnormalised bases
//! did by ~6 cm at phase 1). [`Basis::eval`] and [`Basis::derivative`] fill a vector of all
//! `bases` values; the derivative is the analytic d b_k / d p.

use super::BipError;

/// Settings of the basis (the reference's defaults: 8-36 bases, scale 0.04-0.1).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BasisConfig {
    /// Basis functions per DoF.
    pub bases: usize,
    /// Variance of every basis function (phase units squared).
    pub scale: f64,
    /// Ridge term of the per-demonstration least-squares fit (keeps overlapping bases solvable).
    pub ridge: f64,
}

impl Default for BasisConfig {
    fn default() -> Self {
        Self {
            bases: 10,
            scale: 0.04,
            ridge: 1e-4,
        }
    }
}

impl BasisConfig {
    /// Checks ranges; errors name the field.
    pub fn validate(&self, section: &str) -> Result<(), BipError> {
        if !(2..=64).contains(&self.bases) {
            return Err(BipError::bad(
                format!("{section}.bases"),
                format!("{}: expected 2..=64", self.bases),
            ));
        }
        if !(self.scale > 0.0 && self.scale <= 1.0) {
            return Err(BipError::bad(
                format!("{section}.scale"),
                format!("{}: expected a variance in (0, 1]", self.scale),
            ));
        }
        if !(self.ridge >= 0.0 && self.ridge.is_finite()) {
            return Err(BipError::bad(
                format!("{section}.ridge"),
                format!("{}: expected a finite value >= 0", self.ridge),
            ));
        }
        Ok(())
    }
}

/// The basis.
#[derive(Debug, Clone, PartialEq)]
pub struct Basis {
    centres: Vec<f64>,
    scale: f64,
}

impl Basis {
    /// The basis of `cfg` (validated by the caller).
    pub fn new(cfg: &BasisConfig) -> Self {
        let n = cfg.bases;
        Self {
            centres: (0..n).map(|k| k as f64 / (n - 1) as f64).collect(),
            scale: cfg.scale,
        }
    }

    /// Number of basis functions.
    pub fn len(&self) -> usize {
        self.centres.len()
    }

    /// Never empty (at least 2 bases).
    pub fn is_empty(&self) -> bool {
        self.centres.is_empty()
    }

    /// Values of every basis function at `p`.
    pub fn eval(&self, p: f64, out: &mut [f64]) {
        let mut sum = 0.0;
        for (o, c) in out.iter_mut().zip(&self.centres) {
            *o = (-(p - c).powi(2) / (2.0 * self.scale)).exp();
            sum += *o;
        }
        for o in out.iter_mut() {
            *o /= sum;
        }
    }

    /// Derivatives of every basis function at `p`.
    pub fn derivative(&self, p: f64, out: &mut [f64]) {
        // b_k = g_k / S with g_k' = -(p - c_k) / scale g_k: b_k' = (g_k' - b_k S') / S.
        let g: Vec<f64> = self
            .centres
            .iter()
            .map(|c| (-(p - c).powi(2) / (2.0 * self.scale)).exp())
            .collect();
        let dg: Vec<f64> = self
            .centres
            .iter()
            .zip(&g)
            .map(|(c, g)| -(p - c) / self.scale * g)
            .collect();
        let (s, ds) = (g.iter().sum::<f64>(), dg.iter().sum::<f64>());
        for k in 0..g.len() {
            out[k] = (dg[k] - g[k] / s * ds) / s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bases_sum_to_one() {
        let b = Basis::new(&BasisConfig::default());
        let mut v = vec![0.0; 10];
        for p in [0.0, 0.31, 1.0, 1.2] {
            b.eval(p, &mut v);
            assert!((v.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn derivative_matches_finite_differences() {
        let b = Basis::new(&BasisConfig::default());
        let (mut d, mut lo, mut hi) = (vec![0.0; 10], vec![0.0; 10], vec![0.0; 10]);
        for p in [0.0, 0.13, 0.5, 0.97] {
            b.derivative(p, &mut d);
            b.eval(p - 1e-6, &mut lo);
            b.eval(p + 1e-6, &mut hi);
            for k in 0..10 {
                let fd = (hi[k] - lo[k]) / 2e-6;
                assert!((fd - d[k]).abs() < 1e-6, "p {p} k {k}: {fd} vs {}", d[k]);
            }
        }
    }
}
