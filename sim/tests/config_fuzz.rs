//! Property tests of the TOML config readers: every task's default settings with 1 to 3 leaves
//! replaced by random values of random types (extremes, NaN, infinities, strings, arrays) give
//! either an error naming the file or settings that build an env which resets and steps without
//! a panic; dataset configs the same through their validation; configs round-trip through TOML
//! exactly.

mod common;

use hrigym_sim::config_fuzz::{leaves, mutate};
use hrigym_sim::env::{Env, EnvConfig, TaskConfig};
use hrigym_sim::human::dataset::DatasetConfig;
use hrigym_sim::task::handover::HandoverConfig;
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The default settings of `task` as a TOML table.
fn default_table(task: &str) -> toml::Table {
    toml::from_str(&TaskConfig::default_for(task).unwrap().to_toml()).unwrap()
}

proptest! {
    // A fixed seed: the same cases every run (a failure is reproducible).
    #![proptest_config(ProptestConfig {
        cases: 300,
        rng_seed: proptest::test_runner::RngSeed::Fixed(7),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_settings_are_an_error_or_an_env_that_steps(
        task in prop::sample::select(vec!["handover-h2r", "handover-r2h", "telemanip"]),
        seed in any::<u64>(),
    ) {
        let mut t = default_table(task);
        let paths = leaves(&t, &[]);
        let edits = mutate(&mut ChaCha8Rng::seed_from_u64(seed), &mut t, &paths, 3).join(", ");
        let text = toml::to_string(&t).unwrap();
        match TaskConfig::from_toml(task, &text, "cfg.toml") {
            Err(e) => prop_assert!(e.to_string().contains("cfg.toml"), "{}", e),
            Ok(cfg) => {
                let (m, h) = common::shared();
                // Either refused by the env's own checks, or it runs.
                if let Ok(mut env) = Env::new(m, h, task, cfg, EnvConfig::default()) {
                    let r = env.reset(Some(3));
                    prop_assert!(r.is_ok(), "{} [{}]: reset: {:?}", task, edits, r.err());
                    for _ in 0..5 {
                        let s = env.step(&vec![0.1; env.action_len()]);
                        prop_assert!(s.is_ok(), "{} [{}]: step: {:?}", task, edits, s.err());
                        let s = s.unwrap();
                        prop_assert!(s.obs.iter().all(|v| v.is_finite()), "{} [{}]: NaN", task, edits);
                        if s.terminated || s.truncated {
                            break;
                        }
                    }
                }
            }
        }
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

proptest! {
    // Accepted dataset configs are generated, so fewer cases.
    #![proptest_config(ProptestConfig {
        cases: 40,
        rng_seed: proptest::test_runner::RngSeed::Fixed(8),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_dataset_configs_are_an_error_or_a_dataset(
        seed in any::<u64>(),
    ) {
        let small = DatasetConfig { participants: 1, per_goal: 1, ..Default::default() };
        let mut t: toml::Table = toml::from_str(&toml::to_string(&small).unwrap()).unwrap();
        let paths = leaves(&t, &[]);
        mutate(&mut ChaCha8Rng::seed_from_u64(seed), &mut t, &paths, 3);
        let text = toml::to_string(&t).unwrap();
        let Ok(cfg) = toml::from_str::<DatasetConfig>(&text) else { return Ok(()) };
        let out = tempfile::tempdir().unwrap();
        let dir = out.path().join("d");
        match hrigym_sim::human::dataset::estimate(&cfg) {
            // Small enough to write here: it is written whole, or refused leaving nothing.
            Ok(e) if e.movements <= 30 => match hrigym_sim::human::dataset::generate(&cfg, &dir) {
                Ok(sum) => prop_assert_eq!(sum.movements as u64, e.movements),
                Err(err) => {
                    prop_assert!(!err.to_string().is_empty());
                    prop_assert!(!dir.exists(), "{} left a folder: {}", text, err);
                }
            },
            _ => {}
        }
    }
}
