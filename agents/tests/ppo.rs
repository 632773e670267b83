//! PPO's pieces and the learner: GAE against a hand computation, the running statistics against
//! one pass over all the data, the Gaussian's log-density against its formula, gradient
//! clipping, an update that moves the policy toward positive advantages, a vector env's replay
//! that rebuilds an episode exactly, and a run that resumes bit for bit (its best checkpoint
//! too), keeps its best evaluation's state in `best/`, does not depend on the thread count and
//! drives `eval-controllers`' policy table.

use std::path::Path;
use std::sync::Mutex;

use hrigym_agents::drivers::make_driver_with;
use hrigym_agents::rl::actor_critic::{ActorCritic, gaussian_log_prob, to_vec};
use hrigym_agents::rl::frames::FrameStack;
use hrigym_agents::rl::learner::{
    PpoLearner, PpoRunConfig, TrpoLearner, TrpoRunConfig, load_policy_parts, mean_action,
    task_config,
};
use hrigym_agents::rl::normalize::{RewardScaler, RunningMeanStd};
use hrigym_agents::rl::ppo::{Ppo, PpoConfig, clip_grad_norm};
use hrigym_agents::rl::rollout::{Batch, End, EnvTrace, gae};
use hrigym_agents::rl::trpo::{Trpo, TrpoConfig, conjugate_gradient, gaussian_kl};
use hrigym_agents::rl::{UpdateContext, UpdateRule};
use hrigym_agents::run::Learner;
use hrigym_agents::run::best::Best;
use hrigym_agents::run::train::{RunConfig, RunFile, TrainOptions, train};
use hrigym_sim::env::{Env, EnvConfig};
use hrigym_sim::policy::Driver;
use hrigym_sim::rollout::{NoHook, run_episode};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tch::{Kind, Tensor};

/// libtorch's global generator initialises weights: one seeded model at a time.
static SEEDED: Mutex<()> = Mutex::new(());

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() < 1e-5
}

#[test]
fn gae_follows_its_recursion_and_stops_at_episode_ends() {
    // Episode A: two steps then terminal; episode B: two steps, cut with bootstrap 2.0.
    let tr = EnvTrace {
        values: vec![1.0, 0.5, 0.2, 0.4],
        rewards: vec![1.0, 2.0, 0.0, 1.0],
        ends: vec![End::Continue, End::Terminal, End::Continue, End::Cut(2.0)],
        ..Default::default()
    };
    let (g, l) = (0.9f32, 0.8f32);
    let (adv, ret) = gae(&tr, g, l);
    let d1 = 2.0 - 0.5; // terminal: no next value
    let d0 = 1.0 + g * 0.5 - 1.0;
    let d3 = 1.0 + g * 2.0 - 0.4; // cut: bootstrapped
    let d2 = 0.0 + g * 0.4 - 0.2;
    let want = [d0 + g * l * d1, d1, d2 + g * l * d3, d3];
    for (i, (a, w)) in adv.iter().zip(want).enumerate() {
        assert!(close(*a, w), "advantage {i}: {a} vs {w}");
        assert!(close(ret[i], w + tr.values[i]), "return {i}");
    }
}

#[test]
fn running_statistics_merge_batches_like_one_pass() {
    let rows: Vec<f64> = (0..60)
        .map(|i| ((i * 37 % 11) as f64) * 0.3 - 1.0)
        .collect();
    let mut once = RunningMeanStd::new(3);
    once.update(&rows);
    let mut parts = RunningMeanStd::new(3);
    for c in rows.chunks(9) {
        parts.update(c);
    }
    for i in 0..3 {
        assert!((once.mean[i] - parts.mean[i]).abs() < 1e-12);
        assert!((once.var[i] - parts.var[i]).abs() < 1e-12);
        // Against the direct statistics of the column (the 1e-4 prior barely shows).
        let col: Vec<f64> = rows.iter().skip(i).step_by(3).copied().collect();
        let m = col.iter().sum::<f64>() / col.len() as f64;
        let v = col.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / col.len() as f64;
        assert!((once.mean[i] - m).abs() < 1e-4, "{} vs {m}", once.mean[i]);
        assert!((once.var[i] - v).abs() < 1e-3, "{} vs {v}", once.var[i]);
    }
    let mut out = Vec::new();
    once.normalize_into(&[1e9, 0.0, -1e9], 10.0, &mut out);
    assert_eq!((out[0], out[2]), (10.0, -10.0), "clipped");
    // Saved and restored exactly; a wrong length is refused.
    let mut back = RunningMeanStd::new(3);
    back.from_json(&serde_json::from_str(&once.to_json().to_string()).unwrap())
        .unwrap();
    assert_eq!(back, once);
    assert!(RunningMeanStd::new(2).from_json(&once.to_json()).is_err());
    // Rewards: divided by the return's std, an ended env's return restarts.
    let mut s = RewardScaler::new(2, 0.5, 10.0);
    s.scale(&[1.0, 2.0], &[true, true], &[false, true]);
    assert_eq!(s.returns, vec![1.0, 0.0]);
    s.scale(&[1.0, 1.0], &[true, false], &[false, false]);
    assert_eq!(s.returns, vec![1.5, 0.0], "an inactive env's return waits");
}

