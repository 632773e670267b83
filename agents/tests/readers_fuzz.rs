//! Property tests of the dataset readers: arbitrary bytes in a movement CSV or a manifest never
//! panic (they give a value or an error naming the file), and a well-formed movement round-trips
//! through its CSV exactly as written.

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
