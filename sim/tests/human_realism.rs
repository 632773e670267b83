//! The synthetic human behaves like the people of the source studies (facts and sources in
//! ../shared/notes/human-motion.md): Fitts-law timing, early peak speed, MGA scaling and timing,
//! OpenPose-like confidence, gaze leading the hand, walking paths; and it is deterministic.

use std::path::PathBuf;

use hrigym_sim::human::camera::{SensorCamera, observe};
use hrigym_sim::human::dataset::{DatasetConfig, DatasetKind, generate, grasp_movement, job_rng};
use hrigym_sim::human::gaze::{GazeConfig, GazePlan, Tracker, gaze_trajectory, track};
use hrigym_sim::human::grasp::GraspMovement;
use hrigym_sim::human::hand::HumanHand;
use hrigym_sim::human::walk::{WalkLayout, walk};
use hrigym_sim::scene::load_model;

fn scene() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/scene.xml")
}

/// The study-sized set of movements: 8 participants x 3 sizes x 3 goals x 10.
fn movements() -> Vec<GraspMovement> {
    let model = load_model(scene()).unwrap();
    let hand = HumanHand::new(&model).unwrap();
    let mut data = model.make_data();
    let cfg = DatasetConfig::default();
    let mut out = Vec::new();
    let mut index = 0;
    for p in 0..cfg.participants {
        for s in 0..3 {
            for g in 0..cfg.grasp.goals.len() {
                for _ in 0..cfg.per_goal {
                    let mut rng = job_rng(cfg.seed, index);
                    index += 1;
                    out.push(grasp_movement(&cfg, &hand, &mut data, p, s, g, &mut rng));
                }
            }
        }
    }
    out
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn linear_fit(x: &[f64], y: &[f64]) -> (f64, f64, f64) {
    let (mx, my) = (mean(x), mean(y));
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let slope = sxy / sxx;
    let icpt = my - slope * mx;
    let ss_res: f64 = x
        .iter()
        .zip(y)
        .map(|(a, b)| (b - (icpt + slope * a)).powi(2))
        .sum();
    let ss_tot: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
    (slope, icpt, 1.0 - ss_res / ss_tot)
}

#[test]
fn peak_wrist_speed_comes_before_mid_movement() {
    let ms = movements();
    let mut fracs = Vec::new();
    for m in &ms {
        let (t0, mt) = (m.truth.onset, m.truth.movement_time);
        // Speed from 1 ms samples, low-passed with a 100 ms moving average (tremor removed, as
        // motion-capture analyses filter before finding the peak).
        let dt = 0.001;
        let n = (mt / dt) as usize;
        let pos: Vec<[f64; 3]> = (0..=n)
            .map(|i| m.transport.pos(t0 + i as f64 * dt))
            .collect();
        let speed: Vec<f64> = pos
            .windows(2)
            .map(|w| {
                ((w[1][0] - w[0][0]).powi(2)
                    + (w[1][1] - w[0][1]).powi(2)
                    + (w[1][2] - w[0][2]).powi(2))
                .sqrt()
                    / dt
            })
            .collect();
        let half = 50;
        let smooth: Vec<f64> = (0..speed.len())
            .map(|i| {
                let (a, b) = (i.saturating_sub(half), (i + half + 1).min(speed.len()));
                speed[a..b].iter().sum::<f64>() / (b - a) as f64
            })
            .collect();
        let k = (0..smooth.len())
            .max_by(|a, b| smooth[*a].total_cmp(&smooth[*b]))
            .unwrap();
        fracs.push((k as f64 + 0.5) * dt / mt);
    }
    let inside =
        fracs.iter().filter(|f| (0.35..=0.55).contains(*f)).count() as f64 / fracs.len() as f64;
    eprintln!(
        "peak speed at {:.3} of MT on average; {:.1} % in 0.35..0.55",
        mean(&fracs),
        100.0 * inside
    );
    assert!((0.35..=0.55).contains(&mean(&fracs)));
    assert!(inside > 0.95);
    // Before mid-movement, not merely near it: a symmetric (minimum-jerk) profile peaks at 0.5.
    assert!(
        mean(&fracs) < 0.46,
        "the mean peak ({:.3} of MT) must come clearly before 0.5",
        mean(&fracs)
    );
    let late = fracs.iter().filter(|f| **f >= 0.5).count() as f64 / fracs.len() as f64;
    assert!(
        late < 0.05,
        "{:.1} % of peaks at or after mid-movement",
        100.0 * late
    );
}

#[test]
fn movement_time_follows_fitts_law() {
    let ms = movements();
    // Condition means (goal x size), as Fitts regressions are done.
    let mut ids = Vec::new();
    let mut mts = Vec::new();
    for g in 0..3 {
        for s in [0.025, 0.055, 0.075] {
            let sel: Vec<&GraspMovement> = ms
                .iter()
                .filter(|m| m.truth.goal == g && m.truth.object_size == s)
                .collect();
            ids.push(mean(
                &sel.iter()
                    .map(|m| m.truth.index_of_difficulty)
                    .collect::<Vec<_>>(),
            ));
            mts.push(mean(
                &sel.iter()
                    .map(|m| m.truth.movement_time)
                    .collect::<Vec<_>>(),
            ));
        }
    }
    let (b, a, r2) = linear_fit(&ids, &mts);
    eprintln!(
        "Fitts: MT = {a:.3} + {b:.3} ID, R^2 = {r2:.3}; MT range {:.2}..{:.2} s",
        mts.iter().cloned().fold(9.0, f64::min),
        mts.iter().cloned().fold(0.0, f64::max)
    );
    assert!(r2 >= 0.8, "R^2 {r2}");
    assert!(b > 0.0);
    assert!(
        mts.iter().all(|&t| (0.45..=1.1).contains(&t)),
        "reach-to-grasp times {mts:?}"
    );
}

#[test]
fn maximum_grip_aperture_scales_with_size_and_comes_later_for_larger_cubes() {
    let ms = movements();
    let sizes: Vec<f64> = ms.iter().map(|m| m.truth.object_size).collect();
    let mgas: Vec<f64> = ms.iter().map(|m| m.truth.mga).collect();
    let (slope, icpt, _) = linear_fit(&sizes, &mgas);
    eprintln!("MGA = {icpt:.4} + {slope:.3} size");
    assert!((0.7..=0.95).contains(&slope), "slope {slope}");
    assert!(
        ms.iter().all(|m| m.truth.mga > m.truth.object_size),
        "MGA is wider than the object"
    );
    let timing = |s: f64| {
        mean(
            &ms.iter()
                .filter(|m| m.truth.object_size == s)
                .map(|m| (m.truth.t_mga - m.truth.onset) / m.truth.movement_time)
                .collect::<Vec<_>>(),
        )
    };
    let (ts, tm, tl) = (timing(0.025), timing(0.055), timing(0.075));
    eprintln!("MGA timing S {ts:.3} M {tm:.3} L {tl:.3} of MT");
    for t in [ts, tm, tl] {
        assert!((0.55..=0.8).contains(&t), "{t}");
    }
    assert!(ts < tm && tm < tl);
}

#[test]
fn keypoint_confidence_is_openpose_like() {
    let model = load_model(scene()).unwrap();
    let hand = HumanHand::new(&model).unwrap();
    let mut data = model.make_data();
    data.forward();
    let cfg = DatasetConfig::default();
    let cam = SensorCamera::from_data(&data, "sensor", 640, 480).unwrap();
    let (mut all, mut wrist_low, mut tip_low, mut n) = (Vec::new(), 0usize, 0usize, 0usize);
    for i in 0..120 {
        let mut rng = job_rng(1, i);
        let m = grasp_movement(&cfg, &hand, &mut data, i % 8, i % 3, i % 3, &mut rng);
        let frames = observe(&hand, &mut data, &cam, &m, &cfg.camera, &mut rng);
        // 60 Hz with gaps only from dropped frames.
        for w in frames.windows(2) {
            let dt = w[1].t - w[0].t;
            assert!(dt > 0.005 && dt < 0.2, "timestamp step {dt}");
            assert!(w[1].seq > w[0].seq);
        }
        for f in &frames {
            n += 1;
            all.extend(f.points.iter().map(|p| p[0]));
            wrist_low += usize::from(f.points[0][0] < 0.6);
            tip_low += usize::from(f.points[5][0] < 0.6 || f.points[9][0] < 0.6);
        }
    }
    let m = mean(&all);
    eprintln!(
        "mean confidence {m:.3}; below 0.6: wrist {:.3}, thumb or index tip {:.3}",
        wrist_low as f64 / n as f64,
        tip_low as f64 / n as f64
    );
    assert!((0.75..=0.85).contains(&m));
    assert!(tip_low > 3 * wrist_low.max(1));
}

#[test]
fn gaze_reaches_the_goal_before_the_hand() {
    let cfg = GazeConfig::default();
    let goals = [[0.2, 0.1, 0.76], [0.1, 0.0, 0.76], [0.0, -0.1, 0.76]];
    let mut leads = Vec::new();
    for i in 0..200 {
        let mut rng = job_rng(3, i);
        let goal = i % 3;
        let onset = 0.15;
        let g = gaze_trajectory(&cfg, [0.5, -0.06, 0.8], &goals, goal, onset, 1.0, &mut rng);
        let first = g
            .iter()
            .find(|s| s.target == Some(goal))
            .expect("gaze reaches the goal")
            .t;
        assert!(
            g.last().unwrap().target == Some(goal),
            "gaze ends on the goal"
        );
        leads.push(onset - first);
    }
    eprintln!(
        "gaze arrives {:.3} s before the hand's onset on average",
        mean(&leads)
    );
    assert!(leads.iter().all(|&l| l > 0.0));
}

#[test]
fn gaze_plans_lead_the_hand_and_the_tracker_is_noisy_with_dropouts() {
    let cfg = GazeConfig::default();
    let goals = [[0.2, 0.1, 0.76], [0.1, 0.0, 0.76], [0.0, -0.1, 0.76]];
    let (onset, mut leads, mut glances) = (0.15, Vec::new(), 0usize);
    let (mut errors, mut dropped, mut frames) = (Vec::new(), 0usize, 0usize);
    for i in 0..300 {
        let mut rng = job_rng(5, i);
        let goal = i % 3;
        let plan = GazePlan::new(&cfg, [0.5, -0.06, 0.8], &goals, goal, onset, &mut rng);
        leads.push(onset - plan.arrival());
        assert_eq!(plan.at(plan.arrival() + 1e-6).1, Some(goal));
        // A glance at another goal happens before the arrival, never after it.
        let seen: Vec<Option<usize>> = (0..200)
            .map(|k| plan.at(plan.arrival() - 1.0 + k as f64 * 0.005).1)
            .collect();
        glances += usize::from(seen.iter().any(|t| t.is_some_and(|g| g != goal)));
        assert!((0..100).all(|k| plan.at(plan.arrival() + 1e-6 + k as f64 * 0.01).1 == Some(goal)));
        let mut tracker = Tracker::default();
        for k in 0..60 {
            let truth = plan.sample(k as f64 / 60.0, &mut rng);
            let obs = track(&cfg, &mut tracker, &truth, &mut rng);
            frames += 1;
            match obs.direction {
                None => {
                    dropped += 1;
                    assert_eq!(obs.confidence, 0.0);
                }
                Some(d) => {
                    let e: Vec<f64> = (0..3).map(|j| truth.point[j] - cfg.eye[j]).collect();
                    let n = e.iter().map(|v| v * v).sum::<f64>().sqrt();
                    let cos: f64 = (0..3).map(|j| d[j] * e[j] / n).sum();
                    errors.push(cos.clamp(-1.0, 1.0).acos().to_degrees());
                    assert!((0.2..=1.0).contains(&obs.confidence));
                }
            }
        }
    }
    let lead = mean(&leads);
    let share = glances as f64 / 300.0;
    let drop = dropped as f64 / frames as f64;
    errors.sort_by(f64::total_cmp);
    let median = errors[errors.len() / 2];
    eprintln!(
        "gaze arrives {lead:.3} s before onset; glances {share:.2}; dropouts {drop:.3}; median tracker error {median:.2} deg"
    );
    assert!((0.25..=0.35).contains(&lead), "lead {lead}");
    assert!((0.2..=0.4).contains(&share), "glances {share}");
    // A dropout starts with p = 0.01 a frame and lasts 6 frames on average: ~5.7 % of frames.
    assert!((0.02..=0.12).contains(&drop), "dropouts {drop}");
    // Rayleigh median of 0.7 deg per axis: ~0.8-1.1 deg (confidence below 1 widens it).
    assert!((0.6..=1.5).contains(&median), "median error {median}");
}

#[test]
fn walking_paths_match_the_digital_twin_study() {
    let cfg = DatasetConfig::default();
    // The walked path itself: the detector's gross errors off (they are checked below).
    let clean = WalkLayout {
        outlier_probability: 0.0,
        ..cfg.walk.clone()
    };
    let (mut counts, mut longest) = (Vec::new(), Vec::new());
    let (mut detections, mut gross) = (0usize, 0usize);
    for p in 0..14 {
        let part = cfg.population.participant(0, p);
        for d in 0..9 {
            let w = walk(&part, &clean, d, &mut job_rng(0, p * 9 + d));
            // The same seed with the detector's outliers: the same path, a share of the
            // detections displaced (by more than 4 jitter s.d. for most of them).
            let noisy = walk(&part, &cfg.walk, d, &mut job_rng(0, p * 9 + d));
            assert_eq!(noisy.samples.len(), w.samples.len());
            detections += w.samples.len();
            gross += w
                .samples
                .iter()
                .zip(&noisy.samples)
                .filter(|(a, b)| (a[1] - b[1]).hypot(a[2] - b[2]) > 1e-12)
                .count();
            assert!(w.length <= 6.6 + 0.5, "path length {}", w.length);
            let dt = w.samples[1][0] - w.samples[0][0];
            assert!((1.0 / 8.0..=1.0 / 7.0).contains(&dt), "rate {}", 1.0 / dt);
            // Mostly straight: every detection within 0.5 m of the source-destination line.
            let (s, e) = (w.samples[0], cfg.walk.destinations[d]);
            let (ux, uy) = ((e[0] - s[1]) / w.length, (e[1] - s[2]) / w.length);
            let off = w
                .samples
                .iter()
                .map(|q| ((q[1] - s[1]) * uy - (q[2] - s[2]) * ux).abs())
                .fold(0.0, f64::max);
            assert!(off < 0.6, "path strays {off} m");
            counts.push(w.samples.len() as f64);
            if w.length > 6.0 {
                longest.push(w.samples.len() as f64);
            }
        }
    }
    let (lo, hi) = (
        longest.iter().copied().fold(f64::INFINITY, f64::min),
        longest.iter().copied().fold(0.0, f64::max),
    );
    eprintln!(
        "detections per path: mean {:.1}; on the longest paths (> 6 m) {lo}-{hi}, mean {:.1}",
        mean(&counts),
        mean(&longest)
    );
    let share = gross as f64 / detections as f64;
    assert!(
        (cfg.walk.outlier_probability - share).abs() < 0.01,
        "{gross} of {detections} detections are gross errors ({share}), expected a share of {}",
        cfg.walk.outlier_probability
    );
    // [target-pred]: 80-100 detections on the longest (6.6 m) paths at 7-8 Hz.
    assert!(
        (80.0..=100.0).contains(&mean(&longest)),
        "{}",
        mean(&longest)
    );
}

fn read_all(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                files.push((
                    p.strip_prefix(dir).unwrap().display().to_string(),
                    std::fs::read(&p).unwrap(),
                ));
            }
        }
    }
    files.sort();
    files
}

