//! InfoGAIL on a small generated grasp study: the environment's transitions, the scores and GAE
//! against hand computations, bad input named, behaviour cloning that beats the zero action,
//! a discriminator and posterior that learn, an exact resume, and the evaluation's tables.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use hrigym_agents::grasp_data::{PreprocessConfig, preprocess_dir};
use hrigym_agents::infogail::config::InfoGailConfig;
use hrigym_agents::infogail::data::{DatasetId, FeatureSet, GraspSet};
use hrigym_agents::infogail::eval::{evaluate, scores};
use hrigym_agents::infogail::generate::{Spec, generate};
use hrigym_agents::infogail::learner::{InfoGailLearner, load};
use hrigym_agents::rl::gae::gae_episodes;
use hrigym_agents::run::Learner;
use hrigym_agents::run::train::{RunConfig, RunFile, TrainOptions, train};

static SEEDED: Mutex<()> = Mutex::new(());

/// A 4-participant study (72 movements), preprocessed once per test binary.
fn data() -> &'static Path {
    static DIR: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &DIR.get_or_init(|| {
        let tmp = tempfile::tempdir().unwrap();
        let raw = tmp.path().join("raw");
        let cfg = hrigym_sim::human::dataset::DatasetConfig {
            participants: 4,
            per_goal: 2,
            ..Default::default()
        };
        hrigym_sim::human::dataset::generate(&cfg, &raw).unwrap();
        let mdp = tmp.path().join("mdp");
        preprocess_dir(&raw, &mdp, &PreprocessConfig::default()).unwrap();
        (tmp, mdp)
    })
    .1
}

fn small() -> InfoGailConfig {
    InfoGailConfig {
        data: Some(data().to_path_buf()),
        dataset: DatasetId::B,
        features: FeatureSet::All,
        episodes: 6,
        pairs_per_episode: 300,
        code_sample: 60,
        bc_folds: 2,
        bc_epochs: 20,
        minibatch: 100,
        ..Default::default()
    }
}

fn run_opts(dir: &Path, name: &str, learner: InfoGailConfig) -> TrainOptions {
    let file = RunFile {
        algo: Some("infogail".into()),
        run: RunConfig {
            seed: 3,
            checkpoint_every: 1,
            eval_every: 4,
            torch_threads: 1,
            ..Default::default()
        },
        learner,
    };
    let cfg = dir.join(format!("{name}.toml"));
    std::fs::write(&cfg, toml::to_string(&file).unwrap()).unwrap();
    TrainOptions {
        config: Some(cfg),
        out: Some(dir.join(name)),
        ..Default::default()
    }
}

fn metric(dir: &Path, iteration: usize, key: &str) -> f64 {
    let text = std::fs::read_to_string(dir.join("metrics.jsonl")).unwrap();
    text.lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .find(|v| v["iteration"].as_u64() == Some(iteration as u64))
        .and_then(|v| v[key].as_f64())
        .unwrap_or_else(|| panic!("no {key} at iteration {iteration}"))
}

#[test]
fn scores_and_gae_match_hand_computations() {
    // truth 0 0 1 1 2, predicted 0 1 1 1 0.
    let s = scores(&[0, 0, 1, 1, 2], &[0, 1, 1, 1, 0], 3);
    assert_eq!(s.support, vec![2, 2, 1]);
    assert_eq!(s.precision, vec![0.5, 2.0 / 3.0, 0.0]);
    assert_eq!(s.recall, vec![0.5, 1.0, 0.0]);
    assert!((s.f1[1] - 0.8).abs() < 1e-12 && s.f1[2] == 0.0);
    assert!((s.accuracy - 0.6).abs() < 1e-12);
    assert!((s.macro_f1 - (0.5 + 0.8) / 3.0).abs() < 1e-12);
    // Two trajectories, [1, 2] and [3]; gamma 0.5, lambda 0.5.
    let (adv, ret) = gae_episodes(&[1.0, 2.0, 3.0], &[0.5, 1.0, 2.0], &[0, 2, 3], 0.5, 0.5);
    let d1 = 2.0 - 1.0; // the end is terminal
    let d0 = 1.0 + 0.5 * 1.0 - 0.5;
    assert_eq!(adv, vec![d0 + 0.25 * d1, d1, 1.0]);
    assert_eq!(ret, vec![adv[0] + 0.5, adv[1] + 1.0, 3.0]);
}

