//! Difficulty levels: `easy` datasets are byte-identical to those made before levels existed,
//! and each source of difficulty of the `study` level shows its statistic in generated data.

use std::path::Path;

use hrigym_sim::human::dataset::{DatasetConfig, DatasetKind, generate};

/// CRC-32 of every file under `dir` but `config.toml` (which lists the new fields), in path order.
fn digest(dir: &Path) -> u32 {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().unwrap() != "config.toml" {
                files.push(p);
            }
        }
    }
    files.sort();
    let mut h = crc32fast::Hasher::new();
    for f in files {
        h.update(f.strip_prefix(dir).unwrap().to_string_lossy().as_bytes());
        h.update(&std::fs::read(&f).unwrap());
    }
    h.finalize()
}

fn small(kind: DatasetKind) -> DatasetConfig {
    DatasetConfig {
        kind,
        participants: 2,
        per_goal: 1,
        seed: 11,
        ..DatasetConfig::default()
    }
}

#[test]
fn easy_datasets_are_byte_identical_to_those_before_levels() {
    let tmp = tempfile::tempdir().unwrap();
    let mut got = Vec::new();
    for kind in [DatasetKind::Grasp, DatasetKind::Walk, DatasetKind::Handover] {
        let out = tmp.path().join(format!("{kind:?}"));
        generate(&small(kind), &out).unwrap();
        got.push(digest(&out));
    }
    // Digests of the same datasets made by commit 48f1a86, before levels existed.
    assert_eq!(got, vec![0x37ee08a7, 0x66fbec5e, 0xc1a8e41c]);
}

/// Binomial 95 % half-width of a share `p` over `n` trials.
fn half_width(p: f64, n: usize) -> f64 {
    1.96 * (p * (1.0 - p) / n as f64).sqrt()
}

#[test]
fn study_grasp_data_show_their_switches_hesitations_and_variability() {
    use hrigym_sim::human::calibration::calibrate;
    use hrigym_sim::human::level::Level;
    let tmp = tempfile::tempdir().unwrap();
    let stats = |level: Level| {
        let mut cfg = DatasetConfig::at_level(DatasetKind::Grasp, level);
        cfg.participants = 4;
        cfg.seed = 5;
        let out = tmp.path().join(level.name());
        generate(&cfg, &out).unwrap();
        let c = calibrate(&out).unwrap();
        move |name: &str| {
            c.stats
                .iter()
                .find(|s| s.name.starts_with(name))
                .unwrap_or_else(|| panic!("{name}"))
                .ours
        }
    };
    let (easy, study) = (stats(Level::Easy), stats(Level::Study));
    // 4 participants x 3 sizes x 7 goals x 10 = 840 reaches.
    let n = 840;
    let switched = study("share of reaches with a mid-reach goal switch");
    assert!(
        (switched - 0.05).abs() < half_width(0.05, n),
        "switch share {switched}"
    );
    assert_eq!(easy("share of reaches with a mid-reach goal switch"), 0.0);
    // Measured from the kinematics: hesitations (10 %) and switches both add velocity peaks,
    // and not every hesitation's dip is deep enough to count.
    let extra = study("share of reaches with an extra velocity peak");
    assert!((0.06..0.2).contains(&extra), "extra peaks {extra}");
    assert_eq!(easy("share of reaches with an extra velocity peak"), 0.0);
    // Within-participant MT variability of 8 % of the log (plus hesitations) against easy's 3 %.
    let (we, ws) = (easy("MT within"), study("MT within"));
    assert!(we < 0.04 && (0.07..0.12).contains(&ws), "{we} {ws}");
}

#[test]
fn study_walks_go_around_the_obstacle_and_stop_at_their_rate() {
    use hrigym_sim::human::dataset::job_rng;
    use hrigym_sim::human::level::Level;
    use hrigym_sim::human::walk::{OBSTACLE_CLEARANCE, walk};
    let cfg = DatasetConfig::at_level(DatasetKind::Walk, Level::Study);
    let mut quiet = cfg.walk.clone();
    (quiet.detection_noise, quiet.outlier_probability) = (0.0, 0.0);
    let [ox, oy, r] = quiet.obstacles[0];
    let mut no_stops = quiet.clone();
    no_stops.stop_probability = 0.0;
    let (mut stopped, mut n) = (0, 0);
    for p in 0..10 {
        let part = cfg.population.participant(3, p);
        for d in 0..quiet.destinations.len() {
            for rep in 0..5 {
                let k = (p * 9 + d) * 5 + rep;
                let w = walk(&part, &quiet, d, &mut job_rng(3, k));
                let straight = walk(&part, &no_stops, d, &mut job_rng(3, k));
                n += 1;
                // The same walk with stops switched off differs only by the stop's time.
                let extra = w.duration - straight.duration;
                if extra > 1e-9 {
                    assert!((extra - quiet.stop_duration).abs() < 1e-9, "{extra}");
                    stopped += 1;
                }
                // Sway (<= 8 cm) is the only thing between the detour and the obstacle.
                let closest = w
                    .samples
                    .iter()
                    .map(|s| ((s[1] - ox).powi(2) + (s[2] - oy).powi(2)).sqrt())
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    closest > r + OBSTACLE_CLEARANCE - 0.12,
                    "walk {k} came within {closest}"
                );
            }
        }
    }
    let share = stopped as f64 / n as f64;
    assert!(
        (share - 0.1).abs() < half_width(0.1, n),
        "stop share {share} of {n}"
    );
}

