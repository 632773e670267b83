//! The grasp MDP of [infogail-thesis], section 4.3.
//!
//! Contract: a state is a sliding window of `window` (5) consecutive frames of the features,
//! oldest first; the action at frame t is `f[t+1] - f[t]`; pairs exist for t = window-1 .. n-2. The
//! initial states are the states at 0, 20, 40, 60 and 80 % of each trajectory's pairs (index
//! floor(p * pairs)).

/// State-action pairs of one trajectory.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Pairs {
    /// Flattened states, `window * dims` per pair.
    pub states: Vec<f64>,
    /// Flattened actions, `dims` per pair.
    pub actions: Vec<f64>,
    /// Number of pairs.
    pub len: usize,
}

/// The fractions of a trajectory at which generation may start.
pub const START_FRACTIONS: [f64; 5] = [0.0, 0.2, 0.4, 0.6, 0.8];

/// State-action pairs of `features` (each row `dims` wide) with a window of `window` frames.
pub fn pairs(features: &[Vec<f64>], window: usize) -> Pairs {
    let n = features.len();
    let mut out = Pairs::default();
    if window == 0 || n < window + 1 {
        return out;
    }
    for t in window - 1..n - 1 {
        for f in &features[t + 1 - window..=t] {
            out.states.extend_from_slice(f);
        }
        out.actions
            .extend(features[t + 1].iter().zip(&features[t]).map(|(a, b)| a - b));
        out.len += 1;
    }
    out
}

/// Pair indices of the initial states.
pub fn start_indices(pairs: usize) -> Vec<usize> {
    if pairs == 0 {
        return Vec::new();
    }
    START_FRACTIONS
        .iter()
        .map(|p| ((p * pairs as f64).floor() as usize).min(pairs - 1))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_and_actions_by_hand() {
        let f: Vec<Vec<f64>> = (0..7).map(|i| vec![i as f64, (i * i) as f64]).collect();
        let p = pairs(&f, 5);
        assert_eq!(p.len, 2);
        assert_eq!(&p.states[..10], &[0., 0., 1., 1., 2., 4., 3., 9., 4., 16.]);
        assert_eq!(&p.actions, &[1., 9., 1., 11.]);
        assert_eq!(start_indices(10), vec![0, 2, 4, 6, 8]);
        assert_eq!(start_indices(2), vec![0, 0, 0, 1, 1]);
    }
}
