//! The grid that chose the walking `particle` preset ([target-pred]'s kinematic filter,
//! `agents/src/eval/presets.rs`): each setting's accuracy at 50 / 70 / 90 % observed, mean over
//! walking datasets of tuning seeds (never the evaluation datasets of the docs).
//!
//! ```sh
//! cargo run --release -p hrigym-agents --example tune_walk_particle -- 1,2,101,102,103,104
//! ```
//!
//! Each seed's dataset is `hrigym data generate --kind walk --seed S` (default settings), made in a
//! temporary folder; the filter is scored on its evaluation half as `eval-predictors --task walk`
//! scores it.

use hrigym_agents::eval::data::load_walk;
use hrigym_agents::eval::presets::{Baselines, Benchmark};
use hrigym_agents::eval::{EvalConfig, evaluate};
use hrigym_agents::predict::particle::ParticleFilter;
use hrigym_sim::human::dataset::{DatasetConfig, DatasetKind, generate};

fn main() {
    let seeds: Vec<u64> = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "1,2".into())
        .split(',')
        .map(|s| {
            s.trim()
                .parse()
                .expect("seeds: a comma-separated list of integers")
        })
        .collect();
    let tmp = std::env::temp_dir().join(format!("tune_walk_particle-{}", std::process::id()));
    let splits: Vec<_> = seeds
        .iter()
        .map(|&seed| {
            let dir = tmp.join(format!("walk-{seed}"));
            let cfg = DatasetConfig {
                kind: DatasetKind::Walk,
                participants: 14,
                per_goal: 2,
                seed,
                ..Default::default()
            };
            generate(&cfg, &dir).expect("walk dataset");
            load_walk(&dir).expect("walk dataset reads back")
        })
        .collect();
    let eval = EvalConfig::for_benchmark(Benchmark::Walk);
    println!("seeds {seeds:?}: mean accuracy at 50 / 70 / 90 % observed");
    println!("| r | accel_noise | outlier_probability | forecast_steps | 50 % | 70 % | 90 % |");
    println!("|---|---|---|---|---|---|---|");
    for r in [0.04, 0.1] {
        for accel_noise in [0.1, 0.3, 1.0, 3.0] {
            for outlier_probability in [0.0, 0.05] {
                let mut acc = [0.0; 3];
                for split in &splits {
                    let mut cfg = Baselines::for_task(Benchmark::Walk, 0)
                        .with_goals(&split.goals)
                        .particle;
                    cfg.r = r;
                    cfg.accel_noise = accel_noise;
                    cfg.outlier_probability = outlier_probability;
                    let mut pf = ParticleFilter::new(2, cfg.clone());
                    let rep = evaluate(&mut pf, &split.eval, &split.goals, &eval);
                    for (a, at) in acc.iter_mut().zip(&rep.at) {
                        *a += at.accuracy / splits.len() as f64;
                    }
                }
                println!(
                    "| {r} | {accel_noise} | {outlier_probability} | 10 | {:.3} | {:.3} | {:.3} |",
                    acc[0], acc[1], acc[2]
                );
            }
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);
}
