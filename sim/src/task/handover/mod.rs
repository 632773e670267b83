//! The handover tasks: human-to-robot (`handover-h2r`) and robot-to-human (`handover-r2h`).
//!
//! Contract (after HandoverSim):
//! - h2r: the synthetic human carries a cube (held by a weld between thumb and index) to a
//!   handover location and holds it there. When the robot's thumb and at least two other fingers
//!   touch the cube for `release_hold_time` (0.1 s), the robot's grasp assist takes the cube and
//!   the human releases it and withdraws. Success: the robot holds the cube, `clear_distance`
//!   away from the human's hand.
//! - r2h: the robot starts holding a cube; the human reaches toward one of the handover locations
//!   with a reach-to-grasp; when the human's hand closes at its goal with the cube within
//!   `grasp_tolerance` of its grip, the human holds it. The robot must present the cube there and
//!   release it (open its hand) after the human holds it. Success: the human holds the cube and
//!   the robot no longer touches it, for 0.2 s.
//! - Failures: human contact (a robot geom pushes a human geom harder than
//!   `contact_force_limit`), drop (nobody holds the cube and it has fallen to the table or below),
//!   timeout (decided by the env), divergence.
//! - Reward ([`HandoverReward`]): +10 on success, -10 on failure, and by default the handover's
//!   progress ([`Handover::progress`]) every step, a success also paying the largest progress
//!   for every step left; or potential-based shaping by the progress; or the first releases'
//!   distance reward.
//!
//! The robot's "grasp assist" is a weld activated by finger contact: it stands in for a stable
//! multi-finger grasp, which this task does not ask a learner to find.

pub mod config;
pub mod grip;
pub mod latch;

pub use config::{HandoverConfig, HandoverReward};
use grip::{carry, weld_relpose};
pub use grip::{hand_closure, robot_grip_point};
pub use latch::{ClosureLatch, ClosureMode};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use super::action::{ActionMode, PALM_UP, solve_palm_pose};
use super::motion_metrics::MotionTracker;
use super::palm_track::PalmTracker;
use super::{EpisodeMetrics, Failure, HandoverView, Outcome, Privileged, Segment, Task};
use crate::error::SimResult;
use crate::handles::ARM_HOME;
use crate::human::camera::SensorCamera;
use crate::human::grasp::GraspMovement;
use crate::human::hand::HumanHand;
use crate::human::handover::HandoverMotion;
use crate::human::layout::{HandoverLayout, rest_quat};
use crate::human::state::Motion;
use crate::human::variation::ReachVariation;
use crate::math::{dist3, quat_mul};
use crate::overlay::Overlay;
use crate::world::World;

/// The largest handover progress ([`Handover::progress`]): 2 for the cube's closeness, 3 once
/// the receiver holds it.
pub const MAX_PROGRESS: f64 = 5.0;

/// Normalised keypoint coordinates are clamped to this magnitude (points far off the image).
pub const OBS_PIXEL_LIMIT: f64 = 10.0;

/// Bound on every observation element: joint speeds are held under the divergence guard's 500,
/// positions under its 50, pixel coordinates under [`OBS_PIXEL_LIMIT`], time under the limit.
pub const OBS_BOUND: f64 = 500.0;

/// The two sides of a handover at one instant (see [`Handover::progress`]).
struct Roles {
    receiver: [f64; 3],
    giver: [f64; 3],
    holds: bool,
}

/// Which way the cube goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Human to robot.
    HumanToRobot,
    /// Robot to human.
    RobotToHuman,
}

#[derive(Debug, Clone)]
enum HumanMotion {
    Carry(HandoverMotion),
    Reach(GraspMovement),
}

impl HumanMotion {
    fn at(&self, t: f64) -> crate::human::HandState {
        match self {
            Self::Carry(m) => m.at(t),
            Self::Reach(m) => m.at(t.min(m.truth.contact_time)),
        }
    }
}

/// Time constant of the close-up camera's focus following the cube (s).
const FOCUS_TAU: f64 = 0.05;

