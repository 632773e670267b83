//! Behaviour cloning and DAgger: the fit recovers a linear teacher's matrix, DAgger's dataset
//! grows by exactly the states its episodes visited with the teacher's actions on them as
//! labels (checked by replaying each episode), and bc and dagger runs resume bit for bit and
//! drive the env as policies.

use std::path::Path;
use std::sync::Mutex;

use hrigym_agents::drivers::make_driver_with;
use hrigym_agents::imitation::config::{BcSchedule, DaggerSchedule, ImitationConfig, Schedule};
use hrigym_agents::imitation::learner::{BcLearner, DaggerLearner, fit, inputs, stats_rows};
use hrigym_agents::nn::adam::{Adam, AdamConfig};
use hrigym_agents::rl::actor_critic::ActorCritic;
use hrigym_agents::rl::frames::{Encoding, FrameStack};
use hrigym_agents::rl::learner::{PpoLearner, PpoRunConfig, task_config};
use hrigym_agents::rl::normalize::RunningMeanStd;
use hrigym_agents::run::Learner;
use hrigym_agents::run::train::{RunConfig, RunFile, TrainOptions, train};
use hrigym_sim::env::{Env, EnvConfig};
use hrigym_sim::registry::make_controller;
use hrigym_sim::rollout::{NoHook, run_episode};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use tch::Tensor;

/// libtorch's global generator initialises weights: one seeded model at a time.
static SEEDED: Mutex<()> = Mutex::new(());

#[test]
fn cloning_a_linear_teacher_recovers_its_matrix() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let (d, a, n) = (5usize, 3usize, 2000usize);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let w: Vec<f32> = (0..a * d).map(|_| rng.random_range(-0.4..0.4)).collect();
    let b: Vec<f32> = (0..a).map(|_| rng.random_range(-0.2..0.2)).collect();
    let x: Vec<f32> = (0..n * d).map(|_| rng.sample(StandardNormal)).collect();
    let mut y = vec![0f32; n * a];
    for r in 0..n {
        for i in 0..a {
            y[r * a + i] = b[i] + (0..d).map(|j| w[i * d + j] * x[r * d + j]).sum::<f32>();
        }
    }
    tch::manual_seed(0);
    let net = ActorCritic::new(d, a, &[], 0.0);
    let mut opt = Adam::new(
        &net.policy_params(),
        AdamConfig {
            lr: 1e-2,
            ..AdamConfig::default()
        },
    );
    let xt = Tensor::from_slice(&x).view([n as i64, d as i64]);
    let yt = Tensor::from_slice(&y).view([n as i64, a as i64]);
    let (first, last) = fit(&net, &mut opt, (&xt, &yt), None, (60, 64), &mut rng);
    assert!(last < 1e-3 * first, "loss {first} -> {last}");
    // The student's effective matrix and offset, read by probing: mean(e_j) - mean(0).
    let probe = |v: &[f32]| {
        hrigym_agents::rl::actor_critic::to_vec(&net.mean(&Tensor::from_slice(v).view([1, -1])))
    };
    let zero = probe(&vec![0.0; d]);
    for i in 0..a {
        assert!(
            (zero[i] - b[i]).abs() < 5e-3,
            "offset {i}: {} vs {}",
            zero[i],
            b[i]
        );
    }
    for j in 0..d {
        let mut e = vec![0.0; d];
        e[j] = 1.0;
        let col = probe(&e);
        for i in 0..a {
            let got = col[i] - zero[i];
            assert!(
                (got - w[i * d + j]).abs() < 5e-3,
                "W[{i}][{j}]: {got} vs {}",
                w[i * d + j]
            );
        }
    }
}

