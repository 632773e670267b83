//! `bench physics` and `bench render`: Rust against MuJoCo's Python bindings on the same MJB.

use std::path::Path;
use std::process::Command;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, bail};
use hrigym_sim::World;
use hrigym_sim::handles::SceneHandles;
use hrigym_sim::render::{RenderOptions, Renderer};
use hrigym_sim::scene::load_model;

use super::{BenchArgs, median, project_root};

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

/// `physics` and `render`: Rust against MuJoCo's Python bindings on the same MJB.
pub fn bench_against_python(args: &BenchArgs, render: bool) -> anyhow::Result<()> {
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
    let mut tiled: Option<(Vec<String>, Vec<f64>)> = None;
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
        // The tiled mode of `render --view`: three cameras of the scene at the same tile size.
        let cams: Vec<String> = hrigym_sim::render::camera_names(&model)
            .into_iter()
            .take(3)
            .collect();
        let mut tiles = hrigym_sim::tiles::TiledRenderer::new(&model, &options, &cams)?;
        let none = hrigym_sim::overlay::Overlay::default();
        tiles.render(world.data_mut(), &none)?;
        let mut tiled_rates = Vec::new();
        for _ in 0..args.repeats {
            let t0 = Instant::now();
            for _ in 0..steps {
                world.step()?;
                tiles.render(world.data_mut(), &none)?;
            }
            tiled_rates.push(steps as f64 / t0.elapsed().as_secs_f64());
        }
        tiled = Some((cams, tiled_rates));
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
            "tiled": tiled.as_ref().map(|(c, r)| serde_json::json!({
                "cameras": c, "frames_per_s_median": median(r.clone()), "all": r,
                "cost_per_frame_over_single": rust / median(r.clone()),
            })),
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
        if let Some((cams, r)) = &tiled {
            let t = median(r.clone());
            println!(
                "  tiled  {t:>12.1} {unit}  ({} tiles of 640x480: {}; {:.2}x a single camera's cost per frame)",
                cams.len(),
                cams.join(", "),
                rust / t
            );
        }
    }
    Ok(())
}
