//! `bench predictors`: the particle filter per trajectory and every baseline's update latency.

use std::time::Instant;

use hrigym_agents::eval::EvalConfig;
use hrigym_agents::eval::presets::{Baselines, Benchmark};
use hrigym_agents::lineup::lineup;

use super::{BenchArgs, median};

/// `bench predictors`: wall time per walking trajectory of the 3000-particle filter (the paper's
/// MATLAB/Python took 12-20 s), the time of its forecast at each RMSE horizon, and the
/// per-update latency of every baseline.
pub fn bench_predictors(args: &BenchArgs) -> anyhow::Result<()> {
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
    let run = Baselines::for_task(Benchmark::Walk, 0).with_goals(goals);
    let mut pf = ParticleFilter::new(
        2,
        ParticleConfig {
            particles: 3000,
            ..run.particle.clone()
        },
    );
    let mut per_traj = Vec::new();
    // The goal-directed forecast simulates every particle to the horizon: timed once per
    // trajectory, at its end, for each of the benchmark's RMSE horizons.
    let eval_cfg = EvalConfig::for_benchmark(Benchmark::Walk);
    let horizons = eval_cfg.rmse_horizons.clone();
    let mut per_forecast = vec![Vec::new(); horizons.len()];
    for _ in 0..args.repeats {
        for t in trials {
            let t0 = Instant::now();
            pf.reset();
            for (time, z) in &t.samples {
                pf.observe(*time, z)?;
                std::hint::black_box(pf.predict(goals));
            }
            per_traj.push(t0.elapsed().as_secs_f64() * 1e3);
            for (h, out) in horizons.iter().zip(per_forecast.iter_mut()) {
                let t0 = Instant::now();
                std::hint::black_box(pf.forecast(*h));
                out.push(t0.elapsed().as_secs_f64() * 1e3);
            }
        }
    }
    let forecast_ms: Vec<(f64, f64)> = horizons
        .iter()
        .zip(per_forecast)
        .map(|(h, v)| (*h, median(v)))
        .collect();
    let samples =
        trials.iter().map(|t| t.samples.len()).sum::<usize>() as f64 / trials.len() as f64;
    let pf_ms = median(per_traj.clone());
    let latencies: Vec<(String, [f64; 3])> = lineup(Benchmark::Walk, &dir, &split, 0, &[])?
        .predictors
        .iter_mut()
        .map(|p| {
            let r = evaluate(p.as_mut(), trials, goals, &eval_cfg);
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
            "samples_per_trajectory": samples, "particle3000_ms_per_trajectory_median": pf_ms,
            "particle3000_forecast_ms_median": forecast_ms.iter().map(|(h, ms)| serde_json::json!({"horizon_s": h, "ms": ms})).collect::<Vec<_>>(),
            "latency": lat})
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
        for (h, ms) in &forecast_ms {
            println!(
                "  its goal-directed forecast {h} s ahead: {ms:.2} ms a call (median; every particle simulated)"
            );
        }
        for (m, l) in &latencies {
            println!(
                "  {m:<10} update latency mean {:.1} us, p95 {:.1} us, max {:.1} us",
                l[0], l[1], l[2]
            );
        }
    }
    Ok(())
}