/// A student fitted to labels that jump between neighbouring rows of an episode: with the
/// smoothness term its action changes less from each row to the next, by the amount the term's
/// weight asks, and it still follows the labels' slow part.
#[test]
fn the_smoothness_term_damps_the_action_change_between_consecutive_rows() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let n = 400usize;
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    // Inputs: a slow phase and a fast noise channel; labels: the slow part plus the noise.
    let mut x = Vec::with_capacity(2 * n);
    let mut y = Vec::with_capacity(n);
    for i in 0..n {
        let slow = (i as f32 / n as f32 * 6.0).sin();
        let fast: f32 = rng.sample(StandardNormal);
        x.extend([slow, fast]);
        y.push(slow + 0.5 * fast);
    }
    let xt = Tensor::from_slice(&x).view([n as i64, 2]);
    let yt = Tensor::from_slice(&y).view([n as i64, 1]);
    let prev = Tensor::from_slice(&(0..n as i64).map(|i| (i - 1).max(0)).collect::<Vec<_>>());
    let run = |smooth: Option<(&Tensor, f64)>| {
        tch::manual_seed(0);
        let net = ActorCritic::new(2, 1, &[16], 0.0);
        let mut opt = Adam::new(
            &net.policy_params(),
            AdamConfig {
                lr: 1e-2,
                ..AdamConfig::default()
            },
        );
        let mut r = ChaCha8Rng::seed_from_u64(1);
        fit(&net, &mut opt, (&xt, &yt), smooth, (80, 50), &mut r);
        hrigym_agents::rl::actor_critic::to_vec(&net.mean(&xt))
    };
    let step_change = |mu: &[f32]| -> f64 {
        mu.windows(2)
            .map(|w| f64::from(w[1] - w[0]).powi(2))
            .sum::<f64>()
            / (n - 1) as f64
    };
    let slow_error = |mu: &[f32]| -> f64 {
        (0..n)
            .map(|i| f64::from(mu[i] - x[2 * i]).powi(2))
            .sum::<f64>()
            / n as f64
    };
    let plain = run(None);
    let zero = run(Some((&prev, 0.0)));
    assert_eq!(plain, zero, "a zero weight is the plain regression");
    let smooth = run(Some((&prev, 4.0)));
    let (c0, c1) = (step_change(&plain), step_change(&smooth));
    assert!(c1 < 0.5 * c0, "step change {c0} -> {c1}");
    assert!(
        slow_error(&smooth) < 0.1,
        "slow part lost: {}",
        slow_error(&smooth)
    );
}

fn small<S: Schedule>() -> ImitationConfig<S> {
    ImitationConfig {
        task: Some("handover-r2h".into()),
        n_envs: 2,
        threads: 2,
        iterations: 3,
        episodes: 3,
        epochs: 2,
        batch_size: 128,
        hidden: vec![16],
        eval_episodes: 1,
        ..Default::default()
    }
}

fn r2h_env() -> Env {
    let model = std::sync::Arc::new(
        hrigym_sim::scene::load_model(Path::new(hrigym_sim::DEFAULT_SCENE)).unwrap(),
    );
    let handles = std::sync::Arc::new(hrigym_sim::handles::SceneHandles::resolve(&model).unwrap());
    Env::new(
        model,
        handles,
        "handover-r2h",
        task_config("handover-r2h").unwrap(),
        EnvConfig::default(),
    )
    .unwrap()
}

