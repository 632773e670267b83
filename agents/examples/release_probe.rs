//! Release probe of a trained `handover-r2h` policy: a diagnostic, labelled so (it reads the
//! task's ground truth, which no policy sees, and it overrides the policy's hand).
//!
//! Runs a `ppo` or `trpo` run's deterministic policy on episode seeds `SEED..` and prints, per
//! episode, when the human took hold of the cube, when the robot's grasp let go, the hand's
//! smallest closure after the hold and the outcome, then the counts of outcomes and of holds
//! and, when forced open, how long the hand took from the open command to letting go. With
//! `OPEN_AFTER` (s) the closure action is replaced by -1 (open) from that long after the human's
//! hold on, the other actions staying the policy's; with `PALM_NOISE` independent Gaussian noise
//! of that standard deviation is added to the six palm actions (then clipped to [-1, 1]), as a
//! stochastic rollout's would be.
//!
//! ```sh
//! cargo run --release -p hrigym-agents --example release_probe -- \
//!     RUN [EPISODES=16] [SEED=5000] [OPEN_AFTER|none] [PALM_NOISE=0]
//! ```

use std::collections::BTreeMap;
use std::path::Path;

use hrigym_agents::drivers::make_driver_with;
use hrigym_agents::rl::learner::task_config;
use hrigym_sim::env::{Env, EnvConfig};
use hrigym_sim::policy::Driver;
use hrigym_sim::task::Privileged;
use hrigym_sim::task::handover::hand_closure;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

fn arg<T: std::str::FromStr>(args: &[String], i: usize, name: &str, default: T) -> T {
    match args.get(i).map(String::as_str) {
        None | Some("none") => default,
        Some(s) => s.parse().unwrap_or_else(|_| {
            eprintln!("error: {name} '{s}' is not a number");
            std::process::exit(2)
        }),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(run) = args.first().map(Path::new) else {
        eprintln!("usage: release_probe RUN [EPISODES] [SEED] [OPEN_AFTER|none] [PALM_NOISE]");
        std::process::exit(2)
    };
    let episodes: u64 = arg(&args, 1, "EPISODES", 16);
    let seed: u64 = arg(&args, 2, "SEED", 5000);
    let open_after: f64 = arg(&args, 3, "OPEN_AFTER", f64::INFINITY);
    let palm_noise: f64 = arg(&args, 4, "PALM_NOISE", 0.0);
    let fail = |e: &dyn std::fmt::Display| -> ! {
        eprintln!("error: {e}");
        std::process::exit(1)
    };
    let task = "handover-r2h";
    let cfg = task_config(task).unwrap_or_else(|e| fail(&e));
    let mut env = Env::from_scene(hrigym_sim::DEFAULT_SCENE, task, cfg, EnvConfig::default())
        .unwrap_or_else(|e| fail(&e));
    let algo = hrigym_agents::run::folder::run_algo_name(run).unwrap_or_else(|e| fail(&e));
    let Driver::Observation(mut policy) =
        make_driver_with(&algo, &env, Some(run)).unwrap_or_else(|e| fail(&e))
    else {
        fail(&"the run's policy reads ground truth")
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut action = vec![0.0; env.action_len()];
    let mut outcomes: BTreeMap<String, usize> = BTreeMap::new();
    let (mut holds, mut delays) = (0usize, Vec::new());
    for k in 0..episodes {
        let mut obs = env.reset(Some(seed + k)).unwrap_or_else(|e| fail(&e));
        let (mut hold, mut release, mut closure) = (None::<f64>, None::<f64>, None::<f64>);
        loop {
            policy.act(&obs, &mut action).unwrap_or_else(|e| fail(&e));
            let t = env.world().time();
            for a in &mut action[..6] {
                let z: f64 = StandardNormal.sample(&mut rng);
                *a = (*a + palm_noise * z).clamp(-1.0, 1.0);
            }
            if hold.is_some_and(|h| t >= h + open_after) {
                action[6] = -1.0;
            }
            let s = env.step(&action).unwrap_or_else(|e| fail(&e));
            if let Privileged::Handover(p) = env.task().privileged(env.world()) {
                let now = s.info.time;
                if p.human_holds && hold.is_none() {
                    hold = Some(now);
                }
                if !p.robot_holds && release.is_none() {
                    release = Some(now);
                }
                if hold.is_some() {
                    let c = hand_closure(env.world());
                    closure = Some(closure.map_or(c, |m| m.min(c)));
                }
            }
            if s.terminated || s.truncated {
                let m = s.info.metrics;
                let outcome = match (m.success, m.failure.or(s.info.failure)) {
                    (true, _) => "success".to_string(),
                    (false, Some(f)) => format!("{f:?}").to_lowercase(),
                    (false, None) => "unfinished".to_string(),
                };
                let show = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.2} s"));
                let closure = closure.map_or("-".into(), |c| format!("{c:.2}"));
                println!(
                    "seed {}: {outcome} at {:.2} s; human hold {}, grasp let go {}, \
                     smallest closure after the hold {closure}",
                    seed + k,
                    s.info.time,
                    show(hold),
                    show(release),
                );
                *outcomes.entry(outcome).or_default() += 1;
                if let Some(h) = hold {
                    holds += 1;
                    // How long the forced open command took to let go of the cube.
                    if let Some(r) = release.filter(|r| *r > h + open_after) {
                        delays.push(r - h - open_after);
                    }
                }
                break;
            }
            obs = s.obs;
        }
    }
    println!("{episodes} episodes: {outcomes:?}; the human took hold in {holds}");
    if !delays.is_empty() {
        delays.sort_by(f64::total_cmp);
        println!(
            "forced open to letting go: {:.2}-{:.2} s, median {:.2} s ({} episodes)",
            delays[0],
            delays[delays.len() - 1],
            delays[delays.len() / 2],
            delays.len()
        );
    }
}
