//! The telemanipulation intent lookahead: datasets replay in the env and round-trip through
//! their files (CSV and `.npz`), bad files are named by line, the attention module behaves as
//! attention, both networks learn, a stopped and resumed run equals a straight one, early
//! stopping ends a run, and the predictive policies drive a non-privileged env.

use std::path::Path;
use std::sync::Mutex;

use hrigym_agents::drivers::make_driver_with;
use hrigym_agents::intent::attention::MultiHeadAttention;
use hrigym_agents::intent::data::{
    IntentDataConfig, Split, generate, load, record, window_ends, windows,
};
use hrigym_agents::intent::eval::{hold_mse, model_mse};
use hrigym_agents::intent::infer::IntentNet;
use hrigym_agents::intent::learner::{IntentLearner, IntentRunConfig, load_model};
use hrigym_agents::run::checkpoint::RawCheckpoint;
use hrigym_agents::run::train::{RunConfig, RunFile, TrainOptions, train};
use hrigym_sim::env::{Env, EnvConfig};
use hrigym_sim::rollout::{NoHook, run_episode};
use hrigym_sim::task::segment_range;
use tch::{Kind, Tensor, nn};

/// libtorch's global generator initialises weights: one seeded model at a time.
static SEEDED: Mutex<()> = Mutex::new(());

fn small() -> IntentDataConfig {
    IntentDataConfig {
        operators: 3,
        episodes: 3,
        seed: 5,
        ..Default::default()
    }
}

fn telemanip(cfg: hrigym_sim::task::telemanip::TelemanipConfig) -> Env {
    Env::from_scene(
        hrigym_sim::DEFAULT_SCENE,
        "telemanip",
        cfg,
        EnvConfig::default(),
    )
    .unwrap()
}

#[test]
fn a_recorded_episode_is_what_the_env_observes() {
    let cfg = small();
    let seeds = hrigym_agents::intent::data::episode_seeds(&cfg);
    for (i, k) in [(0usize, 0usize), (7, 2)] {
        let ep = record(&cfg, i, k, seeds[i]).unwrap();
        assert_eq!(ep.split, cfg.split_of(k));
        let mut env = telemanip(cfg.task_for(k));
        let layout = env.observation_layout();
        let est = segment_range(&layout, "intent_estimate").unwrap().start;
        let age = segment_range(&layout, "packet_age").unwrap().start;
        let mut obs = env.reset(Some(seeds[i])).unwrap();
        let action = vec![0.0; env.action_len()];
        let mut compared = 0;
        for row in 0..ep.estimate.len() {
            assert_eq!(
                obs[est], ep.estimate[row],
                "episode {i} row {row}: estimate"
            );
            assert!(
                (obs[age] - ep.age[row]).abs() < 1e-9,
                "episode {i} row {row}: age"
            );
            compared += 1;
            let s = env.step(&action).unwrap();
            if s.terminated || s.truncated {
                break;
            }
            obs = s.obs;
        }
        assert!(compared > 60, "compared only {compared} rows");
        assert!(
            ep.estimate.iter().any(|v| v.abs() > 0.1),
            "the operator turns the dial"
        );
    }
}

