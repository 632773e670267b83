//! The lag between two signals: the shift that best aligns a response with its reference.
//!
//! Contract: [`LagTracker::push`] takes one sample of each per environment step and updates, for
//! every shift `s` up to `max_shift`, the running sum of `(response[k] - reference[k - s])^2`, so
//! a step costs `O(max_shift)` whatever the episode length. [`LagTracker::best_shift`] is the
//! shift with the smallest mean over its overlap; [`LagTracker::mse`] the mean at shift 0.

/// Running squared errors per shift.
#[derive(Debug, Clone, Default)]
pub struct LagTracker {
    reference: Vec<f64>,
    sums: Vec<f64>,
}

impl LagTracker {
    /// A tracker over shifts `0..=max_shift`.
    pub fn new(max_shift: usize) -> Self {
        Self {
            reference: Vec::new(),
            sums: vec![0.0; max_shift + 1],
        }
    }

    /// Adds one sample of the reference (the intent) and the response (the object's angle).
    pub fn push(&mut self, reference: f64, response: f64) {
        let k = self.reference.len();
        self.reference.push(reference);
        for (s, sum) in self.sums.iter_mut().enumerate().take(k + 1) {
            let d = response - self.reference[k - s];
            *sum += d * d;
        }
    }

    /// Samples so far.
    pub fn len(&self) -> usize {
        self.reference.len()
    }

    /// No samples yet.
    pub fn is_empty(&self) -> bool {
        self.reference.is_empty()
    }

    /// Mean squared error at shift 0 (0 before the first sample).
    pub fn mse(&self) -> f64 {
        self.sums[0] / self.len().max(1) as f64
    }

    /// The shift (in samples) with the smallest mean squared error; 0 before the first sample.
    pub fn best_shift(&self) -> usize {
        let n = self.len();
        let mut best = (f64::INFINITY, 0);
        for (s, sum) in self.sums.iter().enumerate().take(n) {
            let e = sum / (n - s) as f64;
            if e < best.0 {
                best = (e, s);
            }
        }
        best.1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The direct definition, for comparison.
    fn direct(reference: &[f64], response: &[f64], max_shift: usize) -> usize {
        let n = reference.len();
        let mut best = (f64::INFINITY, 0);
        for s in 0..=max_shift.min(n.saturating_sub(1)) {
            let e = (s..n)
                .map(|k| {
                    let d = response[k] - reference[k - s];
                    d * d
                })
                .sum::<f64>()
                / (n - s) as f64;
            if e < best.0 {
                best = (e, s);
            }
        }
        best.1
    }

    #[test]
    fn finds_a_known_delay_and_matches_the_direct_definition() {
        let reference: Vec<f64> = (0..300).map(|k| (0.05 * k as f64).sin()).collect();
        let response: Vec<f64> = (0..300)
            .map(|k| if k >= 7 { reference[k - 7] } else { 0.0 })
            .collect();
        let mut t = LagTracker::new(25);
        assert_eq!(t.best_shift(), 0);
        for (a, b) in reference.iter().zip(&response) {
            t.push(*a, *b);
            assert_eq!(
                t.best_shift(),
                direct(&reference[..t.len()], &response[..t.len()], 25)
            );
        }
        assert_eq!(t.best_shift(), 7);
        let mse: f64 = reference
            .iter()
            .zip(&response)
            .map(|(a, b)| (b - a) * (b - a))
            .sum::<f64>()
            / 300.0;
        assert_eq!(t.mse(), mse);
    }
}
