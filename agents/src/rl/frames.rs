//! A policy input of the last few observations: frame stacking for partially observed tasks.
//!
//! Contract: a [`FrameStack`] of `history` frames keeps the newest `history` observations of an
//! episode; its input is those observations normalised one by one with the same statistics and
//! laid back to back, newest first, and while an episode has fewer (its first steps) the oldest
//! one it has stands in for the missing ones. `history = 1` is the observation alone. A robot's
//! observation holds positions, not their rates; the frames before it give the student what a
//! filter would estimate (the human hand's velocity), which the teacher reads from the ground
//! truth. Training ([`crate::imitation`], [`crate::rl::learner`]) and deployment
//! ([`crate::rl::policy`]) build the input with this one rule. With a privileged tail
//! ([`FrameStack::with_tail`]: an asymmetric critic's input) each frame contributes its first
//! `seen` values (the robot's observation) and the newest frame's remaining values (the
//! ground truth) come last, `[seen_t, seen_t-1, ..., priv_t]`: the policy reads the prefix,
//! which is the input the same stack without a tail gives on a robot's observation.
//!
//! [`Encoding::Differences`] lays the same frames out as the newest observation and its
//! differences from each older one, `[o_t, o_t - o_t-1, ..., o_t - o_t-h+1]`, normalised as one
//! vector with statistics of that whole input ([`FrameStack::stats_len`]). Stacked frames share
//! the observation's statistics, so a hand moving a few millimetres a step differs between
//! frames by a small fraction of a standard deviation; as differences, with their own statistics,
//! the motion is of order one in the input. With a privileged tail the differences are those of
//! each frame's first `seen` values and the newest frame's tail follows them, so again the
//! policy's prefix is the input the same stack without a tail gives.

use std::collections::VecDeque;

use super::normalize::RunningMeanStd;

/// How a [`FrameStack`] lays its frames out in the input (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Encoding {
    /// Every frame normalised with the observation's statistics, newest first.
    #[default]
    Stack,
    /// The newest frame, then its differences from each older frame, normalised with
    /// statistics of that whole input.
    Differences,
}

impl Encoding {
    /// The config's name of the encoding (`learner.frames`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Stack => "stack",
            Self::Differences => "differences",
        }
    }
}

/// The newest observations of an episode.
#[derive(Debug, Clone, Default)]
pub struct FrameStack {
    history: usize,
    /// Values of each frame that every frame contributes (none: all of them).
    seen: Option<usize>,
    encoding: Encoding,
    frames: VecDeque<Vec<f64>>,
}

/// Appends the [`Encoding::Differences`] input of `frames` (newest first) before
/// normalisation: the newest, then the newest minus each older one.
pub fn differences_into<'a>(mut frames: impl Iterator<Item = &'a [f64]>, out: &mut Vec<f64>) {
    let Some(newest) = frames.next() else {
        return;
    };
    out.extend_from_slice(newest);
    for f in frames {
        out.extend(newest.iter().zip(f).map(|(a, b)| a - b));
    }
}

impl FrameStack {
    /// Keeps `history` frames (at least 1).
    pub fn new(history: usize) -> Self {
        Self::with_encoding(history, Encoding::Stack)
    }

    /// Keeps `history` frames (at least 1) laid out by `encoding`.
    pub fn with_encoding(history: usize, encoding: Encoding) -> Self {
        Self {
            history: history.max(1),
            seen: None,
            encoding,
            frames: VecDeque::new(),
        }
    }

    /// Keeps `history` frames of which the input holds the first `seen` values each, then the
    /// newest frame's values after them (see the module docs).
    pub fn with_tail(history: usize, seen: usize) -> Self {
        Self::with_tail_encoding(history, seen, Encoding::Stack)
    }

    /// [`FrameStack::with_tail`] with the seen values laid out by `encoding`.
    pub fn with_tail_encoding(history: usize, seen: usize, encoding: Encoding) -> Self {
        Self {
            seen: Some(seen),
            ..Self::with_encoding(history, encoding)
        }
    }

    /// The input's length for frames of `obs` values.
    pub fn input_len(&self, obs: usize) -> usize {
        let seen = self.seen.map_or(obs, |s| s.min(obs));
        self.history * seen + (obs - seen)
    }

    /// Frames per input.
    pub fn history(&self) -> usize {
        self.history
    }

