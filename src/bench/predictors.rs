//! `bench predictors`: the particle filter per trajectory and every baseline's update latency.

use std::time::Instant;

use hrigym_agents::eval::EvalConfig;
use hrigym_agents::eval::presets::{Benchmark, PresetFile};
use hrigym_agents::lineup::lineup;

use super::{BenchArgs, median};

/// `bench predictors`: wall time per walking trajectory of the two 3000-particle filters (the
/// paper's MATLAB/Python took 12-20 s), the time of their forecasts at each RMSE horizon, and
/// the per-update latency of every baseline.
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
    let run = PresetFile::shipped(Benchmark::Walk)
        .baselines(0)
        .with_goals(goals);
    let eval_cfg = EvalConfig::for_benchmark(Benchmark::Walk);
    let horizons = eval_cfg.rmse_horizons.clone();
    // [target-pred]'s kinematic filter and the goal-directed one, both at 3000 particles (the
    // top of the study's 1000-3000); each forecast timed once per trajectory, at its end, for
    // each of the benchmark's RMSE horizons (the goal-directed forecast simulates every particle).
    let mut filters = Vec::new();
    for (name, cfg) in [
        ("particle", Some(run.particle.clone())),
        ("particle-destinations", run.particle_destinations.clone()),
    ] {
        let Some(cfg) = cfg else { continue };
        let mut pf = ParticleFilter::new(
            2,
            ParticleConfig {
                particles: 3000,
                ..cfg
            },
        );
        let mut per_traj = Vec::new();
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
        filters.push((name, median(per_traj), forecast_ms));
    }
    let samples =
        trials.iter().map(|t| t.samples.len()).sum::<usize>() as f64 / trials.len() as f64;
    let latencies: Vec<(String, [f64; 3])> = lineup(
        Benchmark::Walk,
        &dir,
        &split,
        0,
        &[],
        &PresetFile::shipped(Benchmark::Walk),
    )?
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
            "samples_per_trajectory": samples,
            "particle3000": filters.iter().map(|(name, ms, f)| serde_json::json!({"filter": name, "ms_per_trajectory_median": ms,
                "forecast_ms_median": f.iter().map(|(h, ms)| serde_json::json!({"horizon_s": h, "ms": ms})).collect::<Vec<_>>()})).collect::<Vec<_>>(),
            "latency": lat})
        );
    } else {
        println!(
            "bench predictors ({} walking trajectories x {} repeats, {samples:.0} samples each)",
            trials.len(),
            args.repeats
        );
        for (name, ms, forecast) in &filters {
            println!(
                "  {name}, 3000 particles: {ms:.2} ms a trajectory (median; observe + predict every sample)"
            );
            for (h, f) in forecast {
                println!("    its forecast {h} s ahead: {f:.3} ms a call (median)");
            }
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
