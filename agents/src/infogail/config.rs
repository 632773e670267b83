//! Settings of an InfoGAIL run (`[learner]` of `hrigym train infogail`).
//!
//! Contract: every field is documented and defaulted (the thesis's values where it gives them,
//! `[infogail-thesis]` sections 4.4 and 5); [`InfoGailConfig::validate`] names the first field
//! out of range.

use std::path::PathBuf;

use crate::error::{Error, check_fields};
use crate::infogail::data::{DatasetId, FeatureSet};
use crate::infogail::nets::NetConfig;
use crate::rl::trust_region::TrustRegion;

/// The discriminator's loss.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DiscriminatorKind {
    /// Binary cross-entropy ([infogail-thesis]).
    Bce,
    /// Wasserstein critic with weight clipping (InfoGAIL's TORCS code).
    Wgan,
}

/// Settings of an InfoGAIL run ([infogail-thesis]'s tables 4.4-4.6 where it gives them).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InfoGailConfig {
    /// Folder of `hrigym data preprocess` (`--data`); a run needs one.
    pub data: Option<PathBuf>,
    /// Dataset A (S/M/L) or B (S/L) (`--dataset`).
    pub dataset: DatasetId,
    /// Features: all or aperture (`--features`).
    pub features: FeatureSet,
    /// Network sizes.
    pub nets: NetConfig,
    /// Discount ([infogail-thesis]: 0.997).
    pub gamma: f64,
    /// GAE lambda ([infogail-thesis]: 0.97).
    pub lambda: f64,
    /// TRPO's KL bound ([infogail-thesis]: 0.01).
    pub max_kl: f64,
    /// Conjugate-gradient iterations (InfoGAIL's code: 10).
    pub cg_iters: usize,
    /// Fisher damping (0.1).
    pub cg_damping: f64,
    /// Line-search shrink factor (InfoGAIL's code halves: 0.5).
    pub line_search_shrink: f64,
    /// Line-search tries (10).
    pub line_search_tries: usize,
    /// The generator's fixed Gaussian standard deviation, in data units ([infogail-thesis]: 0.008).
    pub action_std: f64,
    /// InfoGAIL episodes after BC ([infogail-thesis]: 10 000).
    pub episodes: usize,
    /// Generated pairs per episode ([infogail-thesis]: 2000).
    pub pairs_per_episode: usize,
    /// Generated pairs per episode held out to validate the target posterior ([infogail-thesis]'s
    /// "latent code sample": 400).
    pub code_sample: usize,
    /// Discriminator: bce or wgan.
    pub discriminator: DiscriminatorKind,
    /// Discriminator learning rate ([infogail-thesis]: 1e-4 BCE; InfoGAIL's WGAN critic: 5e-5).
    pub d_lr: f64,
    /// WGAN weight clip (0.01).
    pub wgan_clip: f64,
    /// Posterior learning rate ([infogail-thesis]: 1e-5).
    pub q_lr: f64,
    /// Value learning rate ([infogail-thesis]: 1e-4).
    pub v_lr: f64,
    /// Minibatch size of the discriminator, posterior and value updates.
    pub minibatch: usize,
    /// Discriminator passes per episode.
    pub d_epochs: usize,
    /// Posterior passes per episode.
    pub q_epochs: usize,
    /// Value passes per episode.
    pub v_epochs: usize,
    /// Target posterior mixing `qt <- polyak q + (1 - polyak) qt` ([infogail-thesis]: 0.5).
    pub polyak: f64,
    /// Weight of the posterior's term in the reward (1).
    pub info_weight: f64,
    /// Reward augmentation: a constant added to every step's reward (0: none).
    pub reward_bonus: f64,
    /// Behaviour-cloning folds ([infogail-thesis]: 10-fold cross-validation; 0: no BC).
    pub bc_folds: usize,
    /// Epochs per fold ([infogail-thesis]: 100).
    pub bc_epochs: usize,
    /// BC learning rate (Adam).
    pub bc_lr: f64,
    /// BC minibatch size.
    pub bc_batch: usize,
    /// Seed (set from the run's seed).
    pub seed: u64,
}

impl Default for InfoGailConfig {
    fn default() -> Self {
        Self {
            data: None,
            dataset: DatasetId::B,
            features: FeatureSet::All,
            nets: NetConfig::default(),
            gamma: 0.997,
            lambda: 0.97,
            max_kl: 0.01,
            cg_iters: 10,
            cg_damping: 0.1,
            line_search_shrink: 0.5,
            line_search_tries: 10,
            action_std: 0.008,
            episodes: 10_000,
            pairs_per_episode: 2000,
            code_sample: 400,
            discriminator: DiscriminatorKind::Bce,
            d_lr: 1e-4,
            wgan_clip: 0.01,
            q_lr: 1e-5,
            v_lr: 1e-4,
            minibatch: 250,
            d_epochs: 1,
            q_epochs: 1,
            v_epochs: 5,
            polyak: 0.5,
            info_weight: 1.0,
            reward_bonus: 0.0,
            bc_folds: 10,
            bc_epochs: 100,
            bc_lr: 1e-3,
            bc_batch: 128,
            seed: 0,
        }
    }
}

impl InfoGailConfig {
    /// Checks every field; the error names the first out of range.
    pub fn validate(&self) -> Result<(), Error> {
        let pos = |x: f64| x > 0.0 && x.is_finite();
        let checks = [
            ("gamma", (0.0..=1.0).contains(&self.gamma), "in 0..=1"),
            ("lambda", (0.0..=1.0).contains(&self.lambda), "in 0..=1"),
            ("max_kl", pos(self.max_kl), "a positive number"),
            ("cg_iters", self.cg_iters >= 1, "at least 1"),
            ("cg_damping", self.cg_damping >= 0.0, "at least 0"),
            (
                "line_search_shrink",
                self.line_search_shrink > 0.0 && self.line_search_shrink < 1.0,
                "in 0..1 (exclusive)",
            ),
            (
                "line_search_tries",
                self.line_search_tries >= 1,
                "at least 1",
            ),
            ("action_std", pos(self.action_std), "a positive number"),
            (
                "pairs_per_episode",
                self.pairs_per_episode > self.code_sample,
                "more than code_sample",
            ),
            ("d_lr", pos(self.d_lr), "a positive number"),
            ("q_lr", pos(self.q_lr), "a positive number"),
            ("v_lr", pos(self.v_lr), "a positive number"),
            ("wgan_clip", pos(self.wgan_clip), "a positive number"),
            ("minibatch", self.minibatch >= 1, "at least 1"),
            ("polyak", (0.0..=1.0).contains(&self.polyak), "in 0..=1"),
            ("bc_folds", self.bc_folds != 1, "0 (no BC) or at least 2"),
            ("bc_epochs", self.bc_epochs >= 1, "at least 1"),
            ("bc_lr", pos(self.bc_lr), "a positive number"),
            ("bc_batch", self.bc_batch >= 1, "at least 1"),
            (
                "nets.hidden",
                crate::error::width_ok(self.nets.hidden as i64),
                crate::error::WIDTH_RANGE,
            ),
            (
                "nets.layers",
                crate::error::depth_ok(self.nets.layers as i64),
                crate::error::DEPTH_RANGE,
            ),
        ];
        check_fields("learner.", &checks)
    }

    /// The TRPO step's settings.
    pub fn trust_region(&self) -> TrustRegion {
        TrustRegion {
            target_kl: self.max_kl,
            cg_max_steps: self.cg_iters,
            cg_damping: self.cg_damping,
            shrink: self.line_search_shrink,
            max_iter: self.line_search_tries,
        }
    }
}
