//! Helpers shared by the sim crate's integration tests.

use std::path::PathBuf;
use std::sync::Arc;

use hrigym_sim::handles::SceneHandles;
use hrigym_sim::mujoco_rs::prelude::MjModel;
use hrigym_sim::scene::load_model;

/// The shipped scene's model and handles.
pub fn shared() -> (Arc<MjModel>, Arc<SceneHandles>) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/scene.xml");
    let model = Arc::new(load_model(path).unwrap());
    let handles = Arc::new(SceneHandles::resolve(&model).unwrap());
    (model, handles)
}
