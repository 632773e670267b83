//! The glove telemanipulation task (`telemanip`, after seed 002).
//!
//! Contract: a synthetic operator wearing an 11-DoF glove turns an object held in the Allegro
//! hand (a dial on a hinge about the viewing axis, gripped by the four fingertips) with a
//! sigmoidal intent ([`operator`]). The glove samples at the network rate and its packets reach
//! the robot after a random delay, or never ([`network`]). The robot side estimates the intended
//! angle from each glove reading ([`operator::IntentEstimator`]) and retargets it to the 16 hand
//! joints by the twist scheme ([`grasp::HandRetarget`]). The agent commands the hand
//! ([`ActionMode::HandTargets`]; the arm holds the grasp pose) and sees the hand's joints, the
//! object's angle as a camera measures it (with noise), the newest glove packet received, its
//! age and the intent estimated from it; with `privileged = true` also the true intent, the
//! undelayed estimate and the glove as it reads now.
//! - Reward: minus the squared error between the object's angle (relative to its start) and the
//!   intended angle.
//! - Success: after the operator's last rotation and `settle` seconds, the error is within
//!   `success_tolerance`. Failure: drop (the thumb or all three fingers off the object for
//!   `drop_time`), timeout (decided by the env), divergence.
//! - Metrics: angle MSE, lag (the shift in [0, 0.5] s that best aligns the object's angle with
//!   the intent), packet loss, mean packet delay, grip losses, plus the shared jerk and human
//!   distance.
//!
//! Every random draw of an episode comes from the env's generator at reset (the operator, the
//! dial's start angle and a seed for the glove noise and the network), so episodes are
//! reproducible.

pub mod grasp;
pub mod lag;
pub mod network;
pub mod operator;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use self::grasp::{DialGrasp, HandRetarget};
use self::lag::LagTracker;
use self::network::{Link, NetworkConfig};
use self::operator::{GLOVE_CHANNELS, Glove, IntentEstimator, OperatorConfig};
use super::action::ActionMode;
use super::motion_metrics::MotionTracker;
use super::{EpisodeMetrics, Failure, Outcome, Privileged, Segment, Task, TeleMetrics, TeleView};
use crate::error::{SimResult, bad_input};
use crate::world::World;

/// Packet age reported when no packet has arrived yet, and the cap on ages (s).
pub const MAX_AGE: f64 = 1.0;

/// Settings of the telemanipulation task (TOML-loadable; each field documented and defaulted).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TelemanipConfig {
    /// How actions command the robot (only `hand_targets`: the arm holds the grasp).
    pub action_mode: ActionMode,
    /// Append ground truth (intent, undelayed estimate, current glove) to the observation.
    pub privileged: bool,
    /// The operator and the glove.
    pub operator: OperatorConfig,
    /// The network between glove and robot.
    pub network: NetworkConfig,
    /// The dial grasp and retargeting.
    pub grasp: DialGrasp,
    /// Noise of the camera's angle measurement of the object (rad).
    pub angle_noise: f64,
    /// Largest final error that counts as success (rad).
    pub success_tolerance: f64,
    /// Time after the last rotation before success is judged (s).
    pub settle: f64,
    /// How long the grip may be lost before the object counts as dropped (s).
    pub drop_time: f64,
    /// Largest random start angle of the dial either way (rad; the dial is round, so this only
    /// moves its mark).
    pub start_angle: f64,
}

impl Default for TelemanipConfig {
    fn default() -> Self {
        Self {
            action_mode: ActionMode::HandTargets,
            privileged: false,
            operator: OperatorConfig::default(),
            network: NetworkConfig::default(),
            grasp: DialGrasp::default(),
            angle_noise: 0.005,
            success_tolerance: 0.1,
            settle: 0.5,
            drop_time: 0.25,
            start_angle: std::f64::consts::PI,
        }
    }
}

impl TelemanipConfig {
    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> SimResult<()> {
        if self.action_mode != ActionMode::HandTargets {
            return bad_input(
                "action_mode",
                format!(
                    "{:?}: telemanip supports only hand_targets (the arm holds the grasp)",
                    self.action_mode
                ),
            );
        }
        self.operator.validate()?;
        self.network.validate()?;
        self.grasp.validate()?;
        if self.operator.max_angle > self.grasp.max_angle {
            return bad_input(
                "operator.max_angle",
                format!(
                    "{} rad: expected at most grasp.max_angle ({} rad), the retargeting's range",
                    self.operator.max_angle, self.grasp.max_angle
                ),
            );
        }
        for (what, v, lo, hi) in [
            ("angle_noise", self.angle_noise, 0.0, 0.5),
            ("success_tolerance", self.success_tolerance, 1e-3, 1.0),
            ("settle", self.settle, 0.0, 5.0),
            ("drop_time", self.drop_time, 0.0, 5.0),
            ("start_angle", self.start_angle, 0.0, std::f64::consts::PI),
        ] {
            if !(lo..=hi).contains(&v) {
                return bad_input(what, format!("{v}: expected {lo}..{hi}"));
            }
        }
        Ok(())
    }
}

