//! The study's features of a hand trajectory, as FBIP observes them and as its primitive
//! predicts them.
//!
//! Contract: a [`Feature`] is one of [target-pred]'s four (distance, velocity, acceleration,
//! jerk). At sample k, "distance" is the displacement vector from the trajectory's first sample
//! (the position itself, relative to where the hand started: the forecast needs it), and the
//! others are the magnitudes of the first, second and third derivatives estimated from the
//! displacement over the sample times ([`difference_coefficients`]; `order` previous samples
//! are needed). The primitive's
//! features are the same differences of its own displacement at the same sample times
//! ([`FeatureObs::model`]), so observed and predicted features share their lag and their
//! discretisation; the magnitude is the smooth norm sqrt(|u|^2 + [`NORM_EPS`]^2), whose Jacobian
//! exists at rest.

use super::basis::TimeBasis;

/// Smoothing of the magnitude features (in the feature's units): keeps the Jacobian finite at
/// rest and is far below any speed a hand or a walker has.
pub const NORM_EPS: f64 = 1e-6;

/// One of the study's features.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Feature {
    /// Displacement from the start (the study's distance), one value per dimension.
    Distance,
    /// Speed (magnitude of the first derivative estimate).
    Velocity,
    /// Magnitude of the second derivative estimate.
    Acceleration,
    /// Magnitude of the third derivative estimate.
    Jerk,
}

impl Feature {
    /// The study's four, in its order.
    pub const ALL: [Feature; 4] = [
        Feature::Distance,
        Feature::Velocity,
        Feature::Acceleration,
        Feature::Jerk,
    ];

    /// Previous samples the feature needs.
    pub fn order(self) -> usize {
        match self {
            Self::Distance => 0,
            Self::Velocity => 1,
            Self::Acceleration => 2,
            Self::Jerk => 3,
        }
    }

    /// Values it has in `dim` dimensions.
    pub fn len(self, dim: usize) -> usize {
        if self == Self::Distance { dim } else { 1 }
    }

    /// Its name in configs.
    pub fn name(self) -> &'static str {
        match self {
            Self::Distance => "distance",
            Self::Velocity => "velocity",
            Self::Acceleration => "acceleration",
            Self::Jerk => "jerk",
        }
    }
}

/// Coefficients `c_m` over the displacements at `times[m]` (newest first) whose sum
/// `sum_m c_m d(times[m])` is the `order`-th derivative estimate at the newest sample: `order!`
/// times the divided difference d[t_0, ..., t_order], exact for a polynomial of degree `order`
/// at any sample spacing.
pub fn difference_coefficients(times: &[f64], order: usize) -> Vec<f64> {
    let factorial: f64 = (1..=order).map(|k| k as f64).product();
    divided(&times[..=order])
        .into_iter()
        .map(|c| c * factorial)
        .collect()
}

/// Coefficients of the divided difference over all of `times`.
fn divided(times: &[f64]) -> Vec<f64> {
    let n = times.len();
    if n == 1 {
        return vec![1.0];
    }
    let span = times[0] - times[n - 1];
    let mut c = vec![0.0; n];
    for (m, v) in divided(&times[..n - 1]).iter().enumerate() {
        c[m] += v / span;
    }
    for (m, v) in divided(&times[1..]).iter().enumerate() {
        c[m + 1] -= v / span;
    }
    c
}

/// One feature observed at one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureObs {
    /// The feature.
    pub feature: Feature,
    /// Times since the onset of this sample and the `order` before it, newest first (s).
    pub times: Vec<f64>,
    /// Its observed value(s).
    pub y: Vec<f64>,
}

fn magnitude(u: &[f64]) -> f64 {
    (u.iter().map(|v| v * v).sum::<f64>() + NORM_EPS * NORM_EPS).sqrt()
}