#[test]
fn the_gaussian_density_and_gradient_clipping_match_their_formulas() {
    let x = Tensor::from_slice(&[0.5f32, -1.0]).view([1, 2]);
    let mean = Tensor::from_slice(&[0.0f32, 0.0]).view([1, 2]);
    let log_std = Tensor::from_slice(&[0.0f32, (2.0f32).ln()]);
    let lp = to_vec(&gaussian_log_prob(&x, &mean, &log_std))[0];
    let c = -0.5 * (2.0 * std::f32::consts::PI).ln();
    let want = (c - 0.125) + (c - 2f32.ln() - 0.125);
    assert!(close(lp, want), "{lp} vs {want}");

    let p = Tensor::from_slice(&[3.0f32, 4.0]).set_requires_grad(true);
    (&p * &p * 0.5).sum(Kind::Float).backward(); // gradient = p, norm 5
    let norm = clip_grad_norm(std::slice::from_ref(&p), 1.0);
    assert!((norm - 5.0).abs() < 1e-6);
    let g = to_vec(&p.grad());
    assert!(close(g[0], 0.6) && close(g[1], 0.8), "{g:?}");
}

/// A batch where the advantage is the sign of the first action component.
fn signed_batch(net: &ActorCritic, rng: &mut ChaCha8Rng) -> Batch {
    let n = 256;
    let obs: Vec<f32> = (0..n * 3)
        .map(|i| ((i * 7 % 13) as f32) / 13.0 - 0.5)
        .collect();
    let (act, lp, val) = net.sample(&obs, n, rng);
    let adv: Vec<f32> = (0..n).map(|i| act[2 * i].signum()).collect();
    Batch {
        obs: Tensor::from_slice(&obs).view([n as i64, 3]),
        actions: Tensor::from_slice(&act).view([n as i64, 2]),
        log_probs: Tensor::from_slice(&lp),
        values: Tensor::from_slice(&val),
        advantages: Tensor::from_slice(&adv),
        returns: Tensor::from_slice(&vec![1.0f32; n]),
        teacher: None,
        n,
    }
}

fn action0_mean(net: &ActorCritic, b: &Batch) -> f32 {
    to_vec(&net.mean(&b.obs).narrow(1, 0, 1).mean(Kind::Float))[0]
}

fn value_error(net: &ActorCritic, b: &Batch) -> f32 {
    to_vec(&(net.value(&b.obs) - 1.0).square().mean(Kind::Float))[0]
}

fn stat(m: &[(String, f64)], k: &str) -> f64 {
    m.iter().find(|(n, _)| n == k).map(|(_, v)| *v).unwrap()
}

#[test]
fn a_ppo_update_moves_the_policy_toward_positive_advantages() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    tch::manual_seed(0);
    let net = ActorCritic::new(3, 2, &[16, 16], 0.0);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let batch = signed_batch(&net, &mut rng);
    let cfg = PpoConfig {
        n_epochs: 4,
        learning_rate: 3e-3,
        ..Default::default()
    };
    let mut ppo = Ppo::new(&cfg, &net);
    let (before, v_before) = (action0_mean(&net, &batch), value_error(&net, &batch));
    let st = ppo.update(&cfg, &net, &batch, &mut rng, &UpdateContext::default());
    let (after, v_after) = (action0_mean(&net, &batch), value_error(&net, &batch));
    assert!(
        after > before + 0.05,
        "mean of action 0: {before} -> {after}"
    );
    assert!(v_after < v_before, "value loss {v_before} -> {v_after}");
    assert_eq!(
        stat(&st, "train/gradient_steps"),
        16.0,
        "4 epochs of 4 minibatches"
    );
    assert!(stat(&st, "train/clip_fraction") > 0.0 && stat(&st, "train/approx_kl") > 0.0);
    // A tight target KL stops early; annealing halves the rate half way.
    let cfg = PpoConfig {
        target_kl: Some(1e-9),
        anneal_lr: true,
        ..cfg
    };
    let st = ppo.update(
        &cfg,
        &net,
        &batch,
        &mut rng,
        &UpdateContext {
            progress: 0.5,
            ..Default::default()
        },
    );
    assert!(stat(&st, "train/gradient_steps") < 16.0, "{st:?}");
    assert!((stat(&st, "train/learning_rate") - 1.5e-3).abs() < 1e-12);
}

fn policy_snapshot(net: &ActorCritic) -> Vec<Tensor> {
    net.policy_params().iter().map(Tensor::copy).collect()
}

fn same_tensors(a: &[Tensor], b: &[Tensor]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.equal(y))
}

#[test]
fn a_critic_warm_up_moves_only_the_value_network_in_ppo_and_trpo() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let frozen = UpdateContext {
        train_actor: false,
        // A teacher's term is no exception: the policy stays frozen.
        bc_weight: 5.0,
        ..Default::default()
    };
    tch::manual_seed(0);
    let net = ActorCritic::new(3, 2, &[16, 16], 0.0);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut batch = signed_batch(&net, &mut rng);
    batch.teacher = Some(Tensor::full([256, 2], 0.7, (Kind::Float, tch::Device::Cpu)));
    let cfg = PpoConfig {
        n_epochs: 4,
        learning_rate: 3e-3,
        ..Default::default()
    };
    let mut ppo = Ppo::new(&cfg, &net);
    let (pi, v) = (policy_snapshot(&net), value_error(&net, &batch));
    let st = ppo.update(&cfg, &net, &batch, &mut rng, &frozen);
    assert!(
        same_tensors(&pi, &policy_snapshot(&net)),
        "the policy moved"
    );
    assert!(
        value_error(&net, &batch) < v,
        "the value network did not learn"
    );
    assert_eq!(stat(&st, "train/gradient_steps"), 16.0);
    // Trained afterwards, the policy moves.
    ppo.update(&cfg, &net, &batch, &mut rng, &UpdateContext::default());
    assert!(!same_tensors(&pi, &policy_snapshot(&net)));

    let cfg = TrpoConfig::default();
    let mut trpo = Trpo::new(&cfg, &net);
    let (pi, v) = (policy_snapshot(&net), value_error(&net, &batch));
    let st = trpo.update(&cfg, &net, &batch, &mut rng, &frozen);
    assert!(
        same_tensors(&pi, &policy_snapshot(&net)),
        "trpo's policy moved"
    );
    assert!(value_error(&net, &batch) < v);
    assert_eq!(stat(&st, "train/step_accepted"), 0.0);
}

