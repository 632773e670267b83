//! hrigym-sim: the MuJoCo world of hrigym.
//!
//! Layers (after dm_control): [`scene`] composes and compiles MJCF; [`world`] owns one model and
//! data with typed [`handles`] resolved once; [`divergence`] turns instability into error values;
//! [`render`] and [`video`] make headless images and MP4s; [`human`] is the synthetic human;
//! [`task`] holds the HRI tasks, [`env`](mod@env) runs one in a world and [`vec_env`] a batch on
//! threads; [`publish`] writes output folders atomically. Higher layers build on [`World`] and
//! never look names up per step.

pub mod check;
pub mod config_fuzz;
pub mod contact_sheet;
pub mod divergence;
pub mod env;
pub mod error;
pub mod handles;
pub mod human;
pub mod math;
pub mod overlay;
pub mod partial;
pub mod physics;
pub mod policy;
pub mod publish;
pub mod registry;
pub mod render;
pub mod render_thread;
pub mod rollout;
pub mod scene;
pub mod showcase;
pub mod summary;
pub mod task;
pub mod tiles;
pub mod vec_env;
pub mod video;
pub mod world;

pub use error::{SimError, SimResult};
pub use render::{RenderOptions, Renderer};
pub use world::World;

/// The scene file shipped with hrigym: the checkout's `assets/scene.xml`, as an absolute path
/// fixed at build time, so the command line finds it from any folder.
pub const DEFAULT_SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/scene.xml");

/// Re-export of the MuJoCo binding, for callers that need raw access.
pub use mujoco_rs;
