//! The telemanipulation task's parts and physics: the network's delay, loss and ordering, the
//! operator's sigmoidal intent, the glove-to-intent estimator, the retargeting grasp, and
//! scripted episodes (the undelayed oracle beats the naive controller by about the network
//! delay; with an ideal network they coincide; an open hand drops the dial; the reward is minus
//! the squared angle error, step by step; success waits for the settled plan).

mod common;
use common::shared;

use hrigym_sim::env::{Env, EnvConfig};
use hrigym_sim::policy::Driver;
use hrigym_sim::registry::make_controller;
use hrigym_sim::rollout::{NoHook, run_episode};
use hrigym_sim::task::handover::HandoverConfig;
use hrigym_sim::task::telemanip::TelemanipConfig;
use hrigym_sim::task::telemanip::network::{Link, NetworkConfig};
use hrigym_sim::task::telemanip::operator::{
    GloveModel, IntentEstimator, IntentPlan, OperatorConfig,
};
use hrigym_sim::task::{EpisodeMetrics, Failure, TeleMetrics};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn episode(cfg: &TelemanipConfig, controller: &str, seed: u64) -> EpisodeMetrics {
    let (m, h) = shared();
    let mut e = Env::new(m, h, "telemanip", cfg.clone(), EnvConfig::default()).unwrap();
    let mut driver = Driver::Privileged(make_controller(controller, e.task()).unwrap());
    run_episode(&mut e, &mut driver, seed, &mut NoHook)
        .unwrap()
        .metrics
}

fn tele(m: &EpisodeMetrics) -> TeleMetrics {
    m.telemanip.expect("telemanip metrics")
}

#[test]
fn a_fixed_delay_link_delivers_each_packet_exactly_that_late() {
    let cfg = NetworkConfig {
        rate: 100.0,
        mean_delay: 0.05,
        jitter: 0.0,
        loss: 0.0,
    };
    let mut link = Link::new(cfg).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    for k in 0..10 {
        link.send(0.01 * k as f64, k, &mut rng);
    }
    assert!(
        link.receive(0.049).is_none(),
        "nothing arrives before 50 ms"
    );
    assert_eq!(link.receive(0.05).unwrap().payload, 0);
    let p = link.receive(0.0851).unwrap();
    assert_eq!(p.payload, 3, "the newest arrived packet wins");
    assert!((p.arrives - p.sent - 0.05).abs() < 1e-12);
    assert_eq!(link.stats.sent, 10);
    assert_eq!(link.stats.lost, 0);
}

#[test]
fn jittered_link_loses_the_configured_share_and_never_goes_back_in_time() {
    let cfg = NetworkConfig {
        loss: 0.1,
        ..Default::default()
    };
    let mut link = Link::new(cfg).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut last_sent = -1.0;
    let mut delays = Vec::new();
    for k in 0..20_000 {
        let t = 0.01 * k as f64;
        link.send(t, k, &mut rng);
        if let Some(p) = link.receive(t) {
            assert!(p.sent >= last_sent, "an older packet replaced a newer one");
            if p.sent > last_sent {
                delays.push(p.arrives - p.sent);
            }
            last_sent = p.sent;
        }
    }
    let loss = link.stats.lost as f64 / link.stats.sent as f64;
    // Binomial standard deviation at n = 20000, p = 0.1 is 0.0021.
    assert!((loss - 0.1).abs() < 0.007, "loss {loss}");
    let mean = delays.iter().sum::<f64>() / delays.len() as f64;
    assert!(
        (0.05..0.075).contains(&mean),
        "mean delay of the packets used {mean}"
    );
    assert!(delays.iter().all(|d| *d > 0.0));
}

#[test]
fn bad_network_settings_name_the_field() {
    for (cfg, field) in [
        (
            NetworkConfig {
                loss: 1.0,
                ..Default::default()
            },
            "network.loss",
        ),
        (
            NetworkConfig {
                rate: 0.0,
                ..Default::default()
            },
            "network.rate",
        ),
        (
            NetworkConfig {
                mean_delay: 0.0,
                ..Default::default()
            },
            "network.jitter",
        ),
    ] {
        let msg = Link::<u8>::new(cfg).unwrap_err().to_string();
        assert!(msg.contains(field), "{msg}");
    }
}

