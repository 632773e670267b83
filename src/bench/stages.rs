//! `bench stages`: where a physics step's time goes, per task under its oracle.
//!
//! Contract: installs MuJoCo's timer callback (`mjcb_time`, process-wide: MuJoCo times its
//! stages only with one installed, which is why this is a bench of its own and not part of the
//! other benches' timings), runs `--repeats` oracle episodes of each task (seeds 0..) through the
//! library's episode runner and reports, per `mj_step`, the mean seconds of each of MuJoCo's
//! stage timers (step, forward, position, velocity, actuation, constraint, advance, and inside
//! position: kinematics, inertia, collision with its broad and narrow phases, make, project),
//! and the mean contacts, constraint rows and solver iterations (over all islands) after each
//! environment step. Stage shares are of the `step` timer.

use std::sync::{Arc, OnceLock};
use std::time::Instant;

use hrigym_agents::drivers::make_driver_with;
use hrigym_sim::env::{Env, EnvConfig, Step, TaskConfig};
use hrigym_sim::handles::SceneHandles;
use hrigym_sim::mujoco_rs::mujoco_c::{mjcb_time, mjtTimer};
use hrigym_sim::overlay::Overlay;
use hrigym_sim::rollout::{EpisodeHook, run_episode};
use hrigym_sim::scene::load_model;

use super::BenchArgs;

/// The stage timers reported, with their names.
const STAGES: [(mjtTimer, &str); 15] = [
    (mjtTimer::mjTIMER_STEP, "step"),
    (mjtTimer::mjTIMER_FORWARD, "forward"),
    (mjtTimer::mjTIMER_INVERSE, "inverse"),
    (mjtTimer::mjTIMER_POSITION, "position"),
    (mjtTimer::mjTIMER_VELOCITY, "velocity"),
    (mjtTimer::mjTIMER_ACTUATION, "actuation"),
    (mjtTimer::mjTIMER_CONSTRAINT, "constraint"),
    (mjtTimer::mjTIMER_ADVANCE, "advance"),
    (mjtTimer::mjTIMER_POS_KINEMATICS, "pos_kinematics"),
    (mjtTimer::mjTIMER_POS_INERTIA, "pos_inertia"),
    (mjtTimer::mjTIMER_POS_COLLISION, "pos_collision"),
    (mjtTimer::mjTIMER_POS_MAKE, "pos_make"),
    (mjtTimer::mjTIMER_POS_PROJECT, "pos_project"),
    (mjtTimer::mjTIMER_COL_BROAD, "col_broad"),
    (mjtTimer::mjTIMER_COL_NARROW, "col_narrow"),
];

static EPOCH: OnceLock<Instant> = OnceLock::new();

/// Seconds since the first call: MuJoCo's clock.
unsafe extern "C" fn now() -> f64 {
    EPOCH.get_or_init(Instant::now).elapsed().as_secs_f64()
}

/// Installs [`now`] as MuJoCo's timer.
fn install_timer() {
    EPOCH.get_or_init(Instant::now);
    // SAFETY: a plain function pointer store into MuJoCo's global callback, done before any
    // simulation of this process runs; `now` is thread-safe (a OnceLock and a clock read).
    unsafe { mjcb_time = Some(now) };
}

/// Sums over one task's episodes.
#[derive(Debug, Default)]
struct Totals {
    /// Seconds per stage (the timers' durations, summed over episodes).
    seconds: [f64; STAGES.len()],
    /// `mj_step` calls (the step timer's count).
    mj_steps: f64,
    env_steps: f64,
    contacts: f64,
    rows: f64,
    iterations: f64,
}

/// Reads the timers after every env step (they restart at each reset).
struct StageHook<'a> {
    totals: &'a mut Totals,
    last: [(f64, i32); STAGES.len()],
}

impl StageHook<'_> {
    fn read(env: &Env) -> [(f64, i32); STAGES.len()] {
        let timer = env.world().data().timer();
        STAGES.map(|(t, _)| (timer[t as usize].duration, timer[t as usize].number))
    }
}