#[test]
fn generated_steps_add_the_action_to_the_newest_frame_and_last_as_long_as_the_expert() {
    hrigym_agents::init_torch(None);
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let l = InfoGailLearner::new(&small(), 1).unwrap();
    let set = l.set();
    let e = &set.experts[0];
    let specs = [
        Spec {
            expert: 0,
            start: e.starts[2],
            code: 0,
        },
        Spec {
            expert: 1,
            start: 0,
            code: 1,
        },
    ];
    let r = generate(l.nets(), set, &specs, None);
    let (sl, d) = (set.state_len(), set.dims);
    assert_eq!(r.offsets[1], e.len - e.starts[2]);
    assert_eq!(r.offsets[2] - r.offsets[1], set.experts[1].len);
    // The first state is the expert's at the start.
    let first: Vec<f32> = e.states[e.starts[2] * sl..(e.starts[2] + 1) * sl]
        .iter()
        .map(|v| *v as f32)
        .collect();
    assert_eq!(&r.states[..sl], &first[..]);
    for p in 0..r.offsets[1] - 1 {
        let (s0, s1) = (
            &r.states[p * sl..(p + 1) * sl],
            &r.states[(p + 1) * sl..(p + 2) * sl],
        );
        assert_eq!(&s1[..sl - d], &s0[d..], "the window shifts");
        for k in 0..d {
            let want = s0[sl - d + k] as f64 + r.actions[p * d + k] as f64;
            assert!((s1[sl - d + k] as f64 - want).abs() < 1e-4);
        }
    }
    assert!(r.codes[..r.offsets[1]].iter().all(|c| *c == 0));
    // Noise from the caller's generator: the same seed, the same trajectories.
    let mut a = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(9);
    let mut b = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(9);
    let ra = generate(l.nets(), set, &specs, Some(&mut a));
    let rb = generate(l.nets(), set, &specs, Some(&mut b));
    assert_eq!(ra.actions, rb.actions);
    assert_ne!(ra.actions, r.actions);
}

#[test]
fn bad_data_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let err = GraspSet::load(tmp.path(), DatasetId::A, FeatureSet::All, "train")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("A_all_train.npz") && err.contains("hrigym data preprocess"),
        "{err}"
    );
    // An .npz without the trajectory arrays.
    let f = tmp.path().join("B_all_train.npz");
    let mut npz = ndarray_npy::NpzWriter::new(std::fs::File::create(&f).unwrap());
    npz.add_array("codes", &ndarray::Array2::<f64>::zeros((2, 2)))
        .unwrap();
    npz.finish().unwrap();
    let err = GraspSet::load(tmp.path(), DatasetId::B, FeatureSet::All, "train")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("'features'") && err.contains("B_all_train.npz"),
        "{err}"
    );
    // Dataset A's file read as B: the class count is checked.
    let err = GraspSet::load(data(), DatasetId::A, FeatureSet::All, "train").map(|s| s.classes);
    assert_eq!(err.unwrap(), 3);
    let cfg = InfoGailConfig {
        line_search_shrink: 1.5,
        ..small()
    };
    let err = InfoGailLearner::new(&cfg, 0).unwrap_err().to_string();
    assert!(err.contains("learner.line_search_shrink"), "{err}");
    let cfg = InfoGailConfig {
        data: None,
        ..small()
    };
    let err = InfoGailLearner::new(&cfg, 0).unwrap_err().to_string();
    assert!(err.contains("--data"), "{err}");
}

