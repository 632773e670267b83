//! `bench bip`: update latency of the BIP filters per chunk of 8 observations, and the time to
//! predict a whole trajectory, at the default dimensions of both handover primitives.

use std::time::Instant;

use hrigym_agents::bip::learner::{BipLearner, BipRunConfig};
use hrigym_agents::bip::{BipEkf, BipEnkf, FilterConfig, PhaseFilter, Sample};
use hrigym_agents::run::Learner;

use super::{BenchArgs, median};

/// One task's measurements.
#[derive(Debug, serde::Serialize)]
struct Row {
    task: String,
    state_len: usize,
    dofs: usize,
    observed_dofs: usize,
    ensemble: usize,
    chunk: usize,
    ekf_update_ms: f64,
    enkf_update_ms: f64,
    trajectory_prediction_ms: f64,
}

/// `bench bip`.
pub fn bench_bip(args: &BenchArgs) -> anyhow::Result<()> {
    let episodes = args.steps.unwrap_or(60);
    let mut rows = Vec::new();
    for task in ["handover-h2r", "handover-r2h"] {
        let cfg = BipRunConfig {
            task: task.into(),
            episodes,
            first_seed: Some(100_000),
            validation_share: 0.0,
            ..Default::default()
        };
        let mut learner = BipLearner::new(&cfg, 0)?;
        for i in 1..=episodes {
            learner.train_step(i)?;
        }
        learner.evaluate()?;
        let prim = learner
            .primitive()
            .ok_or_else(|| anyhow::anyhow!("no primitive"))?
            .clone();
        let demos: Vec<_> = learner
            .demonstrations()
            .iter()
            .map(|(_, d)| d.clone())
            .collect();
        let fcfg = FilterConfig::default();
        let chunks: Vec<Vec<Sample>> = demos
            .iter()
            .flat_map(|d| {
                let s: Vec<Sample> = d
                    .times
                    .iter()
                    .zip(&d.values)
                    .map(|(t, v)| Sample {
                        t: *t - d.times[0],
                        y: prim.observed.iter().map(|&k| v[k]).collect(),
                    })
                    .collect();
                s.chunks(fcfg.chunk).map(|c| c.to_vec()).collect::<Vec<_>>()
            })
            .filter(|c| c.len() == fcfg.chunk)
            .collect();
        let mut ekf = BipEkf::new(prim.clone(), fcfg)?;
        let mut enkf = BipEnkf::new(prim.clone(), fcfg, 0)?;
        let time = |f: &mut dyn PhaseFilter| -> anyhow::Result<f64> {
            let mut v = Vec::new();
            for _ in 0..args.repeats {
                for c in &chunks {
                    // Each chunk on a filter reset just before it: a first update's cost.
                    f.reset(c[0].t - 1e-3);
                    let t0 = Instant::now();
                    f.update(c)?;
                    v.push(t0.elapsed().as_secs_f64() * 1e3);
                }
            }
            Ok(median(v))
        };
        let ekf_ms = time(&mut ekf)?;
        let enkf_ms = time(&mut enkf)?;
        let mut pred = Vec::new();
        for _ in 0..args.repeats * 20 {
            let t0 = Instant::now();
            let traj: Vec<Vec<f64>> = (0..=100).map(|k| ekf.predict(k as f64 / 100.0)).collect();
            std::hint::black_box(traj);
            pred.push(t0.elapsed().as_secs_f64() * 1e3);
        }
        rows.push(Row {
            task: task.into(),
            state_len: ekf.state_len(),
            dofs: prim.dofs.len(),
            observed_dofs: prim.observed.len(),
            ensemble: prim.demo_weights.len(),
            chunk: fcfg.chunk,
            ekf_update_ms: ekf_ms,
            enkf_update_ms: enkf_ms,
            trajectory_prediction_ms: median(pred),
        });
    }
    if args.json {
        println!("{}", serde_json::to_string(&rows)?);
    } else {
        println!(
            "| task | state | DoFs (observed) | ensemble | chunk | EKF update (ms) | EnKF update (ms) | 101-point trajectory (ms) |\n|---|---|---|---|---|---|---|---|"
        );
        for r in &rows {
            println!(
                "| {} | {} | {} ({}) | {} | {} | {:.3} | {:.3} | {:.3} |",
                r.task,
                r.state_len,
                r.dofs,
                r.observed_dofs,
                r.ensemble,
                r.chunk,
                r.ekf_update_ms,
                r.enkf_update_ms,
                r.trajectory_prediction_ms
            );
        }
        println!(
            "medians over {} repeats of every full chunk of {episodes} oracle demonstrations",
            args.repeats
        );
    }
    Ok(())
}
