//! The glove telemanipulation task (`telemanip`, after [glove-telemanip]).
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
//! reproducible. The operator is new every episode by default; with `operators = N` episodes
//! draw from a seeded pool of N people (`only_operator` fixes one), which is how datasets are
//! split by operator. The robot side of the glove (packets, estimates) is a [`stream::GloveStream`],
//! shared with the dataset generators.

pub mod grasp;
pub mod lag;
pub mod network;
pub mod operator;
pub mod stream;

use crate::physics::Physics;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use self::grasp::{DialGrasp, HandRetarget};
use self::lag::LagTracker;
use self::network::NetworkConfig;
use self::operator::{GLOVE_CHANNELS, OperatorConfig};
use self::stream::{GloveStream, draw_stream};
use super::action::ActionMode;
use super::motion_metrics::MotionTracker;
use super::{EpisodeMetrics, Failure, Outcome, Privileged, Segment, Task, TeleMetrics, TeleView};
use crate::error::{SimResult, bad_input};
use crate::human::level::{Level, Leveled};
use crate::world::World;

/// Packet age reported when no packet has arrived yet, and the cap on ages (s).
pub const MAX_AGE: f64 = 1.0;

/// Bound on every observation element: joint speeds are clamped to 50 rad/s, joint angles lie in
/// their ranges, glove channels, packet ages and time are small, and the dial's angle from its
/// start is what the operator turned (under a turn; 500 rad would be 80 turns).
pub const OBS_BOUND: f64 = 500.0;

/// How far ahead of now the `oracle-lead` teacher reads the operator's plan (s): the hand servos'
/// lag behind a target, the oracle's own lag measured on seeds 3000-3099 (the predictive
/// policies' `servo_lag` default), so its commands arrive where the intent will be.
pub const TEACHER_LEAD: f64 = 0.15;

/// Settings of the telemanipulation task (TOML-loadable; each field documented and defaulted).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TelemanipConfig {
    /// How actions command the robot (only `hand_targets`: the arm holds the grasp).
    pub action_mode: ActionMode,
    /// Append ground truth (intent, undelayed estimate, current glove) to the observation.
    pub privileged: bool,
    /// Difficulty level of the operator: picks the defaults of `operator`
    /// ([`crate::human::level`]); a field the config sets overrides its level's default.
    pub level: Level,
    /// The operator and the glove.
    pub operator: OperatorConfig,
    /// Size of the operator pool episodes draw from (0: every episode a new operator drawn from
    /// the episode's seed, so no two episodes share a person).
    pub operators: usize,
    /// Seed of the operator pool (operator k is the same person for the same seed).
    pub operator_seed: u64,
    /// Only this operator of the pool (an index below `operators`); none: each episode draws one.
    pub only_operator: Option<usize>,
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
    /// How the scene is simulated ([`Physics`]): `default` (the scene as written) or `fast`.
    pub physics: Physics,
}

impl Default for TelemanipConfig {
    fn default() -> Self {
        Self {
            action_mode: ActionMode::HandTargets,
            privileged: false,
            level: Level::Easy,
            operator: OperatorConfig::default(),
            operators: 0,
            operator_seed: 0,
            only_operator: None,
            network: NetworkConfig::default(),
            grasp: DialGrasp::default(),
            angle_noise: 0.005,
            success_tolerance: 0.1,
            settle: 0.5,
            drop_time: 0.25,
            start_angle: std::f64::consts::PI,
            physics: Physics::Default,
        }
    }
}

impl Leveled for TelemanipConfig {
    /// At `study` the operator reverses rotations, re-grasps, has tremor bursts and a glove
    /// that drifts and is noisier (sources in [`study_operator`]).
    fn at_level(level: Level) -> Self {
        let mut c = Self {
            level,
            ..Self::default()
        };
        if level == Level::Study {
            c.operator = study_operator();
        }
        c
    }
    fn level(&self) -> Level {
        self.level
    }
}

