//! Overlays: what a video draws into the 3-D scene besides the simulated bodies: the task's
//! ground truth and a predictor's beliefs.
//!
//! Contract: an [`Overlay`] is plain data, rebuilt every frame: the true goal (from the task,
//! [`crate::task::Task::draw_truth`]), the predicted goals with their probabilities, a forecast
//! path, a gaze ray, marks on the telemanipulation dial, one line of text, a status line (the
//! episode's time, then its outcome) and, when asked, a legend of the marks present (colour ->
//! meaning, [`Overlay::legend_entries`]). Tasks and policies fill it through one small interface
//! ([`crate::policy::Policy::draw`] and its privileged counterpart), so any predictor shows up in
//! `hrigym render --overlay` without the renderer knowing it. [`crate::render::Renderer::render_overlay`]
//! turns it into MuJoCo visual-only geoms added to the scene after `mjv_updateScene`: they cost
//! no physics and change no state. Colours: truth green, predictions orange (larger and more
//! opaque with probability), forecast path blue, gaze yellow; dial marks: intended green,
//! received white, predicted orange.

/// Colours (RGBA) of the overlay's marks; the renderer draws with them and the legend names them.
pub mod colour {
    /// The true goal (ground truth).
    pub const TRUTH: [f32; 4] = [0.1, 0.85, 0.2, 0.55];
    /// The human's grip (ground truth).
    pub const HOLD: [f32; 4] = [0.1, 0.85, 0.2, 0.9];
    /// A predicted goal; its alpha is scaled with the probability.
    pub const PREDICTED: [f32; 4] = [1.0, 0.5, 0.0, 1.0];
    /// The forecast path.
    pub const PATH: [f32; 4] = [0.15, 0.35, 1.0, 0.9];
    /// The gaze ray and fixation.
    pub const GAZE: [f32; 4] = [1.0, 0.9, 0.1, 0.9];
    /// The dial's intended angle (ground truth).
    pub const INTENDED: [f32; 4] = [0.1, 0.85, 0.2, 1.0];
    /// The dial's angle from the newest received packet.
    pub const RECEIVED: [f32; 4] = [0.95, 0.95, 0.95, 1.0];
    /// The dial's commanded (predicted) angle.
    pub const COMMANDED: [f32; 4] = [1.0, 0.5, 0.0, 1.0];
}

/// One line of the legend: a colour and what it means.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegendEntry {
    /// The mark's colour (RGBA).
    pub rgba: [f32; 4],
    /// What the colour means.
    pub label: &'static str,
}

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
    /// A second line under the text: the episode's time, and its outcome at the end (same
    /// limits as `text`).
    pub status: Option<String>,
    /// Draw the legend of the marks present in the view's lower left.
    pub legend: bool,
}

impl Overlay {
    /// Nothing to draw.
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }

    /// The legend of the marks this overlay draws, in drawing order (empty when it draws none).
    pub fn legend_entries(&self) -> Vec<LegendEntry> {
        let entry = |rgba, label| LegendEntry { rgba, label };
        let mut out = Vec::new();
        if self.truth_goal.is_some() {
            out.push(entry(colour::TRUTH, "true goal"));
        }
        if self.truth_hold.is_some() {
            out.push(entry(colour::HOLD, "human's grip (truth)"));
        }
        if !self.goals.is_empty() {
            out.push(entry(
                colour::PREDICTED,
                "predicted goals (size: probability)",
            ));
        }
        if self.path.len() >= 2 {
            out.push(entry(colour::PATH, "forecast path"));
        }
        if self.gaze.is_some() {
            out.push(entry(colour::GAZE, "gaze"));
        }
        if let Some(d) = &self.dial {
            for (angle, rgba, label) in [
                (d.intended, colour::INTENDED, "intended angle (truth)"),
                (d.received, colour::RECEIVED, "received angle"),
                (d.predicted, colour::COMMANDED, "commanded angle"),
            ] {
                if angle.is_some() {
                    out.push(entry(rgba, label));
                }
            }
        }
        out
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