#[test]
fn the_behaviour_cloning_term_pulls_the_mean_to_the_teacher_by_its_weight() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let cfg = PpoConfig {
        n_epochs: 4,
        learning_rate: 3e-3,
        ..Default::default()
    };
    // The teacher says 0.7 on action 1, which the advantages do not involve.
    let gap = |weight: f64| {
        tch::manual_seed(0);
        let net = ActorCritic::new(3, 2, &[16, 16], 0.0);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut batch = signed_batch(&net, &mut rng);
        batch.teacher = Some(Tensor::full([256, 2], 0.7, (Kind::Float, tch::Device::Cpu)));
        let mut ppo = Ppo::new(&cfg, &net);
        let ctx = UpdateContext {
            bc_weight: weight,
            ..Default::default()
        };
        let gap = |net: &ActorCritic| {
            to_vec(
                &(net.mean(&batch.obs).narrow(1, 1, 1) - 0.7)
                    .abs()
                    .mean(Kind::Float),
            )[0]
        };
        let before = gap(&net);
        let mut bc = Vec::new();
        for _ in 0..3 {
            let st = ppo.update(&cfg, &net, &batch, &mut rng, &ctx);
            bc.push(
                st.iter()
                    .find(|(k, _)| k == "train/bc_loss")
                    .map(|(_, v)| *v),
            );
        }
        (before, gap(&net), bc)
    };
    let (before, plain, none) = gap(0.0);
    let (_, pulled, bc) = gap(2.0);
    assert!(none.iter().all(Option::is_none), "no term, no statistic");
    assert!(before > 0.6, "{before}");
    assert!(pulled < 0.5 * before, "weight 2: {before} -> {pulled}");
    assert!(
        pulled < 0.5 * plain,
        "with {pulled} against {plain} without"
    );
    let bc: Vec<f64> = bc.into_iter().map(Option::unwrap).collect();
    assert!(bc[2] < bc[0], "bc loss {bc:?}");
}

#[test]
fn conjugate_gradients_and_the_gaussian_kl_match_closed_forms() {
    // A x = b for a symmetric positive definite A.
    let a = Tensor::from_slice(&[4.0f32, 1.0, 0.0, 1.0, 3.0, 1.0, 0.0, 1.0, 2.0]).view([3, 3]);
    let b = Tensor::from_slice(&[1.0f32, 2.0, 3.0]);
    let x = conjugate_gradient(&|v| a.mv(v), &b, 10);
    let r = to_vec(&(a.mv(&x) - &b));
    assert!(r.iter().all(|e| e.abs() < 1e-5), "{r:?}");
    // KL of N(0, 1) || N(1, 2^2) per dimension: ln 2 + (1 + 1) / 8 - 1/2.
    let m0 = Tensor::from_slice(&[0.0f32]).view([1, 1]);
    let m1 = Tensor::from_slice(&[1.0f32]).view([1, 1]);
    let s0 = Tensor::from_slice(&[0.0f32]);
    let s1 = Tensor::from_slice(&[2f32.ln()]);
    let kl = to_vec(&gaussian_kl(&m0, &s0, &m1, &s1))[0];
    assert!(close(kl, 2f32.ln() + 0.25 - 0.5), "{kl}");
    assert!(close(to_vec(&gaussian_kl(&m0, &s0, &m0, &s0))[0], 0.0));
}

#[test]
fn a_trpo_step_stays_in_its_trust_region_and_improves_the_surrogate() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    tch::manual_seed(0);
    let net = ActorCritic::new(3, 2, &[16, 16], 0.0);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let batch = signed_batch(&net, &mut rng);
    let cfg = TrpoConfig::default();
    let mut trpo = Trpo::new(&cfg, &net);
    let (before, v_before) = (action0_mean(&net, &batch), value_error(&net, &batch));
    let st = trpo.update(&cfg, &net, &batch, &mut rng, &UpdateContext::default());
    let (after, v_after) = (action0_mean(&net, &batch), value_error(&net, &batch));
    assert_eq!(stat(&st, "train/step_accepted"), 1.0, "{st:?}");
    let kl = stat(&st, "train/approx_kl");
    assert!(kl > 0.0 && kl <= cfg.target_kl, "KL {kl}");
    assert!(stat(&st, "train/surrogate_gain") > 0.0);
    assert!(after > before, "mean of action 0: {before} -> {after}");
    assert!(v_after < v_before, "value loss {v_before} -> {v_after}");
    // A tiny trust region moves the policy less.
    tch::manual_seed(0);
    let small = ActorCritic::new(3, 2, &[16, 16], 0.0);
    let small_cfg = TrpoConfig {
        target_kl: 1e-4,
        ..Default::default()
    };
    let mut t2 = Trpo::new(&small_cfg, &small);
    let st2 = t2.update(
        &small_cfg,
        &small,
        &batch,
        &mut ChaCha8Rng::seed_from_u64(1),
        &UpdateContext::default(),
    );
    assert!(stat(&st2, "train/approx_kl") <= 1e-4);
    assert!(action0_mean(&small, &batch) - before < after - before);
}

fn r2h_vec(n: usize, threads: usize, env: EnvConfig) -> hrigym_sim::vec_env::VecEnv {
    let model =
        std::sync::Arc::new(hrigym_sim::scene::load_model(hrigym_sim::DEFAULT_SCENE).unwrap());
    let handles = std::sync::Arc::new(hrigym_sim::handles::SceneHandles::resolve(&model).unwrap());
    let cfg = task_config("handover-r2h").unwrap();
    hrigym_sim::vec_env::VecEnv::new(model, handles, "handover-r2h", &cfg, &env, n, threads)
        .unwrap()
}

