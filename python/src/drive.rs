//! What drives an env from Python: the policies attached by key and the scripted controllers,
//! made on first use.

use std::collections::HashMap;

use crate::convert::to_py;
use hrigym_sim::env::Env;
use hrigym_sim::policy::Policy;
use hrigym_sim::registry::make_controller;
use hrigym_sim::task::controllers::Controller;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The policy attached under `key`, or an error listing the keys.
pub(crate) fn attached<'a>(
    map: &'a mut HashMap<String, Box<dyn Policy>>,
    key: &str,
) -> PyResult<&'a mut Box<dyn Policy>> {
    let keys = map.keys().cloned().collect::<Vec<_>>().join(", ");
    map.get_mut(key).ok_or_else(|| {
        PyValueError::new_err(format!(
            "no policy attached as '{key}' (attached: {}); call add_policy first",
            if keys.is_empty() { "none" } else { &keys }
        ))
    })
}

/// The action of scripted controller `name` (made into `cache` on first use) in `env`'s state.
pub(crate) fn scripted(
    cache: &mut HashMap<String, Box<dyn Controller>>,
    env: &Env,
    name: &str,
) -> PyResult<Vec<f64>> {
    if !cache.contains_key(name) {
        let c = make_controller(name, env.task()).map_err(to_py)?;
        cache.insert(name.to_string(), c);
    }
    let c = cache.get_mut(name).expect("inserted above");
    let mut out = vec![0.0; env.action_len()];
    let p = env.task().privileged(env.world());
    c.act(env.world(), &p, &mut out);
    Ok(out)
}
