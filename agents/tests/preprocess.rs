//! The grasp study's preprocessing on small hand-written fixtures with exact expected outputs
//! (fixtures in tests/fixtures/grasp_small: sequence-number gaps, low-confidence thumbs, a
//! pixel-rule violation, an all-NaN trajectory, and ends that need each fill rule), plus bad
//! input.

use std::path::{Path, PathBuf};

use hrigym_agents::grasp_data::{PreprocessConfig, load_trajectories, preprocess_dir};
use ndarray::{Array1, Array2};
use ndarray_npy::NpzReader;

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/grasp_small")
}

fn apertures(t: &hrigym_agents::grasp_data::Trajectory) -> Vec<f64> {
    t.features.iter().map(|f| f[2]).collect()
}

#[test]
fn features_fills_and_interpolation_match_the_hand_computed_values() {
    let (trajs, dropped, sizes) =
        load_trajectories(&fixtures(), &PreprocessConfig::default()).unwrap();
    assert_eq!(sizes, vec![0.025, 0.075]);
    assert_eq!(
        dropped,
        vec!["c.csv".to_string()],
        "the all-NaN trajectory is dropped"
    );
    let by = |name: &str| trajs.iter().find(|t| t.file == name).unwrap();
    // a: [thumb conf 0.5 -> NaN, 30, pixel rule -> NaN, 40]; its NaN start takes the only real
    // starting aperture of participant P1 at size S (trajectory e: 20); the middle is interpolated.
    assert_eq!(apertures(by("a.csv")), vec![20.0, 30.0, 35.0, 40.0]);
    assert_eq!(by("a.csv").nan_share, 0.5);
    assert_eq!(apertures(by("e.csv")), vec![20.0, 24.0, 28.0, 32.0]);
    // b: [50, NaN, 80, NaN]; P1 has no real ending aperture at size L, so the end takes the mean of
    // all participants' real endings at L (f: 66).
    assert_eq!(apertures(by("b.csv")), vec![50.0, 65.0, 80.0, 66.0]);
    assert_eq!(apertures(by("f.csv")), vec![60.0, 62.0, 64.0, 66.0]);
    // The movement starts at the 10th frame: wrist x of a goes 109..112, y 218..224.
    let a = by("a.csv");
    assert_eq!(
        a.features.iter().map(|f| f[0]).collect::<Vec<_>>(),
        vec![109.0, 110.0, 111.0, 112.0]
    );
    assert_eq!(
        a.features.iter().map(|f| f[1]).collect::<Vec<_>>(),
        vec![218.0, 220.0, 222.0, 224.0]
    );
}

fn read2(npz: &mut NpzReader<std::fs::File>, name: &str) -> Array2<f64> {
    npz.by_name(name).unwrap()
}

#[test]
fn written_arrays_and_scaling_are_exact() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("pre");
    let cfg = PreprocessConfig {
        window: 2,
        ..Default::default()
    };
    let summary = preprocess_dir(&fixtures(), &out, &cfg).unwrap();
    assert_eq!((summary.kept, summary.dropped_all_nan), (4, 1));
    // Two trajectories per class: round(0.8 * 2) = 2 go to training, none to test.
    let train = &summary.counts["A"]["train"];
    assert_eq!(train.trajectories, vec![2, 2]);
    assert_eq!(train.pairs, vec![4, 4]);
    assert!(
        !summary.counts.contains_key("B"),
        "Dataset B needs three sizes"
    );
    // Scaling fitted on the training split: x 99..132, y 208..244, aperture minimum 20.
    let s = summary.scaling["A"];
    assert_eq!(
        (s.x, s.y, s.aperture_min),
        ([99.0, 132.0], [208.0, 244.0], 20.0)
    );
    let scaling: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("scaling.json")).unwrap()).unwrap();
    assert_eq!(scaling["A"]["aperture_min"], 20.0);

    let mut npz =
        NpzReader::new(std::fs::File::open(out.join("A_all_train.npz")).unwrap()).unwrap();
    let features = read2(&mut npz, "features");
    let offsets: Array1<i64> = npz.by_name("offsets").unwrap();
    let labels: Array1<i64> = npz.by_name("labels").unwrap();
    assert_eq!(features.dim(), (16, 3));
    assert_eq!(offsets.to_vec(), vec![0, 4, 8, 12, 16]);
    let states = read2(&mut npz, "states");
    let actions = read2(&mut npz, "actions");
    let codes = read2(&mut npz, "codes");
    assert_eq!(states.dim(), (8, 6));
    assert_eq!(actions.dim(), (8, 3));
    assert_eq!(codes.dim(), (8, 2));
    // Find trajectory a (class S, wrist x starts at 109) and check its first pair by hand.
    let ta = (0..4)
        .find(|&k| features[[offsets[k] as usize, 0]] == 2.0 * (109.0 - 99.0) / 33.0 - 1.0)
        .unwrap();
    assert_eq!(labels[ta], 0);
    let sx = |x: f64| 2.0 * (x - 99.0) / 33.0 - 1.0;
    let sy = |y: f64| 2.0 * (y - 208.0) / 36.0 - 1.0;
    let row = 2 * ta;
    let expected_state = [sx(109.0), sy(218.0), 0.0, sx(110.0), sy(220.0), 10.0];
    for (j, e) in expected_state.iter().enumerate() {
        assert!(
            (states[[row, j]] - e).abs() < 1e-12,
            "state[{j}] = {} != {e}",
            states[[row, j]]
        );
    }
    let expected_action = [sx(111.0) - sx(110.0), sy(222.0) - sy(220.0), 5.0];
    for (j, e) in expected_action.iter().enumerate() {
        assert!((actions[[row, j]] - e).abs() < 1e-12);
    }
    assert_eq!((codes[[row, 0]], codes[[row, 1]]), (1.0, 0.0));
    // Initial states at 0/20/40/60/80 % of each trajectory's 2 pairs: pairs 0, 0, 0, 1, 1.
    let init = read2(&mut npz, "init_states");
    assert_eq!(init.dim(), (20, 6));

    let mut ap =
        NpzReader::new(std::fs::File::open(out.join("A_aperture_train.npz")).unwrap()).unwrap();
    let ap_states: Array2<f64> = ap.by_name("states").unwrap();
    assert_eq!(ap_states.dim(), (8, 2));
    for name in [
        "summary.json",
        "config.toml",
        "A_all_test.npz",
        "A_aperture_test.npz",
    ] {
        assert!(out.join(name).is_file(), "{name} missing");
    }
}

