//! Aggregating episodes: a HandoverSim-style summary per controller, and its breakdown by cube
//! size and by handover location.
//!
//! Contract: [`summarise`] turns episode metrics into shares (success, each failure class) and
//! means (execution time over successes, minimum human distance, jerk, telemanipulation means)
//! and the median closest approach of the cube to the receiver's grip (handover);
//! [`breakdown`] groups the same shares by the episode's cube and goal. Empty groups are left
//! out; a mean over no episodes is NaN.

use crate::task::{EpisodeMetrics, Failure, TeleMetrics};

/// Outcome shares of a set of episodes.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Outcomes {
    /// Episodes.
    pub episodes: usize,
    /// Share of successes.
    pub success_rate: f64,
    /// Mean time to success over successes (s).
    pub mean_execution_time: f64,
    /// Share of human-contact failures.
    pub contact: f64,
    /// Share of drops.
    pub drop: f64,
    /// Share of timeouts.
    pub timeout: f64,
    /// Share of divergences.
    pub diverged: f64,
}

/// Aggregated metrics of one controller.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Summary {
    /// Controller name.
    pub controller: String,
    /// Outcome shares.
    #[serde(flatten)]
    pub outcomes: Outcomes,
    /// Mean minimum human-robot distance (m).
    pub min_human_distance: f64,
    /// Mean palm (handover) or fingertip (telemanip) jerk (m^2/s^6).
    pub jerk: f64,
    /// Median over episodes of the closest the cube came to the receiver's grip (m; handover
    /// tasks).
    pub median_closest_handover: Option<f64>,
    /// Telemanipulation means over episodes (none for handover).
    pub telemanip: Option<TeleSummary>,
}

/// Telemanipulation means over episodes.
#[derive(Debug, Clone, serde::Serialize)]
pub struct TeleSummary {
    /// Mean angle MSE (rad^2).
    pub angle_mse: f64,
    /// Root of the mean angle MSE (degrees).
    pub angle_rmse_deg: f64,
    /// Mean lag (s).
    pub lag: f64,
    /// Mean share of packets lost.
    pub packet_loss: f64,
    /// Mean delay of the packets used (s).
    pub mean_delay: f64,
    /// Mean grip losses per episode.
    pub grip_losses: f64,
}

/// Outcome shares of one group of episodes.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Group {
    /// The group's key (cube or goal index).
    pub key: usize,
    /// Outcome shares.
    #[serde(flatten)]
    pub outcomes: Outcomes,
}

/// Outcomes by cube and by handover location.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Breakdown {
    /// Controller name.
    pub controller: String,
    /// By cube index (0 small, 1 medium, 2 large).
    pub by_cube: Vec<Group>,
    /// By handover location index.
    pub by_goal: Vec<Group>,
}

fn outcomes(ms: &[&EpisodeMetrics]) -> Outcomes {
    let n = ms.len().max(1) as f64;
    let share = |f: Failure| ms.iter().filter(|m| m.failure == Some(f)).count() as f64 / n;
    let times: Vec<f64> = ms.iter().filter_map(|m| m.execution_time).collect();
    Outcomes {
        episodes: ms.len(),
        success_rate: ms.iter().filter(|m| m.success).count() as f64 / n,
        mean_execution_time: if times.is_empty() {
            f64::NAN
        } else {
            times.iter().sum::<f64>() / times.len() as f64
        },
        contact: share(Failure::HumanContact),
        drop: share(Failure::Drop),
        timeout: share(Failure::Timeout),
        diverged: share(Failure::Diverged),
    }
}

/// Aggregates episode metrics; see the module docs.
pub fn summarise(controller: &str, ms: &[EpisodeMetrics]) -> Summary {
    let n = ms.len().max(1) as f64;
    let refs: Vec<&EpisodeMetrics> = ms.iter().collect();
    Summary {
        controller: controller.to_string(),
        outcomes: outcomes(&refs),
        min_human_distance: ms.iter().map(|m| m.min_human_distance).sum::<f64>() / n,
        jerk: ms.iter().map(|m| m.jerk).sum::<f64>() / n,
        median_closest_handover: median(ms.iter().filter_map(|m| m.closest_handover).collect()),
        telemanip: tele_summary(ms),
    }
}