/// A deployed policy's episode on `seed` ends by the task's rules (a success or failure, or the
/// time limit at its last step; never a divergence) and repeats exactly: the mean action is a
/// function of the observation.
fn ends_by_the_rules(env: &mut Env, driver: &mut Driver, seed: u64) {
    let a = run_episode(env, driver, seed, &mut NoHook).unwrap();
    let b = run_episode(env, driver, seed, &mut NoHook).unwrap();
    assert!(a.diverged.is_none(), "{a:?}");
    assert!(
        a.terminated || (a.truncated && a.steps == EnvConfig::default().max_episode_steps()),
        "{a:?}"
    );
    assert_eq!(
        (a.steps, a.episode_return.to_bits()),
        (b.steps, b.episode_return.to_bits())
    );
}

fn env_of(task: &str) -> Env {
    Env::from_scene(
        hrigym_sim::DEFAULT_SCENE,
        task,
        task_config(task).unwrap(),
        EnvConfig::default(),
    )
    .unwrap()
}

#[test]
fn a_replayed_episode_continues_exactly_and_autoresets_take_the_given_seed() {
    let mut v = r2h_vec(2, 2, EnvConfig::default());
    v.reset_each(&[7, 8]).unwrap();
    let a = v.envs()[0].action_len();
    let actions: Vec<f64> = (0..30 * 2 * a)
        .map(|i| ((i % 17) as f64 / 8.0 - 1.0) * 0.5)
        .collect();
    let mut history = Vec::new();
    for k in 0..30 {
        v.step(&actions[k * 2 * a..(k + 1) * 2 * a]).unwrap();
        history.extend_from_slice(&actions[k * 2 * a..k * 2 * a + a]);
    }
    let next = vec![0.1; 2 * a];
    let original = v.step(&next).unwrap()[0].obs.clone();
    let mut w = r2h_vec(2, 1, EnvConfig::default());
    w.reset_each(&[0, 0]).unwrap();
    w.replay(0, 7, &history).unwrap();
    let replayed = w.step(&next).unwrap()[0].obs.clone();
    assert_eq!(original, replayed, "same state after the replay");
    assert!(w.replay(3, 7, &history).is_err());

    // An autoreset with a named seed starts the episode that seed starts.
    let mut short = r2h_vec(
        1,
        1,
        EnvConfig {
            max_steps: Some(3),
            ..Default::default()
        },
    );
    short.reset_each(&[5]).unwrap();
    short.set_autoreset_seed(0, 42).unwrap();
    for _ in 0..3 {
        short.step(&vec![0.0; a]).unwrap();
    }
    assert!(short.needs_reset(0));
    let restarted = short.step(&vec![0.0; a]).unwrap().remove(0);
    assert_eq!((restarted.reward, restarted.terminated), (0.0, false));
    assert_eq!(
        restarted.obs,
        env_of("handover-r2h").reset(Some(42)).unwrap()
    );
    assert!(short.set_autoreset_seed(1, 0).is_err());
}

/// `steps` vector steps of an untrained 16-unit policy on `vec` (seeded), collected.
fn collect_untrained(
    vec: hrigym_sim::vec_env::VecEnv,
    steps: usize,
) -> hrigym_agents::rl::rollout::Rollout {
    let (obs, act) = (vec.envs()[0].observation_len(), vec.envs()[0].action_len());
    let mut c =
        hrigym_agents::rl::rollout::Collector::new(vec, 9, 10.0, &FrameStack::new(1)).unwrap();
    let net = ActorCritic::new(obs, act, &[16], 0.0);
    let mut stats = RunningMeanStd::new(obs);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    c.collect(&net, &mut stats, false, None, steps, &mut rng)
        .unwrap()
}

#[test]
fn a_time_limit_is_a_cut_bootstrapped_from_the_final_observation() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    tch::manual_seed(3);
    let vec = r2h_vec(
        1,
        1,
        EnvConfig {
            max_steps: Some(5),
            ..Default::default()
        },
    );
    // 12 vector steps: 5 transitions, the autoreset step (no transition), 5, the autoreset.
    let r = collect_untrained(vec, 12);
    let t = &r.traces[0];
    assert_eq!(t.ends.len(), 10, "{:?}", t.ends);
    assert_eq!(r.env_steps, 12);
    assert_eq!(r.episodes.len(), 2);
    assert!(r.episodes.iter().all(|e| e.len == 5 && !e.success));
    for (k, e) in t.ends.iter().enumerate() {
        match (k, e) {
            (4 | 9, End::Cut(v)) => {
                assert!(v.is_finite());
                // The bootstrap is the value of the episode's own last observation, not of the
                // next episode's first (which the trace holds at k + 1).
                if k == 4 {
                    assert_ne!(*v, t.values[5], "bootstrapped from the reset observation");
                }
            }
            (4 | 9, other) => panic!("the time limit at {k} is {other:?}, not a cut"),
            (_, End::Continue) => {}
            (_, other) => panic!("step {k} is {other:?}"),
        }
    }
}

fn small<C: Default>(
    steps: usize,
    threads: usize,
) -> hrigym_agents::rl::learner::OnPolicyConfig<C> {
    hrigym_agents::rl::learner::OnPolicyConfig {
        task: Some("handover-r2h".into()),
        n_envs: 3,
        threads,
        total_steps: steps,
        n_steps: 150,
        eval_episodes: 1,
        hidden: vec![32, 32],
        ..Default::default()
    }
}

