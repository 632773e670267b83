//! `bench physics-levers`: the cost of a simulated second under each physics lever, per task.
//!
//! Contract: for each task (handover-h2r, handover-r2h, telemanip) and each variant of
//! [`PhysicsSettings`] (the scene as written; sleep; collision filtering; both; a 4 ms step;
//! all three, the `fast` preset; and two solver settings no preset takes), runs the task's oracle over episodes of seeds 0..`--steps`
//! (default 10) through the library's episode runner and measures the env's own physics time
//! (the wall time of its `mj_step`s) per simulated second, and the contacts (also by pair of
//! parts: robot hand, arm, human, cube, dial, table) and constraint rows after each env step. A repeat runs every variant once, in turn, so drifts of a shared
//! machine fall on all of them; the speed-up of a variant is the median over `--repeats` of
//! the scene-as-written's cost over the variant's, taken per repeat.

use std::collections::BTreeMap;
use std::sync::Arc;

use hrigym_agents::drivers::make_driver_with;
use hrigym_sim::World;
use hrigym_sim::env::{Env, EnvConfig, Step, TaskConfig};
use hrigym_sim::handles::SceneHandles;
use hrigym_sim::mujoco_rs::prelude::*;
use hrigym_sim::overlay::Overlay;
use hrigym_sim::physics::{Physics, PhysicsSettings};
use hrigym_sim::rollout::{EpisodeHook, run_episode};
use hrigym_sim::scene::load_model_settings;

use super::{BenchArgs, median};

/// A solver setting no preset changes, measured on the scene as written.
type Tweak = fn(&mut MjOption);

/// The variants measured, with their names: the presets' levers, and solver settings that no
/// preset takes (the solver needs 4-5 iterations a step, far below its cap of 100, so its
/// iteration limits do not bind).
fn variants() -> Vec<(&'static str, PhysicsSettings, Option<Tweak>)> {
    let written = PhysicsSettings::default();
    let levers = vec![
        ("as written (default)", written),
        (
            "sleep",
            PhysicsSettings {
                sleep: true,
                ..written
            },
        ),
        (
            "filter",
            PhysicsSettings {
                filter_collisions: true,
                ..written
            },
        ),
        ("sleep + filter (filtered)", Physics::Filtered.settings()),
        (
            "4 ms step",
            PhysicsSettings {
                step_multiple: 2,
                ..written
            },
        ),
        ("fast", Physics::Fast.settings()),
    ];
    let mut out: Vec<_> = levers.into_iter().map(|(n, s)| (n, s, None)).collect();
    out.push((
        "solver tolerance 1e-6",
        written,
        Some((|o: &mut MjOption| o.tolerance = 1e-6) as Tweak),
    ));
    out.push((
        "no warm start",
        written,
        Some(|o: &mut MjOption| o.disableflags |= MjtDisableBit::mjDSBL_WARMSTART as i32),
    ));
    out
}

/// The part of the scene a geom belongs to: the scene's handles say robot, human, cube and dial
/// (the robot split into the mounted hand, prefix `hand/`, and the arm).
fn part(world: &World, geom: usize) -> &'static str {
    let h = world.handles();
    if h.is_robot[geom] {
        let model = world.model();
        let body = model.geom_bodyid()[geom] as usize;
        let name = model.id_to_name(MjtObjBase::mjOBJ_BODY, body).unwrap_or("");
        if name.starts_with("hand/") {
            "robot hand"
        } else {
            "arm"
        }
    } else if h.is_human[geom] {
        "human"
    } else if h.cubes.iter().any(|c| c.geom == geom) {
        "cube"
    } else if h.dial.geom == geom {
        "dial"
    } else {
        "table, floor"
    }
}

/// Contacts and constraint rows summed after each env step, and contacts by pair of parts.
#[derive(Debug, Default)]
struct Counts {
    env_steps: f64,
    contacts: f64,
    rows: f64,
    pairs: BTreeMap<String, f64>,
}

impl EpisodeHook for Counts {
    fn on_step(&mut self, env: &mut Env, _s: &Step, _o: &Overlay) -> hrigym_sim::SimResult<()> {
        let world = env.world();
        let ffi = world.data().ffi();
        self.env_steps += 1.0;
        self.contacts += f64::from(ffi.ncon);
        self.rows += f64::from(ffi.nefc);
        for (a, b) in world.contact_pairs() {
            let (mut pa, mut pb) = (part(world, a), part(world, b));
            if pa > pb {
                std::mem::swap(&mut pa, &mut pb);
            }
            *self.pairs.entry(format!("{pa} - {pb}")).or_default() += 1.0;
        }
        Ok(())
    }
}

/// One variant's totals over one repeat's episodes of one task.
#[derive(Debug, Default)]
struct Run {
    physics_s: f64,
    sim_s: f64,
    counts: Counts,
    successes: usize,
}

