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
        let kp = world.keypoints();
        let mut robot_pts = vec![world.site_pos(h.palm_site)];
        robot_pts.extend(world.fingertip_pos());
        for r in &robot_pts {
            for k in &kp {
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
