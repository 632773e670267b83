//! Participants: per-person random effects of the motion models.
//!
//! Contract: [`Population::sample`] draws `n` participants from a seeded generator; participant
//! `i` depends only on `(seed, i)`, so adding participants never changes earlier ones. Every
//! population parameter is a documented config field with a default taken from the literature
//! (sources in `../shared/notes/human-motion.md`).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Mean and standard deviation of one normally distributed random effect.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Effect {
    /// Population mean.
    pub mean: f64,
    /// Between-participant standard deviation.
    pub sd: f64,
}

impl Effect {
    /// An effect of this mean and between-participant spread.
    pub const fn new(mean: f64, sd: f64) -> Self {
        Self { mean, sd }
    }

    fn draw(&self, rng: &mut impl Rng, lo: f64, hi: f64) -> f64 {
        let n = Normal::new(self.mean, self.sd.max(0.0)).expect("finite normal");
        n.sample(rng).clamp(lo, hi)
    }
}

/// Distribution of participants' motor parameters.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Population {
    /// Fitts intercept a (s) of MT = a + b log2(D/W + 1). Reach-to-grasp at 30-40 cm takes 0.6-1.0 s.
    pub fitts_a: Effect,
    /// Fitts slope b (s/bit); Fitts' 1954 stylus data give ~0.095 s/bit, grasping is slower.
    pub fitts_b: Effect,
    /// Deceleration skew of the reach (1 = symmetric minimum jerk; >1 peaks earlier).
    pub decel_skew: Effect,
    /// Lateral path curvature as a fraction of the reach distance.
    pub curvature: Effect,
    /// Vertical lift of the path at mid-reach (m).
    pub lift: Effect,
    /// Maximum grip aperture slope against object size (mm/mm; Smeets & Brenner: 0.75-0.9).
    pub mga_slope: Effect,
    /// Maximum grip aperture intercept (m): how much wider than the object the hand opens.
    pub mga_intercept: Effect,
    /// Time of maximum grip aperture as a fraction of MT, for the 2.5 cm cube (60-75 % of MT).
    pub mga_timing: Effect,
    /// How much later (fraction of MT per metre of object size) MGA comes for larger objects.
    pub mga_timing_per_size: Effect,
    /// Relaxed thumb-index aperture at rest (m).
    pub rest_aperture: Effect,
    /// Physiological tremor amplitude (m, 8-12 Hz).
    pub tremor: Effect,
    /// Movement-to-movement variability of MT (standard deviation of log MT).
    pub mt_noise: Effect,
    /// Movement-to-movement variability of MGA (m).
    pub mga_noise: Effect,
    /// Walking speed (m/s) for the walking approach.
    pub walk_speed: Effect,
    /// Lateral gait sway amplitude (m).
    pub walk_sway: Effect,
}

impl Population {
    /// Every effect has a finite mean and a finite, non-negative spread; errors name the field.
    pub fn validate(&self) -> crate::error::SimResult<()> {
        for (mean, sd, e) in [
            (
                "population.fitts_a.mean",
                "population.fitts_a.sd",
                &self.fitts_a,
            ),
            (
                "population.fitts_b.mean",
                "population.fitts_b.sd",
                &self.fitts_b,
            ),
            (
                "population.decel_skew.mean",
                "population.decel_skew.sd",
                &self.decel_skew,
            ),
            (
                "population.curvature.mean",
                "population.curvature.sd",
                &self.curvature,
            ),
            ("population.lift.mean", "population.lift.sd", &self.lift),
            (
                "population.mga_slope.mean",
                "population.mga_slope.sd",
                &self.mga_slope,
            ),
            (
                "population.mga_intercept.mean",
                "population.mga_intercept.sd",
                &self.mga_intercept,
            ),
            (
                "population.mga_timing.mean",
                "population.mga_timing.sd",
                &self.mga_timing,
            ),
            (
                "population.mga_timing_per_size.mean",
                "population.mga_timing_per_size.sd",
                &self.mga_timing_per_size,
            ),
            (
                "population.rest_aperture.mean",
                "population.rest_aperture.sd",
                &self.rest_aperture,
            ),
            (
                "population.tremor.mean",
                "population.tremor.sd",
                &self.tremor,
            ),
            (
                "population.mt_noise.mean",
                "population.mt_noise.sd",
                &self.mt_noise,
            ),
            (
                "population.mga_noise.mean",
                "population.mga_noise.sd",
                &self.mga_noise,
            ),
            (
                "population.walk_speed.mean",
                "population.walk_speed.sd",
                &self.walk_speed,
            ),
            (
                "population.walk_sway.mean",
                "population.walk_sway.sd",
                &self.walk_sway,
            ),
        ] {
            crate::check::finite(mean, e.mean)?;
            crate::check::in_range(sd, e.sd, 0.0, f64::MAX)?;
        }
        Ok(())
    }
}

