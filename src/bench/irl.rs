//! `bench irl`: MEDIRL's inner loop against NumPy, its training time and goal-inference latency.
//!
//! On the default reach data (the study-sized grasp dataset of seed 0, generated into a temporary
//! folder) and the default MDP (2 cm grid over the training reaches): (1) soft value iteration
//! to convergence plus the forward pass of expected visits for one goal, with the reward of a
//! freshly initialised MEDIRL network, in Rust and in `scripts/bench_irl.py` (the same algorithm
//! vectorised with NumPy (the reward factored out of the log-sum-exp as here; the per-move
//! log-sum-exp is timed too), on the same transitions, reward and start distribution, run from this
//! invocation); medians over repeats, their ratio, and the largest difference of the two results;
//! (2) the time of a default MEDIRL run to its early stop or its last iteration; (3) the latency of one goal-inference
//! update (observe + predict) over the evaluation participants' reaches: median, p95, max.

use std::process::Command;
use std::time::Instant;

use anyhow::{Context, bail};
use hrigym_agents::eval::data::load_reach;
use hrigym_agents::irl::medirl::RewardNet;
use hrigym_agents::irl::medirl_run::{MedirlLearner, MedirlRunConfig};
use hrigym_agents::irl::predictor::IrlPredictor;
use hrigym_agents::irl::runs::IrlLearner;
use hrigym_agents::irl::soft_vi::{
    expected_visits, log_policy, soft_value_iteration, start_distribution,
};
use hrigym_agents::predict::Predictor;
use hrigym_agents::run::Learner;
use hrigym_sim::human::dataset::{DatasetConfig, generate};

use super::{BenchArgs, median, project_root};