#[test]
fn daggers_dataset_is_every_visited_state_labelled_by_the_teacher() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let mut cfg: ImitationConfig<DaggerSchedule> = small();
    cfg.schedule = DaggerSchedule {
        beta: 0.5,
        decay: 1.0,
    };
    let mut l = DaggerLearner::new(&cfg, 7).unwrap();
    let mut before = 0;
    for it in 1..=2 {
        let m = l.train_step(it).unwrap();
        let get = |k: &str| m.iter().find(|(n, _)| n == k).unwrap().1;
        let visited = (get("rollout/episodes") * get("rollout/length")).round() as usize;
        let data = l.dataset();
        assert_eq!(get("rollout/episodes"), 3.0);
        assert_eq!(data.len() - before, visited, "iteration {it}: rows added");
        assert!(data.iteration[before..].iter().all(|i| *i == it as u32));
        let by_student = data.by_student[before..].iter().filter(|s| **s).count();
        if it == 1 {
            assert_eq!(by_student, 0, "iteration 1 is the teacher's alone");
        } else {
            // beta 0.5: both act, about half the steps each.
            let share = by_student as f64 / visited as f64;
            assert!((0.3..0.7).contains(&share), "student share {share}");
        }
        before = data.len();
    }
    // Replaying each episode's executed actions from its seed visits the recorded states, and
    // the teacher's action there is the label.
    let data = l.dataset();
    let mut env = r2h_env();
    let mut teacher = make_controller("oracle", env.task()).unwrap();
    let a = data.act_len;
    let mut episodes: Vec<(u64, Vec<usize>)> = Vec::new();
    for i in 0..data.len() {
        match episodes
            .iter_mut()
            .find(|(s, _)| *s == data.episode_seed[i])
        {
            Some((_, rows)) => rows.push(i),
            None => episodes.push((data.episode_seed[i], vec![i])),
        }
    }
    assert_eq!(episodes.len(), 6, "3 episodes in each of 2 iterations");
    // The training inputs with 3 frames are what a FrameStack fed each episode's rows gives,
    // which is how the deployed student builds its input.
    let mut stats = RunningMeanStd::new(data.obs_len);
    let all: Vec<f64> = data.obs.iter().map(|v| f64::from(*v)).collect();
    stats.update(&all);
    let x = inputs(&stats, 10.0, data, &FrameStack::new(3));
    // As differences, with statistics of the whole input taken from the dataset's rows.
    let diff = FrameStack::with_encoding(3, Encoding::Differences);
    let mut dstats = RunningMeanStd::new(diff.stats_len(data.obs_len));
    dstats.update(&stats_rows(data, &diff));
    let xd = inputs(&dstats, 10.0, data, &diff);
    let w = 3 * data.obs_len;
    let mut moving = 0;
    for (_, rows) in &episodes {
        let (mut f, mut g) = (FrameStack::new(3), diff.clone());
        for &i in rows {
            let o: Vec<f64> = data.obs_row(i).iter().map(|v| f64::from(*v)).collect();
            f.push(&o);
            g.push(&o);
            let (mut want, mut want_d) = (Vec::new(), Vec::new());
            f.input_into(&stats, 10.0, &mut want);
            g.input_into(&dstats, 10.0, &mut want_d);
            assert_eq!(&x[i * w..(i + 1) * w], &want[..], "row {i}: stacked input");
            assert_eq!(&xd[i * w..(i + 1) * w], &want_d[..], "row {i}: differences");
            // The motion part spans order one once normalised, not a hundredth.
            moving += want_d[data.obs_len..]
                .iter()
                .filter(|v| v.abs() > 0.5)
                .count();
        }
    }
    assert!(moving > data.len(), "{moving} entries of motion over 0.5");
    let mut label = vec![0.0; a];
    let mut seen = 0;
    for (seed, rows) in &episodes {
        let mut obs = env.reset(Some(*seed)).unwrap();
        for (k, &i) in rows.iter().enumerate() {
            assert_eq!(data.step[i] as usize, k, "seed {seed}: steps in order");
            let o: Vec<f32> = obs.iter().map(|v| *v as f32).collect();
            assert_eq!(o, data.obs_row(i), "row {i}: observation");
            let p = env.task().privileged(env.world());
            teacher.act(env.world(), &p, &mut label);
            let l32: Vec<f32> = label.iter().map(|v| *v as f32).collect();
            assert_eq!(l32, data.label_row(i), "row {i}: label");
            if !data.by_student[i] {
                assert_eq!(data.executed_row(i), data.label_row(i), "row {i}");
            }
            let act: Vec<f64> = data.executed_row(i).iter().map(|v| f64::from(*v)).collect();
            let s = env.step(&act).unwrap();
            // The episode ends exactly at its last recorded row.
            assert_eq!(
                s.terminated || s.truncated,
                k + 1 == rows.len(),
                "seed {seed}: step {k}"
            );
            obs = s.obs;
            seen += 1;
        }
    }
    assert_eq!(seen, data.len());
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

