//! End to end: `hrigym train phase-ann` writes a complete run folder; a run stopped (or
//! interrupted with Ctrl-C) and resumed gives byte-identical metrics and checkpoint to a straight
//! run; `eval-predictors --checkpoint` scores the saved detector exactly as training it in
//! process would; bad configs, folders and checkpoints are clear errors that change nothing.

mod common;

use std::path::{Path, PathBuf};

use common::{fails, generate, hrigym, ok, s};

/// A small grasp dataset (4 participants: 2 training, 2 evaluation).
fn dataset(dir: &Path) -> PathBuf {
    let d = dir.join("grasp");
    generate("grasp", 4, 2, &d);
    d
}

fn config(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn train(args: &[&str]) -> std::process::Output {
    let mut v = vec!["train", "phase-ann"];
    v.extend_from_slice(args);
    hrigym(&v)
}

#[test]
fn a_stopped_and_resumed_run_equals_a_straight_run() {
    let tmp = tempfile::tempdir().unwrap();
    let data = dataset(tmp.path());
    let cfg = config(
        tmp.path(),
        "cfg.toml",
        "[run]\ncheckpoint_every = 7\neval_every = 5\n[learner.model]\nepochs = 40\n",
    );
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let common = ["--config", s(&cfg), "--dataset", s(&data), "--seed", "3"];
    let mut args = common.to_vec();
    args.extend(["--out", s(&a)]);
    let out = ok(&train(&args));
    assert!(out.contains("finished at iteration 40/40"), "{out}");
    let mut args = common.to_vec();
    args.extend(["--out", s(&b), "--stop-after", "20"]);
    let out = ok(&train(&args));
    assert!(out.contains("stopped at iteration 20/40"), "{out}");
    assert!(out.contains("--resume"), "{out}");
    ok(&train(&["--resume", s(&b)]));
    for f in ["metrics.jsonl", "checkpoint.safetensors", "config.toml"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs"
        );
    }
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(a.join("metrics.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 40);
    assert_eq!(lines[39]["iteration"], 40);
    assert!(lines[4]["val/accuracy"].is_number(), "evaluated every 5");
    assert!(lines[3].get("val/accuracy").is_none());
    let (first, last) = (
        lines[0]["train/loss"].as_f64().unwrap(),
        lines[39]["train/loss"].as_f64().unwrap(),
    );
    assert!(last < first, "the loss falls: {first} -> {last}");
    let cfg = std::fs::read_to_string(a.join("config.toml")).unwrap();
    assert!(
        cfg.contains("algo = \"phase-ann\"") && cfg.contains("seed = 3"),
        "{cfg}"
    );
    for f in ["train_loss.png", "val_accuracy.png"] {
        assert!(a.join("plots").join(f).is_file(), "{f}");
    }
    assert_eq!(
        std::fs::read_dir(b.join("tb")).unwrap().count(),
        2,
        "one event file per invocation"
    );
    // One machine line per invocation, with the iteration it started from.
    let hosts = |d: &Path| -> Vec<serde_json::Value> {
        std::fs::read_to_string(d.join("hosts.jsonl"))
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect()
    };
    let (ha, hb) = (hosts(&a), hosts(&b));
    assert_eq!(ha.len(), 1);
    assert_eq!(
        hb.iter()
            .map(|h| h["iteration"].as_u64().unwrap())
            .collect::<Vec<_>>(),
        [0, 20]
    );
    assert_eq!(ha[0]["cpu"], hb[1]["cpu"]);
    assert_eq!(hb[1]["torch_threads"], 1);
    // Resuming a finished run changes nothing.
    ok(&train(&["--resume", s(&a)]));
    assert_eq!(
        std::fs::read(a.join("metrics.jsonl")).unwrap(),
        std::fs::read(b.join("metrics.jsonl")).unwrap()
    );
}

/// Starts `train phase-ann` into `run` and waits until it has logged `lines` iterations.
fn start_training(cfg: &Path, data: &Path, run: &Path, lines: usize) -> std::process::Child {
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_hrigym"))
        .args([
            "train",
            "phase-ann",
            "--config",
            s(cfg),
            "--dataset",
            s(data),
            "--out",
            s(run),
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let metrics = run.join("metrics.jsonl");
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(&metrics)
        .map(|m| m.lines().count())
        .unwrap_or(0)
        < lines
    {
        assert!(t0.elapsed().as_secs() < 120, "training never started");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    child
}

#[test]
fn ctrl_c_writes_a_checkpoint_that_resumes_exactly() {
    use std::io::Read;
    let tmp = tempfile::tempdir().unwrap();
    let data = dataset(tmp.path());
    let cfg = config(
        tmp.path(),
        "cfg.toml",
        "[run]\ncheckpoint_every = 1000000\n[learner.model]\nepochs = 1000000\n",
    );
    let run = tmp.path().join("int");
    let mut child = start_training(&cfg, &data, &run, 10);
    let metrics = run.join("metrics.jsonl");
    let pid = child.id().to_string();
    assert!(
        std::process::Command::new("kill")
            .args(["-INT", &pid])
            .status()
            .unwrap()
            .success()
    );
    let status = child.wait().unwrap();
    let mut out = String::new();
    child
        .stdout
        .take()
        .unwrap()
        .read_to_string(&mut out)
        .unwrap();
    assert_eq!(status.code(), Some(130), "{out}");
    assert!(out.contains("interrupted at iteration"), "{out}");
    let n: usize = out
        .split("interrupted at iteration ")
        .nth(1)
        .and_then(|r| r.split('/').next())
        .and_then(|v| v.parse().ok())
        .unwrap();
    assert_eq!(
        std::fs::read_to_string(&metrics).unwrap().lines().count(),
        n
    );
    // The same run stopped at the same iteration has the same checkpoint.
    let straight = tmp.path().join("straight");
    let n_s = n.to_string();
    ok(&train(&[
        "--config",
        s(&cfg),
        "--dataset",
        s(&data),
        "--out",
        s(&straight),
        "--stop-after",
        &n_s,
    ]));
    assert_eq!(
        std::fs::read(run.join("checkpoint.safetensors")).unwrap(),
        std::fs::read(straight.join("checkpoint.safetensors")).unwrap()
    );
    assert_eq!(
        std::fs::read(&metrics).unwrap(),
        std::fs::read(straight.join("metrics.jsonl")).unwrap()
    );
}

fn strip_latency(json: &str) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_str(json).unwrap();
    for r in v.as_array_mut().unwrap() {
        r.as_object_mut().unwrap().remove("latency_us");
    }
    v
}

#[test]
fn eval_predictors_scores_the_saved_detector_as_in_process_training_would() {
    let tmp = tempfile::tempdir().unwrap();
    let data = dataset(tmp.path());
    // The in-process detector trains on every training participant with the preset settings.
    let cfg = config(
        tmp.path(),
        "cfg.toml",
        "[learner]\nvalidation_participants = 0\n",
    );
    let run = tmp.path().join("run");
    ok(&train(&[
        "--config",
        s(&cfg),
        "--dataset",
        s(&data),
        "--out",
        s(&run),
    ]));
    let eval = |extra: &[&str], out: &str| {
        let mut a = vec![
            "eval-predictors",
            "--task",
            "reach",
            "--dataset",
            s(&data),
            "--json",
            "--out",
        ];
        let o = tmp.path().join(out);
        let o = o.to_str().unwrap().to_string();
        a.push(&o);
        a.extend_from_slice(extra);
        strip_latency(&ok(&hrigym(&a)))
    };
    let trained_here = eval(&[], "r1");
    let loaded = eval(&["--checkpoint", s(&run)], "r2");
    assert_eq!(trained_here, loaded);
    let md = std::fs::read_to_string(tmp.path().join("r2/report.md")).unwrap();
    assert!(md.contains("loaded from run"), "{md}");
    // A reach detector is refused on the walking benchmark.
    let walk = tmp.path().join("walk");
    generate("walk", 3, 1, &walk);
    fails(
        &hrigym(&[
            "eval-predictors",
            "--task",
            "walk",
            "--dataset",
            s(&walk),
            "--out",
            s(&tmp.path().join("r3")),
            "--checkpoint",
            s(&run),
        ]),
        &["Reach", "not Walk"],
    );
    // Trains a walking detector from config file `cfg` into `out`; its resolved config.
    let train_walk = |cfg: &Path, out: &Path| {
        ok(&train(&[
            "--config",
            s(cfg),
            "--task",
            "walk",
            "--dataset",
            s(&walk),
            "--out",
            s(out),
        ]));
        std::fs::read_to_string(out.join("config.toml")).unwrap()
    };
    // A walking detector trained with the defaults gets eval-predictors' walking settings
    // (features over samples 10 apart, labels by displacement) and scores as the in-process one.
    let walk_run = tmp.path().join("walk_run");
    let resolved = train_walk(&cfg, &walk_run);
    assert!(
        resolved.contains("span = 10") && resolved.contains("homing_by = \"displacement\""),
        "{resolved}"
    );
    // A field the file sets keeps its value; the others take the walking settings.
    let partial = config(
        tmp.path(),
        "partial.toml",
        "[learner]\nvalidation_participants = 0\n[learner.model]\nspan = 4\nepochs = 5\n",
    );
    let resolved = train_walk(&partial, &tmp.path().join("partial_run"));
    assert!(
        resolved.contains("span = 4") && resolved.contains("homing_by = \"displacement\""),
        "{resolved}"
    );
    let walk_eval = |extra: &[&str], out: &str| {
        let o = tmp.path().join(out);
        let mut a = vec![
            "eval-predictors",
            "--task",
            "walk",
            "--dataset",
            s(&walk),
            "--json",
            "--out",
            o.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        strip_latency(&ok(&hrigym(&a)))
    };
    assert_eq!(
        walk_eval(&[], "w1"),
        walk_eval(&["--checkpoint", s(&walk_run)], "w2")
    );
}

#[test]
fn bad_configs_folders_and_checkpoints_are_clear_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let data = dataset(tmp.path());
    let d = s(&data);
    let out = tmp.path().join("o");
    let o = s(&out);
    let bad = config(tmp.path(), "unknown.toml", "[learner]\nepoch = 3\n");
    fails(
        &train(&["--config", s(&bad), "--dataset", d, "--out", o]),
        &["unknown.toml", "unknown field `epoch`"],
    );
    let bad = config(tmp.path(), "type.toml", "[run]\nseed = \"zero\"\n");
    fails(
        &train(&["--config", s(&bad), "--dataset", d, "--out", o]),
        &["type.toml", "line 2", "seed", "expected u64"],
    );
    let bad = config(tmp.path(), "neg.toml", "[learner.model]\nepochs = -5\n");
    fails(
        &train(&["--config", s(&bad), "--dataset", d, "--out", o]),
        &["neg.toml", "epochs", "expected usize"],
    );
    let seeded = config(tmp.path(), "seed.toml", "[run]\nseed = 1\n");
    fails(
        &train(&[
            "--config",
            s(&seeded),
            "--seed",
            "2",
            "--dataset",
            d,
            "--out",
            o,
        ]),
        &["--seed", "contradicts run.seed = 1"],
    );
    fails(&train(&["--out", o]), &["needs a dataset"]);
    assert!(!out.exists(), "a failed start leaves no run folder");
    fails(
        &hrigym(&["train", "ppo-wizard", "--dataset", d]),
        &["invalid value 'ppo-wizard'", "phase-ann"],
    );
    // A non-empty --out is refused unless --force.
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("keep.txt"), "mine").unwrap();
    let small = config(tmp.path(), "small.toml", "[learner.model]\nepochs = 3\n");
    fails(
        &train(&["--config", s(&small), "--dataset", d, "--out", o]),
        &["is not empty", "--force"],
    );
    assert!(out.join("keep.txt").is_file());
    ok(&train(&[
        "--config",
        s(&small),
        "--dataset",
        d,
        "--out",
        o,
        "--force",
    ]));
    assert!(!out.join("keep.txt").exists());
    // Resume: not a run, a truncated checkpoint, a foreign file, a conflicting flag.
    fails(
        &train(&["--resume", s(tmp.path())]),
        &["is not a run folder"],
    );
    fails(
        &train(&["--resume", o, "--seed", "4"]),
        &["a resumed run keeps the config"],
    );
    let ckpt = out.join("checkpoint.safetensors");
    let good = std::fs::read(&ckpt).unwrap();
    let metrics = std::fs::read(out.join("metrics.jsonl")).unwrap();
    std::fs::write(&ckpt, &good[..good.len() / 2]).unwrap();
    fails(
        &train(&["--resume", o]),
        &["checkpoint.safetensors", "truncated"],
    );
    std::fs::write(&ckpt, b"hello").unwrap();
    fails(&train(&["--resume", o]), &["checkpoint.safetensors"]);
    assert_eq!(
        std::fs::read(out.join("metrics.jsonl")).unwrap(),
        metrics,
        "nothing touched"
    );
    std::fs::write(&ckpt, &good).unwrap();
    // A predictor's run is no policy; a plain folder is no run.
    for policy in [o, s(tmp.path())] {
        let e = hrigym(&[
            "eval-controllers",
            "--task",
            "handover-h2r",
            "--policy",
            policy,
            "--episodes",
            "1",
        ]);
        let needle = if policy == o {
            "trains a predictor, not a policy"
        } else {
            "is not a run folder"
        };
        fails(&e, &[needle]);
    }
    fails(
        &hrigym(&[
            "render",
            "--task",
            "handover-h2r",
            "--policy",
            o,
            "--out",
            s(&tmp.path().join("never.mp4")),
        ]),
        &["trains a predictor, not a policy"],
    );
    // A run of another algorithm, and of an unknown one.
    let cfg_path = out.join("config.toml");
    let text = std::fs::read_to_string(&cfg_path).unwrap();
    let with_algo = |a: &str| {
        std::fs::write(
            &cfg_path,
            text.replace("algo = \"phase-ann\"", &format!("algo = \"{a}\"")),
        )
        .unwrap()
    };
    with_algo("ppo");
    fails(
        &train(&["--resume", o]),
        &["is a 'ppo' run, not a 'phase-ann' run"],
    );
    with_algo("sac");
    fails(&train(&["--resume", o]), &["'sac'", "phase-ann", "ppo"]);
}

#[test]
fn a_killed_run_resumes_from_its_last_checkpoint_and_leaves_no_litter() {
    let tmp = tempfile::tempdir().unwrap();
    let data = dataset(tmp.path());
    let cfg = config(
        tmp.path(),
        "cfg.toml",
        "[run]\ncheckpoint_every = 1\n[learner.model]\nepochs = 1000000\n",
    );
    let run = tmp.path().join("killed");
    let child = start_training(&cfg, &data, &run, 20);
    let metrics = run.join("metrics.jsonl");
    std::process::Command::new("kill")
        .args(["-KILL", &child.id().to_string()])
        .status()
        .unwrap();
    let mut child = child;
    child.wait().unwrap();
    // The checkpoint on disk is whole; resuming continues from it.
    let out = ok(&train(&["--resume", s(&run), "--stop-after", "3"]));
    assert!(out.contains("stopped at iteration"), "{out}");
    let names: Vec<String> = std::fs::read_dir(&run)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial-"))
        .collect();
    assert!(names.is_empty(), "litter left: {names:?}");
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(&metrics)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let its: Vec<u64> = lines
        .iter()
        .map(|l| l["iteration"].as_u64().unwrap())
        .collect();
    assert!(
        its.windows(2).all(|w| w[1] == w[0] + 1),
        "iterations continue without gaps or repeats"
    );
}
