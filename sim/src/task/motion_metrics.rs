//! Safety and smoothness metrics shared by every task: the smallest distance between the robot's
//! hand and the human's keypoints, and the mean squared jerk of a tracked robot point.
//!
//! Contract: [`MotionTracker::update`] is called once per environment step with the step length;
//! jerk comes from third differences of the tracked point's positions at environment steps.

use crate::math::dist3;
use crate::world::World;

/// Running minimum human distance and mean squared jerk.
#[derive(Debug, Clone, Default)]
pub struct MotionTracker {
    history: Vec<[f64; 3]>,
    jerk_sum: f64,
    jerk_n: usize,
    min_distance: f64,
}

impl MotionTracker {
    /// A fresh tracker.
    pub fn new() -> Self {
        Self {
            min_distance: f64::INFINITY,
            ..Default::default()
        }
    }

    /// Starts over.
    pub fn reset(&mut self) {
        *self = Self::new();
    }

    /// Records one environment step: `point` is the tracked robot point (m), `dt` the step (s).
    pub fn update(&mut self, world: &World, point: [f64; 3], dt: f64) {
        let h = world.handles();
        let mut robot_pts = vec![world.site_pos(h.palm_site)];
        robot_pts.extend(world.fingertip_pos());
        self.record(&robot_pts, &world.keypoints(), point, dt);
    }

    /// [`MotionTracker::update`] on given points: the robot's hand points, the human's keypoints
    /// and the tracked point (m).
    pub fn record(&mut self, robot: &[[f64; 3]], human: &[[f64; 3]], point: [f64; 3], dt: f64) {
        for r in robot {
            for k in human {
                self.min_distance = self.min_distance.min(dist3(*r, *k));
            }
        }
        self.history.push(point);
        let n = self.history.len();
        if n >= 4 {
            let p = &self.history[n - 4..];
            let j: f64 = (0..3)
                .map(|i| ((p[3][i] - 3.0 * p[2][i] + 3.0 * p[1][i] - p[0][i]) / dt.powi(3)).powi(2))
                .sum();
            self.jerk_sum += j;
            self.jerk_n += 1;
        }
    }

    /// Smallest robot-human distance so far (m).
    pub fn min_distance(&self) -> f64 {
        self.min_distance
    }

    /// Mean squared jerk so far (m^2/s^6); 0 before four steps.
    pub fn jerk(&self) -> f64 {
        if self.jerk_n == 0 {
            0.0
        } else {
            self.jerk_sum / self.jerk_n as f64
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_distance_and_jerk() {
        // A point moving as x = t^3 (jerk 6 everywhere), sampled every 0.1 s.
        let mut m = MotionTracker::new();
        assert_eq!(m.jerk(), 0.0);
        for k in 0..10 {
            let t = 0.1 * k as f64;
            let p = [t * t * t, 0.0, 0.0];
            // The human's keypoint 0.5 m away along y, the robot's hand at the point.
            m.record(&[p], &[[p[0], 0.5 + 0.01 * k as f64, 0.0]], p, 0.1);
        }
        assert!((m.jerk() - 36.0).abs() < 1e-6, "{}", m.jerk());
        assert!((m.min_distance() - 0.5).abs() < 1e-12);
        // Constant velocity has no jerk.
        let mut c = MotionTracker::new();
        for k in 0..6 {
            let p = [0.2 * k as f64, 0.0, 0.0];
            c.record(&[p], &[[0.0, 2.0, 0.0]], p, 0.02);
        }
        assert!(c.jerk() < 1e-12 && (c.min_distance() - 2.0).abs() < 1e-12);
    }
}