#[test]
fn bc_beats_the_zero_action_and_the_adversaries_learn() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let cfg = InfoGailConfig {
        episodes: 30,
        d_lr: 1e-3,
        q_lr: 1e-3,
        ..small()
    };
    let out = train::<InfoGailLearner>(&run_opts(tmp.path(), "learn", cfg)).unwrap();
    assert!(out.finished());
    let dir = tmp.path().join("learn");
    // The zero action's MSE in action standard deviations is 1 + mean^2/var >= 1.
    for fold in 1..=2 {
        let v = metric(&dir, fold, "bc/val_loss");
        assert!(
            v < 0.6,
            "fold {fold}: BC validation MSE {v} (the zero action scores >= 1)"
        );
    }
    let first = metric(&dir, 3, "train/d_loss");
    let last = metric(&dir, 32, "train/d_loss");
    assert!(last < first, "discriminator loss {first} -> {last}");
    assert!(metric(&dir, 32, "train/d_generated") > metric(&dir, 32, "train/d_expert"));
    let acc = metric(&dir, 32, "val/q_target_accuracy");
    assert!(
        acc > 0.6,
        "target posterior accuracy {acc} on held-out generated pairs (chance 0.5)"
    );
    assert!(
        metric(&dir, 32, "train/step_accepted") == 1.0
            || metric(&dir, 31, "train/step_accepted") == 1.0
    );
    assert!(metric(&dir, 32, "train/kl") <= 0.01);
    for f in [
        "fig_bc_loss.png",
        "fig_d_q_losses.png",
        "fig_reward_value_trpo.png",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    // The evaluation: five starts, the paper's values beside, scores in range.
    let l = load(&dir).unwrap();
    let r = evaluate(&l, data()).unwrap();
    assert_eq!(r.starts.len(), 5);
    assert_eq!(r.paper_macro_f1[2], 0.91);
    assert_eq!(r.choice_accuracy.len(), 5);
    for j in 0..5 {
        // Right = chose the true code and named it, or chose a wrong code and named another.
        let (c, a, acc) = (
            r.choice_accuracy[j],
            r.posterior_agreement[j],
            r.starts[j].accuracy,
        );
        assert!(
            acc <= c + (1.0 - a) + 1e-9,
            "start {j}: accuracy {acc}, choice {c}, agreement {a}"
        );
    }
    let n: usize = r.starts[0].support.iter().sum();
    let test = GraspSet::load(data(), DatasetId::B, FeatureSet::All, "test").unwrap();
    assert_eq!(n, test.experts.len());
    for s in r.starts.iter().chain(&r.baseline_starts) {
        assert!((0.0..=1.0).contains(&s.macro_f1) && (0.0..=1.0).contains(&s.accuracy));
    }
    assert!(
        r.baseline_starts.iter().all(|s| s.accuracy > 0.6),
        "the supervised baseline separates S from L: {:?}",
        r.baseline_starts
            .iter()
            .map(|s| s.accuracy)
            .collect::<Vec<_>>()
    );
}

#[test]
fn the_wgan_critic_keeps_its_weights_clipped_and_the_bonus_shifts_every_reward() {
    hrigym_agents::init_torch(None);
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let cfg = InfoGailConfig {
        discriminator: hrigym_agents::infogail::config::DiscriminatorKind::Wgan,
        d_lr: 5e-3,
        bc_folds: 0,
        ..small()
    };
    // The same seed gives the same weights: only the bonus differs.
    let plain = InfoGailLearner::new(&cfg, 2).unwrap();
    let bonus = InfoGailLearner::new(
        &InfoGailConfig {
            reward_bonus: 2.0,
            ..cfg.clone()
        },
        2,
    )
    .unwrap();
    let spec = [Spec {
        expert: 0,
        start: 0,
        code: 0,
    }];
    let r0 = plain.rewards(&generate(plain.nets(), plain.set(), &spec, None));
    let r1 = bonus.rewards(&generate(bonus.nets(), bonus.set(), &spec, None));
    assert!(!r0.is_empty() && r0.len() == r1.len());
    for (a, b) in r0.iter().zip(&r1) {
        assert!((b - a - 2.0).abs() < 1e-5, "{a} + 2 != {b}");
    }
    let mut l = plain;
    for it in 1..=3 {
        let m = l.train_step(it).unwrap();
        let d = m.iter().find(|(k, _)| k == "train/d_loss").unwrap().1;
        assert!(d.is_finite(), "critic loss {d}");
    }
    let most = l
        .nets()
        .params("d")
        .iter()
        .map(|p| p.abs().max().double_value(&[]))
        .fold(0.0, f64::max);
    assert!(
        most <= 0.01 + 1e-7 && most > 0.0,
        "largest critic weight {most}"
    );
}

#[test]
fn a_resumed_run_continues_bit_for_bit() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let cfg = InfoGailConfig {
        bc_epochs: 3,
        ..small()
    };
    let straight =
        train::<InfoGailLearner>(&run_opts(tmp.path(), "straight", cfg.clone())).unwrap();
    assert!(straight.finished());
    // Stop inside BC (after fold 1) and again inside the InfoGAIL episodes.
    let mut opts = run_opts(tmp.path(), "resumed", cfg);
    opts.stop_after = Some(1);
    assert!(!train::<InfoGailLearner>(&opts).unwrap().finished());
    for stop in [Some(3), None] {
        let resume = TrainOptions {
            resume: Some(tmp.path().join("resumed")),
            stop_after: stop,
            ..Default::default()
        };
        train::<InfoGailLearner>(&resume).unwrap();
    }
    let read = |run: &str, f: &str| std::fs::read(tmp.path().join(run).join(f)).unwrap();
    assert_eq!(
        String::from_utf8(read("straight", "metrics.jsonl")).unwrap(),
        String::from_utf8(read("resumed", "metrics.jsonl")).unwrap()
    );
    assert!(
        read("straight", "checkpoint.safetensors") == read("resumed", "checkpoint.safetensors")
    );
}