/// A straight run and one stopped after an iteration and resumed give the same files, and the
/// student drives an env through the policy registry.
fn resumes_exactly_and_drives<L: Learner>(algo: &str, cfg: L::Config) {
    let tmp = tempfile::tempdir().unwrap();
    let file = wrap(algo, cfg);
    train::<L>(&opts(tmp.path(), "straight", &file)).unwrap();
    let mut o = opts(tmp.path(), "resumed", &file);
    o.stop_after = Some(1);
    assert!(!train::<L>(&o).unwrap().finished());
    let o = TrainOptions {
        resume: Some(tmp.path().join("resumed")),
        ..Default::default()
    };
    assert!(train::<L>(&o).unwrap().finished());
    let read = |run: &str, f: &str| std::fs::read(tmp.path().join(run).join(f)).unwrap();
    assert_eq!(
        String::from_utf8(read("straight", "metrics.jsonl")).unwrap(),
        String::from_utf8(read("resumed", "metrics.jsonl")).unwrap(),
        "{algo}: metrics differ after a resume"
    );
    assert!(
        read("straight", "checkpoint.safetensors") == read("resumed", "checkpoint.safetensors"),
        "{algo}: the checkpoint differs after a resume"
    );
    let mut env = r2h_env();
    let run = tmp.path().join("straight");
    let mut driver = make_driver_with(algo, &env, Some(&run)).unwrap();
    assert!(!driver.is_privileged());
    let ep = run_episode(&mut env, &mut driver, 5000, &mut NoHook).unwrap();
    assert!(ep.steps > 0);
    // A missing run is refused with the command that makes one.
    let e = make_driver_with(algo, &env, None).unwrap_err().to_string();
    assert!(e.contains(&format!("{algo} --task handover-r2h")), "{e}");
}

#[test]
fn a_bc_run_resumes_exactly_and_its_student_drives_the_env() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    resumes_exactly_and_drives::<BcLearner>("bc", small::<BcSchedule>());
}

#[test]
fn a_dagger_run_resumes_exactly_and_its_student_drives_the_env() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let mut cfg = small::<DaggerSchedule>();
    cfg.iterations = 2;
    resumes_exactly_and_drives::<DaggerLearner>("dagger", cfg);
}

/// A ppo run of `ppo` (its `init` the run `student`) with the privileged critic: before any
/// update its evaluation on the same seeds is the student's own final one, value for value;
/// frozen for a whole run (a warm-up as long as the run, the student's statistics kept) it
/// still acts as the student did; with the statistics learning from its rollouts the same
/// frozen weights act otherwise. Returns the fresh learner; leaves `ppo` with `norm_obs` on and
/// the warm-up as long as the run.
fn starts_as_the_student(dir: &Path, student: &Path, ppo: &mut PpoRunConfig) -> PpoLearner {
    ppo.asymmetric_critic = true;
    ppo.eval_episodes = 2;
    let mut fresh = PpoLearner::new(ppo, 9).unwrap();
    let mut at_start = fresh.evaluate().unwrap();
    at_start.sort_by(|a, b| a.0.cmp(&b.0));
    let own = last_eval(student);
    assert!(own.iter().any(|(k, _)| k == "eval/return"), "{own:?}");
    assert_eq!(at_start, own);
    ppo.critic_warmup_steps = ppo.total_steps;
    ppo.norm_obs = false;
    train::<PpoLearner>(&opts(dir, "frozen", &wrap("ppo", ppo.clone()))).unwrap();
    assert_eq!(last_eval(&dir.join("frozen")), own);
    ppo.norm_obs = true;
    train::<PpoLearner>(&opts(dir, "drifting", &wrap("ppo", ppo.clone()))).unwrap();
    assert_ne!(last_eval(&dir.join("drifting")), own);
    fresh
}

#[test]
fn a_student_of_frame_differences_resumes_drives_and_starts_ppo_of_differences_acting_as_it_did() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let mut cfg = small::<DaggerSchedule>();
    cfg.iterations = 2;
    cfg.history = 3;
    cfg.frames = Encoding::Differences;
    resumes_exactly_and_drives::<DaggerLearner>("dagger", cfg.clone());
    let tmp = tempfile::tempdir().unwrap();
    cfg.iterations = 1;
    cfg.eval_episodes = 2;
    train::<DaggerLearner>(&opts(tmp.path(), "student", &wrap("dagger", cfg))).unwrap();
    let student = tmp.path().join("student");
    let mut ppo = ppo_small();
    ppo.init = Some(student.clone());
    ppo.history = 3;
    // A stacked run is refused by name.
    let e = PpoLearner::new(&ppo, 0).unwrap_err().to_string();
    assert!(
        e.contains("learner.frames = \"differences\"") && e.contains("as stack"),
        "{e}"
    );
    // With the student's frames, and the privileged critic's input after them, the run's
    // policy starts as the student and stays so frozen; its statistics learn from the
    // rollouts' inputs of differences. It resumes exactly and deploys.
    ppo.frames = Encoding::Differences;
    starts_as_the_student(tmp.path(), &student, &mut ppo);
    ppo.critic_warmup_steps = 0;
    ppo_resumes_exactly(tmp.path(), ppo.clone());
    let mut env = r2h_env();
    let mut driver = make_driver_with("ppo", &env, Some(&tmp.path().join("straight"))).unwrap();
    let ep = run_episode(&mut env, &mut driver, 5000, &mut NoHook).unwrap();
    assert!(ep.steps > 0);
}

