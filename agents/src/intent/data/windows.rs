//! The complete windows of the episodes: `window` received estimates and the next `lookahead`.

use crate::intent::data::episode::IntentEpisode;

/// Complete windows of one episode: for each row `k` with `window - 1 <= k` and
/// `k + lookahead < rows`, the received estimate of rows `k - window + 1 ..= k` and of rows
/// `k + 1 ..= k + lookahead`.
pub fn window_ends(ep: &IntentEpisode, window: usize, lookahead: usize) -> std::ops::Range<usize> {
    let n = ep.estimate.len();
    if n < window + lookahead {
        return 0..0;
    }
    window - 1..n - lookahead
}

/// Complete windows of some episodes, flattened ([`window_ends`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Windows {
    /// `n * window` inputs, oldest first.
    pub inputs: Vec<f64>,
    /// `n * lookahead` targets.
    pub targets: Vec<f64>,
    /// The newest packet's age at each window's end (s).
    pub age: Vec<f64>,
    /// Windows.
    pub n: usize,
    /// Samples per window.
    pub window: usize,
    /// Targets per window.
    pub lookahead: usize,
}

/// Every complete window of `episodes`.
pub fn windows(episodes: &[&IntentEpisode], window: usize, lookahead: usize) -> Windows {
    let mut w = Windows {
        window,
        lookahead,
        ..Default::default()
    };
    for ep in episodes {
        for k in window_ends(ep, window, lookahead) {
            w.inputs.extend_from_slice(&ep.estimate[k + 1 - window..=k]);
            w.targets
                .extend_from_slice(&ep.estimate[k + 1..=k + lookahead]);
            w.age.push(ep.age[k]);
            w.n += 1;
        }
    }
    w
}