impl EpisodeHook for StageHook<'_> {
    fn on_reset(&mut self, env: &mut Env, _obs: &[f64], _o: &Overlay) -> hrigym_sim::SimResult<()> {
        self.last = Self::read(env);
        Ok(())
    }

    fn on_step(&mut self, env: &mut Env, _s: &Step, _o: &Overlay) -> hrigym_sim::SimResult<()> {
        let now = Self::read(env);
        for (k, ((d1, n1), (d0, n0))) in now.iter().zip(&self.last).enumerate() {
            self.totals.seconds[k] += d1 - d0;
            if k == 0 {
                self.totals.mj_steps += f64::from(n1 - n0);
            }
        }
        self.last = now;
        let data = env.world().data();
        let ffi = data.ffi();
        self.totals.env_steps += 1.0;
        self.totals.contacts += f64::from(ffi.ncon);
        self.totals.rows += f64::from(ffi.nefc);
        let islands = (ffi.nisland.max(1) as usize).min(ffi.solver_niter.len());
        self.totals.iterations += ffi.solver_niter[..islands]
            .iter()
            .map(|&n| f64::from(n))
            .sum::<f64>();
        Ok(())
    }
}

/// Runs the bench; see the module docs.
pub fn bench_stages(args: &BenchArgs) -> anyhow::Result<()> {
    install_timer();
    let model = Arc::new(load_model(&args.scene)?);
    let handles = Arc::new(SceneHandles::resolve(&model)?);
    let mut rows = Vec::new();
    for task in ["handover-h2r", "handover-r2h", "telemanip"] {
        let mut env = Env::new(
            model.clone(),
            handles.clone(),
            task,
            TaskConfig::default_for(task)?,
            EnvConfig::default(),
        )?;
        let mut driver = make_driver_with("oracle", &env, None)?;
        let mut totals = Totals::default();
        for seed in 0..args.repeats as u64 {
            let mut hook = StageHook {
                totals: &mut totals,
                last: [(0.0, 0); STAGES.len()],
            };
            run_episode(&mut env, &mut driver, seed, &mut hook)?;
        }
        anyhow::ensure!(
            totals.mj_steps > 0.0 && totals.seconds[0] > 0.0,
            "{task}: MuJoCo's timers recorded no step (is the timer callback installed?)"
        );
        let per_step: Vec<(&str, f64)> = STAGES
            .iter()
            .zip(&totals.seconds)
            .map(|((_, name), s)| (*name, s / totals.mj_steps))
            .collect();
        rows.push(serde_json::json!({
            "task": task,
            "episodes": args.repeats,
            "mj_steps": totals.mj_steps,
            "seconds_per_mj_step": per_step.iter().map(|(n, s)| (n.to_string(), serde_json::json!(s))).collect::<serde_json::Map<_, _>>(),
            "share_of_step": per_step.iter().map(|(n, s)| (n.to_string(), serde_json::json!(s / per_step[0].1))).collect::<serde_json::Map<_, _>>(),
            "contacts_per_env_step": totals.contacts / totals.env_steps,
            "constraint_rows_per_env_step": totals.rows / totals.env_steps,
            "solver_iterations_per_env_step": totals.iterations / totals.env_steps,
        }));
    }
    if args.json {
        println!("{}", serde_json::json!({"bench": "stages", "tasks": rows}));
        return Ok(());
    }
    println!(
        "bench stages (oracle, {} episode(s) a task; MuJoCo's timers per mj_step, share of its step)",
        args.repeats
    );
    for r in &rows {
        println!(
            "  {}: {:.0} mj_steps; {:.1} contacts, {:.1} constraint rows, {:.1} solver iterations per env step",
            r["task"].as_str().unwrap_or(""),
            r["mj_steps"].as_f64().unwrap_or(0.0),
            r["contacts_per_env_step"].as_f64().unwrap_or(0.0),
            r["constraint_rows_per_env_step"].as_f64().unwrap_or(0.0),
            r["solver_iterations_per_env_step"].as_f64().unwrap_or(0.0),
        );
        for (_, name) in STAGES {
            let s = r["seconds_per_mj_step"][name].as_f64().unwrap_or(0.0);
            let share = r["share_of_step"][name].as_f64().unwrap_or(0.0);
            println!(
                "    {name:<15} {:>8.1} us  {:>5.1} %",
                s * 1e6,
                100.0 * share
            );
        }
    }
    Ok(())
}
