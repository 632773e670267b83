//! Property tests of the TOML config readers: arbitrary text never panics (a config or an error
//! naming the source), and configs round-trip through TOML exactly.

use hrigym_sim::env::TaskConfig;
use hrigym_sim::human::dataset::DatasetConfig;
use hrigym_sim::task::handover::HandoverConfig;
use proptest::prelude::*;

proptest! {
    // A fixed seed: the same cases every run (a failure is reproducible).
    #![proptest_config(ProptestConfig {
        cases: 300,
        rng_seed: proptest::test_runner::RngSeed::Fixed(7),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,300}") {
        for task in ["handover-h2r", "telemanip"] {
            if let Err(e) = TaskConfig::from_toml(task, &text, "cfg.toml") {
                prop_assert!(e.to_string().contains("cfg.toml"), "{}", e);
            }
        }
        let _ = toml::from_str::<DatasetConfig>(&text);
    }

    #[test]
    fn handover_configs_round_trip(jitter in 0.0f64..0.2, limit in 1.0f64..100.0, cubes in proptest::collection::vec(0usize..3, 1..4), seed in any::<u64>()) {
        let cfg = HandoverConfig {
            goal_jitter: jitter,
            contact_force_limit: limit,
            cubes,
            population_seed: seed,
            ..Default::default()
        };
        let text = TaskConfig::from(cfg.clone()).to_toml();
        let back = TaskConfig::from_toml("handover-r2h", &text, "x").unwrap();
        prop_assert_eq!(back, TaskConfig::from(cfg));
    }

    #[test]
    fn dataset_configs_round_trip(participants in 1usize..50, per_goal in 1usize..20, seed in any::<u64>(), drop in 0.0f64..0.9) {
        let mut cfg = DatasetConfig { participants, per_goal, seed, ..Default::default() };
        cfg.camera.drop_probability = drop;
        let text = toml::to_string_pretty(&cfg).unwrap();
        prop_assert_eq!(toml::from_str::<DatasetConfig>(&text).unwrap(), cfg);
    }
}
