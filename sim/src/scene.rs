//! Scene loading and composition.
//!
//! Contract: [`load_model`] turns an MJCF file into a compiled [`MjModel`], or a [`SimError`] that
//! names the file and carries MuJoCo's message. Besides MJCF's own `<attach>`, a scene may declare
//! *mounts*: custom text elements named `hrigym:mount:<prefix>` whose data is
//! `"<model file> <parent body> <x y z> <qw qx qy qz>"`. Each mount attaches the model file's world
//! body contents, names prefixed with `<prefix>`, at a frame with that pose inside the parent body.
//! This is how the hand sits in the last link of an arm that is itself attached, which plain MJCF
//! cannot express. A model without mounts loads exactly as MuJoCo alone would load it.

use std::path::{Path, PathBuf};

use mujoco_rs::prelude::*;

use crate::error::{SimError, SimResult};
use crate::physics::{Physics, PhysicsSettings};

/// The custom-text name prefix that declares a mount.
pub const MOUNT_PREFIX: &str = "hrigym:mount:";

/// One parsed mount declaration.
#[derive(Debug, Clone, PartialEq)]
pub struct Mount {
    /// Name prefix given to every element of the mounted model.
    pub prefix: String,
    /// Model file, resolved against the scene file's folder.
    pub file: PathBuf,
    /// Body of the scene that receives the model.
    pub parent: String,
    /// Position of the mount frame in the parent body.
    pub pos: [f64; 3],
    /// Orientation (w, x, y, z) of the mount frame in the parent body.
    pub quat: [f64; 4],
}

impl Mount {
    /// Parses the data string of a `hrigym:mount:<prefix>` text element.
    pub fn parse(scene: &Path, name: &str, data: &str) -> SimResult<Self> {
        let err = |message: String| SimError::Mount {
            path: scene.to_path_buf(),
            name: name.to_string(),
            message,
        };
        let prefix = name.strip_prefix(MOUNT_PREFIX).unwrap_or(name).to_string();
        let fields: Vec<&str> = data.split_whitespace().collect();
        if fields.len() != 9 {
            return Err(err(format!(
                "expected 9 fields \"<file> <parent body> <x y z> <qw qx qy qz>\", got {}",
                fields.len()
            )));
        }
        let mut nums = [0.0; 7];
        for (i, f) in fields[2..].iter().enumerate() {
            nums[i] = f
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    err(format!(
                        "field {} is '{f}', expected a finite number",
                        i + 3
                    ))
                })?;
        }
        let quat = [nums[3], nums[4], nums[5], nums[6]];
        if quat.iter().map(|q| q * q).sum::<f64>() < 1e-12 {
            return Err(err("the quaternion is zero".into()));
        }
        let dir = scene.parent().unwrap_or(Path::new("."));
        Ok(Self {
            prefix,
            file: dir.join(fields[0]),
            parent: fields[1].to_string(),
            pos: [nums[0], nums[1], nums[2]],
            quat,
        })
    }
}

fn load_error(path: &Path, message: impl Into<String>) -> SimError {
    SimError::Load {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

fn read_spec(path: &Path) -> SimResult<MjSpec> {
    // MuJoCo only logs when it cannot open a file; check first for a clear message.
    std::fs::metadata(path).map_err(|e| load_error(path, e.to_string()))?;
    MjSpec::from_xml(path).map_err(|e| load_error(path, e.to_string()))
}

fn mounts_in(path: &Path, spec: &MjSpec) -> SimResult<Vec<Mount>> {
    spec.text_iter()
        .filter(|t| t.name().starts_with(MOUNT_PREFIX))
        .map(|t| Mount::parse(path, t.name(), t.data()))
        .collect()
}

/// Loads and compiles an MJCF file, performing its mounts, with the scene's own physics.
pub fn load_model(path: impl AsRef<Path>) -> SimResult<MjModel> {
    load_model_with(path, Physics::Default)
}

/// Loads and compiles an MJCF file, performing its mounts, then applying a physics preset.
pub fn load_model_with(path: impl AsRef<Path>, physics: Physics) -> SimResult<MjModel> {
    load_model_settings(path, &physics.settings())
}

/// Loads and compiles an MJCF file, performing its mounts, then applying physics settings
/// (benchmarks compare single levers this way; tasks name a [`Physics`] preset).
pub fn load_model_settings(
    path: impl AsRef<Path>,
    physics: &PhysicsSettings,
) -> SimResult<MjModel> {
    let path = path.as_ref();
    if physics.step_multiple == 0 {
        return Err(SimError::BadInput {
            what: "physics step_multiple",
            message: "0: expected at least 1".into(),
        });
    }
    let mut spec = read_spec(path)?;
    let mounts = mounts_in(path, &spec)?;
    for mount in &mounts {
        let mut child = read_spec(&mount.file)?;
        let parent = spec
            .body_mut(&mount.parent)
            .ok_or_else(|| SimError::Mount {
                path: path.to_path_buf(),
                name: format!("{MOUNT_PREFIX}{}", mount.prefix),
                message: format!("parent body '{}' does not exist", mount.parent),
            })?;
        let frame = parent.add_frame().with_pos(mount.pos).with_quat(mount.quat);
        frame
            .attach_by_deep_copy(&mut child, &mount.prefix, "")
            .map_err(|e| SimError::Mount {
                path: path.to_path_buf(),
                name: format!("{MOUNT_PREFIX}{}", mount.prefix),
                message: format!("attaching '{}' failed: {e}", mount.file.display()),
            })?;
    }
    physics.apply(&mut spec);
    spec.compile().map_err(|e| load_error(path, e.to_string()))
}
