//! A first-order low-pass filter between a student's network and the robot: the executed action
//! is the previous executed action moved a share of the way toward the network's.
//!
//! Contract: with weight `alpha` in [0, 1), [`ActionFilter::apply`] turns the action `a_t` a
//! policy chose into the executed `alpha * e_{t-1} + (1 - alpha) * a_t`, where `e_{t-1}` is the
//! episode's previous executed action, whoever chose it ([`ActionFilter::record`] keeps an
//! action taken by someone else, a DAgger teacher); the first action of an episode
//! ([`ActionFilter::reset`]) passes unchanged. A filtered action is rounded to f32, the
//! precision datasets record executed actions in, so a recorded episode replays. `alpha = 0`
//! leaves every action untouched, bit for bit. Legged-robot imitation deploys its policies
//! behind such a filter (Peng et al. 2020, "Learning agile robotic locomotion skills by
//! imitating animals"): the step-to-step changes a student passes on from noisy inputs are what
//! makes a robot's motion jerky, and a filter damps them by construction, where a loss term
//! (`learner.smoothness`) only discourages them.

/// The filter of one episode's actions; see the module docs.
#[derive(Debug, Clone, Default)]
pub struct ActionFilter {
    alpha: f64,
    prev: Vec<f64>,
}

impl ActionFilter {
    /// A filter of weight `alpha` (0: off) with no previous action.
    pub fn new(alpha: f64) -> Self {
        Self {
            alpha,
            prev: Vec::new(),
        }
    }

    /// The weight of the previous executed action.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// Forgets the previous action: the next one starts an episode.
    pub fn reset(&mut self) {
        self.prev.clear();
    }

    /// Filters the policy's action `a` in place into the executed one and keeps it.
    pub fn apply(&mut self, a: &mut [f64]) {
        if self.alpha == 0.0 {
            return;
        }
        if self.prev.len() == a.len() {
            for (a, p) in a.iter_mut().zip(&self.prev) {
                *a = f64::from((self.alpha * p + (1.0 - self.alpha) * *a) as f32);
            }
        }
        self.record(a);
    }

    /// Keeps `executed`, an action taken without the filter (a teacher's), as the previous one.
    pub fn record(&mut self, executed: &[f64]) {
        if self.alpha == 0.0 {
            return;
        }
        self.prev.clear();
        self.prev.extend_from_slice(executed);
    }
}

/// Whether `alpha` is a filter weight (finite, in [0, 1)).
pub fn alpha_ok(alpha: f64) -> bool {
    (0.0..1.0).contains(&alpha)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_is_approached_geometrically_and_reset_forgets() {
        let mut f = ActionFilter::new(0.75);
        let mut a = [0.0, 0.0];
        f.apply(&mut a);
        assert_eq!(a, [0.0, 0.0], "the first action passes");
        for k in 1..=6 {
            let mut a = [1.0, -0.5];
            f.apply(&mut a);
            let want = 1.0 - 0.75f64.powi(k);
            assert!((a[0] - want).abs() < 1e-6, "step {k}: {} vs {want}", a[0]);
            assert!((a[1] + 0.5 * want).abs() < 1e-6);
            assert_eq!(a[0], f64::from(a[0] as f32), "rounded to f32");
        }
        f.reset();
        let mut a = [1.0, -0.5];
        f.apply(&mut a);
        assert_eq!(a, [1.0, -0.5], "a new episode's first action passes");
    }

    #[test]
    fn a_recorded_action_is_the_previous_one_and_zero_is_the_identity() {
        let mut f = ActionFilter::new(0.5);
        f.record(&[0.4]);
        let mut a = [0.0];
        f.apply(&mut a);
        assert!((a[0] - 0.2).abs() < 1e-7);
        let mut off = ActionFilter::new(0.0);
        for v in [0.1, 0.7, -0.3f64] {
            let mut a = [v + 1e-13];
            off.apply(&mut a);
            assert_eq!(a, [v + 1e-13], "alpha 0 changes nothing, bit for bit");
        }
        assert!(alpha_ok(0.0) && alpha_ok(0.9) && !alpha_ok(1.0) && !alpha_ok(-0.1));
        assert!(!alpha_ok(f64::NAN));
    }
}