#[test]
fn intent_is_sigmoidal_and_within_range() {
    let cfg = OperatorConfig::default();
    for seed in 0..20 {
        let plan = IntentPlan::draw(&cfg, &mut ChaCha8Rng::seed_from_u64(seed));
        let dt = 0.001;
        let ts: Vec<f64> = (0..8000).map(|k| k as f64 * dt).collect();
        let psi: Vec<f64> = ts.iter().map(|t| plan.at(*t)).collect();
        assert!(psi.iter().all(|p| p.abs() <= cfg.max_angle + 1e-12));
        assert_eq!(psi[0], 0.0);
        assert!(plan.end() <= cfg.longest_plan() + 1e-9);
        // Within the first rotation: slow start, fastest near the middle, slow end.
        let moving: Vec<usize> = (1..psi.len())
            .filter(|&k| (psi[k] - psi[k - 1]).abs() > 1e-9)
            .collect();
        let (first, _) = (moving[0], moving[moving.len() - 1]);
        let mut end = first;
        while end + 1 < psi.len() && (psi[end + 1] - psi[end]).abs() > 1e-9 {
            end += 1;
        }
        let speed = |k: usize| (psi[k] - psi[k - 1]).abs() / dt;
        let peak = (first + 1..=end)
            .max_by(|a, b| speed(*a).total_cmp(&speed(*b)))
            .unwrap();
        let rel = (peak - first) as f64 / (end - first) as f64;
        assert!((0.4..0.6).contains(&rel), "seed {seed}: peak at {rel}");
        assert!(
            speed(first + 1) < 0.1 * speed(peak),
            "seed {seed}: abrupt start"
        );
        assert!(speed(end) < 0.1 * speed(peak), "seed {seed}: abrupt end");
    }
}

#[test]
fn the_estimator_inverts_the_nominal_glove_and_approximates_other_hands() {
    let nominal = GloveModel::default();
    let est = IntentEstimator::new(nominal.reading(0.0));
    for psi in [-0.6, -0.25, 0.0, 0.3, 0.6] {
        let e = est.estimate(&nominal.reading(psi), 0.0);
        assert!((e - psi).abs() < 1e-6, "nominal hand: {psi} -> {e}");
    }
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        let hand = GloveModel::draw(0.05, &mut rng);
        let est = IntentEstimator::new(hand.reading(0.0));
        for psi in [-0.5, 0.5] {
            worst = worst.max((est.estimate(&hand.reading(psi), 0.0) - psi).abs() / 0.5);
        }
    }
    assert!(worst > 1e-4, "drawn hands differ from the nominal one");
    eprintln!("worst relative estimation error {worst}");
    assert!(worst < 0.3, "relative estimation error {worst}");
}

#[test]
fn retargeting_puts_the_fingertips_on_the_rim() {
    let (m, h) = shared();
    let e = Env::new(
        m,
        h,
        "telemanip",
        TelemanipConfig::default(),
        EnvConfig::default(),
    )
    .unwrap();
    let task = e.task();
    assert_eq!(task.name(), "telemanip");
    let mut scratch =
        hrigym_sim::World::with_handles(e.world().model().clone(), e.world().handles().clone());
    let r = hrigym_sim::task::telemanip::grasp::HandRetarget::build(
        &mut scratch,
        &Default::default(),
        0.01,
    )
    .unwrap();
    assert!(
        r.residual < 1e-3,
        "fingertips {} m off their contacts",
        r.residual
    );
    // Turning the dial one way moves the index finger's abduction one way, monotonically.
    let ab: Vec<f64> = (-6..=6).map(|k| r.targets(0.1 * k as f64)[0]).collect();
    assert!(ab.windows(2).all(|w| w[1] < w[0]), "{ab:?}");
}

