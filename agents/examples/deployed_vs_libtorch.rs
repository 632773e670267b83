//! The trained policy's two networks on the same episodes: libtorch's, which the training run's
//! periodic evaluations (and so the choice of `best/`) use, and the libtorch-free deployed one
//! (`rl::mlp_policy::MlpMean`), which `eval-controllers`, `render` and Python use.
//!
//! Both act with the Gaussian's mean on episode seeds `SEED..SEED+EPISODES-1` in an env with the
//! run's task and hand closure (the training run's evaluation env). Prints each network's
//! successes, the number of episodes whose outcome or length differs between the two, and the
//! largest difference of one action element over every step either network was asked for.
//!
//! ```sh
//! cargo run --release -p hrigym-agents --example deployed_vs_libtorch -- RUN [EPISODES=100] [SEED=5000]
//! ```

use std::path::Path;

use hrigym_agents::drivers::make_driver_with;
use hrigym_agents::rl::UpdateRule;
use hrigym_agents::rl::learner::{OnPolicyConfig, load_policy_parts, mean_action};
use hrigym_agents::rl::ppo::Ppo;
use hrigym_agents::rl::trpo::Trpo;
use hrigym_agents::run::folder::read_run_file;
use hrigym_sim::env::{Env, EnvConfig};
use hrigym_sim::policy::Driver;

fn fail(e: &dyn std::fmt::Display) -> ! {
    eprintln!("error: {e}");
    std::process::exit(1)
}

fn arg(args: &[String], i: usize, name: &str, default: u64) -> u64 {
    args.get(i).map_or(default, |s| {
        s.parse()
            .unwrap_or_else(|_| fail(&format!("{name} '{s}' is not a whole number")))
    })
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(run) = args.first().map(Path::new) else {
        eprintln!("usage: deployed_vs_libtorch RUN [EPISODES] [SEED]");
        std::process::exit(2)
    };
    let episodes = arg(&args, 1, "EPISODES", 100);
    let seed = arg(&args, 2, "SEED", 5000);
    if episodes == 0 {
        fail(&"EPISODES must be at least 1")
    }
    match hrigym_agents::run::folder::run_algo_name(run)
        .unwrap_or_else(|e| fail(&e))
        .as_str()
    {
        "ppo" => compare::<Ppo>(run, episodes, seed),
        "trpo" => compare::<Trpo>(run, episodes, seed),
        other => fail(&format!(
            "{}: a '{other}' run, not ppo or trpo",
            run.display()
        )),
    }
}

/// Plays the on-policy run (rule `U`) in `run` with both networks and prints the comparison.
fn compare<U: UpdateRule>(run: &Path, episodes: u64, seed: u64) {
    // The run's evaluation env: its resolved config's task and task settings, built as the
    // learner builds it (errors name file and field).
    let (file, _) = read_run_file::<OnPolicyConfig<U::Config>>(&run.join("config.toml"), U::ALGO)
        .unwrap_or_else(|e| fail(&e));
    let cfg = &file.learner;
    let task = cfg.task_name().unwrap_or_else(|e| fail(&e));
    let tcfg = cfg.env_task_config().unwrap_or_else(|e| fail(&e));
    let mut env = Env::from_scene(hrigym_sim::DEFAULT_SCENE, task, tcfg, EnvConfig::default())
        .unwrap_or_else(|e| fail(&e));
    let Driver::Observation(mut deployed) =
        make_driver_with(U::ALGO, &env, Some(run)).unwrap_or_else(|e| fail(&e))
    else {
        fail(&"the run's policy reads ground truth")
    };
    let act_len = env.action_len();
    let parts = load_policy_parts::<U>(run, task, env.observation_len(), act_len)
        .unwrap_or_else(|e| fail(&e));
    let (stats, clip, scale) = (&parts.stats, parts.clip_obs, &parts.action_scale);
    let (mut wins, mut outcome_differs, mut length_differs) = ([0usize; 2], 0, 0);
    let mut worst = 0f64;
    let (mut a, mut b) = (vec![0.0; act_len], vec![0.0; act_len]);
    for k in 0..episodes {
        let mut ends = [(false, 0usize); 2];
        // net 0: libtorch (the training run's evaluation); net 1: the deployed network.
        for (net, end) in ends.iter_mut().enumerate() {
            let mut obs = env.reset(Some(seed + k)).unwrap_or_else(|e| fail(&e));
            deployed.reset(seed + k);
            let mut steps = 0;
            loop {
                deployed.act(&obs, &mut a).unwrap_or_else(|e| fail(&e));
                mean_action(&parts.net, stats, clip, scale, &obs, &mut b);
                for (x, y) in a.iter().zip(&b) {
                    worst = worst.max((x - y).abs());
                }
                let s = env
                    .step(if net == 0 { &b } else { &a })
                    .unwrap_or_else(|e| fail(&e));
                steps += 1;
                if s.terminated || s.truncated {
                    *end = (s.info.metrics.success, steps);
                    break;
                }
                obs = s.obs;
            }
        }
        for (w, e) in wins.iter_mut().zip(&ends) {
            *w += e.0 as usize;
        }
        outcome_differs += (ends[0].0 != ends[1].0) as usize;
        length_differs += (ends[0].1 != ends[1].1) as usize;
    }
    println!(
        "{}: {episodes} episodes, seeds {seed}..{}, task overrides {:?}",
        run.display(),
        seed + episodes - 1,
        cfg.task_overrides
    );
    println!(
        "  successes: libtorch (training evaluation) {}, deployed (eval-controllers) {}",
        wins[0], wins[1]
    );
    println!(
        "  episodes whose outcome differs: {outcome_differs}; whose length differs: {length_differs}; largest action difference {worst:.2e}"
    );
}
