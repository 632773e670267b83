//! `hrigym bench`: speed against a baseline measured in the same invocation.
//!
//! `physics`: steps/s of the composed scene from Rust against MuJoCo's Python `mj_step` loop on the
//! same compiled model (written to an MJB file, so both load exactly the same model), after the
//! same keyframe reset. `render`: frames/s (a physics step, scene update and a 640x480 RGB read
//! back per frame) against MuJoCo's Python `Renderer`. Medians over repeats, and their ratio.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, bail};
use hrigym_sim::World;
use hrigym_sim::handles::SceneHandles;
use hrigym_sim::render::{RenderOptions, Renderer};
use hrigym_sim::scene::load_model;

/// Arguments of `hrigym bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// What to measure.
    #[arg(value_enum)]
    pub what: BenchKind,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Scene file.
    #[arg(long, default_value = hrigym_sim::DEFAULT_SCENE)]
    pub scene: PathBuf,
    /// Steps (physics) or frames (render) per repeat.
    #[arg(long)]
    pub steps: Option<usize>,
    /// Repeats; the median is reported.
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
    /// Python interpreter with mujoco==3.17.0 (default: the project's .venv).
    #[arg(long)]
    pub python: Option<PathBuf>,
}

/// Benchmarks.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum BenchKind {
    /// Physics steps per second, Rust against Python.
    Physics,
    /// Rendered frames per second at 640x480, Rust against Python.
    Render,
    /// Generating and preprocessing the study-sized grasp dataset (720 movements).
    Human,
    /// Prediction baselines: particle filter (3000 particles) per trajectory, update latency of all.
    Predictors,
    /// Share of an env step spent in its own physics steps; VecEnv throughput at 1 and 2 threads.
    Env,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn project_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn python_baseline(
    python: &Path,
    mjb: &Path,
    mode: &str,
    steps: usize,
    repeats: usize,
) -> anyhow::Result<f64> {
    let script = project_root().join("scripts/bench_mujoco.py");
    let out = Command::new(python)
        .arg(&script)
        .args(["--model"])
        .arg(mjb)
        .args([
            "--mode",
            mode,
            "--steps",
            &steps.to_string(),
            "--repeats",
            &repeats.to_string(),
        ])
        .output()
        .with_context(|| {
            format!(
                "cannot run the Python baseline with '{}' (run scripts/setup.sh)",
                python.display()
            )
        })?;
    if !out.status.success() {
        bail!(
            "the Python baseline failed: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).context("the Python baseline printed no JSON")?;
    v["median_per_s"]
        .as_f64()
        .context("the Python baseline's JSON has no median_per_s")
}

/// `bench human`: wall time of `data generate` and `data preprocess` at the study's size.
fn bench_human(args: &BenchArgs) -> anyhow::Result<()> {
    use hrigym_agents::grasp_data::{PreprocessConfig, preprocess_dir};
    use hrigym_sim::human::dataset::{DatasetConfig, generate};
    let cfg = DatasetConfig {
        scene: args.scene.clone(),
        ..Default::default()
    };
    let (mut gen_s, mut pre_s) = (Vec::new(), Vec::new());
    let mut last = None;
    for r in 0..args.repeats {
        let tmp = tempfile::tempdir()?;
        let raw = tmp.path().join(format!("raw{r}"));
        let t0 = Instant::now();
        let s = generate(&cfg, &raw)?;
        gen_s.push(t0.elapsed().as_secs_f64());
        let t1 = Instant::now();
        let p = preprocess_dir(&raw, &tmp.path().join("pre"), &PreprocessConfig::default())?;
        pre_s.push(t1.elapsed().as_secs_f64());
        last = Some((s.movements, s.frames, p.kept));
    }
    let (movements, frames, kept) = last.expect("at least one repeat");
    let (g, p) = (median(gen_s.clone()), median(pre_s.clone()));
    if args.json {
        println!(
            "{}",
            serde_json::json!({
                "bench": "human", "repeats": args.repeats, "movements": movements, "frames": frames,
                "kept_after_preprocessing": kept, "threads": rayon_threads(),
                "generate_median_s": g, "generate_all_s": gen_s, "preprocess_median_s": p, "preprocess_all_s": pre_s,
                "generate_ms_per_movement": 1e3 * g / movements as f64,
            })
        );
    } else {
        println!(
            "bench human ({} repeats, medians; {movements} movements, {frames} frames)",
            args.repeats
        );
        println!(
            "  generate    {g:>8.3} s  ({:.3} ms a movement)",
            1e3 * g / movements as f64
        );
        println!("  preprocess  {p:>8.3} s  ({kept} trajectories kept)");
    }
    Ok(())
}

/// `bench predictors`: wall time per walking trajectory of the 3000-particle filter (the seed's
/// MATLAB/Python took 12-20 s) and the per-update latency of every baseline.
fn bench_predictors(args: &BenchArgs) -> anyhow::Result<()> {
    use hrigym_agents::eval::data::load_walk;
    use hrigym_agents::eval::evaluate;
    use hrigym_agents::predict::Predictor;
    use hrigym_agents::predict::particle::{ParticleConfig, ParticleFilter};
    use hrigym_sim::human::dataset::{DatasetConfig, DatasetKind, generate};
    let tmp = tempfile::tempdir()?;
    let dir = tmp.path().join("walk");
    generate(
        &DatasetConfig {
            kind: DatasetKind::Walk,
            participants: 14,
            per_goal: 2,
            ..Default::default()
        },
        &dir,
    )?;
    let split = load_walk(&dir)?;
    let (trials, goals) = (&split.eval, &split.goals);
    let run = crate::eval_cmd::EvalRun::for_task(crate::eval_cmd::Task::Walk, 0);
    let mut pf = ParticleFilter::new(
        2,
        ParticleConfig {
            particles: 3000,
            ..run.particle.clone()
        },
    );
    let mut per_traj = Vec::new();
    for _ in 0..args.repeats {
        for t in trials {
            let t0 = Instant::now();
            pf.reset();
            for (time, z) in &t.samples {
                pf.observe(*time, z)?;
                std::hint::black_box(pf.predict(goals));
            }
            per_traj.push(t0.elapsed().as_secs_f64() * 1e3);
        }
    }
    let samples =
        trials.iter().map(|t| t.samples.len()).sum::<usize>() as f64 / trials.len() as f64;
    let pf_ms = median(per_traj.clone());
    let latencies: Vec<(String, [f64; 3])> = run
        .predictors(2, &split.train)?
        .iter_mut()
        .map(|p| {
            let r = evaluate(p.as_mut(), trials, goals, &run.eval);
            (r.method, r.latency_us)
        })
        .collect();
    if args.json {
        let lat: serde_json::Map<String, serde_json::Value> = latencies
            .iter()
            .map(|(m, l)| {
                (
                    m.clone(),
                    serde_json::json!({"mean_us": l[0], "p95_us": l[1], "max_us": l[2]}),
                )
            })
            .collect();
        println!(
            "{}",
            serde_json::json!({"bench": "predictors", "trajectories": trials.len(), "repeats": args.repeats,
            "samples_per_trajectory": samples, "particle3000_ms_per_trajectory_median": pf_ms, "latency": lat})
        );
    } else {
        println!(
            "bench predictors ({} walking trajectories x {} repeats, {samples:.0} samples each)",
            trials.len(),
            args.repeats
        );
        println!(
            "  particle filter, 3000 particles: {pf_ms:.2} ms a trajectory (median; observe + predict every sample)"
        );
        for (m, l) in &latencies {
            println!(
                "  {m:<10} update latency mean {:.1} us, p95 {:.1} us, max {:.1} us",
                l[0], l[1], l[2]
            );
        }
    }
    Ok(())
}

/// `bench env`: the share of an env step spent in physics, and VecEnv throughput.
fn bench_env(args: &BenchArgs) -> anyhow::Result<()> {
    use hrigym_sim::env::{Env, EnvConfig};
    use hrigym_sim::task::handover::HandoverConfig;
    use hrigym_sim::vec_env::VecEnv;
    let model = Arc::new(load_model(&args.scene)?);
    let handles = Arc::new(SceneHandles::resolve(&model)?);
    let cfg = EnvConfig::default();
    let steps = args.steps.unwrap_or(400);
    let task = "handover-h2r";
    let zero = vec![0.0; 7];
    // Env steps (resets excluded), the physics inside them (the env's own MuJoCo steps on its own
    // workload: the human moving, the hand servoing), and for reference raw mj_steps from reset.
    let mut raw_s = Vec::new();
    let mut env_s = Vec::new();
    let mut inner_s = Vec::new();
    let make_env = || {
        Env::new(
            model.clone(),
            handles.clone(),
            task,
            HandoverConfig::default(),
            cfg.clone(),
        )
    };
    for r in 0..args.repeats {
        let mut env = make_env()?;
        env.reset(Some(r as u64))?;
        let (mut total, physics0) = (0.0, env.physics_seconds());
        for _ in 0..steps {
            let t0 = Instant::now();
            let s = env.step(&zero)?;
            total += t0.elapsed().as_secs_f64();
            if s.terminated || s.truncated {
                env.reset(None)?;
            }
        }
        env_s.push(total / steps as f64);
        inner_s.push((env.physics_seconds() - physics0) / steps as f64);
        env.reset(Some(r as u64))?;
        let world = env.world_mut();
        let t0 = Instant::now();
        for _ in 0..steps * cfg.frame_skip {
            world.data_mut().step();
        }
        raw_s.push(t0.elapsed().as_secs_f64() / steps as f64);
    }
    let inner_t = median(inner_s);
    let (env_t, raw_t) = (median(env_s), median(raw_s));
    // VecEnv throughput on the same workload as its baseline: every env of the batch runs the
    // same `steps` steps from the same kind of seeded start as a single env run just before it,
    // in the same repeat; the ratio is taken per repeat and its median reported.
    let n_envs = 8;
    let single = 1.0 / env_t;
    let mut vec_rates = Vec::new();
    for threads in [1usize, 2] {
        let (mut rates, mut ratios) = (Vec::new(), Vec::new());
        for r in 0..args.repeats {
            let seed = 1000 * r as u64;
            let mut env = make_env()?;
            env.reset(Some(seed))?;
            let t0 = Instant::now();
            for _ in 0..steps {
                if env.step(&zero).map(|s| s.terminated || s.truncated)? {
                    env.reset(None)?;
                }
            }
            let base = steps as f64 / t0.elapsed().as_secs_f64();
            let mut v = VecEnv::new(
                model.clone(),
                handles.clone(),
                task,
                &HandoverConfig::default().into(),
                &cfg,
                n_envs,
                threads,
            )?;
            v.reset(seed)?;
            let actions = vec![0.0; 7 * n_envs];
            let t0 = Instant::now();
            for _ in 0..steps {
                v.step(&actions)?;
            }
            let rate = (steps * n_envs) as f64 / t0.elapsed().as_secs_f64();
            rates.push(rate);
            ratios.push(rate / base);
        }
        vec_rates.push((threads, median(rates), median(ratios)));
    }
    // Telemanipulation start-up: the retargeting table every telemanip env builds.
    let mut build_s = Vec::new();
    let mut residual = 0.0;
    for _ in 0..args.repeats {
        let mut scratch = hrigym_sim::World::with_handles(model.clone(), handles.clone());
        let t0 = Instant::now();
        let r = hrigym_sim::task::telemanip::grasp::HandRetarget::build(
            &mut scratch,
            &Default::default(),
            0.01,
        )?;
        build_s.push(t0.elapsed().as_secs_f64());
        residual = r.residual;
    }
    let build_t = median(build_s);
    let share = inner_t / env_t;
    if args.json {
        println!(
            "{}",
            serde_json::json!({"bench": "env", "task": task, "frame_skip": cfg.frame_skip, "env_step_s": env_t, "raw_physics_s": raw_t,
                "physics_in_env_s": inner_t, "physics_share": share, "single_env_steps_per_s": single,
                "vec_env": vec_rates.iter().map(|(t, r, q)| serde_json::json!({"threads": t, "envs": n_envs, "env_steps_per_s": r, "ratio_to_single": q})).collect::<Vec<_>>(),
                "telemanip_retarget_build_s": build_t, "telemanip_retarget_residual_m": residual})
        );
    } else {
        println!(
            "bench env ({task}, frame_skip {}, {} repeats x {steps} steps, medians)",
            cfg.frame_skip, args.repeats
        );
        println!("  env step       {:>9.1} us", env_t * 1e6);
        println!(
            "  physics in it  {:>9.1} us  (its {} mj_steps)",
            inner_t * 1e6,
            cfg.frame_skip
        );
        println!("  physics share  {:>9.1} %", 100.0 * share);
        println!(
            "  raw mj_steps   {:>9.1} us  ({} from a reset, for reference)",
            raw_t * 1e6,
            cfg.frame_skip
        );
        println!("  single env     {single:>9.0} env-steps/s");
        for (t, r, q) in &vec_rates {
            println!(
                "  VecEnv x{n_envs}, {t} thread(s): {r:>7.0} env-steps/s ({q:.2}x a single env on the same steps, median of per-repeat ratios)"
            );
        }
        println!(
            "  telemanip retargeting table: built in {:.1} ms, fingertips within {:.2} mm of their contacts",
            build_t * 1e3,
            residual * 1e3
        );
    }
    Ok(())
}

fn rayon_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// Runs the command.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.repeats > 0, "--repeats must be at least 1");
    match args.what {
        BenchKind::Human => bench_human(args),
        BenchKind::Predictors => bench_predictors(args),
        BenchKind::Env => bench_env(args),
        BenchKind::Physics => bench_against_python(args, false),
        BenchKind::Render => bench_against_python(args, true),
    }
}

/// `physics` and `render`: Rust against MuJoCo's Python bindings on the same MJB.
fn bench_against_python(args: &BenchArgs, render: bool) -> anyhow::Result<()> {
    let python = args
        .python
        .clone()
        .unwrap_or_else(|| project_root().join(".venv/bin/python"));
    let options = RenderOptions::default();
    let mut model = load_model(&args.scene)?;
    options.apply_to_model(&mut model);
    let tmp = tempfile::Builder::new()
        .prefix("hrigym-bench")
        .suffix(".mjb")
        .tempfile()?;
    model
        .save_to_file(tmp.path())
        .map_err(|e| anyhow::anyhow!("saving the MJB: {e}"))?;
    let model = Arc::new(model);
    let handles = Arc::new(SceneHandles::resolve(&model)?);
    let mut world = World::with_handles(model.clone(), handles);
    let reset = |world: &mut World| -> anyhow::Result<()> {
        if world.keyframe_names().iter().any(|k| k == "arm/home") {
            world.reset_keyframe("arm/home")?;
        }
        Ok(())
    };
    reset(&mut world)?;
    let (label, unit, steps, rust_rates) = if !render {
        let steps = args.steps.unwrap_or(5000);
        world.step_n(200)?;
        let mut rates = Vec::new();
        for _ in 0..args.repeats {
            let t0 = Instant::now();
            world.step_n(steps)?;
            rates.push(steps as f64 / t0.elapsed().as_secs_f64());
        }
        ("physics", "steps/s", steps, rates)
    } else {
        let steps = args.steps.unwrap_or(60);
        let mut renderer = Renderer::new(&model, &options)?;
        renderer.render(world.data_mut())?;
        let mut rates = Vec::new();
        for _ in 0..args.repeats {
            let t0 = Instant::now();
            for _ in 0..steps {
                world.step()?;
                renderer.render(world.data_mut())?;
            }
            rates.push(steps as f64 / t0.elapsed().as_secs_f64());
        }
        ("render", "frames/s", steps, rates)
    };
    let rust = median(rust_rates.clone());
    let py = python_baseline(&python, tmp.path(), label, steps, args.repeats)?;
    let ratio = rust / py;
    if args.json {
        let v = serde_json::json!({
            "bench": label, "unit": unit, "steps_per_repeat": steps, "repeats": args.repeats,
            "scene": args.scene, "nq": model.ffi().nq, "nv": model.ffi().nv,
            "rust_median": rust, "rust_all": rust_rates, "python_median": py, "ratio_rust_over_python": ratio,
        });
        println!("{v}");
    } else {
        println!(
            "bench {label} ({} repeats x {steps}, medians; nq {}, nv {})",
            args.repeats,
            model.ffi().nq,
            model.ffi().nv
        );
        println!("  rust   {rust:>12.1} {unit}");
        println!("  python {py:>12.1} {unit}  (mujoco Python bindings, same MJB)");
        println!("  ratio  {ratio:>12.3}  (rust / python)");
    }
    Ok(())
}