/// A handover task.
#[derive(Debug)]
pub struct Handover {
    dir: Direction,
    cfg: HandoverConfig,
    hand: HumanHand,
    camera: Option<SensorCamera>,
    motion: Option<HumanMotion>,
    cube: usize,
    goal: usize,
    handover_point: [f64; 3],
    timer: f64,
    last_t: f64,
    metrics: EpisodeMetrics,
    motion_metrics: MotionTracker,
    dt_env: f64,
    potential: f64,
    latch: ClosureLatch,
    palm: PalmTracker,
}

impl Handover {
    /// The episode's reach variation toward goal `g` of `layout` and the first goal's wrist
    /// position of a switch, where the config's `reach` section is active; drawn from a
    /// generator seeded from the episode's only then, so easy episodes are unchanged.
    fn variation(
        &self,
        layout: &HandoverLayout,
        g: usize,
        rng: &mut ChaCha8Rng,
    ) -> Option<(ReachVariation, Option<[f64; 3]>)> {
        if !self.cfg.reach.is_active() {
            return None;
        }
        let mut vr = ChaCha8Rng::seed_from_u64(rng.random());
        let v = self.cfg.reach.draw(layout.start, &layout.goals, g, &mut vr);
        Some((v, v.switch.map(|s| layout.goals[s.first_goal])))
    }

    /// A handover task for `world`'s scene.
    /// `dt` is the environment step (s), the rate of the motion metrics.
    pub fn new(world: &World, dir: Direction, cfg: HandoverConfig, dt: f64) -> SimResult<Self> {
        cfg.validate()?;
        Ok(Self {
            dir,
            hand: HumanHand::new(world.model())?,
            cfg,
            camera: None,
            motion: None,
            cube: 0,
            goal: 0,
            handover_point: [0.0; 3],
            timer: 0.0,
            last_t: 0.0,
            metrics: EpisodeMetrics::default(),
            motion_metrics: MotionTracker::new(),
            dt_env: dt,
            potential: 0.0,
            latch: ClosureLatch::new(dir == Direction::RobotToHuman),
            palm: PalmTracker::new(),
        })
    }

    fn human_rel(&self, world: &World) -> ([f64; 3], [f64; 4]) {
        weld_relpose(world, world.handles().human_holds[self.cube])
    }

    /// The human's grip point (where a held cube's centre sits) now.
    fn hold_point(&self, world: &World) -> [f64; 3] {
        let h = world.handles();
        let (rel, _) = self.human_rel(world);
        carry(
            world.data().xpos()[h.human.root_body],
            world.data().xquat()[h.human.root_body],
            rel,
        )
    }

    fn human_holds(&self, world: &World) -> bool {
        world.equality_active(world.handles().human_holds[self.cube])
    }

    /// The robot's weld of this task: taking (h2r) or presenting (r2h) the cube in play.
    fn robot_weld(&self, world: &World) -> usize {
        let h = world.handles();
        match self.dir {
            Direction::HumanToRobot => h.robot_holds[self.cube],
            Direction::RobotToHuman => h.robot_presents[self.cube],
        }
    }

    /// Where the robot holds (or would hold) the cube now.
    fn grip_point(&self, world: &World) -> [f64; 3] {
        robot_grip_point(world, self.robot_weld(world))
    }

    fn robot_holds(&self, world: &World) -> bool {
        world.equality_active(self.robot_weld(world))
    }

    /// Thumb and at least two other fingers touch the cube.
    fn robot_grips(&self, world: &World) -> bool {
        let touched = world.fingers_touching(world.handles().cubes[self.cube].geom);
        touched[3] && touched[..3].iter().filter(|t| **t).count() >= 2
    }

    /// The handover's progress now, 0 to [`MAX_PROGRESS`] (see [`HandoverReward`]):
    /// `1 - tanh(5 d) + exp(-(d / 0.03)^2)` for the distance `d` (m) of the cube to the receiver's
    /// grip (a pull from the robot's start half a metre away, and the last centimetres of the
    /// 3 cm the human's grasp tolerates), and once the receiver holds the cube 1 more, plus the
    /// giver's grip clearing the cube, `min(1, e / clear_distance)` for the distance `e` of the
    /// cube to the giver's grip, and (r2h) the robot hand's opening `1 - closure`.
    pub fn progress(&self, world: &World) -> f64 {
        self.progress_of(world, self.cube_pos(world), &self.roles(world))
    }