impl Default for Population {
    fn default() -> Self {
        Self {
            fitts_a: Effect::new(0.26, 0.03),
            fitts_b: Effect::new(0.125, 0.012),
            decel_skew: Effect::new(1.08, 0.03),
            curvature: Effect::new(0.05, 0.02),
            lift: Effect::new(0.05, 0.012),
            mga_slope: Effect::new(0.82, 0.035),
            mga_intercept: Effect::new(0.032, 0.005),
            mga_timing: Effect::new(0.64, 0.02),
            mga_timing_per_size: Effect::new(1.0, 0.15),
            rest_aperture: Effect::new(0.03, 0.004),
            tremor: Effect::new(0.0004, 0.0001),
            mt_noise: Effect::new(0.03, 0.005),
            mga_noise: Effect::new(0.004, 0.001),
            walk_speed: Effect::new(0.6, 0.06),
            walk_sway: Effect::new(0.025, 0.006),
        }
    }
}

/// One participant's motor parameters.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Participant {
    /// Index in the population.
    pub id: usize,
    /// Fitts intercept (s).
    pub fitts_a: f64,
    /// Fitts slope (s/bit).
    pub fitts_b: f64,
    /// Deceleration skew (>= 1).
    pub decel_skew: f64,
    /// Lateral curvature (fraction of distance, signed).
    pub curvature: f64,
    /// Vertical lift (m).
    pub lift: f64,
    /// MGA slope (m/m).
    pub mga_slope: f64,
    /// MGA intercept (m).
    pub mga_intercept: f64,
    /// MGA time fraction for the smallest object.
    pub mga_timing: f64,
    /// MGA time shift per metre of object size.
    pub mga_timing_per_size: f64,
    /// Rest aperture (m).
    pub rest_aperture: f64,
    /// Tremor amplitude (m).
    pub tremor: f64,
    /// Log-MT noise.
    pub mt_noise: f64,
    /// MGA noise (m).
    pub mga_noise: f64,
    /// Walking speed (m/s).
    pub walk_speed: f64,
    /// Gait sway (m).
    pub walk_sway: f64,
}

/// The generator of participant `i` for a seed (its own stream, independent of the others).
pub fn participant_rng(seed: u64, i: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x005e_ed0f_9a27);
    rng.set_stream(i as u64);
    rng
}

impl Population {
    /// Draws participant `i`.
    pub fn participant(&self, seed: u64, i: usize) -> Participant {
        let mut r = participant_rng(seed, i);
        Participant {
            id: i,
            fitts_a: self.fitts_a.draw(&mut r, 0.05, 1.0),
            fitts_b: self.fitts_b.draw(&mut r, 0.03, 0.4),
            decel_skew: self.decel_skew.draw(&mut r, 1.0, 2.0),
            curvature: self.curvature.draw(&mut r, -0.2, 0.2),
            lift: self.lift.draw(&mut r, 0.0, 0.15),
            mga_slope: self.mga_slope.draw(&mut r, 0.5, 1.1),
            mga_intercept: self.mga_intercept.draw(&mut r, 0.01, 0.06),
            mga_timing: self.mga_timing.draw(&mut r, 0.5, 0.8),
            mga_timing_per_size: self.mga_timing_per_size.draw(&mut r, 0.0, 3.0),
            rest_aperture: self.rest_aperture.draw(&mut r, 0.015, 0.05),
            tremor: self.tremor.draw(&mut r, 0.0, 0.002),
            mt_noise: self.mt_noise.draw(&mut r, 0.0, 0.2),
            mga_noise: self.mga_noise.draw(&mut r, 0.0, 0.02),
            walk_speed: self.walk_speed.draw(&mut r, 0.3, 1.6),
            walk_sway: self.walk_sway.draw(&mut r, 0.0, 0.08),
        }
    }

    /// Draws participants `0..n`.
    pub fn sample(&self, seed: u64, n: usize) -> Vec<Participant> {
        (0..n).map(|i| self.participant(seed, i)).collect()
    }
}