/// The telemanipulation metrics of `controller`'s episodes on seeds 0-3.
fn four(cfg: &TelemanipConfig, controller: &str) -> Vec<TeleMetrics> {
    (0..4)
        .map(|seed| tele(&episode(cfg, controller, seed)))
        .collect()
}

/// The mean of `f` over episodes.
fn mean(v: &[TeleMetrics], f: fn(&TeleMetrics) -> f64) -> f64 {
    v.iter().map(f).sum::<f64>() / v.len() as f64
}

#[test]
fn the_oracle_tracks_better_and_earlier_than_the_naive_controller() {
    let cfg = TelemanipConfig::default();
    let (naive, oracle) = (four(&cfg, "naive"), four(&cfg, "oracle"));
    let (mse_n, mse_o) = (
        mean(&naive, |m| m.angle_mse),
        mean(&oracle, |m| m.angle_mse),
    );
    let (lag_n, lag_o) = (mean(&naive, |m| m.lag), mean(&oracle, |m| m.lag));
    assert!(mse_o < mse_n, "oracle MSE {mse_o} vs naive {mse_n}");
    let extra = lag_n - lag_o;
    assert!(
        (0.03..0.15).contains(&extra),
        "the network adds {extra} s of lag (mean delay 70 ms)"
    );
    assert!(mse_o < 0.02, "the oracle tracks: MSE {mse_o} rad^2");
    assert!(mean(&naive, |m| m.packet_loss) > 0.0);
}

#[test]
fn the_lead_teacher_cancels_the_servos_lag() {
    // Commanding the planned intent TEACHER_LEAD ahead, the dial follows it with almost no lag
    // and a smaller error than the undelayed oracle's, which trails by the servos' ~0.15 s.
    let cfg = TelemanipConfig::default();
    let (oracle, lead) = (four(&cfg, "oracle"), four(&cfg, "oracle-lead"));
    let (mse_o, mse_l) = (mean(&oracle, |m| m.angle_mse), mean(&lead, |m| m.angle_mse));
    let (lag_o, lag_l) = (mean(&oracle, |m| m.lag), mean(&lead, |m| m.lag));
    assert!(mse_l < 0.7 * mse_o, "lead MSE {mse_l} vs oracle {mse_o}");
    assert!(
        lag_l < lag_o - 0.08,
        "lead lag {lag_l} s vs oracle {lag_o} s"
    );
}

#[test]
fn with_an_ideal_network_naive_and_oracle_coincide() {
    let cfg = TelemanipConfig {
        network: NetworkConfig::ideal(100.0),
        ..Default::default()
    };
    let (a, b) = (episode(&cfg, "naive", 2), episode(&cfg, "oracle", 2));
    assert_eq!(a, b);
    assert_eq!(tele(&a).packet_loss, 0.0);
}

#[test]
fn an_open_hand_drops_the_dial() {
    let (m, h) = shared();
    let mut e = Env::new(
        m,
        h,
        "telemanip",
        TelemanipConfig::default(),
        EnvConfig::default(),
    )
    .unwrap();
    e.reset(Some(0)).unwrap();
    let open = vec![-1.0; 16];
    for _ in 0..100 {
        let s = e.step(&open).unwrap();
        if s.terminated {
            assert_eq!(s.info.failure, Some(Failure::Drop));
            assert!(tele(&s.info.metrics).grip_losses >= 1);
            assert!(s.info.time < 1.0, "dropped only at {} s", s.info.time);
            return;
        }
    }
    panic!("opening the hand never dropped the dial");
}