fn run_file(steps: usize, threads: usize) -> RunFile<PpoRunConfig> {
    let mut learner: PpoRunConfig = small(steps, threads);
    learner.update.batch_size = 150;
    learner.update.n_epochs = 2;
    wrap("ppo", learner)
}

fn wrap<C>(algo: &str, learner: C) -> RunFile<C> {
    RunFile {
        algo: Some(algo.into()),
        run: RunConfig {
            seed: 4,
            checkpoint_every: 1,
            eval_every: 2,
            torch_threads: 1,
            ..Default::default()
        },
        learner,
    }
}

fn opts<C: serde::Serialize>(dir: &Path, name: &str, file: &RunFile<C>) -> TrainOptions {
    let cfg = dir.join(format!("{name}.toml"));
    std::fs::write(&cfg, toml::to_string(file).unwrap()).unwrap();
    TrainOptions {
        config: Some(cfg),
        out: Some(dir.join(name)),
        ..Default::default()
    }
}

fn same_files(tmp: &Path, a: &str, b: &str) {
    let read = |run: &str, f: &str| std::fs::read(tmp.join(run).join(f)).unwrap();
    assert_eq!(
        String::from_utf8(read(a, "metrics.jsonl")).unwrap(),
        String::from_utf8(read(b, "metrics.jsonl")).unwrap(),
        "metrics differ after a resume"
    );
    assert!(
        read(a, "checkpoint.safetensors") == read(b, "checkpoint.safetensors"),
        "the checkpoint differs after a resume"
    );
    // The best evaluation's record and state too.
    for f in ["best/selection.json", "best/checkpoint.safetensors"] {
        assert!(read(a, f) == read(b, f), "{f} differs after a resume");
    }
}

/// Trains `file` as run "resumed" stopped after `stop` iterations, resumes it to the end and
/// checks it against the straight run "straight" in `tmp` (metrics and checkpoint, byte for byte).
fn stopped_and_resumed_equals_straight<L: Learner>(
    tmp: &Path,
    file: &RunFile<L::Config>,
    stop: usize,
) {
    let mut o = opts(tmp, "resumed", file);
    o.stop_after = Some(stop);
    assert!(!train::<L>(&o).unwrap().finished());
    let o = TrainOptions {
        resume: Some(tmp.join("resumed")),
        ..Default::default()
    };
    assert!(train::<L>(&o).unwrap().finished());
    same_files(tmp, "straight", "resumed");
}

#[test]
fn a_ppo_run_resumes_exactly_ignores_the_thread_count_and_drives_the_env() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let file = run_file(4 * 450, 2);
    assert_eq!(PpoLearner::iterations(&file.learner), 4);
    let straight = train::<PpoLearner>(&opts(tmp.path(), "straight", &file)).unwrap();
    assert!(straight.finished());
    let metrics = std::fs::read_to_string(tmp.path().join("straight/metrics.jsonl")).unwrap();
    let lines: Vec<serde_json::Value> = metrics
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 4);
    assert_eq!(lines[3]["time/env_steps"].as_f64(), Some(1800.0));
    for k in [
        "train/approx_kl",
        "train/explained_variance",
        "eval/success_rate",
        "rollout/return",
    ] {
        assert!(
            lines[3][k].as_f64().is_some_and(f64::is_finite),
            "{k}: {}",
            lines[3]
        );
    }

    // The best evaluation (success rate, then return; the earliest of equals) is kept in
    // straight/best, with its record.
    let evals: Vec<(usize, f64, f64)> = lines
        .iter()
        .filter_map(|l| {
            Some((
                l["iteration"].as_u64()? as usize,
                l["eval/success_rate"].as_f64()?,
                l["eval/return"].as_f64()?,
            ))
        })
        .collect();
    assert_eq!(evals.iter().map(|e| e.0).collect::<Vec<_>>(), [2, 4]);
    let want = evals
        .iter()
        .fold(None, |b: Option<&(usize, f64, f64)>, e| match b {
            Some(b) if (e.1, e.2) <= (b.1, b.2) => Some(b),
            _ => Some(e),
        })
        .unwrap();
    let best = straight
        .best
        .clone()
        .expect("ppo keeps its best evaluation");
    assert_eq!(best.iteration, want.0);
    assert_eq!(best.values, [want.1, want.2]);
    let record = tmp.path().join("straight/best/selection.json");
    let saved: Best = serde_json::from_str(&std::fs::read_to_string(&record).unwrap()).unwrap();
    assert_eq!(saved, best);
    // Its checkpoint is the state of that iteration: a run stopped there saved the same bytes.
    let mut o = opts(tmp.path(), "upto", &file);
    o.stop_after = Some(best.iteration);
    train::<PpoLearner>(&o).unwrap();
    assert!(
        std::fs::read(tmp.path().join("upto/checkpoint.safetensors")).unwrap()
            == std::fs::read(tmp.path().join("straight/best/checkpoint.safetensors")).unwrap(),
        "best/ holds iteration {}'s state",
        best.iteration
    );
    // A record of other metrics is refused on resume, naming the file.
    std::fs::write(
        tmp.path().join("upto/best/selection.json"),
        r#"{"iteration": 1, "select_by": ["eval/return"], "values": [1.0]}"#,
    )
    .unwrap();
    let resume_err = |run: &str| {
        train::<PpoLearner>(&TrainOptions {
            resume: Some(tmp.path().join(run)),
            ..Default::default()
        })
        .unwrap_err()
        .to_string()
    };
    let err = resume_err("upto");
    assert!(
        err.contains("upto/best/selection.json") && err.contains("select_by"),
        "{err}"
    );

    // RUN/best is for loading, not for resuming: its run rewrites it.
    let err = resume_err("straight/best");
    assert!(
        err.contains("best checkpoint") && err.contains("resume the run"),
        "{err}"
    );

    // Stopped after 1 (episodes of 150-step rollouts run across the stop), resumed.
    stopped_and_resumed_equals_straight::<PpoLearner>(tmp.path(), &file, 1);

    // One thread: the same numbers at every iteration. Without keep_best no best/ is written.
    let mut one = run_file(4 * 450, 1);
    one.run.keep_best = false;
    let out = train::<PpoLearner>(&opts(tmp.path(), "one", &one)).unwrap();
    assert!(out.best.is_none() && !tmp.path().join("one/best").exists());
    let one_lines = std::fs::read_to_string(tmp.path().join("one/metrics.jsonl")).unwrap();
    assert_eq!(one_lines, metrics, "the run depends on the thread count");

    // The trained policy drives a non-privileged env; a wrong task and a privileged env are refused.
    let run = tmp.path().join("straight");
    let mut env = env_of("handover-r2h");
    let mut driver = make_driver_with("ppo", &env, Some(&run)).unwrap();
    assert!(!driver.is_privileged());
    ends_by_the_rules(&mut env, &mut driver, 1000);
    // The deployed policy (evaluated without libtorch) acts as the training network's mean.
    let parts = load_policy_parts::<Ppo>(
        &run,
        "handover-r2h",
        env.observation_len(),
        env.action_len(),
    )
    .unwrap();
    let Driver::Observation(mut policy) = make_driver_with("ppo", &env, Some(&run)).unwrap() else {
        panic!("ppo is observation-only")
    };
    let mut obs = env.reset(Some(1001)).unwrap();
    let (mut a, mut b) = (vec![0.0; env.action_len()], vec![0.0; env.action_len()]);
    for _ in 0..60 {
        policy.act(&obs, &mut a).unwrap();
        mean_action(
            &parts.net,
            &parts.stats,
            parts.clip_obs,
            &parts.action_scale,
            &obs,
            &mut b,
        );
        let worst = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-5, "deployed vs training network: {worst}");
        obs = env.step(&a).unwrap().obs;
    }
    // The best checkpoint's folder loads and drives the env like a run.
    let mut best_driver = make_driver_with("ppo", &env, Some(&run.join("best"))).unwrap();
    ends_by_the_rules(&mut env, &mut best_driver, 1000);
    let h2r = env_of("handover-h2r");
    let err = make_driver_with("ppo", &h2r, Some(&run))
        .unwrap_err()
        .to_string();
    assert!(err.contains("trained on handover-r2h"), "{err}");
    let err = make_driver_with("ppo", &env, None).unwrap_err().to_string();
    assert!(err.contains("--policy-run"), "{err}");
    // A contradicting --task and a missing task are named.
    let mut cfg = file.learner.clone();
    let cli = hrigym_agents::run::CliInputs {
        task: Some("telemanip".into()),
        ..Default::default()
    };
    let err = PpoLearner::apply_cli(&mut cfg, &cli)
        .unwrap_err()
        .to_string();
    assert!(err.contains("contradicts learner.task"), "{err}");
    let err = PpoLearner::new(&PpoRunConfig::default(), 0)
        .unwrap_err()
        .to_string();
    assert!(err.contains("learner.task"), "{err}");
}