    /// Where the cube must go and whence it comes now: the receiver's grip, the giver's grip,
    /// and whether the receiver holds the cube.
    fn roles(&self, world: &World) -> Roles {
        self.roles_with(world, self.human_holds(world), self.robot_holds(world))
    }

    /// [`Self::roles`] with the two holds already read.
    fn roles_with(&self, world: &World, human_holds: bool, robot_holds: bool) -> Roles {
        match self.dir {
            Direction::HumanToRobot => Roles {
                receiver: self.grip_point(world),
                giver: self.hold_point(world),
                holds: robot_holds,
            },
            Direction::RobotToHuman => Roles {
                receiver: self.hold_point(world),
                giver: self.grip_point(world),
                holds: human_holds,
            },
        }
    }

    /// [`Self::progress`] with the cube's position and the roles already read.
    fn progress_of(&self, world: &World, cube: [f64; 3], r: &Roles) -> f64 {
        let g = |d: f64, s: f64| (-(d / s).powi(2)).exp();
        let d = dist3(r.receiver, cube);
        let mut p = 1.0 - (5.0 * d).tanh() + g(d, 0.03);
        if r.holds {
            p += 1.0 + (dist3(r.giver, cube) / self.cfg.clear_distance).min(1.0);
            if self.dir == Direction::RobotToHuman {
                p += 1.0 - hand_closure(world);
            }
        }
        p
    }

    fn cube_pos(&self, world: &World) -> [f64; 3] {
        world.cube_pose(self.cube).map(|p| p.0).unwrap_or([0.0; 3])
    }

    /// The human's finger posture: a pinch with the other fingers tucked.
    fn posture(&self, aperture: f64) -> [f64; 20] {
        self.hand.pinch_posture(aperture)
    }

    fn place_human(&self, world: &mut World, t: f64) -> SimResult<crate::human::HandState> {
        let s = self.motion.as_ref().expect("motion set at reset").at(t);
        world.set_human_wrist_target(&s.wrist, &s.quat)?;
        let posture = self.posture(s.aperture);
        world.set_human_finger_targets(&posture)?;
        Ok(s)
    }

    fn park_other_cubes(&self, world: &mut World) -> SimResult<()> {
        let spots = [[-0.2, 0.32], [-0.2, -0.32], [0.45, 0.32]];
        let mut k = 0;
        for i in 0..3 {
            if i != self.cube {
                let edge = world.handles().cubes[i].edge;
                world.set_cube_pose(
                    i,
                    &[spots[k][0], spots[k][1], 0.75 + 0.5 * edge],
                    &[1.0, 0.0, 0.0, 0.0],
                )?;
                k += 1;
            }
        }
        Ok(())
    }
}

fn jittered(
    layout: &HandoverLayout,
    g: usize,
    jitter: f64,
    rng: &mut ChaCha8Rng,
) -> HandoverLayout {
    let mut l = layout.clone();
    if jitter > 0.0 {
        for v in l.goals[g].iter_mut() {
            *v += rng.random_range(-jitter..=jitter);
        }
    }
    l
}

