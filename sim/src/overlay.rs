//! Overlays: what a video draws into the 3-D scene besides the simulated bodies: the task's
//! ground truth and a predictor's beliefs.
//!
//! Contract: an [`Overlay`] is plain data, rebuilt every frame: the true goal (from the task,
//! [`crate::task::Task::draw_truth`]), the predicted goals with their probabilities, a forecast
//! path, a gaze ray and one line of text. Tasks and policies fill it through one small interface
//! ([`crate::policy::Policy::draw`] and its privileged counterpart), so any predictor shows up in
//! `hrigym render --overlay` without the renderer knowing it. [`crate::render::Renderer::render_overlay`]
//! turns it into MuJoCo visual-only geoms added to the scene after `mjv_updateScene`: they cost
//! no physics and change no state. Colours: truth green, predictions orange (larger and more
//! opaque with probability), forecast path blue, gaze yellow.

/// A predicted goal and its probability.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalMarker {
    /// Position (m, world frame).
    pub pos: [f64; 3],
    /// Probability in [0, 1].
    pub probability: f64,
}

/// What to draw over one frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Overlay {
    /// The true goal (ground truth, from the task).
    pub truth_goal: Option<[f64; 3]>,
    /// Where the human's hand holds (or will hold) the object now (ground truth, from the task).
    pub truth_hold: Option<[f64; 3]>,
    /// Predicted goals.
    pub goals: Vec<GoalMarker>,
    /// Forecast path, oldest point first (m, world frame).
    pub path: Vec<[f64; 3]>,
    /// Gaze ray: eye position and fixation point (m, world frame).
    pub gaze: Option<([f64; 3], [f64; 3])>,
    /// One line of text (ASCII, at most 99 characters; longer text is cut).
    pub text: Option<String>,
}

impl Overlay {
    /// Nothing to draw.
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }

    /// The most probable predicted goal, if any.
    pub fn best_goal(&self) -> Option<GoalMarker> {
        self.goals
            .iter()
            .copied()
            .max_by(|a, b| a.probability.total_cmp(&b.probability))
    }
}

/// Radius (m) of a predicted goal's marker at probability `p`: 6 mm at 0 to 20 mm at 1.
pub fn marker_radius(p: f64) -> f64 {
    0.006 + 0.014 * p.clamp(0.0, 1.0)
}