#[test]
fn a_dataset_round_trips_through_its_files_and_bad_files_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("ds");
    let cfg = small();
    let summary = generate(&cfg, &out, &|_| {}).unwrap();
    assert_eq!(summary.episodes, 9);
    let ds = load(&out).unwrap();
    assert_eq!(ds.config, cfg);
    let seeds = hrigym_agents::intent::data::episode_seeds(&cfg);
    for ep in &ds.episodes {
        let want = record(&cfg, ep.index, ep.operator, seeds[ep.index]).unwrap();
        assert_eq!(*ep, want, "episode {} reads back exactly", ep.index);
    }
    // One operator per split; windows counted per split.
    for (i, split) in Split::ALL.into_iter().enumerate() {
        let eps = ds.split(split);
        assert_eq!(eps.len(), 3, "{split:?}");
        let w = windows(&eps, cfg.window, cfg.lookahead);
        assert_eq!(w.n, summary.windows[i]);
        let expect: usize = eps.iter().map(|e| window_ends(e, 20, 20).len()).sum();
        assert_eq!(w.n, expect);
    }
    // The .npz holds the same windows.
    let file = std::fs::File::open(out.join("windows_train.npz")).unwrap();
    let mut npz = ndarray_npy::NpzReader::new(file).unwrap();
    let inputs: ndarray::Array2<f64> = npz.by_name("inputs").unwrap();
    let targets: ndarray::Array2<f64> = npz.by_name("targets").unwrap();
    let w = windows(&ds.split(Split::Train), 20, 20);
    assert_eq!(inputs.shape(), &[w.n, 20]);
    assert_eq!(inputs.iter().copied().collect::<Vec<_>>(), w.inputs);
    assert_eq!(targets.iter().copied().collect::<Vec<_>>(), w.targets);

    // A corrupted episode file is refused at its line and column.
    let f = out.join("episodes/episode_0004.csv");
    let text = std::fs::read_to_string(&f).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines[5] = lines[5].replacen(',', ",x", 2).replacen(",x", ",", 1);
    std::fs::write(&f, lines.join("\n")).unwrap();
    let err = load(&out).unwrap_err().to_string();
    assert!(
        err.contains("episode_0004.csv:6") && err.contains("estimate"),
        "{err}"
    );
    // Not a dataset, and an existing output folder.
    let err = load(tmp.path()).unwrap_err().to_string();
    assert!(err.contains("not a telemanip dataset"), "{err}");
    let err = generate(&cfg, &out, &|_| {}).unwrap_err().to_string();
    assert!(err.contains("not empty"), "{err}");
    let bad = IntentDataConfig {
        operators: 2,
        ..small()
    };
    let err = generate(&bad, &tmp.path().join("b"), &|_| {})
        .unwrap_err()
        .to_string();
    assert!(err.contains("operators"), "{err}");
    assert!(
        !tmp.path().join("b").exists(),
        "nothing written on a bad config"
    );
}

#[test]
fn attention_weights_are_distributions_and_heads_are_permutation_equivariant() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    tch::manual_seed(3);
    let vs = nn::VarStore::new(tch::Device::Cpu);
    let mha = MultiHeadAttention::new(&vs.root(), 8, 2);
    let x = Tensor::randn([3, 5, 8], (Kind::Float, tch::Device::Cpu));
    let (w, y) = mha.forward_with_weights(&x);
    assert_eq!(w.size(), [3, 2, 5, 5]);
    assert_eq!(y.size(), [3, 5, 8]);
    let sums = w.sum_dim_intlist(-1, false, Kind::Float);
    assert!(sums.allclose(&Tensor::ones_like(&sums), 1e-5, 1e-6, false));
    // Without positions, attention commutes with reordering the tokens.
    let perm = Tensor::from_slice(&[4i64, 2, 0, 1, 3]);
    let (_, yp) = mha.forward_with_weights(&x.index_select(1, &perm));
    assert!(yp.allclose(&y.index_select(1, &perm), 1e-5, 1e-6, false));
    // A query attends more to a key that matches it: scaling one token changes the weights.
    let x2 = x.copy();
    let _ = x2.narrow(1, 0, 1).g_mul_scalar_(3.0);
    let (w2, _) = mha.forward_with_weights(&x2);
    assert!(!w2.allclose(&w, 1e-4, 1e-5, false));
}

fn run_config(data: &Path, kind: &str, epochs: usize) -> RunFile<IntentRunConfig> {
    let mut learner = IntentRunConfig {
        data: Some(data.to_path_buf()),
        epochs,
        stride: 2,
        ..Default::default()
    };
    learner.model.kind = hrigym_agents::intent::model::ModelKind::parse(kind).unwrap();
    learner.adam.lr = 1e-3;
    learner.model.attention.blocks = 2;
    RunFile {
        algo: Some("intent".into()),
        run: RunConfig {
            seed: 1,
            checkpoint_every: 1,
            eval_every: 1,
            torch_threads: 1,
            ..Default::default()
        },
        learner,
    }
}

