//! Physiological tremor: a smooth, seeded 8-12 Hz oscillation, analytic in time.
//!
//! Contract: [`Tremor::at`] is a pure function of time once the tremor is drawn.

use rand::Rng;

/// Three sinusoids per axis with random frequencies in 8-12 Hz and random phases.
#[derive(Debug, Clone, PartialEq)]
pub struct Tremor {
    amp: f64,
    freq: [[f64; 3]; 3],
    phase: [[f64; 3]; 3],
}

impl Tremor {
    /// Draws a tremor of RMS amplitude about `amp` (m) per axis.
    pub fn draw(amp: f64, rng: &mut impl Rng) -> Self {
        let mut freq = [[0.0; 3]; 3];
        let mut phase = [[0.0; 3]; 3];
        for axis in 0..3 {
            for k in 0..3 {
                freq[axis][k] = rng.random_range(8.0..12.0);
                phase[axis][k] = rng.random_range(0.0..std::f64::consts::TAU);
            }
        }
        Self { amp, freq, phase }
    }

    /// No tremor.
    pub fn none() -> Self {
        Self {
            amp: 0.0,
            freq: [[0.0; 3]; 3],
            phase: [[0.0; 3]; 3],
        }
    }

    /// Displacement (m) at time `t` (s).
    pub fn at(&self, t: f64) -> [f64; 3] {
        // Three unit sinusoids have RMS sqrt(3/2); scale to the requested RMS.
        let scale = self.amp / 1.5_f64.sqrt();
        [0, 1, 2].map(|a| {
            scale
                * (0..3)
                    .map(|k| (std::f64::consts::TAU * self.freq[a][k] * t + self.phase[a][k]).sin())
                    .sum::<f64>()
        })
    }
}