/// The `eval/*` values of the last line of run `dir`'s metrics (the final evaluation).
fn last_eval(dir: &Path) -> Vec<(String, f64)> {
    let text = std::fs::read_to_string(dir.join("metrics.jsonl")).unwrap();
    let last: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    let mut m: Vec<(String, f64)> = last
        .as_object()
        .unwrap()
        .iter()
        .filter(|(k, _)| k.starts_with("eval/"))
        .map(|(k, v)| (k.clone(), v.as_f64().unwrap()))
        .collect();
    m.sort_by(|a, b| a.0.cmp(&b.0));
    m
}

#[test]
fn a_student_of_several_observations_resumes_drives_and_starts_ppo_acting_as_it_did() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let mut cfg = small::<DaggerSchedule>();
    cfg.iterations = 2;
    cfg.history = 3;
    resumes_exactly_and_drives::<DaggerLearner>("dagger", cfg.clone());
    let tmp = tempfile::tempdir().unwrap();
    cfg.iterations = 1;
    cfg.eval_episodes = 2;
    train::<DaggerLearner>(&opts(tmp.path(), "student", &wrap("dagger", cfg))).unwrap();
    let student = tmp.path().join("student");
    let mut ppo = ppo_small();
    ppo.init = Some(student.clone());
    let e = PpoLearner::new(&ppo, 0).unwrap_err().to_string();
    assert!(
        e.contains("history = 3") && e.contains("learner.history"),
        "{e}"
    );
    // With the student's history, and the privileged critic's input after the frames, the
    // fine-tuning run's policy before any update is the student.
    ppo.history = 3;
    let fresh = starts_as_the_student(tmp.path(), &student, &mut ppo);
    let seen = r2h_env().observation_len() as i64;
    for (name, t) in fresh.tensors() {
        if name == "net.pi.l0.weight" {
            assert_eq!(t.size()[1], 3 * seen, "the policy reads 3 observations");
        }
        if name == "net.vf.l0.weight" {
            assert_eq!(
                t.size()[1],
                3 * seen + 7,
                "the critic, and the ground truth once"
            );
        }
    }
}

#[test]
fn ppo_with_frames_a_warm_up_and_a_teachers_term_resumes_exactly_and_deploys() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let mut cfg = ppo_small();
    cfg.total_steps = 3 * 2 * 100;
    cfg.history = 2;
    cfg.asymmetric_critic = true;
    cfg.critic_warmup_steps = 200;
    cfg.bc.weight = 1.0;
    cfg.bc.decay_steps = 400;
    ppo_resumes_exactly(tmp.path(), cfg.clone());
    let text = std::fs::read_to_string(tmp.path().join("straight/metrics.jsonl")).unwrap();
    // The first rollout only warms the critic up; the teacher's weight falls 1 -> 0.5 -> 0.
    let lines: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let col = |k: &str| -> Vec<Option<f64>> { lines.iter().map(|l| l[k].as_f64()).collect() };
    assert_eq!(
        col("train/actor_trained"),
        [Some(0.0), Some(1.0), Some(1.0)]
    );
    assert_eq!(col("train/bc_weight"), [None, Some(0.5), None]);
    assert!(col("train/bc_loss")[1].is_some_and(|v| v.is_finite() && v > 0.0));
    // The policy drives a robot's env with its two frames.
    let mut env = r2h_env();
    let run = tmp.path().join("straight");
    let mut driver = make_driver_with("ppo", &env, Some(&run)).unwrap();
    let ep = run_episode(&mut env, &mut driver, 5000, &mut NoHook).unwrap();
    assert!(ep.steps > 0);
    // A trpo run has no such term.
    let mut t = hrigym_agents::rl::learner::TrpoRunConfig {
        task: Some("handover-r2h".into()),
        n_envs: 2,
        ..Default::default()
    };
    t.bc.weight = 1.0;
    let e = hrigym_agents::rl::learner::TrpoLearner::new(&t, 0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("learner.bc.weight") && e.contains("trpo"), "{e}");
    // A teacher the task does not have is named.
    cfg.bc.teacher = "naive".into();
    let e = PpoLearner::new(&cfg, 0).unwrap_err().to_string();
    assert!(
        e.contains("learner.bc.teacher") && e.contains("oracle"),
        "{e}"
    );
}