#[test]
fn a_trpo_run_keeps_its_trust_region_resumes_exactly_and_drives_the_env() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let mut learner: TrpoRunConfig = small(3 * 450, 2);
    learner.update.n_critic_updates = 2;
    let file = wrap("trpo", learner);
    train::<TrpoLearner>(&opts(tmp.path(), "straight", &file)).unwrap();
    let text = std::fs::read_to_string(tmp.path().join("straight/metrics.jsonl")).unwrap();
    for l in text.lines() {
        let v: serde_json::Value = serde_json::from_str(l).unwrap();
        let kl = v["train/approx_kl"].as_f64().unwrap();
        assert!(kl <= 0.01, "the trust region holds: {l}");
    }
    stopped_and_resumed_equals_straight::<TrpoLearner>(tmp.path(), &file, 2);
    let mut env = env_of("handover-r2h");
    let run = tmp.path().join("straight");
    let mut driver = make_driver_with("trpo", &env, Some(&run)).unwrap();
    ends_by_the_rules(&mut env, &mut driver, 1000);
    let err = make_driver_with("ppo", &env, Some(&run))
        .unwrap_err()
        .to_string();
    assert!(err.contains("is a 'trpo' run, not a 'ppo' run"), "{err}");
}

#[test]
fn the_deployed_policy_network_gives_libtorchs_mean_without_libtorch() {
    use hrigym_agents::rl::mlp_policy::MlpMean;
    use hrigym_agents::run::checkpoint::{Checkpoint, RawCheckpoint};
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("checkpoint.safetensors");
    let (obs, act) = (11, 4);
    tch::manual_seed(7);
    let net = ActorCritic::new(obs, act, &[32, 16], -0.5);
    // Weights of realistic size: the orthogonal init's 0.01 output gain would hide mistakes.
    tch::no_grad(|| {
        for (_, mut t) in net.named() {
            let r = Tensor::randn(t.size(), (Kind::Float, tch::Device::Cpu)) * 0.7;
            t.copy_(&r);
        }
    });
    Checkpoint {
        algo: "ppo".into(),
        iteration: 1,
        tensors: net
            .named()
            .into_iter()
            .map(|(n, t)| (format!("net.{n}"), t))
            .collect(),
        state: serde_json::json!({}),
    }
    .save(&path)
    .unwrap();
    let raw = RawCheckpoint::load(&path, "ppo").unwrap();
    let mlp = MlpMean::from_checkpoint(&raw, &path, "net.pi", obs, act).unwrap();
    assert_eq!(mlp.input_len(), obs);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut worst = 0f32;
    for _ in 0..50 {
        let x: Vec<f32> = (0..obs)
            .map(|_| rand::Rng::random_range(&mut rng, -3.0..3.0))
            .collect();
        let want = net.act_mean(&x);
        let got = mlp.mean(&x);
        assert_eq!(got.len(), act);
        for (a, b) in got.iter().zip(&want) {
            worst = worst.max((a - b).abs());
        }
    }
    assert!(worst < 1e-5, "largest difference {worst}");
    // Another env's sizes are refused, naming the layer and shapes.
    let err = MlpMean::from_checkpoint(&raw, &path, "net.pi", obs + 1, act)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("net.pi.l0") && err.contains("[_, 12]"),
        "{err}"
    );
    let err = MlpMean::from_checkpoint(&raw, &path, "net.pi", obs, act + 2)
        .unwrap_err()
        .to_string();
    assert!(err.contains("4 outputs, the env 6 actions"), "{err}");
    let err = MlpMean::from_checkpoint(&raw, &path, "net.nope", obs, act)
        .unwrap_err()
        .to_string();
    assert!(err.contains("has no tensor 'net.nope.l0.weight'"), "{err}");
}