#[test]
fn the_same_seed_gives_identical_outputs() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = PreprocessConfig::default();
    preprocess_dir(&fixtures(), &tmp.path().join("1"), &cfg).unwrap();
    preprocess_dir(&fixtures(), &tmp.path().join("2"), &cfg).unwrap();
    for name in ["A_all_train.npz", "summary.json"] {
        assert_eq!(
            std::fs::read(tmp.path().join("1").join(name)).unwrap(),
            std::fs::read(tmp.path().join("2").join(name)).unwrap()
        );
    }
}

fn copy_fixtures(to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(fixtures()).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, to.join(p.file_name().unwrap())).unwrap();
    }
}

fn fails(dir: &Path, needles: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let msg = preprocess_dir(dir, &out, &PreprocessConfig::default())
        .unwrap_err()
        .to_string();
    for n in needles {
        assert!(msg.contains(n), "'{msg}' lacks '{n}'");
    }
    assert!(!out.exists(), "a partial output folder was left");
    assert_eq!(
        std::fs::read_dir(tmp.path()).unwrap().count(),
        0,
        "temporary files were left"
    );
}

#[test]
fn bad_input_names_the_file_and_line() {
    let tmp = tempfile::tempdir().unwrap();
    // Wrong column count on line 4 of a.csv.
    let d = tmp.path().join("cols");
    copy_fixtures(&d);
    let text = std::fs::read_to_string(d.join("a.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines[3].push_str(",1.0");
    std::fs::write(d.join("a.csv"), lines.join("\n")).unwrap();
    fails(&d, &["a.csv:4", "69 columns, expected 68"]);
    // A non-numeric cell on line 6 of e.csv, column 4.
    let d = tmp.path().join("cell");
    copy_fixtures(&d);
    let text = std::fs::read_to_string(d.join("e.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut cells: Vec<&str> = lines[5].split(',').collect();
    cells[3] = "abc";
    lines[5] = cells.join(",");
    std::fs::write(d.join("e.csv"), lines.join("\n")).unwrap();
    fails(&d, &["e.csv:6", "column 4", "'abc'"]);
    // A missing header.
    let d = tmp.path().join("header");
    copy_fixtures(&d);
    let text = std::fs::read_to_string(d.join("b.csv")).unwrap();
    std::fs::write(
        d.join("b.csv"),
        text.lines().skip(1).collect::<Vec<_>>().join("\n"),
    )
    .unwrap();
    fails(&d, &["b.csv:1", "missing header"]);
    // An empty folder, and a manifest naming a missing file.
    let d = tmp.path().join("empty");
    std::fs::create_dir_all(&d).unwrap();
    fails(&d, &["empty", "no manifest.csv"]);
    let d = tmp.path().join("missing");
    copy_fixtures(&d);
    std::fs::remove_file(d.join("f.csv")).unwrap();
    fails(&d, &["manifest.csv", "f.csv"]);
}

/// Replaces cell `col` (0-based) of line `line` (1-based) of `file` in a copy of the fixtures.
fn with_cell(root: &Path, name: &str, file: &str, line: usize, col: usize, value: &str) -> PathBuf {
    let d = root.join(name);
    copy_fixtures(&d);
    let text = std::fs::read_to_string(d.join(file)).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut cells: Vec<String> = lines[line - 1].split(',').map(String::from).collect();
    cells[col] = value.to_string();
    lines[line - 1] = cells.join(",");
    std::fs::write(d.join(file), lines.join("\n")).unwrap();
    d
}

#[test]
fn non_finite_absurd_or_missing_cells_and_duplicate_rows_are_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    // RWrist is keypoint 0: columns 3 (p), 4 (x), 5 (y), 1-based.
    for (name, col, value, needles) in [
        (
            "ninf",
            4,
            "-inf",
            vec!["a.csv:5", "column 5 (RWrist_y)", "not a finite number"],
        ),
        (
            "inf",
            3,
            "inf",
            vec!["a.csv:5", "column 4 (RWrist_x)", "not a finite number"],
        ),
        ("nan", 3, "NaN", vec!["a.csv:5", "not a finite number"]),
        (
            "huge_seq",
            0,
            "1e308",
            vec!["a.csv:5", "column 1", "outside"],
        ),
        (
            "prob",
            2,
            "1.5",
            vec!["a.csv:5", "column 3 (RWrist_p)", "outside 0..1"],
        ),
        ("pixel", 4, "3e9", vec!["a.csv:5", "outside"]),
        ("cut", 67, "", vec!["a.csv:5", "column 68", "empty cell"]),
    ] {
        let d = with_cell(t, name, "a.csv", 5, col, value);
        fails(&d, &needles);
    }
    // A duplicated manifest row.
    let d = t.join("dup");
    copy_fixtures(&d);
    let text = std::fs::read_to_string(d.join("manifest.csv")).unwrap();
    let second = text.lines().nth(1).unwrap().to_string();
    std::fs::write(d.join("manifest.csv"), format!("{text}{second}\n")).unwrap();
    fails(&d, &["manifest.csv", "is listed again (first at line 2)"]);
}

#[test]
fn manifest_values_and_headers_are_checked() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    // A listed file may not leave the dataset's folder.
    for (name, file) in [("up", "../../../../etc/passwd"), ("abs", "/etc/passwd")] {
        let d = with_cell(t, name, "manifest.csv", 2, 0, file);
        fails(&d, &["manifest.csv:2", "leaves the dataset's folder"]);
    }
    // An object size that is not a size (it panicked as NaN).
    for (name, size) in [("nan", "nan"), ("neg", "-0.02"), ("huge", "5.0")] {
        let d = with_cell(t, name, "manifest.csv", 3, 2, size);
        fails(&d, &["manifest.csv:3", "object_size", size]);
    }
    // A movement whose header names a column otherwise than the layout.
    let d = t.join("swapped");
    copy_fixtures(&d);
    let text = std::fs::read_to_string(d.join("c.csv")).unwrap();
    let swapped = text.replacen("RWrist_x,RWrist_y", "RWrist_y,RWrist_x", 1);
    assert_ne!(swapped, text);
    std::fs::write(d.join("c.csv"), swapped).unwrap();
    fails(&d, &["c.csv:1", "column 4", "'RWrist_y' where 'RWrist_x'"]);
}

#[test]
fn the_evaluation_loaders_refuse_indices_out_of_range() {
    use hrigym_agents::eval::data::load_reach;
    use hrigym_sim::human::dataset::{DatasetConfig, generate};
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("grasp");
    let cfg = DatasetConfig {
        participants: 2,
        per_goal: 1,
        ..Default::default()
    };
    generate(&cfg, &dir).unwrap();
    let manifest = std::fs::read_to_string(dir.join("manifest.csv")).unwrap();
    assert!(load_reach(&dir).is_ok());
    for bad in ["-4", "4000000000"] {
        let mut lines: Vec<String> = manifest.lines().map(String::from).collect();
        let mut cells: Vec<String> = lines[1].split(',').map(String::from).collect();
        cells[1] = bad.to_string();
        lines[1] = cells.join(",");
        std::fs::write(dir.join("manifest.csv"), lines.join("\n") + "\n").unwrap();
        let e = load_reach(&dir).unwrap_err().to_string();
        assert!(
            e.contains("manifest.csv:2") && e.contains(&format!("'{bad}' is not an index")),
            "{e}"
        );
    }
}