#[test]
fn bad_telemanip_settings_name_the_field() {
    let (m, h) = shared();
    let build = |cfg: TelemanipConfig| {
        Env::new(m.clone(), h.clone(), "telemanip", cfg, EnvConfig::default())
            .unwrap_err()
            .to_string()
    };
    let mut cfg = TelemanipConfig::default();
    cfg.operator.max_angle = 1.0;
    let msg = build(cfg);
    assert!(msg.contains("operator.max_angle"), "{msg}");
    let msg = build(TelemanipConfig {
        action_mode: Default::default(),
        ..Default::default()
    });
    assert!(
        msg.contains("action_mode") && msg.contains("hand_targets"),
        "{msg}"
    );
    let mut cfg = TelemanipConfig::default();
    cfg.operator.rotations = [3, 1];
    assert!(build(cfg).contains("operator.rotations"));
    let msg = Env::new(
        m.clone(),
        h.clone(),
        "telemanip",
        HandoverConfig::default(),
        EnvConfig::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(msg.contains("needs a telemanip config"), "{msg}");
    let text = "angle_noise = 0.01\n[network]\nmean_delay = 0.1\n";
    let parsed = hrigym_sim::env::TaskConfig::from_toml("telemanip", text, "t.toml").unwrap();
    match parsed {
        hrigym_sim::env::TaskConfig::Telemanip(c) => {
            assert_eq!(c.network.mean_delay, 0.1);
            assert_eq!(c.angle_noise, 0.01);
        }
        other => panic!("parsed {other:?}"),
    }
    let msg =
        hrigym_sim::env::TaskConfig::from_toml("telemanip", "[network]\ndelay = 1\n", "t.toml")
            .unwrap_err()
            .to_string();
    assert!(msg.contains("t.toml") && msg.contains("delay"), "{msg}");
}

/// The dial's angle after ramping the retargeted targets to `psi` over 1 s and holding 1 s.
fn settled_angle(cfg: &TelemanipConfig, psi: f64) -> f64 {
    let (m, h) = shared();
    let mut e = Env::new(m, h, "telemanip", cfg.clone(), EnvConfig::default()).unwrap();
    e.reset(Some(0)).unwrap();
    let mut scratch =
        hrigym_sim::World::with_handles(e.world().model().clone(), e.world().handles().clone());
    let r = hrigym_sim::task::telemanip::grasp::HandRetarget::build(&mut scratch, &cfg.grasp, 0.01)
        .unwrap();
    let mut a = vec![0.0; 16];
    let mut obs = Vec::new();
    for k in 0..100 {
        let target = psi * (k as f64 / 50.0).min(1.0);
        hrigym_sim::task::action::normalise_hand_targets(e.world(), &r.targets(target), &mut a);
        obs = e.step(&a).unwrap().obs;
    }
    obs[32]
}

#[test]
fn the_calibrated_retargeting_turns_the_dial_to_the_commanded_angle() {
    // DialGrasp::calibration (0.88) compensates the pads rolling on the rim: without it
    // (1.0) the dial overshoots the commanded angle.
    let exact = TelemanipConfig {
        angle_noise: 0.0,
        ..Default::default()
    };
    let mut uncalibrated = exact.clone();
    uncalibrated.grasp.calibration = 1.0;
    for psi in [-0.4, 0.4] {
        let (a, b) = (
            settled_angle(&exact, psi),
            settled_angle(&uncalibrated, psi),
        );
        eprintln!("commanded {psi}: calibrated {a:.4}, uncalibrated {b:.4}");
        assert!((a - psi).abs() < 0.04, "calibrated: {a} for {psi}");
        assert!(
            (b - psi).abs() > (a - psi).abs(),
            "uncalibrated {b} vs {a} for {psi}"
        );
        assert!(
            b.abs() > psi.abs(),
            "without calibration the dial overshoots: {b}"
        );
    }
}

#[test]
fn a_pool_operator_is_the_same_person_whatever_else_is_drawn() {
    use hrigym_sim::task::telemanip::operator::{Glove, Operator};
    let cfg = OperatorConfig::default();
    let a = Operator::of_pool(&cfg, 7, 3);
    assert_eq!(a, Operator::of_pool(&cfg, 7, 3));
    assert_ne!(
        a,
        Operator::of_pool(&cfg, 7, 4),
        "operators of a pool differ"
    );
    assert_ne!(a, Operator::of_pool(&cfg, 8, 3), "pools differ by seed");
    // Tempo scales the plan: the same draws at a slower tempo end later by that factor.
    let fast = IntentPlan::draw_at_tempo(&cfg, 0.8, &mut ChaCha8Rng::seed_from_u64(1));
    let slow = IntentPlan::draw_at_tempo(&cfg, 1.2, &mut ChaCha8Rng::seed_from_u64(1));
    let onset = |p: &IntentPlan| {
        (0..2000)
            .map(|k| k as f64 * 1e-3)
            .find(|t| p.at(*t) != 0.0)
            .unwrap()
    };
    let (of, os) = (onset(&fast), onset(&slow));
    assert!((of - os).abs() < 2e-3, "same onset: {of} vs {os}");
    let ratio = (slow.end() - os) / (fast.end() - of);
    assert!(
        (ratio - 1.5).abs() < 0.01,
        "durations scale with tempo: {ratio}"
    );
    // Tempos spread across a pool, within the clamp.
    let tempos: Vec<f64> = (0..50)
        .map(|k| Operator::of_pool(&cfg, 0, k).tempo)
        .collect();
    assert!(tempos.iter().all(|t| (0.6..=1.6).contains(t)));
    let spread = tempos.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - tempos.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(spread > 0.2, "tempo spread {spread}");
    // A glove for a pool operator keeps that operator.
    let g = Glove::for_operator(a.clone(), &cfg, &mut ChaCha8Rng::seed_from_u64(2));
    assert_eq!(g.operator, a);
}

#[test]
fn a_fixed_pool_operator_outside_the_pool_names_the_field() {
    let (m, h) = shared();
    let cfg = TelemanipConfig {
        operators: 4,
        only_operator: Some(4),
        ..Default::default()
    };
    let err = Env::new(m, h, "telemanip", cfg, EnvConfig::default()).unwrap_err();
    assert!(err.to_string().contains("only_operator"), "{err}");
}

/// Steps the oracle through one episode of `cfg`; returns every step's reward and the last info.
fn oracle_rewards(cfg: &TelemanipConfig, seed: u64) -> (Vec<f64>, hrigym_sim::env::StepInfo) {
    let (m, h) = shared();
    let mut e = Env::new(m, h, "telemanip", cfg.clone(), EnvConfig::default()).unwrap();
    let mut ctrl = make_controller("oracle", e.task()).unwrap();
    e.reset(Some(seed)).unwrap();
    let mut a = vec![0.0; e.action_len()];
    let mut rewards = Vec::new();
    loop {
        let p = e.task().privileged(e.world());
        ctrl.act(e.world(), &p, &mut a);
        let s = e.step(&a).unwrap();
        rewards.push(s.reward);
        if s.terminated || s.truncated {
            return (rewards, s.info);
        }
    }
}

#[test]
fn the_reward_is_the_squared_angle_error_and_success_waits_for_the_settled_plan() {
    let cfg = TelemanipConfig::default();
    let (rewards, info) = oracle_rewards(&cfg, 4);
    // Each step pays -(angle - intent)^2, so the return is -n times the episode's angle MSE.
    assert!(rewards.iter().all(|r| *r <= 0.0 && r.is_finite()));
    let mse = tele(&info.metrics).angle_mse;
    let mean = -rewards.iter().sum::<f64>() / rewards.len() as f64;
    assert!(
        (mean - mse).abs() <= 1e-9 * mse.max(1e-12),
        "{mean} vs {mse}"
    );
    assert!(mse > 0.0);
    // The oracle succeeds, and not before the operator's plan has ended and settled.
    assert!(info.metrics.success, "{info:?}");
    let at = info.metrics.execution_time.unwrap();
    // A 5 s settle moves success at least 4.5 s later: it waits for the settled plan.
    let late = oracle_rewards(
        &TelemanipConfig {
            settle: 5.0,
            ..cfg.clone()
        },
        4,
    )
    .1;
    let later = late.metrics.execution_time;
    assert!(
        later.is_none_or(|t| t >= at + 5.0 - cfg.settle - 1e-9),
        "a longer settle waits longer: {at} -> {later:?}"
    );
}