#[test]
fn a_teacher_that_the_task_does_not_have_is_refused_by_name() {
    let mut cfg = small::<BcSchedule>();
    cfg.teacher = "naive".into();
    let e = BcLearner::new(&cfg, 0).unwrap_err().to_string();
    assert!(e.contains("learner.teacher") && e.contains("oracle"), "{e}");
    let mut cfg = small::<DaggerSchedule>();
    cfg.schedule.beta = 1.5;
    let e = DaggerLearner::new(&cfg, 0).unwrap_err().to_string();
    assert!(e.contains("learner.schedule.beta"), "{e}");
}

#[test]
fn the_asymmetric_critic_sees_the_ground_truth_and_the_policy_does_not() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    tch::manual_seed(1);
    let (obs, seen, act) = (121usize, 114usize, 7usize);
    let net = ActorCritic::asymmetric(obs, seen, act, &[16], 0.0);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let x: Vec<f32> = (0..obs).map(|_| rng.sample(StandardNormal)).collect();
    let mut y = x.clone();
    for v in &mut y[seen..] {
        *v += 3.0;
    }
    let t = |v: &[f32]| Tensor::from_slice(v).view([1, -1]);
    let to = hrigym_agents::rl::actor_critic::to_vec;
    // Changing the privileged tail changes the value and leaves the action bit for bit.
    assert_eq!(to(&net.mean(&t(&x))), to(&net.mean(&t(&y))));
    assert_ne!(net.values(&x, 1), net.values(&y, 1));
    // Changing the observation part changes the action.
    let mut z = x.clone();
    z[0] += 3.0;
    assert_ne!(to(&net.mean(&t(&x))), to(&net.mean(&t(&z))));
}

/// Trains `cfg` as run "straight" in `dir`, and as run "resumed" stopped after one iteration and
/// resumed; both give the same checkpoint and metrics, byte for byte.
fn ppo_resumes_exactly(dir: &Path, cfg: PpoRunConfig) {
    let file = wrap("ppo", cfg);
    train::<PpoLearner>(&opts(dir, "straight", &file)).unwrap();
    let mut o = opts(dir, "resumed", &file);
    o.stop_after = Some(1);
    assert!(!train::<PpoLearner>(&o).unwrap().finished());
    let o = TrainOptions {
        resume: Some(dir.join("resumed")),
        ..Default::default()
    };
    assert!(train::<PpoLearner>(&o).unwrap().finished());
    let read = |run: &str, f: &str| std::fs::read(dir.join(run).join(f)).unwrap();
    assert!(
        read("straight", "checkpoint.safetensors") == read("resumed", "checkpoint.safetensors")
    );
    assert_eq!(
        read("straight", "metrics.jsonl"),
        read("resumed", "metrics.jsonl")
    );
}

fn ppo_small() -> PpoRunConfig {
    let mut c = PpoRunConfig {
        task: Some("handover-r2h".into()),
        n_envs: 2,
        threads: 2,
        total_steps: 2 * 2 * 100,
        n_steps: 100,
        eval_episodes: 1,
        hidden: vec![16],
        ..Default::default()
    };
    c.update.batch_size = 100;
    c.update.n_epochs = 1;
    c
}

