//! `bench intent`: the intent predictors' single-window inference latency (single-threaded
//! libtorch; [glove-telemanip] reports 11-32 ms, the budget is 1 ms) and their training time
//! per epoch on the default telemanip dataset (10 operators x 20 episodes, generated here).

use std::time::Instant;

use hrigym_agents::intent::data::{IntentDataConfig, generate};
use hrigym_agents::intent::learner::{IntentLearner, IntentRunConfig};
use hrigym_agents::intent::model::ModelKind;
use hrigym_agents::run::Learner;

use super::{BenchArgs, median};

/// One network's measurements.
#[derive(Debug, serde::Serialize)]
struct Row {
    model: &'static str,
    parameters: i64,
    training_windows: usize,
    predict_ms_median: f64,
    predict_ms_p95: f64,
    epoch_s: f64,
}

/// `bench intent`.
pub fn bench_intent(args: &BenchArgs) -> anyhow::Result<()> {
    let tmp = tempfile::tempdir()?;
    let data = tmp.path().join("telemanip");
    generate(&IntentDataConfig::default(), &data, &|_| {})?;
    let calls = args.steps.unwrap_or(1000);
    let epochs = args.repeats.min(3);
    let mut rows = Vec::new();
    for kind in [ModelKind::Attention, ModelKind::Lstm] {
        let mut cfg = IntentRunConfig {
            data: Some(data.clone()),
            ..Default::default()
        };
        cfg.model.kind = kind;
        let mut learner = IntentLearner::new(&cfg, 0)?;
        let mut epoch_s = Vec::new();
        for e in 1..=epochs {
            let t0 = Instant::now();
            learner.train_step(e)?;
            epoch_s.push(t0.elapsed().as_secs_f64());
        }
        let model = learner.into_best()?;
        let window: Vec<f64> = (0..cfg.model.window).map(|k| 0.01 * k as f64).collect();
        let mut lat = Vec::with_capacity(calls);
        for _ in 0..calls {
            let t0 = Instant::now();
            std::hint::black_box(model.predict(std::hint::black_box(&window)));
            lat.push(t0.elapsed().as_secs_f64() * 1e3);
        }
        lat.sort_by(f64::total_cmp);
        rows.push(Row {
            model: kind.name(),
            parameters: model.parameter_count(),
            training_windows: learner_windows(&cfg)?,
            predict_ms_median: median(lat.clone()),
            predict_ms_p95: lat[(0.95 * (lat.len() - 1) as f64).round() as usize],
            epoch_s: median(epoch_s),
        });
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        println!(
            "intent predictors (libtorch threads {}; {calls} single-window predictions, {epochs} epochs; medians)",
            hrigym_agents::init_torch(None)
        );
        println!("| model | parameters | training windows | predict (ms) | p95 (ms) | epoch (s) |");
        println!("|---|---|---|---|---|---|");
        for r in &rows {
            println!(
                "| {} | {} | {} | {:.3} | {:.3} | {:.2} |",
                r.model,
                r.parameters,
                r.training_windows,
                r.predict_ms_median,
                r.predict_ms_p95,
                r.epoch_s
            );
        }
    }
    Ok(())
}

fn learner_windows(cfg: &IntentRunConfig) -> anyhow::Result<usize> {
    let ds = hrigym_agents::intent::data::load(cfg.data.as_ref().expect("set above"))?;
    let w = hrigym_agents::intent::data::windows(
        &ds.split(hrigym_agents::intent::data::Split::Train),
        cfg.model.window,
        cfg.model.lookahead,
    );
    Ok(w.n.div_ceil(cfg.stride))
}