fn write_config(dir: &Path, file: &RunFile<IntentRunConfig>) -> std::path::PathBuf {
    let p = dir.join(format!("{}.toml", file.learner.model.kind.name()));
    std::fs::write(&p, toml::to_string(file).unwrap()).unwrap();
    p
}

fn opts(config: Option<&Path>, out: &Path) -> TrainOptions {
    TrainOptions {
        config: config.map(Path::to_path_buf),
        out: Some(out.to_path_buf()),
        ..Default::default()
    }
}

#[test]
fn both_networks_learn_resume_exactly_and_stop_early() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("ds");
    generate(&small(), &data, &|_| {}).unwrap();
    let ds = load(&data).unwrap();
    let val = windows(&ds.split(Split::Validation), 20, 20);
    for kind in ["lstm", "attention"] {
        let cfg = write_config(tmp.path(), &run_config(&data, kind, 4));
        let straight = tmp.path().join(format!("{kind}-straight"));
        let out = train::<IntentLearner>(&opts(Some(&cfg), &straight)).unwrap();
        assert!(out.finished() && out.iteration == 4);
        let lines: Vec<serde_json::Value> = std::fs::read_to_string(straight.join("metrics.jsonl"))
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        let loss = |i: usize| lines[i]["train/loss"].as_f64().unwrap();
        assert!(loss(3) < loss(0), "{kind}: training loss falls: {lines:?}");
        // The trained network beats holding the last value a few steps ahead.
        let (model, _) = load_model(&straight).unwrap();
        // The libtorch-free network the policies (and Python) use predicts what libtorch does.
        let path = straight.join("checkpoint.safetensors");
        let ck = RawCheckpoint::load(&path, "intent").unwrap();
        let net =
            IntentNet::from_checkpoint(&ck, &path, model.config(), model.scale(), true).unwrap();
        let mut worst = 0f64;
        for win in val.inputs.chunks_exact(val.window).take(200) {
            for (a, b) in net.predict(win).iter().zip(model.predict(win)) {
                worst = worst.max((a - b).abs() / model.scale());
            }
        }
        assert!(
            worst < 1e-4,
            "{kind}: largest difference {worst} (in scale units)"
        );
        // A config the weights do not fit (the LSTM's width, the attention's convolution).
        let mut other = model.config().clone();
        other.lstm.hidden += 1;
        other.attention.ff += 1;
        let err = IntentNet::from_checkpoint(&ck, &path, &other, model.scale(), true)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("has shape") && err.contains("another model config"),
            "{err}"
        );
        let (mse, hold) = (model_mse(&model, &val), hold_mse(&val));
        assert!(
            mse[9] < hold[9],
            "{kind}: m = 10 MSE {} vs hold {}",
            mse[9],
            hold[9]
        );

        // Stopped after 2, resumed: byte-identical metrics and checkpoint.
        let resumed = tmp.path().join(format!("{kind}-resumed"));
        let mut o = opts(Some(&cfg), &resumed);
        o.stop_after = Some(2);
        assert!(!train::<IntentLearner>(&o).unwrap().finished());
        let mut o = opts(None, &resumed);
        o.out = None;
        o.resume = Some(resumed.clone());
        assert!(train::<IntentLearner>(&o).unwrap().finished());
        for f in ["metrics.jsonl", "checkpoint.safetensors"] {
            assert_eq!(
                std::fs::read(straight.join(f)).unwrap(),
                std::fs::read(resumed.join(f)).unwrap(),
                "{kind}: {f} differs after a resume"
            );
        }
    }
    // Early stopping: with no learning the validation loss never improves after epoch 1.
    let mut file = run_config(&data, "lstm", 50);
    file.learner.adam.lr = 0.0;
    file.learner.patience = 2;
    let cfg = write_config(tmp.path(), &file);
    let out = train::<IntentLearner>(&opts(Some(&cfg), &tmp.path().join("early"))).unwrap();
    assert!(out.converged && out.finished(), "{out:?}");
    assert_eq!(out.iteration, 3, "best at 1, then 2 epochs of patience");
    // keep_best = false ([glove-telemanip]'s fixed epochs): the run yields its last epoch's
    // weights, in libtorch and in the libtorch-free network alike, where the default yields the
    // best validation epoch's.
    // Adam at 3.0 overshoots, so the best validation epoch is not the last (asserted below).
    let mut file = run_config(&data, "lstm", 3);
    file.learner.adam.lr = 3.0;
    let mut last = file.clone();
    last.learner.keep_best = false;
    let (a, b) = (tmp.path().join("keep-best"), tmp.path().join("keep-last"));
    let cfg_a = write_config(tmp.path(), &file);
    train::<IntentLearner>(&opts(Some(&cfg_a), &a)).unwrap();
    let cfg_b = tmp.path().join("last.toml");
    std::fs::write(&cfg_b, toml::to_string(&last).unwrap()).unwrap();
    train::<IntentLearner>(&opts(Some(&cfg_b), &b)).unwrap();
    let metrics = |d: &Path| std::fs::read_to_string(d.join("metrics.jsonl")).unwrap();
    assert_eq!(
        metrics(&a),
        metrics(&b),
        "the setting changes what a run yields, not training"
    );
    let (best_model, _) = load_model(&a).unwrap();
    let (last_model, _) = load_model(&b).unwrap();
    let path = b.join("checkpoint.safetensors");
    let ck = RawCheckpoint::load(&path, "intent").unwrap();
    let cfg = last_model.config().clone();
    let net_last = IntentNet::from_checkpoint(&ck, &path, &cfg, last_model.scale(), false).unwrap();
    let net_best = IntentNet::from_checkpoint(&ck, &path, &cfg, last_model.scale(), true).unwrap();
    let win = &val.inputs[..val.window];
    let close = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .all(|(p, q)| (p - q).abs() < 1e-4 * last_model.scale())
    };
    assert!(close(&net_last.predict(win), &last_model.predict(win)));
    assert!(close(&net_best.predict(win), &best_model.predict(win)));
    let lines: Vec<serde_json::Value> = metrics(&a)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let best_epoch = lines[2]["val/best_epoch"].as_f64().unwrap();
    assert!(
        best_epoch < 3.0,
        "best epoch {best_epoch}: the test needs an earlier one"
    );
    assert!(
        !close(&last_model.predict(win), &best_model.predict(win)),
        "best epoch {best_epoch}: the last epoch's weights differ from it"
    );
}