#[test]
fn late_gazes_arrive_after_the_hands_onset_at_their_rate() {
    use hrigym_sim::human::gaze::{GazeConfig, GazePlan};
    use rand::SeedableRng;
    let cfg = GazeConfig {
        late_probability: 0.1,
        ..GazeConfig::default()
    };
    let goals = [[0.2, 0.1, 0.78], [0.1, 0.0, 0.78], [0.0, -0.1, 0.78]];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let n = 3000;
    let late = (0..n)
        .filter(|_| {
            GazePlan::new(&cfg, [0.5, 0.0, 0.8], &goals, 1, 0.15, &mut rng).arrival() > 0.15
        })
        .count();
    let share = late as f64 / n as f64;
    assert!(
        (share - 0.1).abs() < half_width(0.1, n),
        "late share {share}"
    );
}

#[test]
fn handover_task_configs_take_a_level_in_toml_and_json_with_fields_overriding_it() {
    use hrigym_sim::human::level::{Level, study_population, study_reach};
    use hrigym_sim::registry::TaskConfig;
    let handover = |c: TaskConfig| match c {
        TaskConfig::Handover(h) => h,
        TaskConfig::Telemanip(_) => panic!("a handover config"),
    };
    let easy = handover(TaskConfig::from_toml("handover-h2r", "", "t").unwrap());
    assert_eq!(easy.level, Level::Easy);
    assert!(!easy.reach.is_active());
    let text = "level = \"study\"\nparticipants = 3\n[reach]\nswitch_probability = 0.2\n";
    let study = handover(TaskConfig::from_toml("handover-r2h", text, "t").unwrap());
    assert_eq!(study.population, study_population());
    assert_eq!(study.participants, 3);
    assert_eq!(study.reach.switch_probability, 0.2);
    assert_eq!(
        study.reach.hesitation_probability,
        study_reach().hesitation_probability
    );
    let json = serde_json::json!({"level": "study", "reach": {"switch_probability": 0.2}, "participants": 3});
    let from_json = handover(TaskConfig::from_json("handover-r2h", json).unwrap());
    assert_eq!(from_json, study);
    let e = TaskConfig::from_toml("handover-h2r", "level = \"expert\"\n", "f.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("expert") && e.contains("easy, study"), "{e}");
    let e = TaskConfig::from_json(
        "handover-h2r",
        serde_json::json!({"reach": {"switch_probability": "x"}}),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("reach.switch_probability"), "{e}");
}

#[test]
fn study_operators_reverse_regrasp_and_burst_at_their_rates_and_intent_stays_continuous() {
    use hrigym_sim::task::telemanip::operator::{Glove, IntentPlan, Operator, OperatorConfig};
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
    let cfg = OperatorConfig::default();
    let (mut base, mut reversed) = (0, 0);
    for _ in 0..1500 {
        let plan = IntentPlan::draw(&cfg, &mut rng);
        let n0 = plan.rotations();
        let end = plan.end();
        let varied = plan.clone().with_reversals(0.3, &mut rng);
        base += n0;
        reversed += varied.rotations() - n0;
        // The intent has no jumps: 1 ms apart it moves by less than its fastest rate allows.
        let mut last = varied.at(0.0);
        for i in 1..=(end * 1000.0) as usize {
            let a = varied.at(i as f64 / 1000.0);
            assert!((a - last).abs() < 0.02, "a jump of {} at {i} ms", a - last);
            last = a;
        }
        assert!(varied.at(end + 1.0).abs() <= cfg.max_angle + 1e-12);
    }
    let share = reversed as f64 / base as f64;
    assert!(
        (share - 0.3).abs() < half_width(0.3, base),
        "reversal share {share}"
    );

    let faulty = OperatorConfig {
        regrasp_probability: 0.4,
        burst_probability: 0.25,
        tremor: 0.0,
        sensor_noise: 0.0,
        ..OperatorConfig::default()
    };
    let (mut regrasps, mut bursts, n) = (0, 0, 2000);
    for _ in 0..n {
        let op = Operator::draw(&faulty, &mut rng);
        let g = Glove::for_operator(op, &faulty, &mut rng);
        let f = g.faults.clone().expect("faults drawn when set");
        bursts += usize::from(f.burst.is_some());
        if let Some((t, offsets)) = f.regrasp {
            regrasps += 1;
            // Without noise the re-grasp is a step of exactly its offsets.
            let (a, b) = (g.sample(t - 1e-7, &mut rng), g.sample(t + 1e-7, &mut rng));
            for (c, o) in offsets.iter().enumerate() {
                assert!((b[c] - a[c] - o).abs() < 1e-4, "channel {c}");
            }
        }
    }
    let (r, b) = (regrasps as f64 / n as f64, bursts as f64 / n as f64);
    assert!((r - 0.4).abs() < half_width(0.4, n), "re-grasp share {r}");
    assert!((b - 0.25).abs() < half_width(0.25, n), "burst share {b}");
}
