//! `predictive-attention` and `predictive-lstm`: telemanipulation that commands the intent an
//! intent run predicts, so the network delay disappears ([glove-telemanip], section 4).
//!
//! Contract: the policy sees only the non-privileged `telemanip` observation. Each step it
//! appends the observed `intent_estimate` (the estimate from the newest glove packet) to a
//! history of the last `window` steps (padded with the first value at an episode's start), asks
//! the run's predictor for the next `lookahead` steps, and reads the prediction at
//! `(packet_age + servo_lag) / dt` steps ahead (linear between steps, 0 = the newest
//! estimate, capped at the lookahead): the packet's value is `packet_age` old, and the hand's
//! servos take `servo_lag` to follow a target. That angle goes through the same retargeting
//! table as the task's own controllers (built here from the env's grasp settings and the robot
//! model, what the robot side knows) to the 16 hand targets. Before the first packet it holds
//! the rest grasp. The overlay marks the received and the commanded angle on the dial (the task
//! marks the intended one) and its text gives them with the lookahead.

use std::path::Path;

use hrigym_sim::env::Env;
use hrigym_sim::error::SimResult;
use hrigym_sim::overlay::Overlay;
use hrigym_sim::policy::Policy;
use hrigym_sim::registry::TaskConfig;
use hrigym_sim::task::action::{hand_servo_ranges, normalise_in_ranges};
use hrigym_sim::task::segment_range;
use hrigym_sim::task::telemanip::MAX_AGE;
use hrigym_sim::task::telemanip::grasp::HandRetarget;
use hrigym_sim::world::World;

use crate::error::Error;
use crate::intent::config::{ModelConfig, ModelKind};
use crate::intent::infer::IntentNet;
use crate::policies::entry::{PolicyEntry, run_needed};

/// Settings of the delay-compensating policy (each field documented and defaulted).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PredictiveConfig {
    /// How long the hand's servos take to follow a target (s), added to the packet's age: the
    /// `oracle` controller's lag, which has no network delay (`hrigym eval-controllers --task
    /// telemanip --controller oracle --seed 3000 --episodes 100`: 150 ms; seeds no evaluation
    /// uses).
    pub servo_lag: f64,
}

impl Default for PredictiveConfig {
    fn default() -> Self {
        Self { servo_lag: 0.15 }
    }
}

/// The policy; see the module docs.
pub struct PredictiveIntent {
    name: &'static str,
    model: IntentNet,
    retarget: HandRetarget,
    ranges: [[f64; 2]; 16],
    estimate_at: usize,
    age_at: usize,
    dt: f64,
    servo_lag: f64,
    history: Vec<f64>,
    window: Vec<f64>,
    last: Option<(f64, f64, f64)>,
}

impl std::fmt::Debug for PredictiveIntent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "PredictiveIntent({})", self.name)
    }
}

/// The policy name for a model kind.
pub fn policy_name(kind: ModelKind) -> &'static str {
    match kind {
        ModelKind::Attention => "predictive-attention",
        ModelKind::Lstm => "predictive-lstm",
    }
}

/// What a policy reads from an intent run's `[learner]` section (the saved config is resolved;
/// the training fields are the trainer's business).
#[derive(Debug, Default, serde::Deserialize)]
struct Learner {
    #[serde(default)]
    model: ModelConfig,
    /// The run yields its best validation weights (true) or its last epoch's.
    #[serde(default = "yes")]
    keep_best: bool,
    #[serde(default)]
    policy: PredictiveConfig,
}

fn yes() -> bool {
    true
}

/// The algorithm's name in run folders.
pub const INTENT_ALGO: &str = "intent";

/// Builds the policy of intent run `dir` for `env`; with `want`, the run must have trained that
/// network. The network runs without libtorch ([`IntentNet`]).
pub fn load(dir: &Path, env: &Env, want: Option<ModelKind>) -> Result<Box<dyn Policy>, Error> {
    if crate::run::folder::run_algo_name(dir)? != INTENT_ALGO {
        return Err(Error::path(dir, "is not an intent run"));
    }
    let (file, ck) = crate::run::folder::read_run_raw::<Learner>(dir, INTENT_ALGO)?;
    let path = crate::run::folder::checkpoint_path(dir);
    let scale = ck.state["scale"]
        .as_f64()
        .ok_or_else(|| Error::path(&path, "has no 'scale' in its state"))?;
    let model = IntentNet::from_checkpoint(
        &ck,
        &path,
        &file.learner.model,
        scale,
        file.learner.keep_best,
    )?;
    let kind = model.config().kind;
    if let Some(w) = want.filter(|w| *w != kind) {
        return Err(Error::path(
            dir,
            format!(
                "trained the {} network, not {}: run it as {}",
                kind.name(),
                w.name(),
                policy_name(kind)
            ),
        ));
    }
    Ok(Box::new(PredictiveIntent::new(
        model,
        &file.learner.policy,
        env,
    )?))
}