fn run(env: &mut Env, episodes: u64) -> anyhow::Result<Run> {
    let mut driver = make_driver_with("oracle", env, None)?;
    let mut r = Run::default();
    for seed in 0..episodes {
        let p0 = env.physics_seconds();
        let end = run_episode(env, &mut driver, seed, &mut r.counts)?;
        r.physics_s += env.physics_seconds() - p0;
        r.sim_s += env.world().time();
        r.successes += usize::from(end.metrics.success);
    }
    Ok(r)
}

/// Runs the bench; see the module docs.
pub fn bench_levers(args: &BenchArgs) -> anyhow::Result<()> {
    let episodes = args.steps.unwrap_or(10) as u64;
    let variants = variants();
    let mut rows = Vec::new();
    // One compiled model per variant, shared by the three tasks' envs.
    let models = variants
        .iter()
        .map(|(_, s, tweak)| {
            let mut model = load_model_settings(&args.scene, s)?;
            if let Some(t) = tweak {
                // SAFETY: a plain option field written before any data exists for the model.
                t(&mut unsafe { model.ffi_mut() }.opt);
            }
            let model = Arc::new(model);
            let handles = Arc::new(SceneHandles::resolve(&model)?);
            Ok((model, handles))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    for task in ["handover-h2r", "handover-r2h", "telemanip"] {
        let mut envs = models
            .iter()
            .map(|(model, handles)| {
                Ok(Env::with_loaded_physics(
                    model.clone(),
                    handles.clone(),
                    task,
                    TaskConfig::default_for(task)?,
                    EnvConfig::default(),
                )?)
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let mut runs: Vec<Vec<Run>> = (0..variants.len()).map(|_| Vec::new()).collect();
        for _ in 0..args.repeats {
            for (v, env) in envs.iter_mut().enumerate() {
                runs[v].push(run(env, episodes)?);
            }
        }
        let cost = |r: &Run| r.physics_s / r.sim_s;
        for (v, (name, _, _)) in variants.iter().enumerate() {
            let speedup = median(
                runs[0]
                    .iter()
                    .zip(&runs[v])
                    .map(|(a, b)| cost(a) / cost(b))
                    .collect(),
            );
            let last = runs[v].last().expect("at least one repeat");
            rows.push(serde_json::json!({
                "task": task,
                "variant": name,
                "episodes": episodes,
                "physics_s_per_sim_s": median(runs[v].iter().map(cost).collect()),
                "speedup": speedup,
                "contacts_per_env_step": last.counts.contacts / last.counts.env_steps,
                "constraint_rows_per_env_step": last.counts.rows / last.counts.env_steps,
                "oracle_successes": last.successes,
                "contacts_by_pair_per_env_step": last.counts.pairs.iter()
                    .map(|(k, n)| (k.clone(), serde_json::json!(n / last.counts.env_steps)))
                    .collect::<serde_json::Map<_, _>>(),
            }));
        }
    }
    if args.json {
        println!(
            "{}",
            serde_json::json!({"bench": "physics-levers", "repeats": args.repeats, "rows": rows})
        );
        return Ok(());
    }
    println!(
        "bench physics-levers (oracle, {episodes} episodes a task and variant, median of {} repeats)",
        args.repeats
    );
    println!(
        "  {:<14} {:<26} {:>16} {:>9} {:>9} {:>6} {:>9}",
        "task", "variant", "physics s/sim s", "speed-up", "contacts", "rows", "successes"
    );
    for r in &rows {
        println!(
            "  {:<14} {:<26} {:>16.4} {:>8.2}x {:>9.1} {:>6.1} {:>6}/{}",
            r["task"].as_str().unwrap_or(""),
            r["variant"].as_str().unwrap_or(""),
            r["physics_s_per_sim_s"].as_f64().unwrap_or(0.0),
            r["speedup"].as_f64().unwrap_or(0.0),
            r["contacts_per_env_step"].as_f64().unwrap_or(0.0),
            r["constraint_rows_per_env_step"].as_f64().unwrap_or(0.0),
            r["oracle_successes"].as_u64().unwrap_or(0),
            episodes,
        );
    }
    println!("  contacts per env step by pair of parts (as written -> filtered):");
    for task in ["handover-h2r", "handover-r2h", "telemanip"] {
        let of = |variant: &str| {
            rows.iter()
                .find(|r| r["task"] == task && r["variant"] == variant)
                .map(|r| r["contacts_by_pair_per_env_step"].clone())
                .unwrap_or_default()
        };
        let (a, b) = (of("as written (default)"), of("sleep + filter (filtered)"));
        let mut line = format!("    {task}:");
        for (k, v) in a.as_object().into_iter().flatten() {
            let after = b[k].as_f64().unwrap_or(0.0);
            line.push_str(&format!(
                " {k} {:.1} -> {after:.1};",
                v.as_f64().unwrap_or(0.0)
            ));
        }
        println!("{line}");
    }
    Ok(())
}
