//! A multi-view 3-D body-pose detector's estimate of the wrist (OpenPose-like triangulation).
//!
//! Contract: [`Detector3dConfig`] is off by default (the `easy` level: reach predictors read the
//! wrist's truth); where it is active, [`Detector3dConfig::observe`] turns the true wrist at each
//! camera frame into a detection from the generator passed in: Gaussian error of `noise` per
//! axis, with probability `outlier_probability` a gross error of `outlier_sd` per axis (a 2-D
//! failure triangulated: a segment put on an object, swapped limbs), and with probability
//! `dropout_probability` no detection at all. Every draw is made for every frame, so one setting
//! does not shift another's.

use rand::Rng;
use rand_distr::{Distribution, Normal};

use crate::error::SimResult;

/// Settings of the 3-D wrist detector (all off by default).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Detector3dConfig {
    /// Error of a good detection (m, standard deviation per axis).
    pub noise: f64,
    /// Share of detections that are gross errors (0 to below 1).
    pub outlier_probability: f64,
    /// Displacement of a gross error (m, standard deviation per axis).
    pub outlier_sd: f64,
    /// Share of frames without a detection (0 to below 1).
    pub dropout_probability: f64,
}

impl Default for Detector3dConfig {
    fn default() -> Self {
        Self {
            noise: 0.0,
            outlier_probability: 0.0,
            outlier_sd: 0.05,
            dropout_probability: 0.0,
        }
    }
}

impl Detector3dConfig {
    /// Whether the detector is on: datasets write `detections/` only then.
    pub fn is_active(&self) -> bool {
        self.noise > 0.0 || self.outlier_probability > 0.0 || self.dropout_probability > 0.0
    }

    /// Ranges of every field; errors name it.
    pub fn validate(&self) -> SimResult<()> {
        use crate::check::{in_range, probability_below_one};
        in_range("detector.noise", self.noise, 0.0, 1.0)?;
        probability_below_one("detector.outlier_probability", self.outlier_probability)?;
        in_range("detector.outlier_sd", self.outlier_sd, 0.0, 5.0)?;
        probability_below_one("detector.dropout_probability", self.dropout_probability)
    }

    /// Detections of the true wrist `truth` (time, position) at each frame; dropped frames are
    /// left out.
    pub fn observe(&self, truth: &[(f64, [f64; 3])], rng: &mut impl Rng) -> Vec<(f64, [f64; 3])> {
        let n = Normal::new(0.0, 1.0).expect("finite");
        truth
            .iter()
            .filter_map(|(t, p)| {
                let e: [f64; 3] = std::array::from_fn(|_| n.sample(rng));
                let g: [f64; 3] = std::array::from_fn(|_| n.sample(rng));
                let (u_out, u_drop): (f64, f64) = (rng.random(), rng.random());
                let gross = if u_out < self.outlier_probability {
                    self.outlier_sd
                } else {
                    0.0
                };
                (u_drop >= self.dropout_probability).then(|| {
                    (
                        *t,
                        std::array::from_fn(|k| p[k] + self.noise * e[k] + gross * g[k]),
                    )
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn detections_have_their_noise_outliers_and_dropouts() {
        let d = Detector3dConfig {
            noise: 0.013,
            outlier_probability: 0.1,
            outlier_sd: 0.04,
            dropout_probability: 0.03,
        };
        let truth: Vec<(f64, [f64; 3])> = (0..20_000).map(|i| (i as f64, [0.0; 3])).collect();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let obs = d.observe(&truth, &mut rng);
        let kept = obs.len() as f64 / truth.len() as f64;
        // Binomial 95 % half-width at p = 0.97 over 20 000 frames: 0.0024.
        assert!((kept - 0.97).abs() < 0.0024, "kept {kept}");
        // The study level's settings give Nakano et al. 2020's error shares (47 % under 20 mm,
        // 80 % under 30 mm, 10 % over 40 mm) within a few points.
        let share = |f: &dyn Fn(f64) -> bool| {
            obs.iter()
                .filter(|(_, p)| f(p.iter().map(|x| x * x).sum::<f64>().sqrt()))
                .count() as f64
                / obs.len() as f64
        };
        let (under20, under30, over40) = (
            share(&|r| r < 0.02),
            share(&|r| r < 0.03),
            share(&|r| r > 0.04),
        );
        assert!((0.37..0.52).contains(&under20), "under 20 mm {under20}");
        assert!((0.74..0.86).contains(&under30), "under 30 mm {under30}");
        assert!((0.07..0.13).contains(&over40), "over 40 mm {over40}");
        let none = Detector3dConfig::default();
        assert!(!none.is_active());
        assert_eq!(none.observe(&truth[..10], &mut rng), truth[..10].to_vec());
    }
}
