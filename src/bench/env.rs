//! `bench env`: the share of an env step spent in physics, and VecEnv throughput.

use std::sync::Arc;
use std::time::Instant;

use hrigym_sim::handles::SceneHandles;
use hrigym_sim::scene::load_model;

use super::{BenchArgs, median};

/// `bench env`: the share of an env step spent in physics, and VecEnv throughput.
pub fn bench_env(args: &BenchArgs) -> anyhow::Result<()> {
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
