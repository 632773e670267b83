//! `bench ppo-sweep`: PPO's training rate against the vector env's size and threads, beside the
//! vector env's own rate in the same runs.
//!
//! Contract: for handover-r2h (the PPO benchmark's task, `default` physics), 1 and 2 threads and
//! 1, 2, 4, 8, 16 and 32 envs, a PPO learner of the default settings (SB3's update, 64-64
//! networks) with rollouts of 2048 env steps (`n_steps` = 2048 / envs) trains `--steps`
//! iterations (default 3) in process; the point's rates are its own [`Learner::perf`]: env
//! steps per second of rollouts and updates together, and of the vector env's steps alone.
//! A repeat measures every point once, in turn; medians over `--repeats` are reported.
//! `--plot PATH` writes both rates' curves as a PNG.

use hrigym_agents::rl::learner::{OnPolicyConfig, PpoLearner};
use hrigym_agents::run::Learner;

use super::sweep::{ENVS, plot_rates};
use super::{BenchArgs, median};

const THREADS: [usize; 2] = [1, 2];
const TASK: &str = "handover-r2h";
const ROLLOUT: usize = 2048;

/// One point's (training, envs) env-steps/s.
fn point(envs: usize, threads: usize, iterations: usize) -> anyhow::Result<(f64, f64)> {
    let cfg = OnPolicyConfig {
        task: Some(TASK.into()),
        n_envs: envs,
        threads,
        n_steps: ROLLOUT / envs,
        total_steps: ROLLOUT * iterations,
        eval_episodes: 1,
        ..Default::default()
    };
    let mut learner = PpoLearner::new(&cfg, 0)?;
    for it in 1..=iterations {
        learner.train_step(it)?;
    }
    let perf = learner.perf();
    let rate = |key: &str| {
        perf.iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| *v)
            .ok_or_else(|| anyhow::anyhow!("the learner reported no {key}"))
    };
    Ok((rate("perf/rate_training")?, rate("perf/rate_envs")?))
}

/// Runs the bench; see the module docs.
pub fn bench_ppo_sweep(args: &BenchArgs) -> anyhow::Result<()> {
    let iterations = args.steps.unwrap_or(3);
    let mut samples = vec![vec![(Vec::new(), Vec::new()); ENVS.len()]; THREADS.len()];
    for _ in 0..args.repeats {
        for (c, &threads) in THREADS.iter().enumerate() {
            for (k, &n) in ENVS.iter().enumerate() {
                let (training, envs) = point(n, threads, iterations)?;
                samples[c][k].0.push(training);
                samples[c][k].1.push(envs);
            }
        }
    }
    let medians: Vec<(Vec<f64>, Vec<f64>)> = samples
        .iter()
        .map(|curve| {
            (
                curve.iter().map(|s| median(s.0.clone())).collect(),
                curve.iter().map(|s| median(s.1.clone())).collect(),
            )
        })
        .collect();
    if let Some(path) = &args.plot {
        let mut curves = Vec::new();
        for (threads, (training, envs)) in THREADS.iter().zip(&medians) {
            curves.push((
                format!("PPO training, {threads} thread(s)"),
                training.clone(),
            ));
            curves.push((format!("its vector env, {threads} thread(s)"), envs.clone()));
        }
        plot_rates(
            path,
            &format!("PPO on {TASK}: env-steps/s of training and of its envs"),
            &curves,
        )?;
    }
    if args.json {
        let rows: Vec<_> = THREADS
            .iter()
            .zip(&medians)
            .map(|(t, (training, envs))| {
                serde_json::json!({"threads": t, "envs": ENVS,
                    "training_steps_per_s": training, "env_steps_per_s": envs})
            })
            .collect();
        println!(
            "{}",
            serde_json::json!({"bench": "ppo-sweep", "task": TASK, "iterations": iterations,
                "rollout": ROLLOUT, "repeats": args.repeats, "curves": rows})
        );
        return Ok(());
    }
    println!(
        "bench ppo-sweep ({TASK}, rollouts of {ROLLOUT} env steps, {iterations} iterations a point, median of {} repeats): env-steps/s of training / of its vector env (share)",
        args.repeats
    );
    for (threads, (training, envs)) in THREADS.iter().zip(&medians) {
        print!("  {threads} thread(s):");
        for ((n, t), e) in ENVS.iter().zip(training).zip(envs) {
            print!("  {n} envs {t:.0} / {e:.0} ({:.0} %)", 100.0 * t / e);
        }
        println!();
    }
    Ok(())
}
