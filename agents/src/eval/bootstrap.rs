//! Confidence intervals by the cluster bootstrap.
//!
//! Contract: [`cluster_interval`] resamples whole clusters (participants, or episodes) with
//! replacement from a generator seeded by the caller, recomputes the pooled share of successes
//! each time, and returns the percentile interval; the same seed gives the same interval.
//! [`statistic_interval`] does the same for any statistic of the resampled items (e.g. a
//! macro F1).
//! Resampling participants rather than trials keeps the interval honest when one participant's
//! trials are alike (they are not independent draws).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A share and its bootstrap interval.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Interval {
    /// The share on all the data.
    pub value: f64,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

/// The share of `outcomes` that are true with its `level` (e.g. 0.95) percentile interval over
/// `resamples` cluster bootstrap draws, clusters given by `cluster` (one label per outcome).
pub fn cluster_interval(
    outcomes: &[bool],
    cluster: &[usize],
    resamples: usize,
    level: f64,
    seed: u64,
) -> Interval {
    let mut labels: Vec<usize> = cluster.to_vec();
    labels.sort_unstable();
    labels.dedup();
    // Per cluster: (successes, trials).
    let counts: Vec<(usize, usize)> = labels
        .iter()
        .map(|l| {
            outcomes
                .iter()
                .zip(cluster)
                .filter(|(_, c)| *c == l)
                .fold((0, 0), |(s, n), (o, _)| (s + usize::from(*o), n + 1))
        })
        .collect();
    let share = |(s, n): (usize, usize)| {
        if n == 0 {
            f64::NAN
        } else {
            s as f64 / n as f64
        }
    };
    let total = counts.iter().fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    let value = share(total);
    if counts.is_empty() || resamples == 0 {
        return Interval {
            value,
            lo: value,
            hi: value,
        };
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let draws = (0..resamples)
        .map(|_| {
            let mut sum = (0, 0);
            for _ in 0..counts.len() {
                let c = counts[rng.random_range(0..counts.len())];
                sum = (sum.0 + c.0, sum.1 + c.1);
            }
            share(sum)
        })
        .collect();
    percentile_interval(value, draws, level)
}

/// `value` with the `level` percentile interval of its bootstrap `draws`.
fn percentile_interval(value: f64, mut draws: Vec<f64>, level: f64) -> Interval {
    draws.sort_by(f64::total_cmp);
    let q = |p: f64| draws[((draws.len() - 1) as f64 * p).round() as usize];
    let tail = 0.5 * (1.0 - level);
    Interval {
        value,
        lo: q(tail),
        hi: q(1.0 - tail),
    }
}

/// A statistic of items and its `level` percentile interval over `resamples` bootstrap draws of
/// the items (with replacement, from a generator seeded by `seed`); `stat` receives the indices
/// of one draw (all items, in order, for the value itself).
pub fn statistic_interval(
    items: usize,
    resamples: usize,
    level: f64,
    seed: u64,
    stat: impl Fn(&[usize]) -> f64,
) -> Interval {
    let all: Vec<usize> = (0..items).collect();
    let value = stat(&all);
    if items == 0 || resamples == 0 {
        return Interval {
            value,
            lo: value,
            hi: value,
        };
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let draws = (0..resamples)
        .map(|_| {
            let pick: Vec<usize> = (0..items).map(|_| rng.random_range(0..items)).collect();
            stat(&pick)
        })
        .collect();
    percentile_interval(value, draws, level)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_clusters_give_a_point_and_mixed_ones_an_interval() {
        let outcomes = [true, false, true, false];
        let same = cluster_interval(&outcomes, &[0, 0, 1, 1], 500, 0.95, 1);
        assert_eq!((same.value, same.lo, same.hi), (0.5, 0.5, 0.5));
        let split = cluster_interval(&outcomes, &[0, 1, 0, 1], 500, 0.95, 1);
        assert_eq!(split.value, 0.5);
        assert_eq!((split.lo, split.hi), (0.0, 1.0));
        assert_eq!(
            split,
            cluster_interval(&outcomes, &[0, 1, 0, 1], 500, 0.95, 1)
        );
    }

    #[test]
    fn a_statistic_of_independent_items_agrees_with_the_share_interval() {
        let outcomes: Vec<bool> = (0..400).map(|i| i % 10 < 3).collect();
        let cluster: Vec<usize> = (0..400).collect();
        let share =
            |ix: &[usize]| ix.iter().filter(|i| outcomes[**i]).count() as f64 / ix.len() as f64;
        let a = statistic_interval(400, 2000, 0.95, 7, share);
        let b = cluster_interval(&outcomes, &cluster, 2000, 0.95, 7);
        assert_eq!(a.value, b.value);
        assert!(
            (a.lo - b.lo).abs() < 0.02 && (a.hi - b.hi).abs() < 0.02,
            "{a:?} {b:?}"
        );
    }

    #[test]
    fn the_interval_of_independent_trials_matches_the_binomial_width() {
        // 400 clusters of one trial at p = 0.3: the 95 % half-width is 1.96 sqrt(p q / n) = 0.045.
        let outcomes: Vec<bool> = (0..400).map(|i| i % 10 < 3).collect();
        let cluster: Vec<usize> = (0..400).collect();
        let iv = cluster_interval(&outcomes, &cluster, 2000, 0.95, 7);
        let half = 0.5 * (iv.hi - iv.lo);
        assert!((half - 0.045).abs() < 0.008, "half-width {half}");
        assert!(iv.lo < 0.3 && iv.hi > 0.3);
    }
}
