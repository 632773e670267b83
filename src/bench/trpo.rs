//! `bench trpo`: the time of one TRPO update (`rl::trpo::Trpo`, sb3-contrib's algorithm) on a
//! synthetic batch, for `scripts/bench_trpo.py` to set beside sb3-contrib's `TRPO.train()` on
//! the same sizes: a batch of `--steps` transitions (2000) of 15-dim observations and 3-dim
//! actions (the grasp MDP's), separate 64-64 tanh policy and value networks, 10
//! conjugate-gradient iterations, up to 10 line-search tries, one value pass over the batch as
//! a single minibatch. One libtorch thread. Prints the median milliseconds per update.

use std::time::Instant;

use hrigym_agents::rl::actor_critic::{ActorCritic, gaussian_log_prob};
use hrigym_agents::rl::rollout::Batch;
use hrigym_agents::rl::trpo::{Trpo, TrpoConfig};
use hrigym_agents::rl::{UpdateContext, UpdateRule};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tch::{Kind, Tensor};

use super::{BenchArgs, median};

/// `bench trpo`.
pub fn bench_trpo(args: &BenchArgs) -> anyhow::Result<()> {
    let n = args.steps.unwrap_or(2000);
    anyhow::ensure!(n >= 2, "--steps must be at least 2");
    let (obs, act) = (15usize, 3usize);
    tch::manual_seed(0);
    let net = ActorCritic::new(obs, act, &[64, 64], 0.0);
    let cfg = TrpoConfig {
        batch_size: n,
        n_critic_updates: 1,
        cg_max_steps: 10,
        line_search_max_iter: 10,
        ..Default::default()
    };
    let x = Tensor::randn([n as i64, obs as i64], (Kind::Float, tch::Device::Cpu));
    let a = Tensor::randn([n as i64, act as i64], (Kind::Float, tch::Device::Cpu));
    let (lp, v) = tch::no_grad(|| {
        (
            gaussian_log_prob(&a, &net.mean(&x), net.log_std()),
            net.value(&x),
        )
    });
    let batch = Batch {
        advantages: Tensor::randn([n as i64], (Kind::Float, tch::Device::Cpu)),
        returns: Tensor::randn([n as i64], (Kind::Float, tch::Device::Cpu)),
        obs: x,
        actions: a,
        log_probs: lp,
        values: v,
        teacher: None,
        n,
    };
    let mut trpo = Trpo::new(&cfg, &net);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    // One warm-up update, then the timed ones.
    trpo.update(&cfg, &net, &batch, &mut rng, &UpdateContext::default());
    let mut ms = Vec::new();
    let mut tries = Vec::new();
    for _ in 0..args.repeats {
        let t0 = Instant::now();
        let m = trpo.update(&cfg, &net, &batch, &mut rng, &UpdateContext::default());
        ms.push(t0.elapsed().as_secs_f64() * 1e3);
        tries.push(
            m.iter()
                .find(|(k, _)| k == "train/line_search_tries")
                .map_or(0.0, |(_, v)| *v),
        );
    }
    let out = serde_json::json!({
        "batch": n,
        "obs": obs,
        "act": act,
        "hidden": [64, 64],
        "cg_iterations": cfg.cg_max_steps,
        "update_ms_median": median(ms.clone()),
        "update_ms_all": ms,
        "line_search_tries_median": median(tries),
    });
    if args.json {
        println!("{out}");
    } else {
        println!(
            "TRPO update, batch {n}, 64-64 policy and value, CG {}: {:.2} ms (median of {})",
            cfg.cg_max_steps,
            out["update_ms_median"].as_f64().unwrap_or(f64::NAN),
            args.repeats
        );
    }
    Ok(())
}