impl PredictiveIntent {
    /// The policy of `model` for `env` (a non-privileged `telemanip` env).
    pub fn new(model: IntentNet, cfg: &PredictiveConfig, env: &Env) -> Result<Self, Error> {
        let name = policy_name(model.config().kind);
        let TaskConfig::Telemanip(task) = env.task_config() else {
            return Err(Error::bad(
                "policy",
                format!("'{name}' drives telemanip, not {}", env.task().name()),
            ));
        };
        if !(0.0..=1.0).contains(&cfg.servo_lag) {
            return Err(Error::bad(
                "learner.policy.servo_lag",
                format!("{} s: expected 0..1", cfg.servo_lag),
            ));
        }
        let layout = env.observation_layout();
        let at = |seg: &str| {
            segment_range(&layout, seg)
                .map(|r| r.start)
                .ok_or_else(|| Error::bad("policy", format!("no '{seg}' in the observation")))
        };
        let mut scratch =
            World::with_handles(env.world().model().clone(), env.world().handles().clone());
        let retarget = HandRetarget::build(&mut scratch, &task.grasp, 0.01)?;
        Ok(Self {
            name,
            ranges: hand_servo_ranges(env.world()),
            estimate_at: at("intent_estimate")?,
            age_at: at("packet_age")?,
            dt: env.dt(),
            servo_lag: cfg.servo_lag,
            history: Vec::new(),
            window: vec![0.0; model.config().window],
            retarget,
            model,
            last: None,
        })
    }

    /// The angle to command now from the newest estimate, the packet age and the prediction
    /// (`lookahead` values after the newest).
    fn at_lookahead(&self, newest: f64, age: f64, predicted: &[f64]) -> (f64, f64) {
        let steps = ((age + self.servo_lag) / self.dt).clamp(0.0, predicted.len() as f64);
        let i = steps.floor() as usize;
        let value = |k: usize| if k == 0 { newest } else { predicted[k - 1] };
        let a = steps - i as f64;
        let v = if i >= predicted.len() {
            value(predicted.len())
        } else {
            (1.0 - a) * value(i) + a * value(i + 1)
        };
        (v, steps * self.dt)
    }
}

impl Policy for PredictiveIntent {
    fn name(&self) -> &str {
        self.name
    }

    fn reset(&mut self, _seed: u64) {
        self.history.clear();
        self.last = None;
    }

    fn act(&mut self, obs: &[f64], out: &mut [f64]) -> SimResult<()> {
        let (estimate, age) = (obs[self.estimate_at], obs[self.age_at]);
        self.history.push(estimate);
        let w = self.window.len();
        if self.history.len() > w {
            self.history.drain(..self.history.len() - w);
        }
        let pad = w - self.history.len();
        self.window[..pad].fill(self.history[0]);
        self.window[pad..].copy_from_slice(&self.history);
        let angle = if age >= MAX_AGE {
            // No packet yet: the rest grasp.
            self.last = None;
            0.0
        } else {
            let predicted = self.model.predict(&self.window);
            let (angle, ahead) = self.at_lookahead(estimate, age, &predicted);
            self.last = Some((estimate, angle, ahead));
            angle
        };
        normalise_in_ranges(&self.ranges, &self.retarget.targets(angle), out);
        Ok(())
    }

    fn draw(&self, out: &mut Overlay) {
        if let (Some(d), Some((rx, cmd, _))) = (out.dial.as_mut(), self.last) {
            d.received = Some(rx);
            d.predicted = Some(cmd);
        }
        out.text = Some(match self.last {
            Some((rx, cmd, ahead)) => format!(
                "{}: received {:+.3}, commanded {:+.3} rad ({:.0} ms ahead)",
                self.name,
                rx,
                cmd,
                1e3 * ahead
            ),
            None => format!("{}: waiting for the first glove packet", self.name),
        });
    }
}

/// The policies of an intent run: the attention and the LSTM predictor's.
pub const POLICIES: &[PolicyEntry] = &[
    PolicyEntry {
        name: "predictive-attention",
        tasks: &["telemanip"],
        summary: "commands the intent the attention predictor of an intent run forecasts at the packet's age + the servo lag (delay compensation)",
        build: |env, run| from_run(env, run, ModelKind::Attention),
    },
    PolicyEntry {
        name: "predictive-lstm",
        tasks: &["telemanip"],
        summary: "as predictive-attention, with an intent run's LSTM predictor",
        build: |env, run| from_run(env, run, ModelKind::Lstm),
    },
];

/// The policy of intent run `run` (which must be given) with network `kind`.
fn from_run(env: &Env, run: Option<&Path>, kind: ModelKind) -> Result<Box<dyn Policy>, Error> {
    let train = format!("intent --model {}", kind.name());
    let run = run_needed(run, policy_name(kind), "predictor", &train)?;
    load(run, env, Some(kind))
}