    /// How the frames are laid out.
    pub fn encoding(&self) -> Encoding {
        self.encoding
    }

    /// The length of the statistics that normalise the input for frames of `obs` values: the
    /// observation's (stacked frames) or the whole input's (differences).
    pub fn stats_len(&self, obs: usize) -> usize {
        match self.encoding {
            Encoding::Stack => obs,
            Encoding::Differences => self.input_len(obs),
        }
    }

    /// A new episode starts: forgets every frame.
    pub fn clear(&mut self) {
        self.frames.clear();
    }

    /// Takes in the episode's newest observation.
    pub fn push(&mut self, obs: &[f64]) {
        if self.frames.len() == self.history {
            self.frames.pop_back();
        }
        self.frames.push_front(obs.to_vec());
    }

    /// Frame `k` back (0: the newest), the oldest held where the episode has fewer; none before
    /// the first push.
    pub fn frame(&self, k: usize) -> Option<&[f64]> {
        let last = self.frames.len().checked_sub(1)?;
        Some(&self.frames[k.min(last)])
    }

    /// Appends the input (every frame normalised with `stats` and clipped to `clip`, newest
    /// first, then the newest frame's tail where there is one) to `out`; nothing before the
    /// first push.
    pub fn input_into(&self, stats: &RunningMeanStd, clip: f64, out: &mut Vec<f32>) {
        let Some(newest) = self.frame(0) else {
            return;
        };
        if self.encoding == Encoding::Differences {
            let mut raw = Vec::with_capacity(self.history * newest.len());
            self.raw_into(&mut raw);
            stats.normalize_into(&raw, clip, out);
            return;
        }
        let seen = self.seen.map_or(newest.len(), |s| s.min(newest.len()));
        for k in 0..self.history {
            if let Some(f) = self.frame(k) {
                stats.normalize_part_into(&f[..seen], 0, clip, out);
            }
        }
        stats.normalize_part_into(&newest[seen..], seen, clip, out);
    }

    /// Appends the [`Encoding::Differences`] input before normalisation (the seen values'
    /// differences, then the newest frame's tail; nothing before the first push).
    pub fn raw_into(&self, out: &mut Vec<f64>) {
        let Some(newest) = self.frame(0) else {
            return;
        };
        let seen = self.seen.map_or(newest.len(), |s| s.min(newest.len()));
        differences_into(
            (0..self.history).filter_map(|k| self.frame(k).map(|f| &f[..seen])),
            out,
        );
        out.extend_from_slice(&newest[seen..]);
    }
}

