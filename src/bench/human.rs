//! `bench human`: generating and preprocessing the study-sized grasp dataset.

use std::time::Instant;

use super::{BenchArgs, median, rayon_threads};

/// `bench human`: wall time of `data generate` and `data preprocess` at the study's size.
pub fn bench_human(args: &BenchArgs) -> anyhow::Result<()> {
    use hrigym_agents::grasp_data::{PreprocessConfig, preprocess_dir};
    use hrigym_sim::human::dataset::{DatasetConfig, generate};
    let cfg = DatasetConfig {
        scene: args.scene.clone(),
        ..Default::default()
    };
    let (mut gen_s, mut pre_s) = (Vec::new(), Vec::new());
    let mut last = None;
    for r in 0..args.repeats {
        let tmp = tempfile::tempdir()?;
        let raw = tmp.path().join(format!("raw{r}"));
        let t0 = Instant::now();
        let s = generate(&cfg, &raw)?;
        gen_s.push(t0.elapsed().as_secs_f64());
        let t1 = Instant::now();
        let p = preprocess_dir(&raw, &tmp.path().join("pre"), &PreprocessConfig::default())?;
        pre_s.push(t1.elapsed().as_secs_f64());
        last = Some((s.movements, s.frames, p.kept));
    }
    let (movements, frames, kept) = last.expect("at least one repeat");
    let (g, p) = (median(gen_s.clone()), median(pre_s.clone()));
    if args.json {
        println!(
            "{}",
            serde_json::json!({
                "bench": "human", "repeats": args.repeats, "movements": movements, "frames": frames,
                "kept_after_preprocessing": kept, "threads": rayon_threads(),
                "generate_median_s": g, "generate_all_s": gen_s, "preprocess_median_s": p, "preprocess_all_s": pre_s,
                "generate_ms_per_movement": 1e3 * g / movements as f64,
            })
        );
    } else {
        println!(
            "bench human ({} repeats, medians; {movements} movements, {frames} frames)",
            args.repeats
        );
        println!(
            "  generate    {g:>8.3} s  ({:.3} ms a movement)",
            1e3 * g / movements as f64
        );
        println!("  preprocess  {p:>8.3} s  ({kept} trajectories kept)");
    }
    Ok(())
}
