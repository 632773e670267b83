//! Generalised advantage estimation (Schulman et al., 2016), written once for the on-policy
//! rollouts and InfoGAIL's trajectories.
//!
//! Contract: [`gae_with`] walks the transitions backwards; `next(t)` says what follows
//! transition `t`: the value to bootstrap from (0 at a terminal end, the cut state's value at a
//! time-limit cut) and whether the advantage chains on (1) or restarts (0). It returns the
//! advantages and the returns (advantage + value), in the precision of its inputs.
//! [`gae_episodes`] is the case of back-to-back episodes whose ends are terminal.

use std::ops::{Add, Mul, Sub};

/// Advantages and returns; see the module docs.
pub fn gae_with<T>(
    rewards: &[T],
    values: &[T],
    next: impl Fn(usize) -> (T, T),
    gamma: T,
    lambda: T,
) -> (Vec<T>, Vec<T>)
where
    T: Copy + Default + Add<Output = T> + Sub<Output = T> + Mul<Output = T>,
{
    let n = rewards.len();
    let mut adv = vec![T::default(); n];
    let mut next_adv = T::default();
    for t in (0..n).rev() {
        let (next_v, chain) = next(t);
        let delta = rewards[t] + gamma * next_v - values[t];
        next_adv = delta + gamma * lambda * chain * next_adv;
        adv[t] = next_adv;
    }
    let ret = adv.iter().zip(values).map(|(a, v)| *a + *v).collect();
    (adv, ret)
}

/// GAE over episodes stored back to back, episode `k` spanning `offsets[k]..offsets[k + 1]`,
/// each ending terminally.
pub fn gae_episodes(
    rewards: &[f64],
    values: &[f64],
    offsets: &[usize],
    gamma: f64,
    lambda: f64,
) -> (Vec<f64>, Vec<f64>) {
    let last = |t: usize| offsets.binary_search(&(t + 1)).is_ok();
    gae_with(
        rewards,
        values,
        |t| {
            if last(t) || t + 1 >= values.len() {
                (0.0, 0.0)
            } else {
                (values[t + 1], 1.0)
            }
        },
        gamma,
        lambda,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_terminal_step_is_its_reward_minus_its_value() {
        let (a, r) = gae_episodes(&[1.0], &[0.25], &[0, 1], 0.9, 0.95);
        assert_eq!(a, vec![0.75]);
        assert_eq!(r, vec![1.0]);
    }

    #[test]
    fn episodes_do_not_leak_into_each_other() {
        let rewards = [1.0, 2.0, 3.0, 4.0];
        let values = [0.5, 0.1, 0.2, 0.3];
        let (joined, _) = gae_episodes(&rewards, &values, &[0, 2, 4], 0.99, 0.9);
        let (first, _) = gae_episodes(&rewards[..2], &values[..2], &[0, 2], 0.99, 0.9);
        let (second, _) = gae_episodes(&rewards[2..], &values[2..], &[0, 2], 0.99, 0.9);
        assert_eq!(joined, [first, second].concat());
        // Within an episode the advantage chains: a0 = d0 + gamma lambda a1.
        let d1 = 2.0 - 0.1;
        let d0 = 1.0 + 0.99 * 0.1 - 0.5;
        assert!((joined[0] - (d0 + 0.99 * 0.9 * d1)).abs() < 1e-12);
    }
}