/// For each row of a dataset whose rows carry (episode, step) and come in step order within an
/// episode, the row `k` steps back in the same episode, or the episode's first row where it has
/// fewer: `back[i][k]` for `k` in `0..history` (`back[i][0] == i`).
pub fn rows_back(episode: &[(u32, u64)], step: &[u32], history: usize) -> Vec<Vec<usize>> {
    let mut at: std::collections::HashMap<((u32, u64), u32), usize> = Default::default();
    let mut out = Vec::with_capacity(step.len());
    for (i, (e, s)) in episode.iter().zip(step).enumerate() {
        at.insert((*e, *s), i);
        let mut row = Vec::with_capacity(history);
        let mut last = i;
        for k in 0..history.max(1) as u32 {
            if let Some(j) = s.checked_sub(k).and_then(|t| at.get(&(*e, t))) {
                last = *j;
            }
            row.push(last);
        }
        out.push(row);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_input_is_newest_first_and_the_first_frame_fills_in() {
        let stats = RunningMeanStd::new(1);
        let mut f = FrameStack::new(3);
        let mut x = Vec::new();
        f.input_into(&stats, 10.0, &mut x);
        assert!(x.is_empty());
        f.push(&[1.0]);
        f.input_into(&stats, 10.0, &mut x);
        assert_eq!(x, [1.0, 1.0, 1.0]);
        for v in [2.0, 3.0, 4.0] {
            f.push(&[v]);
        }
        x.clear();
        f.input_into(&stats, 10.0, &mut x);
        assert_eq!(x, [4.0, 3.0, 2.0]);
        f.clear();
        f.push(&[7.0]);
        x.clear();
        f.input_into(&stats, 10.0, &mut x);
        assert_eq!(x, [7.0, 7.0, 7.0]);
    }

    #[test]
    fn a_tail_comes_once_after_the_frames_and_the_prefix_is_the_plain_input() {
        let mut stats = RunningMeanStd::new(3);
        stats.mean = vec![1.0, 0.0, 10.0];
        let mut tail = FrameStack::with_tail(2, 2);
        let mut plain = FrameStack::new(2);
        for o in [[1.0, 2.0, 30.0], [3.0, 4.0, 50.0]] {
            tail.push(&o);
            plain.push(&o[..2]);
        }
        let (mut x, mut y) = (Vec::new(), Vec::new());
        tail.input_into(&stats, 100.0, &mut x);
        plain.input_into(&stats, 100.0, &mut y);
        assert_eq!(x.len(), tail.input_len(3));
        // Newest seen part, the one before, then the newest tail (normalised with its own mean).
        assert_eq!(x, [2.0, 4.0, 0.0, 2.0, 40.0]);
        assert_eq!(x[..4], y[..]);
    }

    #[test]
    fn differences_are_the_newest_frame_then_its_motion_with_statistics_of_their_own() {
        let mut f = FrameStack::with_encoding(3, Encoding::Differences);
        assert_eq!(f.input_len(2), 6);
        assert_eq!(f.stats_len(2), 6);
        assert_eq!(FrameStack::new(3).stats_len(2), 2);
        let mut stats = RunningMeanStd::new(6);
        stats.mean = vec![10.0, 0.0, 0.0, 0.0, 1.0, 0.0];
        let mut x = Vec::new();
        f.input_into(&stats, 100.0, &mut x);
        assert!(x.is_empty());
        // One frame: it fills the older ones in, so the motion is zero.
        f.push(&[12.0, 5.0]);
        f.input_into(&stats, 100.0, &mut x);
        assert_eq!(x, [2.0, 5.0, 0.0, 0.0, -1.0, 0.0]);
        f.push(&[13.0, 4.0]);
        f.push(&[15.0, 1.0]);
        let mut raw = Vec::new();
        f.raw_into(&mut raw);
        assert_eq!(raw, [15.0, 1.0, 2.0, -3.0, 3.0, -4.0]);
        x.clear();
        f.input_into(&stats, 100.0, &mut x);
        assert_eq!(x, [5.0, 1.0, 2.0, -3.0, 2.0, -4.0]);
        // Each entry is clipped like a stacked input's.
        x.clear();
        f.input_into(&stats, 2.5, &mut x);
        assert_eq!(x, [2.5, 1.0, 2.0, -2.5, 2.0, -2.5]);
    }

    #[test]
    fn differences_with_a_tail_move_the_seen_values_and_keep_the_newest_tail() {
        let mut tail = FrameStack::with_tail_encoding(2, 2, Encoding::Differences);
        let mut plain = FrameStack::with_encoding(2, Encoding::Differences);
        assert_eq!(tail.stats_len(3), 5);
        let mut stats = RunningMeanStd::new(5);
        stats.mean[4] = 10.0;
        for o in [[1.0, 2.0, 30.0], [3.0, 5.0, 50.0]] {
            tail.push(&o);
            plain.push(&o[..2]);
        }
        let mut raw = Vec::new();
        tail.raw_into(&mut raw);
        assert_eq!(raw, [3.0, 5.0, 2.0, 3.0, 50.0]);
        let (mut x, mut y) = (Vec::new(), Vec::new());
        tail.input_into(&stats, 100.0, &mut x);
        plain.input_into(&RunningMeanStd::new(4), 100.0, &mut y);
        assert_eq!(x, [3.0, 5.0, 2.0, 3.0, 40.0]);
        assert_eq!(x[..4], y[..]);
    }

    #[test]
    fn an_encoding_is_named_as_its_config_spells_it() {
        for e in [Encoding::Stack, Encoding::Differences] {
            assert_eq!(serde_json::to_value(e).unwrap(), e.name());
        }
    }

    #[test]
    fn rows_back_follow_each_episode_as_the_stack_would() {
        // Two episodes interleaved: A at rows 0, 2, 3; B at rows 1, 4.
        let ep = [(1, 10), (1, 11), (1, 10), (1, 10), (1, 11)];
        let step = [0, 0, 1, 2, 1];
        let back = rows_back(&ep, &step, 3);
        assert_eq!(back[0], [0, 0, 0]);
        assert_eq!(back[3], [3, 2, 0]);
        assert_eq!(back[4], [4, 1, 1]);
    }
}