impl Task for Handover {
    fn name(&self) -> &'static str {
        match self.dir {
            Direction::HumanToRobot => "handover-h2r",
            Direction::RobotToHuman => "handover-r2h",
        }
    }

    fn observation_layout(&self) -> Vec<Segment> {
        let mut l = vec![
            Segment::seen("arm_qpos", 7),
            Segment::seen("arm_qvel", 7),
            Segment::seen("hand_qpos", 16),
            Segment::seen("palm_pos", 3),
            Segment::seen("palm_axes", 6),
            Segment::seen("cube_pos", 3),
            Segment::seen("cube_quat", 4),
            Segment::seen("cube_size", 1),
            Segment::seen("keypoints", 66),
            Segment::seen("time", 1),
        ];
        if self.cfg.privileged {
            l.extend([
                Segment::truth("hold_point", 3),
                Segment::truth("handover_point", 3),
                Segment::truth("phase", 1),
            ]);
        }
        l
    }

    fn reset(&mut self, world: &mut World, rng: &mut ChaCha8Rng) -> SimResult<()> {
        world.reset();
        for eq in world
            .handles()
            .human_holds
            .iter()
            .chain(&world.handles().robot_holds.clone())
            .chain(&world.handles().robot_presents.clone())
            .copied()
            .collect::<Vec<_>>()
        {
            world.set_equality(eq, false);
        }
        self.cube = self.cfg.cubes[rng.random_range(0..self.cfg.cubes.len())];
        let edge = world.handles().cubes[self.cube].edge;
        let participant = self.cfg.population.participant(
            self.cfg.population_seed,
            rng.random_range(0..self.cfg.participants),
        );
        let g = rng.random_range(0..self.cfg.layout.goals.len());
        self.goal = g;
        let layout = jittered(&self.cfg.layout, g, self.cfg.goal_jitter, rng);
        let onset = rng.random_range(self.cfg.onset[0]..=self.cfg.onset[1]);
        let (rel, rel_q) = self.human_rel(world);
        let mut arm = ARM_HOME;
        arm[0] += 0.1 * Normal::new(0.0, 1.0).expect("finite").sample(rng);
        let hand = match self.dir {
            Direction::HumanToRobot => {
                let mut m = HandoverMotion::new(&participant, &layout, g, edge, onset, rng);
                if let Some((v, first)) = self.variation(&layout, g, rng) {
                    m.vary(&v, &self.cfg.reach, first);
                }
                self.handover_point = carry(m.transport.goal, layout.quat, rel);
                self.motion = Some(HumanMotion::Carry(m));
                super::action::HAND_OPEN
            }
            Direction::RobotToHuman => {
                let wrist_goal = layout.goals[g];
                let mut m = GraspMovement::new(
                    &participant,
                    g,
                    layout.start,
                    wrist_goal,
                    rest_quat(),
                    layout.quat,
                    edge,
                    onset,
                    0.0,
                    rng,
                );
                if let Some((v, first)) = self.variation(&layout, g, rng) {
                    m.vary(&v, &self.cfg.reach, first);
                }
                self.handover_point = carry(m.transport.goal, layout.quat, rel);
                self.motion = Some(HumanMotion::Reach(m));
                // The cube will sit on the upturned fingers, the hand closed on it.
                super::action::HAND_CLOSED
            }
        };
        // The robot starts palm up in front of its base.
        world.set_robot_qpos(&arm, &hand)?;
        let start = [
            -0.3 + 0.03 * Normal::new(0.0, 1.0).expect("finite").sample(rng),
            0.0,
            0.95,
        ];
        solve_palm_pose(world, start, &PALM_UP, 60)?;
        let q = world.arm_qpos();
        world.set_arm_targets(&q)?;
        world.set_hand_targets(&hand)?;
        // Place the human exactly at its start (root and fingers), then the cube.
        let s = self.motion.as_ref().expect("set above").at(0.0);
        let posture = self.posture(s.aperture);
        self.hand
            .keypoints(world.data_mut(), s.wrist, s.quat, &posture);
        self.place_human(world, 0.0)?;
        world.forward();
        let (pos, quat) = match self.dir {
            Direction::HumanToRobot => (carry(s.wrist, s.quat, rel), quat_mul(s.quat, rel_q)),
            Direction::RobotToHuman => {
                let link7 = world.handles().link7;
                (self.grip_point(world), world.data().xquat()[link7])
            }
        };
        world.set_cube_pose(self.cube, &pos, &quat)?;
        self.park_other_cubes(world)?;
        let eq = match self.dir {
            Direction::HumanToRobot => world.handles().human_holds[self.cube],
            Direction::RobotToHuman => world.handles().robot_presents[self.cube],
        };
        world.set_equality(eq, true);
        world.forward();
        let data = world.data();
        self.camera = Some(SensorCamera::from_data(data, "sensor", 640, 480)?);
        self.timer = 0.0;
        self.last_t = world.time();
        self.metrics = EpisodeMetrics {
            min_human_distance: f64::INFINITY,
            cube: Some(self.cube),
            goal: Some(self.goal),
            ..Default::default()
        };
        self.motion_metrics.reset();
        self.potential = self.progress(world);
        let cube = self.cube_pos(world);
        world.follow_focus(cube, 1.0);
        self.latch = ClosureLatch::new(self.dir == Direction::RobotToHuman);
        self.palm.reset();
        Ok(())
    }

    fn prepare(&mut self, world: &mut World) -> SimResult<()> {
        let t = world.time();
        // The close-up camera follows the cube with a 0.05 s time constant: smooth on video,
        // never far behind an exchange.
        let alpha = 1.0 - (-self.dt_env / FOCUS_TAU).exp();
        let cube = self.cube_pos(world);
        world.follow_focus(cube, alpha);
        self.place_human(world, t).map(|_| ())
    }

    fn substep(&mut self, world: &mut World) -> SimResult<()> {
        let t = world.time();
        let dt = world.timestep();
        let h = world.handles().clone();
        match self.dir {
            Direction::HumanToRobot => {
                if self.human_holds(world) && !self.robot_holds(world) {
                    self.timer = if self.robot_grips(world) {
                        self.timer + dt
                    } else {
                        0.0
                    };
                    if self.timer >= self.cfg.release_hold_time {
                        world.set_equality(self.robot_weld(world), true);
                        world.set_equality(h.human_holds[self.cube], false);
                        if let Some(HumanMotion::Carry(m)) = &mut self.motion {
                            m.release_at(t);
                        }
                    }
                }
            }
            Direction::RobotToHuman => {
                let contact_time = match &self.motion {
                    Some(HumanMotion::Reach(m)) => m.truth.contact_time,
                    _ => f64::INFINITY,
                };
                if !self.human_holds(world)
                    && t >= contact_time - 0.05
                    && dist3(self.hold_point(world), self.cube_pos(world))
                        < self.cfg.grasp_tolerance
                {
                    world.set_equality(h.human_holds[self.cube], true);
                }
                if self.robot_holds(world) && hand_closure(world) < 0.35 {
                    world.set_equality(self.robot_weld(world), false);
                }
            }
        }
        Ok(())
    }

    fn observe(&mut self, world: &World, rng: &mut ChaCha8Rng, out: &mut Vec<f64>) {
        out.clear();
        let h = world.handles();
        let (q, v) = (world.data().qpos(), world.data().qvel());
        out.extend(h.arm.iter().map(|j| q[j.qpos]));
        out.extend(h.arm.iter().map(|j| v[j.dof]));
        out.extend(h.hand.iter().map(|j| q[j.qpos]));
        out.extend(world.site_pos(h.palm_site));
        let m = world.site_mat(h.palm_site);
        out.extend([m[0], m[3], m[6], m[1], m[4], m[7]]);
        let (p, quat) = world
            .cube_pose(self.cube)
            .unwrap_or(([0.0; 3], [1.0, 0.0, 0.0, 0.0]));
        out.extend(p);
        out.extend(quat);
        // The cube's edge, as a depth camera's box detection measures it.
        out.push(h.cubes[self.cube].edge);
        let std = Normal::new(0.0, 1.0).expect("finite");
        let kp = world.keypoints();
        for k in kp {
            match self
                .camera
                .as_ref()
                .and_then(|c| c.project(k).map(|px| (px, c.size())))
            {
                Some(([x, y], [w, hgt])) => {
                    let nx = x + self.cfg.keypoint_noise * std.sample(rng);
                    let ny = y + self.cfg.keypoint_noise * std.sample(rng);
                    out.extend([
                        (2.0 * nx / w - 1.0).clamp(-OBS_PIXEL_LIMIT, OBS_PIXEL_LIMIT),
                        (2.0 * ny / hgt - 1.0).clamp(-OBS_PIXEL_LIMIT, OBS_PIXEL_LIMIT),
                        (0.8 + 0.05 * std.sample(rng)).clamp(0.0, 1.0),
                    ]);
                }
                None => out.extend([0.0, 0.0, 0.0]),
            }
        }
        out.push(world.time());
        if self.cfg.privileged {
            out.extend(self.hold_point(world));
            out.extend(self.handover_point);
            out.push(
                self.motion
                    .as_ref()
                    .map_or(0.0, |m| m.at(world.time()).phase),
            );
        }
    }

    fn evaluate(&mut self, world: &World) -> Outcome {
        let h = world.handles();
        let t = world.time();
        let step_dt = (t - self.last_t).max(1e-9);
        self.last_t = t;
        // Metrics: distance of hand to human keypoints, palm jerk.
        self.motion_metrics
            .update(world, world.site_pos(h.palm_site), self.dt_env);
        self.metrics.min_human_distance = self.motion_metrics.min_distance();
        self.metrics.jerk = self.motion_metrics.jerk();
        let human_holds = self.human_holds(world);
        let robot_holds = self.robot_holds(world);
        let cube = self.cube_pos(world);
        let edge = h.cubes[self.cube].edge;
        let max_force = world.max_contact_force_where(|a, b| {
            (h.is_robot[a] && h.is_human[b]) || (h.is_robot[b] && h.is_human[a])
        });
        let mut failure = None;
        if max_force > self.cfg.contact_force_limit {
            failure = Some(Failure::HumanContact);
        } else if !human_holds && !robot_holds && cube[2] < 0.75 + 0.5 * edge + 0.02 {
            failure = Some(Failure::Drop);
        }
        let roles = self.roles_with(world, human_holds, robot_holds);
        let d = dist3(roles.receiver, cube);
        self.metrics.closest_handover = Some(self.metrics.closest_handover.map_or(d, |c| c.min(d)));
        let success = failure.is_none()
            && match self.dir {
                Direction::HumanToRobot => {
                    robot_holds
                        && !human_holds
                        && dist3(self.hold_point(world), cube) > self.cfg.clear_distance
                }
                Direction::RobotToHuman => {
                    let touching = world.contact_pairs().any(|(a, b)| {
                        let c = h.cubes[self.cube].geom;
                        (a == c && h.is_robot[b]) || (b == c && h.is_robot[a])
                    });
                    self.timer = if human_holds && !robot_holds && !touching {
                        self.timer + step_dt
                    } else {
                        0.0
                    };
                    self.timer >= 0.2
                }
            };
        let mut reward = match self.cfg.reward {
            HandoverReward::Distance => {
                (-(d / 0.1).powi(2)).exp() + if roles.holds { 1.0 } else { 0.0 }
            }
            HandoverReward::Staged => self.progress_of(world, cube, &roles),
            HandoverReward::Shaped => {
                // A terminal state's potential is 0 (the shaping then leaves the optimal
                // policies of the sparse reward unchanged).
                let next = if success || failure.is_some() {
                    0.0
                } else {
                    self.progress_of(world, cube, &roles)
                };
                let shaping = self.cfg.shaping_discount * next - self.potential;
                self.potential = next;
                shaping
            }
        };
        if success {
            reward += 10.0;
            self.metrics.success = true;
            self.metrics.execution_time = Some(t);
        }
        if let Some(f) = failure {
            reward -= 10.0;
            self.metrics.failure = Some(f);
        }
        Outcome {
            reward,
            success,
            failure,
        }
    }

    fn metrics(&self) -> EpisodeMetrics {
        self.metrics
    }

    fn success_keeps(&self) -> f64 {
        match self.cfg.reward {
            HandoverReward::Staged => MAX_PROGRESS,
            HandoverReward::Shaped | HandoverReward::Distance => 0.0,
        }
    }

    fn privileged(&self, world: &World) -> Privileged {
        Privileged::Handover(HandoverView {
            handover_point: self.handover_point,
            hold_point: self.hold_point(world),
            phase: self
                .motion
                .as_ref()
                .map_or(0.0, |m| m.at(world.time()).phase),
            cube: self.cube,
            human_holds: self.human_holds(world),
            robot_holds: self.robot_holds(world),
            grip_point: self.grip_point(world),
        })
    }

    fn action_mode(&self) -> ActionMode {
        self.cfg.action_mode
    }

    fn apply_action(&mut self, world: &mut World, action: &[f64]) -> SimResult<()> {
        let mode = self.cfg.action_mode;
        if self.cfg.closure == ClosureMode::Continuous {
            return mode.apply_tracked(world, action, &mut self.palm);
        }
        // Checked before the latch reads it, so a bad action never flips the latch.
        mode.check(action)?;
        let mut a = action.to_vec();
        a[6] = self.latch.command(a[6]);
        mode.apply_tracked(world, &a, &mut self.palm)
    }

    fn draw_truth(&self, world: &World, out: &mut Overlay) {
        out.truth_goal = Some(self.handover_point);
        out.truth_hold = Some(self.hold_point(world));
    }
}
