//! The grid that chose the reach baselines' presets (`assets/presets/reach.toml`): each setting's
//! accuracy at 50 / 70 / 90 % observed, mean over reach datasets of tuning seeds (never the
//! evaluation datasets of the docs, which use seed 0), every trial of each (a tuning dataset has
//! no held-out half to protect).
//!
//! ```sh
//! cargo run -p hrigym-agents --example tune_reach_baselines -- 101,102 [--level study] [BASELINE...]
//! ```
//!
//! BASELINE (linear, kalman-cv, kalman-ca, particle; default all) limits the sweep.
//!
//! Each seed's dataset is `hrigym data generate --kind grasp --seed S` (default settings: 8
//! participants, 10 reaches per goal and size), made in a temporary folder; each baseline is
//! scored as `eval-predictors --task reach` scores it. The best setting of each baseline (mean of
//! the three accuracies) is printed last.

use hrigym_agents::eval::data::load_reach;
use hrigym_agents::eval::presets::{Baselines, Benchmark};
use hrigym_agents::eval::{EvalConfig, evaluate};
use hrigym_agents::predict::Predictor;
use hrigym_agents::predict::kalman::KalmanFilter;
use hrigym_agents::predict::linear::LinearExtrapolation;
use hrigym_agents::predict::particle::ParticleFilter;
use hrigym_agents::trial::Trial;
use hrigym_sim::human::dataset::{DatasetConfig, generate};

/// One dataset's trials and goals.
struct Set {
    trials: Vec<Trial>,
    goals: Vec<Vec<f64>>,
}

/// Mean accuracy at each observed share over `sets`.
fn score(make: &dyn Fn() -> Box<dyn Predictor>, sets: &[Set], eval: &EvalConfig) -> [f64; 3] {
    let mut acc = [0.0; 3];
    for s in sets {
        let mut p = make();
        let rep = evaluate(p.as_mut(), &s.trials, &s.goals, eval);
        for (a, at) in acc.iter_mut().zip(&rep.at) {
            *a += at.accuracy / sets.len() as f64;
        }
    }
    acc
}