#[test]
fn same_seed_gives_byte_identical_files_whatever_the_thread_count() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = DatasetConfig {
        participants: 2,
        per_goal: 2,
        scene: scene(),
        ..Default::default()
    };
    let run = |threads: usize, name: &str| {
        let out = tmp.path().join(name);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| generate(&cfg, &out)).unwrap();
        read_all(&out)
    };
    let (a, b) = (run(1, "a"), run(2, "b"));
    assert_eq!(a.len(), b.len());
    assert!(a == b, "files differ between 1 and 2 threads");
    let c = {
        let out = tmp.path().join("c");
        generate(
            &DatasetConfig {
                seed: 1,
                ..cfg.clone()
            },
            &out,
        )
        .unwrap();
        read_all(&out)
    };
    assert!(a != c, "another seed gives other data");
    let walk_cfg = DatasetConfig {
        kind: DatasetKind::Walk,
        participants: 2,
        per_goal: 1,
        ..cfg.clone()
    };
    generate(&walk_cfg, &tmp.path().join("w1")).unwrap();
    generate(&walk_cfg, &tmp.path().join("w2")).unwrap();
    assert!(read_all(&tmp.path().join("w1")) == read_all(&tmp.path().join("w2")));
}

#[test]
fn an_existing_output_folder_is_refused_and_nothing_partial_is_left() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("d");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("keep.txt"), "x").unwrap();
    let cfg = DatasetConfig {
        participants: 1,
        per_goal: 1,
        scene: scene(),
        ..Default::default()
    };
    assert!(
        generate(&cfg, &out)
            .unwrap_err()
            .to_string()
            .contains("not empty")
    );
    let bad = DatasetConfig {
        scene: tmp.path().join("missing.xml"),
        ..cfg
    };
    let out2 = tmp.path().join("e");
    assert!(generate(&bad, &out2).is_err());
    assert!(!out2.exists());
    let leftovers: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(leftovers.len(), 1, "{leftovers:?}");
}