#[test]
fn an_action_scale_caps_what_training_and_the_deployed_policy_command() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let scale = vec![0.1, 0.2, 0.3, 0.05, 0.05, 0.05, 0.5];
    let mut file = run_file(450, 2);
    file.learner.action_scale = scale.clone();
    // log std 1: most samples fall outside [-1, 1] and clip, so the caps are reached.
    file.learner.log_std_init = 1.0;
    train::<PpoLearner>(&opts(tmp.path(), "scaled", &file)).unwrap();
    // The actions the envs received (kept in the checkpoint for the replay on resume).
    let run = tmp.path().join("scaled");
    let ck = hrigym_agents::run::checkpoint::RawCheckpoint::load(
        &hrigym_agents::run::folder::checkpoint_path(&run),
        "ppo",
    )
    .unwrap();
    let books: Vec<hrigym_agents::rl::rollout::EnvBook> =
        serde_json::from_value(ck.state["envs"].clone()).unwrap();
    let applied: Vec<f64> = books.iter().flat_map(|b| b.actions.clone()).collect();
    assert!(applied.len() >= 7 * 100, "{} actions", applied.len());
    for (i, s) in scale.iter().enumerate() {
        let col: Vec<f64> = applied.iter().skip(i).step_by(7).copied().collect();
        let top = col.iter().fold(0.0_f64, |m, a| m.max(a.abs()));
        assert!(top <= s + 1e-12, "element {i}: {top} above its scale {s}");
        assert!(
            top >= 0.999 * s,
            "element {i}: its cap {s} never reached ({top})"
        );
    }
    // The deployed policy scales its mean the same way, as the training network's mean does.
    let mut env = env_of("handover-r2h");
    let Driver::Observation(mut policy) = make_driver_with("ppo", &env, Some(&run)).unwrap() else {
        panic!("ppo is observation-only")
    };
    let parts = load_policy_parts::<Ppo>(&run, "handover-r2h", env.observation_len(), 7).unwrap();
    assert_eq!(parts.action_scale, scale);
    let obs = env.reset(Some(1001)).unwrap();
    let (mut a, mut b) = (vec![0.0; 7], vec![0.0; 7]);
    policy.act(&obs, &mut a).unwrap();
    mean_action(
        &parts.net,
        &parts.stats,
        parts.clip_obs,
        &scale,
        &obs,
        &mut b,
    );
    for i in 0..7 {
        assert!(
            a[i].abs() <= scale[i] + 1e-12,
            "deployed element {i}: {}",
            a[i]
        );
        assert!(
            (a[i] - b[i]).abs() < 1e-5,
            "deployed {a:?} vs training {b:?}"
        );
    }
    // A scale of the wrong length or outside (0, 1] is refused, naming the field.
    for bad in [vec![0.5; 6], vec![0.0; 7], vec![1.5; 7]] {
        let mut cfg = file.learner.clone();
        cfg.action_scale = bad;
        let err = PpoLearner::new(&cfg, 0).unwrap_err().to_string();
        assert!(err.contains("learner.action_scale"), "{err}");
    }
}

#[test]
fn a_latched_closure_run_needs_a_latched_env_and_only_handover_tasks_take_it() {
    use hrigym_sim::env::TaskConfig;
    use hrigym_sim::task::handover::ClosureMode;
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let mut file = run_file(450, 2);
    file.learner
        .task_overrides
        .insert("closure".into(), toml::Value::String("latched".into()));
    train::<PpoLearner>(&opts(tmp.path(), "latched", &file)).unwrap();
    let run = tmp.path().join("latched");
    // The env the policy drives must latch too: the default (continuous) one is refused.
    let plain = env_of("handover-r2h");
    let err = match make_driver_with("ppo", &plain, Some(&run)) {
        Ok(_) => panic!("a latched run loaded into a continuous env"),
        Err(e) => e.to_string(),
    };
    assert!(
        err.contains("closure = \"latched\"") && err.contains("closure is \"continuous\""),
        "{err}"
    );
    let mut cfg = task_config("handover-r2h").unwrap();
    let TaskConfig::Handover(h) = &mut cfg else {
        panic!("a handover config")
    };
    h.closure = ClosureMode::Latched;
    let mut env = Env::from_scene(
        hrigym_sim::DEFAULT_SCENE,
        "handover-r2h",
        cfg,
        EnvConfig::default(),
    )
    .unwrap();
    let Driver::Observation(mut policy) = make_driver_with("ppo", &env, Some(&run)).unwrap() else {
        panic!("ppo is observation-only")
    };
    let obs = env.reset(Some(1001)).unwrap();
    let mut a = vec![0.0; 7];
    policy.act(&obs, &mut a).unwrap();
    assert!(a.iter().all(|v| v.is_finite() && v.abs() <= 1.0), "{a:?}");
    // The telemanipulation task has no handover closure: its settings type refuses the field.
    let mut tele = file.learner.clone();
    tele.task = Some("telemanip".into());
    let err = PpoLearner::new(&tele, 0).unwrap_err().to_string();
    assert!(
        err.contains("learner.task_overrides") && err.contains("unknown field `closure`"),
        "{err}"
    );
    // privileged is the learner's own, labelled setting.
    let mut sneaky = file.learner.clone();
    sneaky
        .task_overrides
        .insert("privileged".into(), toml::Value::Boolean(true));
    let err = PpoLearner::new(&sneaky, 0).unwrap_err().to_string();
    assert!(err.contains("learner.privileged"), "{err}");
}