#[test]
fn ppo_from_a_dagger_student_with_an_asymmetric_critic_starts_from_it_resumes_and_deploys() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let mut student = small::<DaggerSchedule>();
    student.iterations = 1;
    train::<DaggerLearner>(&opts(tmp.path(), "student", &wrap("dagger", student))).unwrap();
    let dir = tmp.path().join("student");
    let mut cfg = ppo_small();
    cfg.asymmetric_critic = true;
    cfg.init = Some(dir.clone());
    // The policy network and the observation's statistics are the student's.
    let fresh = PpoLearner::new(&cfg, 9).unwrap();
    let ck = hrigym_agents::run::checkpoint::Checkpoint::load(
        &dir.join("checkpoint.safetensors"),
        "dagger",
    )
    .unwrap();
    let plain = r2h_env().observation_len();
    for (name, t) in fresh.tensors() {
        if name.starts_with("net.pi.") {
            let src = ck.tensor(&name).unwrap();
            assert!(t.equal(&src), "{name} is not the student's");
            if name.ends_with("l0.weight") {
                assert_eq!(
                    t.size()[1],
                    plain as i64,
                    "the policy reads the observation only"
                );
            }
        }
        if name == "net.vf.l0.weight" {
            assert_eq!(
                t.size()[1],
                plain as i64 + 7,
                "the critic reads the ground truth too"
            );
        }
    }
    let mean = |v: &serde_json::Value| v["obs_stats"]["mean"].as_array().unwrap().clone();
    let (s, p) = (mean(&fresh.state()), mean(&ck.state));
    assert_eq!(
        s[..plain],
        p[..],
        "the observation's statistics are the student's"
    );
    assert!(s[plain..].iter().all(|v| v.as_f64() == Some(0.0)));
    // A run of it resumes exactly, and its policy drives a robot's (unprivileged) env.
    ppo_resumes_exactly(tmp.path(), cfg);
    let mut env = r2h_env();
    let run = tmp.path().join("straight");
    let mut driver = make_driver_with("ppo", &env, Some(&run)).unwrap();
    let ep = run_episode(&mut env, &mut driver, 5000, &mut NoHook).unwrap();
    assert!(ep.steps > 0);
    // Starting from a run of another task is refused, naming it.
    let mut bad = ppo_small();
    bad.task = Some("handover-h2r".into());
    bad.init = Some(dir);
    let e = PpoLearner::new(&bad, 0).unwrap_err().to_string();
    assert!(
        e.contains("learner.init") && e.contains("handover-r2h"),
        "{e}"
    );
}

/// The row of `data` of episode `seed`'s step `step`.
fn row_of(data: &hrigym_agents::imitation::dataset::Dataset, seed: u64, step: u32) -> usize {
    (0..data.len())
        .find(|&i| data.episode_seed[i] == seed && data.step[i] == step && data.iteration[i] == 2)
        .unwrap_or_else(|| panic!("no row of seed {seed} step {step}"))
}