#[test]
fn unprojecting_a_projected_point_at_its_depth_returns_it_and_samples_interpolate() {
    use hrigym_sim::human::state::{HandState, Motion, SampledMotion};
    let model = load_model(scene()).unwrap();
    let mut data = model.make_data();
    data.forward();
    let cam = SensorCamera::from_data(&data, "sensor", 640, 480).unwrap();
    for p in [[0.5, 0.1, 0.8], [0.3, -0.2, 0.75], [0.6, 0.25, 0.9]] {
        let px = cam.project(p).expect("in front of the camera");
        let back = cam.unproject(px, cam.depth(p));
        for k in 0..3 {
            assert!((back[k] - p[k]).abs() < 1e-9, "{p:?} -> {px:?} -> {back:?}");
        }
    }
    let s = |t: f64, x: f64| HandState {
        t,
        wrist: [x, 0.0, 1.0],
        quat: [1.0, 0.0, 0.0, 0.0],
        aperture: x,
        phase: t,
    };
    let m = SampledMotion {
        states: vec![s(0.0, 0.0), s(1.0, 2.0)],
    };
    assert_eq!(m.at(0.25).wrist[0], 0.5);
    assert_eq!(m.at(0.25).aperture, 0.5);
    assert_eq!(m.at(-1.0).wrist[0], 0.0);
    assert_eq!(m.at(5.0).wrist[0], 2.0);
    assert_eq!(m.end_time(), 1.0);
}
