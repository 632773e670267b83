//! Gaussian radial basis functions of time since the movement's onset, with their time
//! derivatives.
//!
//! Contract: `bases` (>= 4) Gaussians `g_k(t) = exp(-(t - c_k)^2 / (2 sigma^2))` with centres
//! evenly spaced from one spacing before the primitive's support [0, T] to one after it
//! (spacing T / (bases - 3)) and one width sigma = `width` x the spacing. They are not
//! normalised: [target-pred]'s FBIP writes the bare Gaussian; the centres beyond the ends give
//! the support's edges the same coverage as its middle (with centres only on [0, T] a resting
//! hand's constant is missed by ~3 % at T). Times outside the support are clamped to it (before the onset the hand has not
//! moved; after T it rests where it stopped), so a primitive is defined at every time.

/// The basis of one primitive.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TimeBasis {
    centres: Vec<f64>,
    sigma: f64,
    support: f64,
}

impl TimeBasis {
    /// `bases` (>= 4) Gaussians over [0, `support`] (> 0) of width `width` (> 0) spacings.
    pub fn new(bases: usize, support: f64, width: f64) -> Self {
        let spacing = support / (bases - 3) as f64;
        Self {
            centres: (0..bases).map(|k| (k as f64 - 1.0) * spacing).collect(),
            sigma: width * spacing,
            support,
        }
    }

    /// Number of basis functions.
    pub fn len(&self) -> usize {
        self.centres.len()
    }

    /// Never empty (at least 4 bases).
    pub fn is_empty(&self) -> bool {
        self.centres.is_empty()
    }

    /// The support's end T (s).
    pub fn support(&self) -> f64 {
        self.support
    }

    /// Values of every basis function at time `t` (clamped to the support).
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        let t = t.clamp(0.0, self.support);
        for (o, c) in out.iter_mut().zip(&self.centres) {
            *o = (-(t - c).powi(2) / (2.0 * self.sigma * self.sigma)).exp();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centres_span_the_support_and_times_clamp() {
        // Spacing 1: centres at -1, 0, 1, 2, 3.
        let b = TimeBasis::new(5, 2.0, 1.0);
        let (mut v, mut w) = (vec![0.0; 5], vec![0.0; 5]);
        b.eval(0.0, &mut v);
        assert_eq!(v[1], 1.0);
        assert!((v[0] - (-0.5f64).exp()).abs() < 1e-12);
        assert!((v[2] - (-0.5f64).exp()).abs() < 1e-12);
        b.eval(-3.0, &mut w);
        assert_eq!(v, w);
        b.eval(2.0, &mut v);
        b.eval(9.0, &mut w);
        assert_eq!(v, w);
        assert_eq!(v[3], 1.0);
    }
}
