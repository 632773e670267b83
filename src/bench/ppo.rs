//! `bench ppo-update`: the time of one PPO update (`rl::ppo::Ppo`, SB3's defaults: 10 epochs of
//! minibatches of 64, Adam, gradient clipping at 0.5) on a synthetic batch of one default
//! rollout (8 envs x 256 steps = 2048 transitions) of handover-r2h's observation and action
//! sizes, 64-64 policy and value networks, one libtorch thread; and where its time goes: the
//! same minibatch loop with only the loss's forward and backward passes, and the optimiser's
//! clipping and step per parameter tensor (`clip_grad_norm` then `Adam::step`) against the
//! same on one flat buffer (`Adam::clip_and_step`, which PPO uses; bit-identical results).
//! Prints medians over `--repeats`.

use std::time::Instant;

use hrigym_agents::rl::actor_critic::{ActorCritic, gaussian_log_prob};
use hrigym_agents::rl::ppo::{Ppo, PpoConfig, clip_grad_norm, zero_grad};
use hrigym_agents::rl::rollout::Batch;
use hrigym_agents::rl::{UpdateContext, UpdateRule};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tch::{Kind, Tensor};

use super::{BenchArgs, median};

/// Sizes of handover-r2h's observation and action (its default config).
fn sizes(args: &BenchArgs) -> anyhow::Result<(usize, usize)> {
    use hrigym_sim::env::{Env, EnvConfig};
    use hrigym_sim::handles::SceneHandles;
    use hrigym_sim::task::handover::HandoverConfig;
    let model = std::sync::Arc::new(hrigym_sim::scene::load_model(&args.scene)?);
    let handles = std::sync::Arc::new(SceneHandles::resolve(&model)?);
    let env = Env::new(
        model,
        handles,
        "handover-r2h",
        HandoverConfig::default(),
        EnvConfig::default(),
    )?;
    Ok((env.observation_len(), env.action_len()))
}

/// `bench ppo-update`.
pub fn bench_ppo_update(args: &BenchArgs) -> anyhow::Result<()> {
    let n = args.steps.unwrap_or(2048);
    anyhow::ensure!(n >= 2, "--steps must be at least 2");
    let (obs, act) = sizes(args)?;
    tch::manual_seed(0);
    let net = ActorCritic::new(obs, act, &[64, 64], 0.0);
    let cfg = PpoConfig::default();
    let dev = (Kind::Float, tch::Device::Cpu);
    let x = Tensor::randn([n as i64, obs as i64], dev);
    let a = Tensor::randn([n as i64, act as i64], dev);
    let (lp, v) = tch::no_grad(|| {
        (
            gaussian_log_prob(&a, &net.mean(&x), net.log_std()),
            net.value(&x),
        )
    });
    let batch = Batch {
        advantages: Tensor::randn([n as i64], dev),
        returns: Tensor::randn([n as i64], dev),
        obs: x,
        actions: a,
        log_probs: lp,
        values: v,
        teacher: None,
        n,
    };
    let mut ppo = Ppo::new(&cfg, &net);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let ctx = UpdateContext::default();
    ppo.update(&cfg, &net, &batch, &mut rng, &ctx);
    let params = net.vs.trainable_variables();
    let minibatches = cfg.n_epochs * n.div_ceil(cfg.batch_size);
    let mut parts: [Vec<f64>; 4] = Default::default();
    for _ in 0..args.repeats {
        let t0 = Instant::now();
        ppo.update(&cfg, &net, &batch, &mut rng, &ctx);
        parts[0].push(t0.elapsed().as_secs_f64() * 1e3);
        // The loss's forward and backward passes alone, on the same minibatches.
        let t0 = Instant::now();
        for k in 0..minibatches {
            let start = ((k * cfg.batch_size) % n) as i64;
            let len = cfg.batch_size.min(n - start as usize) as i64;
            let o = batch.obs.narrow(0, start, len);
            let (lp, h) = net.evaluate(&o, &batch.actions.narrow(0, start, len));
            let ratio = (&lp - batch.log_probs.narrow(0, start, len)).exp();
            let loss = -(&ratio * batch.advantages.narrow(0, start, len)).mean(Kind::Float)
                + (batch.returns.narrow(0, start, len) - net.value(&o))
                    .square()
                    .mean(Kind::Float)
                    * 0.5
                - h.mean(Kind::Float) * 0.0;
            zero_grad(&params);
            loss.backward();
        }
        parts[1].push(t0.elapsed().as_secs_f64() * 1e3);
        let mut opt = hrigym_agents::nn::adam::Adam::new(&params, Default::default());
        let t0 = Instant::now();
        for _ in 0..minibatches {
            clip_grad_norm(&params, cfg.max_grad_norm);
            opt.step(&params);
        }
        parts[2].push(t0.elapsed().as_secs_f64() * 1e3);
        let mut flat = hrigym_agents::nn::adam::Adam::new_flat(&params, Default::default());
        let t0 = Instant::now();
        for _ in 0..minibatches {
            flat.clip_and_step(&params, cfg.max_grad_norm);
        }
        parts[3].push(t0.elapsed().as_secs_f64() * 1e3);
    }
    let [full, fwd_bwd, per_tensor, flat] = parts.map(median);
    let out = serde_json::json!({
        "batch": n,
        "obs": obs,
        "act": act,
        "minibatches": minibatches,
        "update_ms_median": full,
        "forward_backward_ms_median": fwd_bwd,
        "clip_step_per_tensor_ms_median": per_tensor,
        "clip_step_flat_ms_median": flat,
        "per_minibatch_us": 1e3 * full / minibatches as f64,
    });
    if args.json {
        println!("{out}");
    } else {
        println!(
            "PPO update, batch {n} (obs {obs}, act {act}), {minibatches} minibatches: {full:.1} ms ({:.0} us a minibatch); forward+backward {fwd_bwd:.1} ms; clipping and Adam per tensor {per_tensor:.1} ms, on the flat buffer {flat:.1} ms ({:.1}x) (medians of {})",
            1e3 * full / minibatches as f64,
            per_tensor / flat,
            args.repeats
        );
    }
    Ok(())
}
