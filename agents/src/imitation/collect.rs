//! One iteration's rollouts of an imitation run: whole episodes, the teacher labelling every
//! visited state, the teacher or the student acting.
//!
//! Contract: [`collect`] runs one episode per seed of `seeds` on the vector env, handing each
//! env the next seed when its episode ends (the env's next step is its autoreset, seeded so);
//! an env left without a seed idles (its steps are not recorded). At every recorded state the
//! env's teacher (a privileged scripted controller, one per env) writes its action from the
//! world and the task's ground truth: that is the row's label. One uniform draw per step from
//! the episode's own generator (seeded by the episode's seed) picks the executed action: the
//! teacher's when it is below `beta`, else the student's (its mean, clipped to [-1, 1], through
//! the student's [`ActionFilter`], whose previous action is the episode's last executed one,
//! whoever took it); the executed action is exactly the f32 the dataset records, so its rows
//! replay. The
//! student is asked only when `beta < 1`, for every env at once, with each env's newest
//! `history` observations of its episode ([`FrameStack`]). What
//! an episode does depends on its seed, `beta` and the student alone, whatever the thread count.

use hrigym_sim::task::controllers::Controller;
use hrigym_sim::vec_env::VecEnv;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::dataset::{Dataset, Origin};
use crate::error::Error;
use crate::rl::action_filter::ActionFilter;
use crate::rl::frames::FrameStack;
use crate::rl::rollout::EpisodeStat;

/// One privileged teacher, the task's controller `name`, per env of `vec` (task `task`); a
/// name the task has no controller of is an error on `field` that lists the valid ones.
pub fn teachers_for(
    vec: &VecEnv,
    task: &str,
    name: &str,
    field: &str,
) -> Result<Vec<Box<dyn Controller>>, Error> {
    let spec = hrigym_sim::registry::task_spec(task)?;
    if !spec.has_controller(name) {
        let names: Vec<&str> = spec.controllers.iter().map(|c| c.name).collect();
        return Err(Error::bad(
            field,
            format!(
                "'{name}' is not a controller of {task}; valid: {}",
                names.join(", ")
            ),
        ));
    }
    Ok(vec
        .envs()
        .iter()
        .map(|e| hrigym_sim::registry::make_controller(name, e.task()))
        .collect::<Result<Vec<_>, _>>()?)
}

/// What one collection produced.
#[derive(Debug, Clone, Default)]
pub struct Collection {
    /// Every recorded state with its labels.
    pub rows: Dataset,
    /// The episodes, in the order they ended.
    pub episodes: Vec<EpisodeStat>,
    /// Env steps taken (autoreset and idle steps included).
    pub env_steps: usize,
}

/// The generator of an episode's mixture draws.
fn coins(seed: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(1);
    r
}

/// One env's episode in progress.
#[derive(Debug)]
struct Slot {
    seed: u64,
    steps: u32,
    ret: f64,
    coins: ChaCha8Rng,
    filter: ActionFilter,
}

impl Slot {
    fn new(seed: u64, filter: f64) -> Self {
        Self {
            seed,
            steps: 0,
            ret: 0.0,
            coins: coins(seed),
            filter: ActionFilter::new(filter),
        }
    }
}

/// Runs the episodes of `seeds`; see the module docs. `teachers` holds one controller per env;
/// `student` maps every env's newest observations (a clone of `frames` each: its history and
/// encoding) to their unclipped mean actions, back to back; `filter` is the weight of its
/// action filter (0: none).
pub fn collect(
    vec: &mut VecEnv,
    teachers: &mut [Box<dyn Controller>],
    seeds: &[u64],
    beta: f64,
    iteration: u32,
    (frames, filter): (&FrameStack, f64),
    student: &mut dyn FnMut(&[FrameStack]) -> Vec<f32>,
) -> Result<Collection, Error> {
    let n = vec.len();
    if teachers.len() != n {
        return Err(Error::bad(
            "teachers",
            format!("{} teachers for {n} envs", teachers.len()),
        ));
    }
    let a = vec.envs()[0].action_len();
    let d = vec.envs()[0].observation_len();
    let mut out = Collection {
        rows: Dataset::new(d, a),
        ..Default::default()
    };
    let mut slots: Vec<Option<Slot>> = (0..n)
        .map(|i| seeds.get(i).map(|s| Slot::new(*s, filter)))
        .collect();
    let mut next = n.min(seeds.len());
    let first: Vec<u64> = slots
        .iter()
        .map(|s| s.as_ref().map_or(0, |s| s.seed))
        .collect();
    let mut obs = vec.reset_each(&first)?;
    let mut stacks: Vec<FrameStack> = obs
        .iter()
        .map(|o| {
            let mut f = frames.clone();
            f.clear();
            f.push(o);
            f
        })
        .collect();
    let mut label = vec![0.0; a];
    let mut actions = vec![0.0; n * a];
    while slots.iter().any(Option::is_some) {
        let means = if beta < 1.0 {
            student(&stacks)
        } else {
            Vec::new()
        };
        let resetting: Vec<bool> = (0..n).map(|i| vec.needs_reset(i)).collect();
        actions.fill(0.0);
        for i in 0..n {
            let Some(slot) = slots[i].as_mut() else {
                continue;
            };
            if resetting[i] {
                continue;
            }
            let env = &vec.envs()[i];
            let p = env.task().privileged(env.world());
            teachers[i].act(env.world(), &p, &mut label);
            let by_student = slot.coins.random::<f64>() >= beta;
            let act = &mut actions[i * a..(i + 1) * a];
            if by_student {
                for (o, m) in act.iter_mut().zip(&means[i * a..(i + 1) * a]) {
                    *o = f64::from(*m).clamp(-1.0, 1.0);
                }
                slot.filter.apply(act);
            } else {
                // Rounded to the dataset's f32, so its executed column replays the episode exactly.
                for (o, l) in act.iter_mut().zip(&label) {
                    *o = f64::from(*l as f32);
                }
                slot.filter.record(act);
            }
            out.rows.push(
                &obs[i],
                &label,
                act,
                Origin {
                    iteration,
                    episode_seed: slot.seed,
                    step: slot.steps,
                    by_student,
                },
            );
        }
        let steps = vec.step(&actions)?;
        out.env_steps += n;
        for (i, s) in steps.into_iter().enumerate() {
            if !resetting[i]
                && let Some(slot) = slots[i].as_mut()
            {
                slot.steps += 1;
                slot.ret += s.reward;
                if s.terminated || s.truncated {
                    out.episodes.push(EpisodeStat {
                        ret: slot.ret,
                        len: slot.steps as usize,
                        success: s.info.metrics.success,
                        failure: s.info.metrics.failure.or(s.info.failure),
                        closest_handover: s.info.metrics.closest_handover,
                    });
                    slots[i] = match seeds.get(next) {
                        Some(seed) => {
                            vec.set_autoreset_seed(i, *seed)?;
                            next += 1;
                            Some(Slot::new(*seed, filter))
                        }
                        None => None,
                    };
                }
            }
            if resetting[i] {
                stacks[i].clear();
            }
            stacks[i].push(&s.obs);
            obs[i] = s.obs;
        }
    }
    Ok(out)
}
