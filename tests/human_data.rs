//! End to end: the study-sized synthetic grasp dataset, generated and preprocessed through the
//! command line, shows the study's separability ([infogail-thesis]): object size is recognised from the
//! aperture clearly better between small and large than among small, medium and large.

mod common;

use common::hrigym;
use hrigym_agents::grasp_data::{PreprocessConfig, Trajectory, load_trajectories, split};

/// Nearest-class-mean accuracy of the size class from the trajectory's maximum aperture.
fn accuracy(trajs: &[Trajectory], classes: &[usize]) -> f64 {
    let (train, test) = split(trajs, classes, 0.8, 0);
    let feature = |t: &Trajectory| t.features.iter().map(|f| f[2]).fold(f64::MIN, f64::max);
    let means: Vec<f64> = classes
        .iter()
        .map(|&c| {
            let v: Vec<f64> = train
                .iter()
                .filter(|&&i| trajs[i].class == c)
                .map(|&i| feature(&trajs[i]))
                .collect();
            v.iter().sum::<f64>() / v.len() as f64
        })
        .collect();
    let correct = test
        .iter()
        .filter(|&&i| {
            let f = feature(&trajs[i]);
            let k = (0..classes.len())
                .min_by(|a, b| (f - means[*a]).abs().total_cmp(&(f - means[*b]).abs()))
                .unwrap();
            classes[k] == trajs[i].class
        })
        .count();
    correct as f64 / test.len() as f64
}

