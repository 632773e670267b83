//! Overlays: what a video draws into the 3-D scene besides the simulated bodies: the task's
//! ground truth and a predictor's beliefs.
//!
//! Contract: an [`Overlay`] is plain data, rebuilt every frame: the true goal (from the task,
//! [`crate::task::Task::draw_truth`]), the predicted goals with their probabilities, a forecast
//! path, a gaze ray, marks on the telemanipulation dial and one line of text. Tasks and policies fill it through one small interface
//! ([`crate::policy::Policy::draw`] and its privileged counterpart), so any predictor shows up in
//! `hrigym render --overlay` without the renderer knowing it. [`crate::render::Renderer::render_overlay`]
//! turns it into MuJoCo visual-only geoms added to the scene after `mjv_updateScene`: they cost
//! no physics and change no state. Colours: truth green, predictions orange (larger and more
//! opaque with probability), forecast path blue, gaze yellow; dial marks: intended green,
//! received white, predicted orange.

/// A predicted goal and its probability.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalMarker {
    /// Position (m, world frame).
    pub pos: [f64; 3],
    /// Probability in [0, 1].
    pub probability: f64,
}

/// Angles marked on the telemanipulation dial's face, relative to its start angle (rad).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DialMarks {
    /// Centre of the dial's top face (m, world frame).
    pub centre: [f64; 3],
    /// Unit direction of angle 0 (the start mark) in the face's plane.
    pub zero: [f64; 3],
    /// Unit direction of angle +pi/2 in the face's plane.
    pub quarter: [f64; 3],
    /// Length of the marks (m).
    pub radius: f64,
    /// The operator's intended angle (ground truth, from the task): green.
    pub intended: Option<f64>,
    /// The angle estimated from the newest received packet: white.
    pub received: Option<f64>,
    /// The angle the policy commands from its prediction: orange.
    pub predicted: Option<f64>,
}

impl DialMarks {
    /// The end of a mark at `angle` (m, world frame).
    pub fn tip(&self, angle: f64) -> [f64; 3] {
        let (s, c) = angle.sin_cos();
        std::array::from_fn(|i| {
            self.centre[i] + self.radius * (c * self.zero[i] + s * self.quarter[i])
        })
    }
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
    /// Angles on the telemanipulation dial (the frame from the task, the angles from the task
    /// and the policy).
    pub dial: Option<DialMarks>,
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