/// The median of `v` (the mean of the two middle values of an even count); none when empty.
pub fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(0.5 * (v[(v.len() - 1) / 2] + v[v.len() / 2]))
}

fn tele_summary(ms: &[EpisodeMetrics]) -> Option<TeleSummary> {
    let t: Vec<_> = ms.iter().filter_map(|m| m.telemanip).collect();
    if t.is_empty() {
        return None;
    }
    let n = t.len() as f64;
    let mean = |f: &dyn Fn(&TeleMetrics) -> f64| t.iter().map(f).sum::<f64>() / n;
    let angle_mse = mean(&|m| m.angle_mse);
    Some(TeleSummary {
        angle_mse,
        angle_rmse_deg: angle_mse.sqrt().to_degrees(),
        lag: mean(&|m| m.lag),
        packet_loss: mean(&|m| m.packet_loss),
        mean_delay: mean(&|m| m.mean_delay),
        grip_losses: mean(&|m| m.grip_losses as f64),
    })
}

fn groups(ms: &[EpisodeMetrics], key: impl Fn(&EpisodeMetrics) -> Option<usize>) -> Vec<Group> {
    let keys: std::collections::BTreeSet<usize> = ms.iter().filter_map(&key).collect();
    keys.into_iter()
        .map(|k| {
            let g: Vec<&EpisodeMetrics> = ms.iter().filter(|m| key(m) == Some(k)).collect();
            Group {
                key: k,
                outcomes: outcomes(&g),
            }
        })
        .collect()
}

/// Outcomes of `ms` by cube and by goal; see the module docs.
pub fn breakdown(controller: &str, ms: &[EpisodeMetrics]) -> Breakdown {
    Breakdown {
        controller: controller.to_string(),
        by_cube: groups(ms, |m| m.cube),
        by_goal: groups(ms, |m| m.goal),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ep(success: bool, failure: Option<Failure>, cube: usize, t: f64) -> EpisodeMetrics {
        EpisodeMetrics {
            success,
            failure,
            execution_time: success.then_some(t),
            cube: Some(cube),
            goal: Some(1 - cube.min(1)),
            ..Default::default()
        }
    }

    #[test]
    fn shares_and_groups_by_hand() {
        let ms = [
            ep(true, None, 0, 2.0),
            ep(false, Some(Failure::Drop), 0, 0.0),
            ep(true, None, 2, 4.0),
            ep(false, Some(Failure::Timeout), 2, 0.0),
        ];
        let s = summarise("x", &ms).outcomes;
        assert_eq!((s.success_rate, s.drop, s.timeout), (0.5, 0.25, 0.25));
        assert_eq!(s.mean_execution_time, 3.0);
        let b = breakdown("x", &ms);
        assert_eq!(b.by_cube.len(), 2);
        assert_eq!((b.by_cube[0].key, b.by_cube[0].outcomes.drop), (0, 0.5));
        assert_eq!((b.by_cube[1].key, b.by_cube[1].outcomes.timeout), (2, 0.5));
        assert_eq!(b.by_cube[1].outcomes.mean_execution_time, 4.0);
        assert_eq!(b.by_goal.iter().map(|g| g.key).collect::<Vec<_>>(), [0, 1]);
        assert_eq!(summarise("x", &ms).median_closest_handover, None);
        let near: Vec<EpisodeMetrics> = [0.3, 0.01, 0.2, 0.05]
            .iter()
            .map(|c| EpisodeMetrics {
                closest_handover: Some(*c),
                ..Default::default()
            })
            .collect();
        let m = summarise("x", &near).median_closest_handover.unwrap();
        assert!((m - 0.125).abs() < 1e-15, "{m}");
        assert_eq!(median(vec![3.0, 1.0, 2.0]), Some(2.0));
    }
}