impl FeatureObs {
    /// The feature of the newest of `samples` ((time since onset, displacement), newest first,
    /// at least `order + 1` of them).
    pub fn observe(feature: Feature, samples: &[(f64, Vec<f64>)]) -> Self {
        let n = feature.order() + 1;
        let times: Vec<f64> = samples[..n].iter().map(|s| s.0).collect();
        let c = difference_coefficients(&times, feature.order());
        let dim = samples[0].1.len();
        let u: Vec<f64> = (0..dim)
            .map(|a| c.iter().zip(samples).map(|(c, s)| c * s.1[a]).sum())
            .collect();
        let y = if feature == Feature::Distance {
            u
        } else {
            vec![magnitude(&u)]
        };
        Self { feature, times, y }
    }

    /// The primitive's value of this feature under weights `w` (`dim` DoF-major blocks of
    /// `basis.len()`), and its Jacobian rows with respect to `w`.
    pub fn model(&self, basis: &TimeBasis, w: &[f64], dim: usize) -> (Vec<f64>, Vec<Vec<f64>>) {
        let nb = basis.len();
        let c = difference_coefficients(&self.times, self.feature.order());
        // psi_k = sum_m c_m phi_k(t_m): the difference applied to every basis function.
        let mut psi = vec![0.0; nb];
        let mut phi = vec![0.0; nb];
        for (cm, t) in c.iter().zip(&self.times) {
            basis.eval(*t, &mut phi);
            for k in 0..nb {
                psi[k] += cm * phi[k];
            }
        }
        let u: Vec<f64> = (0..dim)
            .map(|a| (0..nb).map(|k| psi[k] * w[a * nb + k]).sum())
            .collect();
        if self.feature == Feature::Distance {
            let rows = (0..dim)
                .map(|a| {
                    let mut r = vec![0.0; dim * nb];
                    r[a * nb..(a + 1) * nb].copy_from_slice(&psi);
                    r
                })
                .collect();
            return (u, rows);
        }
        let m = magnitude(&u);
        let mut r = vec![0.0; dim * nb];
        for a in 0..dim {
            for k in 0..nb {
                r[a * nb + k] = u[a] / m * psi[k];
            }
        }
        (vec![m], vec![r])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_of_a_cubic_are_exact() {
        // d(t) = t^3 sampled unevenly: the third derivative estimate of a cubic is 6.
        let times = [0.9, 0.8, 0.75, 0.6];
        let c = difference_coefficients(&times, 3);
        let j: f64 = c.iter().zip(&times).map(|(c, t)| c * t.powi(3)).sum();
        assert!((j - 6.0).abs() < 1e-9, "{j}");
        let c2 = difference_coefficients(&times, 2);
        let a: f64 = c2.iter().zip(&times).map(|(c, t)| c * t * t).sum();
        assert!((a - 2.0).abs() < 1e-9, "{a}");
        let c1 = difference_coefficients(&times, 1);
        assert!((c1[0] - 10.0).abs() < 1e-9 && (c1[1] + 10.0).abs() < 1e-9);
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let basis = TimeBasis::new(6, 1.0, 1.0);
        let w: Vec<f64> = (0..12).map(|i| (i as f64 * 0.37).sin()).collect();
        for f in Feature::ALL {
            let obs = FeatureObs {
                feature: f,
                times: vec![0.5, 0.45, 0.41, 0.36][..f.order() + 1].to_vec(),
                y: vec![0.0; f.len(2)],
            };
            let (_, rows) = obs.model(&basis, &w, 2);
            for c in 0..w.len() {
                let (mut lo, mut hi) = (w.clone(), w.clone());
                lo[c] -= 1e-6;
                hi[c] += 1e-6;
                let (vl, _) = obs.model(&basis, &lo, 2);
                let (vh, _) = obs.model(&basis, &hi, 2);
                for r in 0..rows.len() {
                    let fd = (vh[r] - vl[r]) / 2e-6;
                    assert!(
                        (fd - rows[r][c]).abs() < 1e-4 * (1.0 + fd.abs()),
                        "{f:?} row {r} col {c}: {fd} vs {}",
                        rows[r][c]
                    );
                }
            }
        }
    }
}
