//! Physics presets: how the composed scene is simulated.
//!
//! Contract: a [`Physics`] preset names a [`PhysicsSettings`], which [`PhysicsSettings::apply`]
//! writes into a scene's spec before it compiles (so MuJoCo derives everything that depends on
//! it, e.g. the bodies' collision masks). `default` is the scene as written in
//! `assets/scene.xml`; `filtered` and `fast` make a step cheaper, with the differences in
//! outcomes that docs/benchmarks.md ("Cheaper physics") lists. A compiled model tells which settings it has
//! ([`PhysicsSettings::of`]) so an env refuses a model loaded with other settings than its task
//! asks for. The control period never changes: an env takes as many physics steps per env step
//! as its 2 ms-step frame skip spans ([`crate::env::Env::substeps`]).

use mujoco_rs::prelude::*;

/// The physics step of the shipped scene (s); `assets/scene.xml` sets it and a test checks it.
/// (Here, below the registry that re-exports it, so the presets import nothing of the tasks.)
pub const SCENE_TIMESTEP: f64 = 0.002;

/// A named physics preset of the shipped scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Physics {
    /// The scene as written: every robot geom collides with every other, nothing sleeps, 2 ms
    /// steps.
    #[default]
    Default,
    /// Resting free bodies sleep and collisions are filtered by role, 2 ms steps.
    Filtered,
    /// `filtered` with 4 ms steps.
    Fast,
}

impl Physics {
    /// Every preset, for listings and error messages.
    pub const ALL: [Physics; 3] = [Physics::Default, Physics::Filtered, Physics::Fast];

    /// The preset's name as configs write it.
    pub fn name(self) -> &'static str {
        match self {
            Physics::Default => "default",
            Physics::Filtered => "filtered",
            Physics::Fast => "fast",
        }
    }

    /// The settings of the preset.
    pub fn settings(self) -> PhysicsSettings {
        match self {
            Physics::Default => PhysicsSettings::default(),
            Physics::Filtered => PhysicsSettings {
                sleep: true,
                filter_collisions: true,
                step_multiple: 1,
            },
            Physics::Fast => PhysicsSettings {
                step_multiple: 2,
                ..Physics::Filtered.settings()
            },
        }
    }
}

/// The levers a preset sets; every field's default is the scene as written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhysicsSettings {
    /// MuJoCo's sleeping: a free body at rest (the cubes left on the table, the parked dial)
    /// drops out of collision and the solver until something awake touches it; the arm and the
    /// human are actuated and never sleep. Default false.
    pub sleep: bool,
    /// Collision filtering by role (contype/conaffinity): the robot's links and fingers do not
    /// collide among themselves (the tasks' IK and grasps never ask them to), the arm's first
    /// three bodies not with the table or the pedestal (out of their reach); objects, the human
    /// and the robot still meet each other and the table. Default false.
    pub filter_collisions: bool,
    /// The physics step as a multiple of the scene's (2 ms): the env then takes that many
    /// times fewer steps per env step, its control period unchanged. Default 1.
    pub step_multiple: usize,
}

impl Default for PhysicsSettings {
    fn default() -> Self {
        Self {
            sleep: false,
            filter_collisions: false,
            step_multiple: 1,
        }
    }
}

/// A geom's role under collision filtering. A pair collides when either geom's contype meets
/// the other's conaffinity, so a pair is filtered only when both directions miss.
#[derive(Debug, Clone, Copy)]
enum Role {
    Object,
    Human,
    Static,
    Arm,
    Hand,
    ArmBase,
}

impl Role {
    /// The role's contype bit.
    const fn bit(self) -> i32 {
        match self {
            Role::Object => 1,
            Role::Human => 2,
            Role::Static => 4,
            Role::Arm => 8,
            Role::Hand => 16,
            Role::ArmBase => 32,
        }
    }

    /// The roles it collides with, as a conaffinity.
    const fn affinity(self) -> i32 {
        use Role::*;
        match self {
            Object => {
                Object.bit() | Human.bit() | Static.bit() | Arm.bit() | Hand.bit() | ArmBase.bit()
            }
            Human => Object.bit() | Arm.bit() | Hand.bit() | ArmBase.bit(),
            Static => Object.bit() | Arm.bit() | Hand.bit(),
            Arm | Hand => Object.bit() | Human.bit() | Static.bit(),
            ArmBase => Object.bit() | Human.bit(),
        }
    }
}

/// The scene's bodies whose subtrees take a role, in order (a later one overrides an earlier
/// one inside its subtree: the hand is mounted in the arm's last link).
const ROLE_BODIES: [(&str, Role); 4] = [
    ("robot_mount", Role::ArmBase),
    ("arm/link3", Role::Arm),
    ("hand/palm", Role::Hand),
    ("human_hand", Role::Human),
];

impl PhysicsSettings {
    /// Writes the settings into a composed scene's spec (before it compiles); the defaults
    /// change nothing, so a scene loads as MuJoCo alone would load it. A body the filtering
    /// names and the spec lacks is left alone: other scenes compile unfiltered where they
    /// differ.
    pub fn apply(&self, spec: &mut MjSpec) {
        let option = spec.option_mut();
        option.timestep *= self.step_multiple as f64;
        if self.sleep {
            option.enableflags |= MjtEnableBit::mjENBL_SLEEP as i32;
        }
        if !self.filter_collisions {
            return;
        }
        for (body, kind) in ROLE_BODIES {
            set_role(spec, body, kind);
        }
        // Free objects (cubes, dial; 1/1 in the scene) and the static table, pedestal and floor
        // (4/1): the collidable geoms under no role body.
        for geom in spec.geom_iter_mut() {
            let role = match (geom.contype(), geom.conaffinity()) {
                (1, 1) => Role::Object,
                (4, 1) => Role::Static,
                _ => continue,
            };
            geom.set_contype(role.bit());
            geom.set_conaffinity(role.affinity());
        }
    }

    /// The settings a compiled model of the shipped scene was built with: its sleep flag, its
    /// step against the scene's 2 ms, and whether the human's geoms carry the filtered
    /// affinity.
    pub fn of(model: &MjModel) -> Self {
        let opt = model.opt();
        let human =
            (0..model.ffi().ngeom as usize).find(|&g| model.geom_contype()[g] == Role::Human.bit());
        Self {
            sleep: opt.enableflags & MjtEnableBit::mjENBL_SLEEP as i32 != 0,
            filter_collisions: human
                .is_some_and(|g| model.geom_conaffinity()[g] == Role::Human.affinity()),
            step_multiple: (opt.timestep / SCENE_TIMESTEP).round().max(1.0) as usize,
        }
    }
}

fn set_role(spec: &mut MjSpec, body: &str, role: Role) {
    let Some(b) = spec.body_mut(body) else {
        return;
    };
    for geom in b.geom_iter_mut(true) {
        if geom.contype() == 0 && geom.conaffinity() == 0 {
            continue;
        }
        geom.set_contype(role.bit());
        geom.set_conaffinity(role.affinity());
    }
}