#[test]
fn study_sized_dataset_separates_small_and_large_better_than_three_sizes() {
    let tmp = tempfile::tempdir().unwrap();
    let raw = tmp.path().join("raw");
    let out = hrigym(&[
        "data",
        "generate",
        "--kind",
        "grasp",
        "--seed",
        "0",
        "--out",
        raw.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("720 movements"));
    let manifest = std::fs::read_to_string(raw.join("manifest.csv")).unwrap();
    assert_eq!(manifest.lines().count(), 721);
    assert!(raw.join("config.toml").is_file() && raw.join("truth/summary.csv").is_file());

    let (trajs, dropped, _) = load_trajectories(&raw, &PreprocessConfig::default()).unwrap();
    assert!(
        dropped.len() <= 10,
        "{} all-NaN trajectories",
        dropped.len()
    );
    let three = accuracy(&trajs, &[0, 1, 2]);
    let two = accuracy(&trajs, &[0, 2]);
    eprintln!("size from maximum aperture: S/M/L {three:.3}, S/L {two:.3}");
    assert!(two > 0.85, "S/L accuracy {two}");
    assert!(
        two > three + 0.1,
        "S/L {two} is not clearly above S/M/L {three}"
    );

    let pre = tmp.path().join("pre");
    let out = hrigym(&[
        "data",
        "preprocess",
        raw.to_str().unwrap(),
        "--out",
        pre.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "A_all_train.npz",
        "A_aperture_test.npz",
        "B_all_train.npz",
        "B_aperture_test.npz",
        "summary.json",
        "scaling.json",
        "config.toml",
    ] {
        assert!(pre.join(f).is_file(), "{f} missing");
    }
}

#[test]
fn data_commands_report_bad_input() {
    let out = hrigym(&[
        "data",
        "preprocess",
        "/no/such/dataset",
        "--out",
        "/tmp/hrigym-never",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("/no/such/dataset") && !err.contains("panicked"),
        "{err}"
    );
    let tmp = tempfile::tempdir().unwrap();
    let out = hrigym(&[
        "data",
        "generate",
        "--participants",
        "0",
        "--out",
        tmp.path().join("x").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("participants"));
}

#[test]
fn every_dataset_field_is_range_checked_by_its_full_path_and_flags_may_not_contradict_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let run = |cfg_text: &str, extra: &[&str], out: &str| {
        let cfg = tmp.path().join(format!("{out}.toml"));
        std::fs::write(&cfg, cfg_text).unwrap();
        let out = tmp.path().join(out);
        let mut args = vec!["data", "generate", "--config", cfg.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o_s = out.to_str().unwrap().to_string();
        args.extend(["--out", &o_s]);
        (hrigym(&args), out)
    };
    for (i, (text, field)) in [
        (
            "[grasp]\nend_before_contact = -0.1\n",
            "grasp.end_before_contact",
        ),
        ("[handover]\nhold = -1.0\n", "handover.hold"),
        ("kind = \"walk\"\n[walk]\nramp = -2.0\n", "walk.ramp"),
        (
            "kind = \"walk\"\n[walk]\nstep_length = -1.0\n",
            "walk.step_length",
        ),
        (
            "kind = \"walk\"\n[walk]\ndetection_noise = -0.1\n",
            "walk.detection_noise",
        ),
        (
            "kind = \"walk\"\n[walk]\noutlier_probability = 1.0\n",
            "walk.outlier_probability",
        ),
        (
            "kind = \"walk\"\n[walk]\noutlier_sd = -0.5\n",
            "walk.outlier_sd",
        ),
        (
            "[camera]\ndrop_probability = 1.0\n",
            "camera.drop_probability",
        ),
        ("[camera]\nrate_hz = -60.0\n", "camera.rate_hz"),
        (
            "[population.fitts_a]\nmean = 0.2\nsd = -0.01\n",
            "population.fitts_a.sd",
        ),
    ]
    .iter()
    .enumerate()
    {
        let (o, out) = run(text, &[], &format!("bad{i}"));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(field), "{field}: {err}");
        assert!(!out.exists());
    }
    // The file's kind is used; a flag that contradicts it is an error.
    let (o, out) = run(
        "kind = \"walk\"\n",
        &["--participants", "2", "--per-goal", "1"],
        "walk",
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let cfg = std::fs::read_to_string(out.join("config.toml")).unwrap();
    assert!(cfg.contains("kind = \"walk\""), "{cfg}");
    let (o, _) = run("kind = \"walk\"\n", &["--kind", "grasp"], "clash");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("--kind grasp contradicts kind = walk"),
        "{err}"
    );
    let (o, _) = run("seed = 4\n", &["--seed", "5"], "clash2");
    assert!(String::from_utf8_lossy(&o.stderr).contains("--seed 5 contradicts seed = 4"));
    // Handover data generates in the grasp layout's CSV format.
    let (o, out) = run(
        "kind = \"handover\"\nparticipants = 2\nper_goal = 1\n",
        &[],
        "handover",
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let manifest = std::fs::read_to_string(out.join("manifest.csv")).unwrap();
    assert!(
        manifest.lines().count() > 1 && manifest.starts_with("file,participant"),
        "{manifest}"
    );
}

#[test]
fn unbounded_requests_are_refused_before_any_work() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("huge");
    let t0 = std::time::Instant::now();
    let o = hrigym(&[
        "data",
        "generate",
        "--participants",
        "1000000",
        "--per-goal",
        "1000000",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("more than 10000000 movements"),
        "{err}"
    );
    assert!(t0.elapsed().as_secs() < 10 && !out.exists());
    let cfg = hrigym_sim::human::dataset::DatasetConfig {
        participants: 2,
        per_goal: 5,
        ..Default::default()
    };
    let e = hrigym_sim::human::dataset::estimate(&cfg).unwrap();
    assert_eq!(e.movements, 2 * 3 * 3 * 5);
    assert_eq!(
        e.bytes,
        e.movements * hrigym_sim::human::dataset::BYTES_PER_MOVEMENT
    );
}

/// Starts a long `data generate` into `out` and waits until its partial folder appears.
fn start_generating(out: &std::path::Path) -> std::process::Child {
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_hrigym"))
        .args([
            "data",
            "generate",
            "--participants",
            "8",
            "--per-goal",
            "60",
            "--out",
        ])
        .arg(out)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !has_partial(out.parent().unwrap()) {
        assert!(t0.elapsed().as_secs() < 60, "no partial folder appeared");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child
}

fn has_partial(dir: &std::path::Path) -> bool {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .any(|e| e.file_name().to_string_lossy().contains(".partial-"))
}

fn signal(child: &std::process::Child, sig: &str) {
    std::process::Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .unwrap();
}

#[test]
fn ctrl_c_during_generation_exits_130_and_leaves_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("data");
    let mut child = start_generating(&out);
    signal(&child, "-INT");
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{status:?}");
    assert!(
        !out.exists() && !has_partial(tmp.path()),
        "Ctrl-C left litter"
    );
}

#[test]
fn a_killed_generation_leaves_no_output_and_its_litter_is_swept_by_the_next_run() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("data");
    let partial = || has_partial(tmp.path());
    let mut child = start_generating(&out);
    signal(&child, "-KILL");
    child.wait().unwrap();
    assert!(!out.exists(), "a killed run publishes nothing");
    assert!(partial(), "kill -9 leaves the partial folder");
    let o = hrigym(&[
        "data",
        "generate",
        "--participants",
        "2",
        "--per-goal",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no longer runs"));
    assert!(!partial() && out.join("manifest.csv").is_file());
}