#[test]
fn a_student_behind_an_action_filter_collects_and_deploys_through_it() {
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let alpha = 0.6;
    let mut cfg = small::<DaggerSchedule>();
    cfg.iterations = 2;
    cfg.schedule = DaggerSchedule {
        beta: 0.0,
        decay: 0.0,
    };
    let plain_cfg = cfg.clone();
    cfg.action_filter = alpha;
    resumes_exactly_and_drives::<DaggerLearner>("dagger", cfg.clone());
    // Collection: iteration 1 is the teacher's (the filter only keeps its actions), so both
    // learners start iteration 2 with the same student. An episode's first action passes the
    // filter, so its second state is the plain student's too; the second action is the
    // filter's blend of the two, and from there the motion differs.
    let mut plain = DaggerLearner::new(&plain_cfg, 7).unwrap();
    let mut filtered = DaggerLearner::new(&cfg, 7).unwrap();
    for it in 1..=2 {
        plain.train_step(it).unwrap();
        filtered.train_step(it).unwrap();
    }
    let (p, f) = (plain.dataset(), filtered.dataset());
    let seeds: Vec<u64> = (0..f.len())
        .filter(|&i| f.iteration[i] == 2 && f.step[i] == 0)
        .map(|i| f.episode_seed[i])
        .collect();
    assert_eq!(seeds.len(), 3);
    let mut moved = 0;
    for s in seeds {
        let (p0, p1, f0, f1) = (
            row_of(p, s, 0),
            row_of(p, s, 1),
            row_of(f, s, 0),
            row_of(f, s, 1),
        );
        assert!(f.by_student[f0] && f.by_student[f1]);
        assert_eq!(
            f.executed_row(f0),
            p.executed_row(p0),
            "seed {s}: the first action passes"
        );
        assert_eq!(f.obs_row(f1), p.obs_row(p1), "seed {s}: the second state");
        let blend: Vec<f32> = p
            .executed_row(p0)
            .iter()
            .zip(p.executed_row(p1))
            .map(|(a0, a1)| (alpha * f64::from(*a0) + (1.0 - alpha) * f64::from(*a1)) as f32)
            .collect();
        assert_eq!(
            f.executed_row(f1),
            &blend[..],
            "seed {s}: the second action"
        );
        let (p2, f2) = (row_of(p, s, 2), row_of(f, s, 2));
        moved += usize::from(f.obs_row(f2) != p.obs_row(p2));
    }
    assert!(moved > 0, "the filter changed no episode's motion");
    // Deployment: the run's student acts through the same filter, its memory forgotten at
    // reset; the same student without it (its config edited) gives the unfiltered actions.
    let tmp = tempfile::tempdir().unwrap();
    train::<DaggerLearner>(&opts(tmp.path(), "run", &wrap("dagger", cfg))).unwrap();
    let run = tmp.path().join("run");
    let bare = tmp.path().join("bare");
    std::fs::create_dir(&bare).unwrap();
    for name in ["checkpoint.safetensors", "metrics.jsonl"] {
        std::fs::copy(run.join(name), bare.join(name)).unwrap();
    }
    let text = std::fs::read_to_string(run.join("config.toml")).unwrap();
    assert!(text.contains("action_filter = 0.6"), "{text}");
    std::fs::write(
        bare.join("config.toml"),
        text.replace("action_filter = 0.6", "action_filter = 0.0"),
    )
    .unwrap();
    let mut env = r2h_env();
    let load = |dir: &Path, env: &Env| hrigym_agents::imitation::policy::load(dir, env, "dagger");
    let (mut with, mut without) = (load(&run, &env).unwrap(), load(&bare, &env).unwrap());
    let n = env.action_len();
    for episode in 0..2u64 {
        let mut obs = env.reset(Some(5000 + episode)).unwrap();
        with.reset(5000 + episode);
        without.reset(5000 + episode);
        let mut prev: Vec<f64> = Vec::new();
        for t in 0..20 {
            let (mut a, mut raw) = (vec![0.0; n], vec![0.0; n]);
            with.act(&obs, &mut a).unwrap();
            without.act(&obs, &mut raw).unwrap();
            let want: Vec<f64> = if t == 0 {
                raw.clone()
            } else {
                prev.iter()
                    .zip(&raw)
                    .map(|(e, r)| f64::from((alpha * e + (1.0 - alpha) * r) as f32))
                    .collect()
            };
            assert_eq!(a, want, "episode {episode} step {t}");
            let s = env.step(&a).unwrap();
            obs = s.obs;
            prev = a;
        }
    }
    // A filter weight out of range is refused by name, in a config and in a run folder.
    let mut bad = small::<DaggerSchedule>();
    bad.action_filter = 1.0;
    let e = DaggerLearner::new(&bad, 0).unwrap_err().to_string();
    assert!(e.contains("learner.action_filter"), "{e}");
    std::fs::write(
        bare.join("config.toml"),
        text.replace("action_filter = 0.6", "action_filter = 1.5"),
    )
    .unwrap();
    let e = match load(&bare, &env) {
        Ok(_) => panic!("a filter weight of 1.5 was taken"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("action_filter = 1.5"), "{e}");
    // ppo has no filter: starting it from a filtered student is refused by name.
    let mut ppo = ppo_small();
    ppo.init = Some(run);
    let e = PpoLearner::new(&ppo, 0).unwrap_err().to_string();
    assert!(e.contains("learner.action_filter = 0.6"), "{e}");
}