#[test]
fn the_predictive_policies_drive_a_non_privileged_env() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("ds");
    generate(&small(), &data, &|_| {}).unwrap();
    let cfg = write_config(tmp.path(), &run_config(&data, "lstm", 2));
    let run = tmp.path().join("lstm");
    train::<IntentLearner>(&opts(Some(&cfg), &run)).unwrap();
    let mut env = telemanip(Default::default());
    let mut driver = make_driver_with("predictive-lstm", &env, Some(&run)).unwrap();
    assert!(!driver.is_privileged());
    let end = run_episode(&mut env, &mut driver, 11, &mut NoHook).unwrap();
    let tele = end.metrics.telemanip.unwrap();
    // The naive controller on the same episode (the received estimate, held): even 2 epochs of
    // the lookahead beat it here (0.0015 against 0.0033 rad^2); a policy that tracked the wrong
    // signal would not.
    let mut naive = make_driver_with("naive", &env, None).unwrap();
    let base = run_episode(&mut env, &mut naive, 11, &mut NoHook)
        .unwrap()
        .metrics
        .telemanip
        .unwrap();
    assert!(
        tele.angle_mse.is_finite() && tele.angle_mse < base.angle_mse,
        "{tele:?} against naive {base:?}"
    );
    // The wrong network, no run, and a privileged env are refused by name.
    let err = make_driver_with("predictive-attention", &env, Some(&run)).unwrap_err();
    assert!(
        err.to_string().contains("trained the lstm network"),
        "{err}"
    );
    let err = make_driver_with("predictive-lstm", &env, None).unwrap_err();
    assert!(err.to_string().contains("--policy-run"), "{err}");
    let privileged = telemanip(hrigym_sim::task::telemanip::TelemanipConfig {
        privileged: true,
        ..Default::default()
    });
    let err = make_driver_with("predictive-lstm", &privileged, Some(&run)).unwrap_err();
    assert!(err.to_string().contains("privileged = false"), "{err}");
}