/// Runs the benchmark.
pub fn bench_irl(args: &BenchArgs) -> anyhow::Result<()> {
    hrigym_agents::init_torch(None);
    let tmp = tempfile::tempdir()?;
    let dir = tmp.path().join("grasp");
    generate(&DatasetConfig::default(), &dir)?;
    let split = load_reach(&dir)?;
    let cfg = MedirlRunConfig::default();
    let t0 = Instant::now();
    let mut learner = MedirlLearner::from_split(&cfg, 0, &split)?;
    let reward0 = {
        let net = RewardNet::new(&cfg.medirl, learner.setup().demos.features.width(), 0);
        net.rewards(&learner.setup().demos)?
    };
    let demos = learner.setup().demos.clone();
    let vi = &cfg.medirl.soft_vi;
    let (grid, goal) = (&demos.grid, demos.goal_cells[0]);
    let p0 = start_distribution(grid.len(), &demos.paths[0]);
    let mut rust_times = Vec::new();
    let (mut v, mut mu, mut sweeps) = (Vec::new(), Vec::new(), 0);
    for _ in 0..args.repeats {
        let t = Instant::now();
        let sol = soft_value_iteration(grid, goal, &reward0[0], vi)?;
        let lp = log_policy(grid, goal, &reward0[0], &sol.v, vi.gamma);
        mu = expected_visits(grid, goal, &lp, &p0, vi)?;
        rust_times.push(t.elapsed().as_secs_f64());
        sweeps = sol.sweeps;
        v = sol.v;
    }
    // The same problem for NumPy.
    let next: Vec<Vec<i64>> = (0..grid.len())
        .map(|s| {
            (0..27)
                .map(|a| grid.next(s, a).map_or(-1, |t| t as i64))
                .collect()
        })
        .collect();
    let problem = serde_json::json!({
        "next": next, "reward": reward0[0], "p0": p0, "goal": goal, "gamma": vi.gamma,
        "tolerance": vi.tolerance, "max_sweeps": vi.max_sweeps,
        "visit_tolerance": vi.visit_tolerance, "max_visit_steps": vi.max_visit_steps,
    });
    let file = tmp.path().join("problem.json");
    std::fs::write(&file, serde_json::to_vec(&problem)?)?;
    let python = args
        .python
        .clone()
        .unwrap_or_else(|| project_root().join(".venv/bin/python"));
    let out = Command::new(&python)
        .arg(project_root().join("scripts/bench_irl.py"))
        .arg("--problem")
        .arg(&file)
        .args(["--repeats", &args.repeats.to_string()])
        .output()
        .with_context(|| format!("cannot run the NumPy baseline with '{}'", python.display()))?;
    if !out.status.success() {
        bail!(
            "the NumPy baseline failed: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let py: serde_json::Value =
        serde_json::from_slice(&out.stdout).context("the NumPy baseline printed no JSON")?;
    let py_s = py["median_s"].as_f64().context("no median_s")?;
    let naive_s = py["naive_median_s"].as_f64().unwrap_or(f64::NAN);
    let diff = |a: &[f64], key: &str| -> f64 {
        py[key]
            .as_array()
            .map(|b| {
                a.iter()
                    .zip(b)
                    .map(|(x, y)| (x - y.as_f64().unwrap_or(f64::NAN)).abs())
                    .fold(0.0, f64::max)
            })
            .unwrap_or(f64::NAN)
    };
    let (dv, dmu) = (diff(&v, "v"), diff(&mu, "visits"));
    let rust_s = median(rust_times.clone());
    // Training to convergence.
    let mut iterations = 0;
    for it in 1..=cfg.iterations {
        learner.train_step(it)?;
        iterations = it;
        if learner.converged() {
            break;
        }
    }
    let train_s = t0.elapsed().as_secs_f64();
    // Goal-inference latency per observation.
    let model = learner.model()?;
    let mut p = IrlPredictor::new("medirl", model, cfg.data.inference.clone(), None);
    let mut lat = Vec::new();
    for t in &split.eval {
        p.reset();
        for (ts, z) in &t.samples {
            let t1 = Instant::now();
            p.observe(*ts, z)?;
            let _ = p.predict(&split.goals);
            lat.push(t1.elapsed().as_secs_f64() * 1e6);
        }
    }
    lat.sort_by(f64::total_cmp);
    let (lat_med, lat_p95, lat_max) = (
        median(lat.clone()),
        lat[(lat.len() - 1) * 95 / 100],
        lat[lat.len() - 1],
    );
    let ratio = py_s / rust_s;
    if args.json {
        println!(
            "{}",
            serde_json::json!({
                "cells": grid.len(), "dims": grid.dims(), "sweeps": sweeps,
                "python_sweeps": py["sweeps"], "rust_median_s": rust_s, "rust_all_s": rust_times,
                "numpy_median_s": py_s, "numpy_naive_median_s": naive_s, "speedup": ratio, "max_abs_diff_v": dv,
                "max_abs_diff_visits": dmu, "numpy": py["numpy"],
                "train_iterations": iterations, "train_s": train_s,
                "inference_latency_us": [lat_med, lat_p95, lat_max],
            })
        );
    } else {
        println!(
            "soft VI + forward pass, one goal, {} cells {:?} ({sweeps} sweeps; NumPy {}):",
            grid.len(),
            grid.dims(),
            py["sweeps"]
        );
        println!(
            "  rust   {:>9.2} ms (median of {})",
            rust_s * 1e3,
            args.repeats
        );
        println!(
            "  numpy  {:>9.2} ms (NumPy {}, same algorithm, same problem)",
            py_s * 1e3,
            py["numpy"].as_str().unwrap_or("?")
        );
        println!(
            "  ratio  {ratio:>9.2}x  (numpy / rust); results differ by at most {dv:.1e} (V), {dmu:.1e} (visits)"
        );
        println!(
            "  numpy with a log-sum-exp per move instead: {:.2} ms ({:.2}x)",
            naive_s * 1e3,
            naive_s / rust_s
        );
        println!(
            "MEDIRL training (default settings, default data): {iterations} iterations (to the early stop or the last) in {train_s:.1} s (including setup)"
        );
        println!(
            "goal inference update (observe + predict): median {lat_med:.2} us, p95 {lat_p95:.2} us, max {lat_max:.1} us over {} updates",
            lat.len()
        );
    }
    Ok(())
}
