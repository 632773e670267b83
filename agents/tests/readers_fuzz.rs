//! Property tests of the dataset readers: arbitrary bytes in a movement CSV or a manifest never
//! panic (they give a value or an error naming the file), and a well-formed movement round-trips
//! through its CSV exactly as written; InfoGAIL's `.npz` reader gives trajectories or an error
//! naming the file for any offsets, labels, truncation or flipped byte, and reads a valid file whole.

use std::io::Write;

use hrigym_agents::grasp_data::io::{manifest_rows, read_movement};
use proptest::prelude::*;

fn header() -> String {
    hrigym_sim::human::dataset::movement_header().join(",")
}

proptest! {
    // A fixed seed: the same cases every run (a failure is reproducible).
    #![proptest_config(ProptestConfig {
        cases: 200,
        rng_seed: proptest::test_runner::RngSeed::Fixed(7),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn arbitrary_movement_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..2000)) {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("m.csv");
        std::fs::write(&f, &bytes).unwrap();
        if let Err(e) = read_movement(&f) {
            prop_assert!(e.to_string().contains("m.csv"), "{}", e);
        }
    }

    #[test]
    fn arbitrary_manifests_never_panic(text in "[a-z_,.0-9\\n\" -]{0,400}") {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("manifest.csv"), &text).unwrap();
        if let Err(e) = manifest_rows(dir.path(), &["file", "participant", "goal"]) {
            prop_assert!(e.to_string().contains("manifest.csv"), "{}", e);
        }
    }

    #[test]
    fn rows_after_a_valid_header_round_trip(
        rows in proptest::collection::vec(
            (0u32..100_000, 0.0f64..100.0, proptest::collection::vec((0.0f64..=1.0, -5000.0f64..5000.0, -5000.0f64..5000.0), 22)),
            1..6,
        )
    ) {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("m.csv");
        let mut w = std::fs::File::create(&f).unwrap();
        writeln!(w, "{}", header()).unwrap();
        for (seq, t, pts) in &rows {
            let cells: Vec<String> = pts.iter().flat_map(|(p, x, y)| [p.to_string(), x.to_string(), y.to_string()]).collect();
            writeln!(w, "{seq},{t},{}", cells.join(",")).unwrap();
        }
        drop(w);
        let frames = read_movement(&f).unwrap();
        prop_assert_eq!(frames.len(), rows.len());
        for (fr, (seq, t, pts)) in frames.iter().zip(&rows) {
            prop_assert_eq!(fr.seq, i64::from(*seq));
            prop_assert_eq!(fr.t, *t);
            for (k, (p, x, y)) in pts.iter().enumerate() {
                prop_assert_eq!(fr.points[k], [*p, *x, *y]);
            }
        }
    }
}

/// A valid two-class `B_all_train.npz` of `trajs` trajectories of 8 frames.
fn grasp_npz(dir: &std::path::Path, trajs: usize, labels: &[i64], offsets: &[i64]) -> Vec<u8> {
    use ndarray::{Array1, Array2};
    let f = dir.join("B_all_train.npz");
    let mut npz = ndarray_npy::NpzWriter::new(std::fs::File::create(&f).unwrap());
    let rows = 8 * trajs;
    let feats = Array2::from_shape_fn((rows, 3), |(i, k)| (i * 3 + k) as f64 * 0.01);
    npz.add_array("features", &feats).unwrap();
    npz.add_array("codes", &Array2::<f64>::zeros((1, 2)))
        .unwrap();
    npz.add_array("states", &Array2::<f64>::zeros((1, 15)))
        .unwrap();
    npz.add_array("offsets", &Array1::from(offsets.to_vec()))
        .unwrap();
    npz.add_array("labels", &Array1::from(labels.to_vec()))
        .unwrap();
    npz.finish().unwrap();
    std::fs::read(&f).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 100,
        rng_seed: proptest::test_runner::RngSeed::Fixed(11),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// InfoGAIL's `.npz` reader: any offsets and labels (unordered, out of range, negative) and
    /// any truncation or byte flip of a valid file give trajectories or an error naming the file,
    /// never a panic.
    #[test]
    fn grasp_npz_reader_never_panics(
        labels in proptest::collection::vec(-2i64..4, 0..5),
        offsets in proptest::collection::vec(-3i64..60, 0..7),
        cut in 0usize..4000,
        flip in proptest::option::of((0usize..4000, any::<u8>())),
        valid in any::<bool>(),
    ) {
        use hrigym_agents::infogail::data::{DatasetId, FeatureSet, GraspSet};
        let dir = tempfile::tempdir().unwrap();
        let (labels, offsets) = if valid {
            (vec![0, 1, 0, 1, 1], vec![0, 8, 16, 24, 32, 40])
        } else {
            (labels, offsets)
        };
        let mut bytes = grasp_npz(dir.path(), 5, &labels, &offsets);
        let intact = bytes.len();
        if let Some((at, v)) = flip {
            let n = bytes.len();
            bytes[at % n] ^= v;
        }
        bytes.truncate(bytes.len().min(cut.max(1) * 2));
        std::fs::write(dir.path().join("B_all_train.npz"), &bytes).unwrap();
        let untouched = valid && flip.is_none() && bytes.len() == intact;
        match GraspSet::load(dir.path(), DatasetId::B, FeatureSet::All, "train") {
            Ok(set) if untouched => prop_assert_eq!(set.experts.len(), 5),
            Err(e) if untouched => prop_assert!(false, "a valid file was refused: {}", e),
            Ok(set) => {
                prop_assert!(!set.experts.is_empty());
                for e in &set.experts {
                    prop_assert!(e.class < 2 && e.len == e.rows.len() - 5);
                }
            }
            Err(e) => prop_assert!(e.to_string().contains("B_all_train.npz"), "{}", e),
        }
    }
}
