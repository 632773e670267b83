//! `bench vec-sweep`: the native vector env's env-steps/s against its size, threads and physics.
//!
//! Contract: for handover-h2r under the `default` and `fast` physics presets, 1 and 2 threads
//! and 1, 2, 4, 8, 16 and 32 envs, steps a [`VecEnv`] (seeded, zero actions, autoreset) for
//! `--steps` vector steps (default 100) and reports env steps per second; a repeat measures
//! every point once, in turn, and the median over `--repeats` is reported. `--plot PATH`
//! writes the curves as a PNG (env-steps/s against envs, log-log).

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use hrigym_agents::eval::plots::COLORS;
use hrigym_sim::env::{EnvConfig, TaskConfig};
use hrigym_sim::handles::SceneHandles;
use hrigym_sim::physics::Physics;
use hrigym_sim::scene::load_model_with;
use hrigym_sim::task::handover::HandoverConfig;
use hrigym_sim::vec_env::VecEnv;
use plotters::prelude::*;

use super::{BenchArgs, median};

pub(super) const ENVS: [usize; 6] = [1, 2, 4, 8, 16, 32];
const THREADS: [usize; 2] = [1, 2];
const PRESETS: [Physics; 2] = [Physics::Default, Physics::Fast];
const TASK: &str = "handover-h2r";

/// One curve: a preset and a thread count, env-steps/s per entry of [`ENVS`].
struct Curve {
    physics: Physics,
    threads: usize,
    rates: Vec<f64>,
}

/// Runs the bench; see the module docs.
pub fn bench_vec_sweep(args: &BenchArgs) -> anyhow::Result<()> {
    let steps = args.steps.unwrap_or(100);
    let mut samples: Vec<Vec<Vec<f64>>> = vec![vec![Vec::new(); ENVS.len()]; 4];
    let mut setups = Vec::new();
    for physics in PRESETS {
        let cfg: TaskConfig = HandoverConfig {
            physics,
            ..HandoverConfig::default()
        }
        .into();
        let model = Arc::new(load_model_with(&args.scene, physics)?);
        let handles = Arc::new(SceneHandles::resolve(&model)?);
        setups.push((physics, cfg, model, handles));
    }
    for r in 0..args.repeats {
        let mut c = 0;
        for (_, cfg, model, handles) in &setups {
            for threads in THREADS {
                for (k, &n) in ENVS.iter().enumerate() {
                    let mut v = VecEnv::new(
                        model.clone(),
                        handles.clone(),
                        TASK,
                        cfg,
                        &EnvConfig::default(),
                        n,
                        threads,
                    )?;
                    v.reset(1000 * r as u64)?;
                    let actions = vec![0.0; 7 * n];
                    let t0 = Instant::now();
                    for _ in 0..steps {
                        v.step(&actions)?;
                    }
                    samples[c][k].push((steps * n) as f64 / t0.elapsed().as_secs_f64());
                }
                c += 1;
            }
        }
    }
    let mut curves = Vec::new();
    let mut c = 0;
    for physics in PRESETS {
        for threads in THREADS {
            let rates = samples[c].iter().map(|s| median(s.clone())).collect();
            curves.push(Curve {
                physics,
                threads,
                rates,
            });
            c += 1;
        }
    }
    if let Some(path) = &args.plot {
        let labelled: Vec<(String, Vec<f64>)> = curves
            .iter()
            .map(|c| {
                let label = format!("{}, {} thread(s)", c.physics.name(), c.threads);
                (label, c.rates.clone())
            })
            .collect();
        plot_rates(
            path,
            &format!("native vector env, {TASK}: env-steps/s"),
            &labelled,
        )?;
    }
    if args.json {
        let rows: Vec<_> = curves
            .iter()
            .map(|c| {
                serde_json::json!({"physics": c.physics.name(), "threads": c.threads,
                    "envs": ENVS, "env_steps_per_s": c.rates})
            })
            .collect();
        println!(
            "{}",
            serde_json::json!({"bench": "vec-sweep", "task": TASK, "steps": steps,
                "repeats": args.repeats, "curves": rows})
        );
        return Ok(());
    }
    println!(
        "bench vec-sweep ({TASK}, {steps} vector steps a point, median of {} repeats): env-steps/s",
        args.repeats
    );
    print!("  {:<20}", "physics, threads");
    for n in ENVS {
        print!(" {:>8}", format!("{n} envs"));
    }
    println!();
    for c in &curves {
        print!("  {:<20}", format!("{}, {}", c.physics.name(), c.threads));
        for r in &c.rates {
            print!(" {r:>8.0}");
        }
        println!();
    }
    Ok(())
}

/// Env-steps/s curves against [`ENVS`] (log-log) as the PNG `path`, titled `caption`; each
/// curve a label and one rate per entry of [`ENVS`].
pub(super) fn plot_rates(
    path: &Path,
    caption: &str,
    curves: &[(String, Vec<f64>)],
) -> anyhow::Result<()> {
    let fail =
        |e: &dyn std::fmt::Display| anyhow::anyhow!("{}: plotting failed: {e}", path.display());
    let max = curves
        .iter()
        .flat_map(|c| c.1.iter().copied())
        .fold(1.0, f64::max)
        * 1.5;
    let min = curves
        .iter()
        .flat_map(|c| c.1.iter().copied())
        .fold(f64::INFINITY, f64::min)
        / 1.5;
    // Written to a temporary file beside the target and renamed, so no half-written PNG stays.
    // (plotters picks the format from the extension, so the temporary name ends in .png.)
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.partial.png"));
    {
        let root = BitMapBackend::new(&tmp, (800, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 22))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d((1.0..32.0f64).log_scale(), (min..max).log_scale())
            .map_err(|e| fail(&e))?;
        chart
            .configure_mesh()
            .x_desc("envs")
            .y_desc("env steps per second")
            .draw()
            .map_err(|e| fail(&e))?;
        for (i, (label, rates)) in curves.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            let points: Vec<(f64, f64)> =
                ENVS.iter().map(|&n| n as f64).zip(rates.clone()).collect();
            chart
                .draw_series(LineSeries::new(points.clone(), color.stroke_width(2)))
                .map_err(|e| fail(&e))?
                .label(label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 3, color.filled())))
                .map_err(|e| fail(&e))?;
        }
        chart
            .configure_series_labels()
            .border_style(BLACK)
            .background_style(WHITE.mix(0.8))
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(|e| fail(&e))?;
        root.present().map_err(|e| fail(&e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))
}