/// The telemanipulation task.
#[derive(Debug)]
pub struct Telemanip {
    cfg: TelemanipConfig,
    retarget: HandRetarget,
    glove: Option<Glove>,
    link: Link<[f64; GLOVE_CHANNELS]>,
    estimator: IntentEstimator,
    noise: ChaCha8Rng,
    next_send: f64,
    current: [f64; GLOVE_CHANNELS],
    estimate_now: f64,
    received: Option<network::Packet<[f64; GLOVE_CHANNELS]>>,
    estimate_received: f64,
    start_angle: f64,
    lag: LagTracker,
    grip_losses: usize,
    grip_lost_for: f64,
    gripping: bool,
    metrics: EpisodeMetrics,
    tracker: MotionTracker,
    dt_env: f64,
}

/// The hand's grip on the dial: the thumb and at least one other finger touch it.
fn grips(world: &World) -> bool {
    let touched = world.fingers_touching(world.handles().dial.geom);
    touched[3] && touched[..3].iter().any(|t| *t)
}

/// Centre of the four fingertips (the tracked point for jerk).
fn fingertip_centre(world: &World) -> [f64; 3] {
    let tips = world.fingertip_pos();
    let mut c = [0.0; 3];
    for t in tips {
        for i in 0..3 {
            c[i] += 0.25 * t[i];
        }
    }
    c
}

impl Telemanip {
    /// A telemanipulation task for `world`'s scene (builds the retargeting table on a scratch
    /// copy of the world).
    /// `dt` is the environment step (s), the rate of the lag and grip bookkeeping.
    pub fn new(world: &World, cfg: TelemanipConfig, dt: f64) -> SimResult<Self> {
        cfg.validate()?;
        let mut scratch = World::with_handles(world.model().clone(), world.handles().clone());
        let retarget = HandRetarget::build(&mut scratch, &cfg.grasp, 0.01)?;
        Ok(Self {
            link: Link::new(cfg.network.clone())?,
            cfg,
            retarget,
            glove: None,
            estimator: IntentEstimator::new([0.0; GLOVE_CHANNELS]),
            noise: ChaCha8Rng::seed_from_u64(0),
            next_send: 0.0,
            current: [0.0; GLOVE_CHANNELS],
            estimate_now: 0.0,
            received: None,
            estimate_received: 0.0,
            start_angle: 0.0,
            lag: LagTracker::default(),
            grip_losses: 0,
            grip_lost_for: 0.0,
            gripping: true,
            metrics: EpisodeMetrics::default(),
            tracker: MotionTracker::new(),
            dt_env: dt,
        })
    }

    /// The retargeting table (intended angle to hand joint targets).
    pub fn retarget(&self) -> &HandRetarget {
        &self.retarget
    }

    fn glove(&self) -> &Glove {
        self.glove.as_ref().expect("glove drawn at reset")
    }

    /// The object's angle relative to its start (rad).
    fn angle(&self, world: &World) -> f64 {
        world.dial_state().0 - self.start_angle
    }

    fn tele_metrics(&self) -> TeleMetrics {
        let s = self.link.stats;
        TeleMetrics {
            angle_mse: self.lag.mse(),
            lag: self.lag.best_shift() as f64 * self.dt_env,
            packet_loss: if s.sent == 0 {
                0.0
            } else {
                s.lost as f64 / s.sent as f64
            },
            mean_delay: if s.used == 0 {
                0.0
            } else {
                s.delay_sum / s.used as f64
            },
            grip_losses: self.grip_losses,
        }
    }
}