fn main() {
    let seeds: Vec<u64> = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "101,102".into())
        .split(',')
        .map(|s| {
            s.trim()
                .parse()
                .expect("seeds: a comma-separated list of integers")
        })
        .collect();
    let mut rest: Vec<String> = std::env::args().skip(2).collect();
    let level = match rest.iter().position(|a| a == "--level") {
        Some(i) => {
            let name = rest.get(i + 1).cloned().unwrap_or_default();
            rest.drain(i..(i + 2).min(rest.len()));
            hrigym_sim::human::level::Level::parse(&name).expect("--level easy|study")
        }
        None => hrigym_sim::human::level::Level::Easy,
    };
    let only = rest;
    let wanted = |name: &str| only.is_empty() || only.iter().any(|o| o == name);
    let tmp = std::env::temp_dir().join(format!("tune_reach_baselines-{}", std::process::id()));
    let sets: Vec<Set> = seeds
        .iter()
        .map(|&seed| {
            let dir = tmp.join(format!("grasp-{seed}"));
            let cfg = DatasetConfig {
                seed,
                ..DatasetConfig::at_level(hrigym_sim::human::dataset::DatasetKind::Grasp, level)
            };
            generate(&cfg, &dir).expect("grasp dataset");
            let split = load_reach(&dir).expect("grasp dataset reads back");
            let mut trials = split.train;
            trials.extend(split.eval);
            Set {
                trials,
                goals: split.goals,
            }
        })
        .collect();
    let _ = std::fs::remove_dir_all(&tmp);
    let eval = EvalConfig::for_benchmark(Benchmark::Reach);
    let base = Baselines::for_task(Benchmark::Reach, 0);
    println!(
        "tuning seeds {seeds:?}, level {}: mean accuracy at 50 / 70 / 90 % observed",
        level.name()
    );
    let mut best: Vec<(String, f64, String)> = Vec::new();
    let mut report = |name: &str, setting: String, acc: [f64; 3]| {
        let mean = acc.iter().sum::<f64>() / 3.0;
        println!(
            "| {name} | {setting} | {:.3} | {:.3} | {:.3} | {mean:.3} |",
            acc[0], acc[1], acc[2]
        );
        match best.iter_mut().find(|(n, _, _)| n == name) {
            Some(b) if b.1 >= mean => {}
            Some(b) => *b = (name.into(), mean, setting),
            None => best.push((name.into(), mean, setting)),
        }
    };
    println!("| baseline | setting | 50 % | 70 % | 90 % | mean |\n|---|---|---|---|---|---|");
    // goal_scale only scales the goal probabilities, not which goal is most likely, so
    // accuracy does not depend on it: it keeps its preset value.
    // The study level's detector (13 mm per axis, 10 % gross errors) wants longer windows and
    // larger measurement noise than the truth of `easy`: its grid reaches further.
    let study = level == hrigym_sim::human::level::Level::Study;
    let windows: &[usize] = if study {
        &[4, 6, 10, 15, 20]
    } else {
        &[2, 3, 4, 6]
    };
    let rs: &[f64] = if study {
        &[0.005, 0.01, 0.02, 0.05]
    } else {
        &[0.0005, 0.001, 0.002, 0.005]
    };
    for window in windows.iter().copied().filter(|_| wanted("linear")) {
        let mut c = base.linear.clone();
        c.window = window;
        let acc = score(
            &|| Box::new(LinearExtrapolation::new(3, c.clone())),
            &sets,
            &eval,
        );
        report("linear", format!("window {window}"), acc);
    }
    let (cv_qs, ca_qs): (&[f64], &[f64]) = if study {
        (&[0.05, 0.5, 5.0], &[50.0, 500.0, 2000.0])
    } else {
        (&[0.5, 5.0, 50.0, 500.0], &[500.0, 2000.0, 5000.0, 20000.0])
    };
    for (name, template, qs) in [
        ("kalman-cv", &base.kalman_cv, cv_qs),
        ("kalman-ca", &base.kalman_ca, ca_qs),
    ] {
        if !wanted(name) {
            continue;
        }
        for &q in qs {
            for &r in rs {
                let mut c = template.clone();
                c.q = q;
                c.r = r;
                let acc = score(&|| Box::new(KalmanFilter::new(3, c.clone())), &sets, &eval);
                report(name, format!("q {q}, r {r}"), acc);
            }
        }
    }
    // One factor at a time around the preset (2000 particles: each setting takes about 30 s).
    // At `study` the measurement noise reaches the detector's and the gross-error mixture is
    // tried at the detector's 10 % rate.
    let particle_grid: &[(f64, f64, f64)] = if study {
        &[
            (40.0, 0.003, 0.0),
            (40.0, 0.013, 0.0),
            (40.0, 0.03, 0.0),
            (40.0, 0.05, 0.0),
            (40.0, 0.1, 0.0),
            (10.0, 0.03, 0.0),
            (2.5, 0.03, 0.0),
            (40.0, 0.013, 0.1),
            (40.0, 0.03, 0.1),
        ]
    } else {
        &[
            (10.0, 0.003, 0.0),
            (40.0, 0.003, 0.0),
            (100.0, 0.003, 0.0),
            (40.0, 0.001, 0.0),
            (40.0, 0.01, 0.0),
        ]
    };
    for &(accel_noise, r, outliers) in particle_grid.iter().filter(|_| wanted("particle")) {
        let mut c = base.particle.clone();
        c.accel_noise = accel_noise;
        c.r = r;
        c.outlier_probability = outliers;
        let acc = score(
            &|| Box::new(ParticleFilter::new(3, c.clone())),
            &sets,
            &eval,
        );
        report(
            "particle",
            format!("accel_noise {accel_noise}, r {r}, outlier_probability {outliers}"),
            acc,
        );
    }
    println!("\nbest of each (mean of the three accuracies):");
    for (name, mean, setting) in &best {
        println!("- {name}: {setting} ({mean:.3})");
    }
}