#[test]
fn correlated_action_noise_keeps_unit_variance_and_its_correlation_and_resumes_exactly() {
    use hrigym_agents::rl::rollout::correlated_noise;
    use rand_distr::{Distribution, StandardNormal};
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for rho in [0.0_f32, 0.5, 0.9] {
        let rhos = [rho, 0.0];
        let mut state = Vec::new();
        let mut xs = Vec::new();
        for k in 0..40_000 {
            let z: Vec<f32> = (0..2).map(|_| StandardNormal.sample(&mut rng)).collect();
            correlated_noise(&mut state, &z, &rhos);
            if k == 0 {
                assert_eq!(state, z, "an episode's first noise is the draw itself");
            }
            assert_eq!(state[1], z[1], "an element with rho 0 takes its draw");
            xs.push(f64::from(state[0]));
        }
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
        let lag1 = xs
            .windows(2)
            .map(|w| (w[0] - mean) * (w[1] - mean))
            .sum::<f64>()
            / n
            / var;
        assert!((var - 1.0).abs() < 0.05, "rho {rho}: variance {var}");
        assert!(
            (lag1 - f64::from(rho)).abs() < 0.03,
            "rho {rho}: lag-1 correlation {lag1}"
        );
    }
    // A run with correlated noise resumes bit for bit (each env's noise state is checkpointed)
    // and differs from the same run with independent noise.
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let mut file = run_file(3 * 450, 2);
    file.learner.noise_correlation = vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.9];
    train::<PpoLearner>(&opts(tmp.path(), "straight", &file)).unwrap();
    stopped_and_resumed_equals_straight::<PpoLearner>(tmp.path(), &file, 1);
    let mut white = file.clone();
    white.learner.noise_correlation = Vec::new();
    let mut o = opts(tmp.path(), "white", &white);
    o.stop_after = Some(1);
    train::<PpoLearner>(&o).unwrap();
    let first = |run: &str| {
        std::fs::read_to_string(tmp.path().join(run).join("metrics.jsonl"))
            .unwrap()
            .lines()
            .next()
            .unwrap()
            .to_string()
    };
    assert_ne!(
        first("straight"),
        first("white"),
        "the noise changed nothing"
    );
    for bad in [vec![0.9; 6], vec![1.0; 7], vec![-0.1; 7]] {
        let mut cfg = file.learner.clone();
        cfg.noise_correlation = bad;
        let err = PpoLearner::new(&cfg, 0).unwrap_err().to_string();
        assert!(err.contains("learner.noise_correlation"), "{err}");
    }
}

#[test]
fn a_divergence_is_terminal_not_a_bootstrapped_cut() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    tch::manual_seed(3);
    // The shipped scene under a gravity of 10^6 m/s^2: the first step's speeds pass the
    // divergence guard's limit, so every episode ends by divergence.
    let tmp = tempfile::tempdir().unwrap();
    let assets = std::path::Path::new(hrigym_sim::DEFAULT_SCENE)
        .parent()
        .unwrap();
    for f in ["scene.xml", "allegro_right.xml", "iiwa14.xml"] {
        std::fs::copy(assets.join(f), tmp.path().join(f)).unwrap();
    }
    let scene = tmp.path().join("scene.xml");
    let text = std::fs::read_to_string(&scene).unwrap();
    assert!(text.contains("<option timestep=\"0.002\""));
    std::fs::write(
        &scene,
        text.replace(
            "<option timestep=\"0.002\"",
            "<option gravity=\"0 0 -1e6\" timestep=\"0.002\"",
        ),
    )
    .unwrap();
    let model = std::sync::Arc::new(hrigym_sim::scene::load_model(&scene).unwrap());
    let handles = std::sync::Arc::new(hrigym_sim::handles::SceneHandles::resolve(&model).unwrap());
    let cfg = task_config("handover-r2h").unwrap();
    let vec = hrigym_sim::vec_env::VecEnv::new(
        model,
        handles,
        "handover-r2h",
        &cfg,
        &EnvConfig::default(),
        1,
        1,
    )
    .unwrap();
    let r = collect_untrained(vec, 4);
    let t = &r.traces[0];
    assert!(!r.episodes.is_empty(), "no episode ended: {:?}", t.ends);
    assert!(
        r.episodes
            .iter()
            .all(|e| e.failure == Some(hrigym_sim::task::Failure::Diverged)),
        "{:?}",
        r.episodes
    );
    // Each diverged step ends its episode as terminal: no bootstrap from a diverged state.
    let terminal = t.ends.iter().filter(|e| **e == End::Terminal).count();
    assert_eq!(terminal, r.episodes.len(), "{:?}", t.ends);
    let last = t.ends.len() - 1;
    assert!(
        t.ends[..last].iter().all(|e| *e == End::Terminal),
        "a diverged step is bootstrapped: {:?}",
        t.ends
    );
}