/// The study level's operator and glove; each value's source beside it (`human-study.md`
/// section and tag: V verified, D derived, A assumption).
pub fn study_operator() -> OperatorConfig {
    OperatorConfig {
        // 15 % of rotations abandoned and turned back [A]: operators correct misjudged turns;
        // "move-and-wait" under delay (Ferrell 1965 [V qualitative]).
        reversal_probability: 0.15,
        // A re-grasp in 20 % of episodes [A], offsetting the channels like re-donning the glove:
        // 2-5 degrees (§6 [A]), SD 0.05 rad.
        regrasp_probability: 0.2,
        regrasp_offset: 0.05,
        // Tremor bursts in 20 % of episodes [A], 5x the tremor for 0.8 s: finger tremor grows
        // 4-5x with the arm extended and under stress (§6 Growdon 2000 [V]).
        burst_probability: 0.2,
        burst_gain: 5.0,
        burst_duration: 0.8,
        // Glove noise 0.7 degrees RMS and drift 2 degrees per 10 minutes (§6 [A]).
        sensor_noise: 0.0122,
        drift: 5.8e-5,
        ..OperatorConfig::default()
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
        if let Some(k) = self.only_operator
            && k >= self.operators
        {
            return bad_input(
                "only_operator",
                format!(
                    "{k}: expected an index below operators ({}), the pool's size",
                    self.operators
                ),
            );
        }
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
                return bad_input(
                    what,
                    format!("{}: expected {lo}..{hi}", crate::check::Shown(v)),
                );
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
    stream: Option<GloveStream>,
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
            cfg,
            retarget,
            stream: None,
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

    fn stream(&self) -> &GloveStream {
        self.stream.as_ref().expect("stream drawn at reset")
    }

    /// The intended angle at `t` (0 before the first reset).
    fn intent(&self, t: f64) -> f64 {
        self.stream.as_ref().map_or(0.0, |s| s.glove().plan.at(t))
    }

    /// The object's angle relative to its start (rad).
    fn angle(&self, world: &World) -> f64 {
        world.dial_state().0 - self.start_angle
    }

    fn tele_metrics(&self) -> TeleMetrics {
        let s = self.stream.as_ref().map(|s| s.stats()).unwrap_or_default();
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
        let (stream, start_angle) = draw_stream(&self.cfg, rng)?;
        self.start_angle = start_angle;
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
        self.stream = Some(stream);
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
        if let Some(s) = self.stream.as_mut() {
            s.advance(t);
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
        let stream = self.stream.as_ref();
        match stream.and_then(|s| s.received()) {
            Some(p) => out.extend(p.payload),
            None => out.extend([0.0; GLOVE_CHANNELS]),
        }
        out.push(stream.map_or(MAX_AGE, |s| s.age(t)));
        out.push(stream.map_or(0.0, |s| s.estimate_received()));
        out.push(t);
        if self.cfg.privileged {
            out.push(self.intent(t));
            out.push(stream.map_or(0.0, |s| s.estimate_now()));
            out.extend(stream.map_or([0.0; GLOVE_CHANNELS], |s| *s.current()));
        }
    }

    fn evaluate(&mut self, world: &World) -> Outcome {
        let t = world.time();
        self.tracker
            .update(world, fingertip_centre(world), self.dt_env);
        self.metrics.min_human_distance = self.tracker.min_distance();
        self.metrics.jerk = self.tracker.jerk();
        let intent = self.intent(t);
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
            && t >= self.stream().glove().plan.end() + self.cfg.settle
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
        let (now, received) = self
            .stream
            .as_ref()
            .map_or((0.0, 0.0), |s| (s.estimate_now(), s.estimate_received()));
        Privileged::Telemanip(TeleView {
            intent: self.intent(t),
            estimate_now: now,
            estimate_received: received,
            targets_now: self.retarget.targets(now),
            targets_received: self.retarget.targets(received),
            targets_lead: self.retarget.targets(self.intent(t + TEACHER_LEAD)),
        })
    }

    fn action_mode(&self) -> ActionMode {
        self.cfg.action_mode
    }

    fn draw_truth(&self, world: &World, out: &mut crate::overlay::Overlay) {
        let d = world.handles().dial;
        let pos = world.data().mocap_pos()[d.mocap];
        let q = world.data().mocap_quat()[d.mocap];
        let r = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            q[0], q[1], q[2], q[3],
        ));
        // The hinge turns about the mount's z; the start mark lies at the start angle.
        let (s, c) = self.start_angle.sin_cos();
        let axis = |v: nalgebra::Vector3<f64>| -> [f64; 3] { (r * v).into() };
        let zero = axis(nalgebra::Vector3::new(c, s, 0.0));
        let quarter = axis(nalgebra::Vector3::new(-s, c, 0.0));
        let normal = axis(nalgebra::Vector3::z());
        out.dial = Some(crate::overlay::DialMarks {
            centre: std::array::from_fn(|i| pos[i] + (d.half_height + 0.001) * normal[i]),
            zero,
            quarter,
            radius: 0.9 * d.radius,
            intended: Some(self.intent(world.time())),
            received: self.stream.as_ref().map(|s| s.estimate_received()),
            predicted: None,
        });
    }
}