impl Task for Telemanip {
    fn name(&self) -> &'static str {
        "telemanip"
    }

    fn observation_layout(&self) -> Vec<Segment> {
        let mut l = vec![
            Segment::seen("hand_qpos", 16),
            Segment::seen("hand_qvel", 16),
            Segment::seen("dial_angle", 1),
            Segment::seen("dial_speed", 1),
            Segment::seen("glove_packet", GLOVE_CHANNELS),
            Segment::seen("packet_age", 1),
            Segment::seen("intent_estimate", 1),
            Segment::seen("time", 1),
        ];
        if self.cfg.privileged {
            l.extend([
                Segment::truth("intent", 1),
                Segment::truth("estimate_now", 1),
                Segment::truth("glove_now", GLOVE_CHANNELS),
            ]);
        }
        l
    }

    fn reset(&mut self, world: &mut World, rng: &mut ChaCha8Rng) -> SimResult<()> {
        world.reset();
        let glove = Glove::draw(&self.cfg.operator, rng);
        self.start_angle = rng.random_range(-self.cfg.start_angle..=self.cfg.start_angle);
        self.noise = ChaCha8Rng::seed_from_u64(rng.random());
        // The hand starts at the grasp with the fingertips on the rim, jittered a little; the
        // servos then press them in by the grasp's squeeze.
        let n = Normal::new(0.0, 1.0).expect("finite");
        let mut hand = self.retarget.rest();
        for q in hand.iter_mut() {
            *q += 0.01 * n.sample(rng);
        }
        world.set_robot_qpos(&self.retarget.arm, &hand)?;
        world.set_arm_targets(&self.retarget.arm)?;
        world.set_hand_targets(&self.retarget.targets(0.0))?;
        let (pos, quat) = self.retarget.mount;
        world.set_dial(&pos, &quat, self.start_angle)?;
        world.forward();
        // The operator's zero pose calibrates the robot-side estimator.
        let zero = glove.sample(0.0, &mut self.noise);
        self.estimator = IntentEstimator::new(zero);
        self.glove = Some(glove);
        self.link = Link::new(self.cfg.network.clone())?;
        self.next_send = 0.0;
        self.current = zero;
        self.estimate_now = 0.0;
        self.received = None;
        self.estimate_received = 0.0;
        // Lags up to 0.5 s.
        self.lag = LagTracker::new((0.5 / self.dt_env).round() as usize);
        self.grip_losses = 0;
        self.grip_lost_for = 0.0;
        self.gripping = true;
        self.metrics = EpisodeMetrics {
            min_human_distance: f64::INFINITY,
            telemanip: Some(TeleMetrics::default()),
            ..Default::default()
        };
        self.tracker.reset();
        Ok(())
    }

    fn prepare(&mut self, world: &mut World) -> SimResult<()> {
        let t = world.time();
        let period = 1.0 / self.cfg.network.rate;
        while self.next_send <= t + 1e-9 {
            let g = self
                .glove
                .as_ref()
                .expect("glove drawn at reset")
                .sample(self.next_send, &mut self.noise);
            self.current = g;
            self.link.send(self.next_send, g, &mut self.noise);
            self.next_send += period;
        }
        self.estimate_now = self.estimator.estimate(&self.current, self.estimate_now);
        if let Some(p) = self.link.receive(t) {
            if self.received.is_none_or(|r| r.sent < p.sent) {
                self.estimate_received =
                    self.estimator.estimate(&p.payload, self.estimate_received);
            }
            self.received = Some(p);
        }
        Ok(())
    }

    fn substep(&mut self, _world: &mut World) -> SimResult<()> {
        Ok(())
    }

    fn observe(&mut self, world: &World, rng: &mut ChaCha8Rng, out: &mut Vec<f64>) {
        out.clear();
        let h = world.handles();
        let (q, v) = (world.data().qpos(), world.data().qvel());
        out.extend(h.hand.iter().map(|j| q[j.qpos]));
        out.extend(h.hand.iter().map(|j| v[j.dof].clamp(-50.0, 50.0)));
        let n = Normal::new(0.0, 1.0).expect("finite");
        let (_, speed) = world.dial_state();
        out.push(self.angle(world) + self.cfg.angle_noise * n.sample(rng));
        out.push(speed.clamp(-50.0, 50.0));
        let t = world.time();
        match self.received {
            Some(p) => {
                out.extend(p.payload);
                out.push((t - p.sent).min(MAX_AGE));
            }
            None => {
                out.extend([0.0; GLOVE_CHANNELS]);
                out.push(MAX_AGE);
            }
        }
        out.push(self.estimate_received);
        out.push(t);
        if self.cfg.privileged {
            out.push(self.glove.as_ref().map_or(0.0, |g| g.plan.at(t)));
            out.push(self.estimate_now);
            out.extend(self.current);
        }
    }

    fn evaluate(&mut self, world: &World) -> Outcome {
        let t = world.time();
        self.tracker
            .update(world, fingertip_centre(world), self.dt_env);
        self.metrics.min_human_distance = self.tracker.min_distance();
        self.metrics.jerk = self.tracker.jerk();
        let intent = self.glove().plan.at(t);
        let angle = self.angle(world);
        let err = angle - intent;
        self.lag.push(intent, angle);
        let grip = grips(world);
        if !grip && self.gripping {
            self.grip_losses += 1;
        }
        self.gripping = grip;
        self.grip_lost_for = if grip {
            0.0
        } else {
            self.grip_lost_for + self.dt_env
        };
        self.metrics.telemanip = Some(self.tele_metrics());
        let failure = (self.grip_lost_for >= self.cfg.drop_time - 1e-9).then_some(Failure::Drop);
        let success = failure.is_none()
            && t >= self.glove().plan.end() + self.cfg.settle
            && err.abs() <= self.cfg.success_tolerance;
        if success {
            self.metrics.success = true;
            self.metrics.execution_time = Some(t);
        }
        self.metrics.failure = failure;
        Outcome {
            reward: -err * err,
            success,
            failure,
        }
    }

    fn metrics(&self) -> EpisodeMetrics {
        self.metrics
    }

    fn privileged(&self, world: &World) -> Privileged {
        let t = world.time();
        Privileged::Telemanip(TeleView {
            intent: self.glove.as_ref().map_or(0.0, |g| g.plan.at(t)),
            estimate_now: self.estimate_now,
            estimate_received: self.estimate_received,
            targets_now: self.retarget.targets(self.estimate_now),
            targets_received: self.retarget.targets(self.estimate_received),
        })
    }

    fn action_mode(&self) -> ActionMode {
        self.cfg.action_mode
    }
}
