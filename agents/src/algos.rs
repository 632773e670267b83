//! The one table of algorithms: what `hrigym train` trains, what loads a run's policy, what its
//! `--help` lists.
//!
//! Contract: [`ALGOS`] lists each algorithm once: its name, one line on what it learns and from
//! which source, what it produces, the observation-only policies it provides (the policy
//! registry, [`crate::drivers`], lists them), how `--policy RUN` loads a run's policy,
//! and (with `torch`) how it trains. This is the only module that imports every algorithm
//! folder; the command line, the policy registry, the predictor line-up and the Python package
//! read it. Adding a learner is one entry here (`docs/guides/add-a-learner.md`). Sources are
//! cited by key (`docs/references.md`).

use std::path::Path;

use hrigym_sim::env::Env;
use hrigym_sim::policy::Policy;

use crate::error::Error;
#[cfg(feature = "torch")]
use crate::eval::source::PredictorSource;
use crate::policies::entry::PolicyEntry;
use crate::run::folder::run_algo_name;
#[cfg(feature = "torch")]
use crate::run::train::{RunOutcome, TrainOptions, train};

/// What a run's product is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Product {
    /// A predictor (`eval-predictors --checkpoint`).
    Predictor,
    /// A policy (`eval-controllers --policy`, `render --policy`).
    Policy,
}

/// Builds the policy a run folder trained, for an env.
pub type PolicyLoader = fn(&Path, &Env) -> Result<Box<dyn Policy>, Error>;

#[cfg(feature = "torch")]
/// Trains an algorithm through a run folder ([`crate::run::train::train`]).
pub type TrainFn = fn(&TrainOptions) -> Result<RunOutcome, Error>;

/// One algorithm `hrigym train` knows.
#[derive(Debug, Clone, Copy)]
pub struct Algo {
    /// Name.
    pub name: &'static str,
    /// One line on what it learns and from which source.
    pub summary: &'static str,
    /// What it produces.
    pub product: Product,
    /// The named observation-only policies it provides (`--controller NAME --policy-run RUN`).
    pub policies: &'static [PolicyEntry],
    /// How `--policy RUN` loads its policy (algorithms that produce policies).
    pub load_policy: Option<PolicyLoader>,
    /// `--dataset` names one of the source's datasets (`A`, `B`) and `--data` the folder, where
    /// for the other learners both name the folder.
    pub dataset_is_name: bool,
    /// Trains it.
    #[cfg(feature = "torch")]
    pub train: TrainFn,
    /// Its part in `eval-predictors` (algorithms that predict goals).
    #[cfg(feature = "torch")]
    pub predictors: Option<PredictorSource>,
}

/// Every algorithm.
pub const ALGOS: &[Algo] = &[
    Algo {
        name: crate::phase_ann::ALGO,
        summary: "ANN phase detector [target-pred]: homing-phase classifier on reach or walk data",
        product: Product::Predictor,
        policies: &[],
        load_policy: None,
        dataset_is_name: false,
        #[cfg(feature = "torch")]
        train: train::<crate::phase_ann::learner::PhaseAnnLearner>,
        #[cfg(feature = "torch")]
        predictors: Some(crate::phase_ann::source::SOURCE),
    },
    Algo {
        name: crate::bip::learner::ALGO,
        summary: "phase-based Bayesian interaction primitives (Campbell and Ben Amor's BIP / eBIP; not [target-pred]'s feature-based FBIP) from oracle handovers: the bip and ebip policies",
        product: Product::Policy,
        policies: crate::bip::policy::POLICIES,
        load_policy: Some(|dir, env| {
            crate::bip::policy::load(dir, env, crate::bip::policy::Variant::Ekf)
        }),
        dataset_is_name: false,
        #[cfg(feature = "torch")]
        train: train::<crate::bip::learner::BipLearner>,
        #[cfg(feature = "torch")]
        predictors: Some(crate::bip::predictor::SOURCE),
    },
    Algo {
        name: crate::intent::ALGO,
        summary: "telemanipulation intent lookahead [glove-telemanip]: attention or LSTM predictor of the next m intent samples; the predictive-attention and predictive-lstm policies",
        product: Product::Policy,
        policies: crate::intent::policy::POLICIES,
        load_policy: Some(|dir, env| crate::intent::policy::load(dir, env, None)),
        dataset_is_name: false,
        #[cfg(feature = "torch")]
        train: train::<crate::intent::learner::IntentLearner>,
        #[cfg(feature = "torch")]
        predictors: None,
    },
    Algo {
        name: crate::rl::PPO,
        summary: crate::rl::PPO_SUMMARY,
        product: Product::Policy,
        policies: crate::rl::policy::POLICIES_PPO,
        load_policy: Some(|dir, env| crate::rl::policy::load(dir, env, crate::rl::PPO)),
        dataset_is_name: false,
        #[cfg(feature = "torch")]
        train: train::<crate::rl::learner::PpoLearner>,
        #[cfg(feature = "torch")]
        predictors: None,
    },
    Algo {
        name: crate::rl::TRPO,
        summary: crate::rl::TRPO_SUMMARY,
        product: Product::Policy,
        policies: crate::rl::policy::POLICIES_TRPO,
        load_policy: Some(|dir, env| crate::rl::policy::load(dir, env, crate::rl::TRPO)),
        dataset_is_name: false,
        #[cfg(feature = "torch")]
        train: train::<crate::rl::learner::TrpoLearner>,
        #[cfg(feature = "torch")]
        predictors: None,
    },
    Algo {
        name: crate::imitation::BC,
        summary: "behaviour cloning of the privileged oracle: an observation-only MLP student fit to the teacher's actions on its own demonstrations",
        product: Product::Policy,
        policies: crate::imitation::policy::POLICIES_BC,
        load_policy: Some(|dir, env| {
            crate::imitation::policy::load(dir, env, crate::imitation::BC)
        }),
        dataset_is_name: false,
        #[cfg(feature = "torch")]
        train: train::<crate::imitation::learner::BcLearner>,
        #[cfg(feature = "torch")]
        predictors: None,
    },
    Algo {
        name: crate::imitation::DAGGER,
        summary: "DAgger (Ross, Gordon and Bagnell 2011): the observation-only student acts (a decaying mixture with the privileged oracle), the oracle labels every visited state, the student retrains on the aggregate",
        product: Product::Policy,
        policies: crate::imitation::policy::POLICIES_DAGGER,
        load_policy: Some(|dir, env| {
            crate::imitation::policy::load(dir, env, crate::imitation::DAGGER)
        }),
        dataset_is_name: false,
        #[cfg(feature = "torch")]
        train: train::<crate::imitation::learner::DaggerLearner>,
        #[cfg(feature = "torch")]
        predictors: None,
    },
    Algo {
        name: crate::infogail::ALGO,
        summary: "InfoGAIL with TRPO [infogail-thesis] on the preprocessed grasp study: a generator of reaches per object size and a posterior that recovers the size; eval-infogail scores it",
        product: Product::Predictor,
        policies: &[],
        load_policy: None,
        dataset_is_name: true,
        #[cfg(feature = "torch")]
        train: train::<crate::infogail::learner::InfoGailLearner>,
        #[cfg(feature = "torch")]
        predictors: None,
    },
    Algo {
        name: crate::irl::SMEIRL,
        summary: "SMEIRL [target-pred]: a linear reward from sampled trajectories on a 3-D grid of the reach workspace; goal inference and forecasts for eval-predictors",
        product: Product::Predictor,
        policies: &[],
        load_policy: None,
        dataset_is_name: false,
        #[cfg(feature = "torch")]
        train: train::<crate::irl::smeirl_run::SmeirlLearner>,
        #[cfg(feature = "torch")]
        predictors: Some(crate::irl::source::SMEIRL_SOURCE),
    },
    Algo {
        name: crate::irl::MEDIRL,
        summary: "MEDIRL [target-pred]: a reward network on a 3-D grid of the reach workspace from the training participants' reaches; goal inference (uniform or gaze prior) and forecasts for eval-predictors",
        product: Product::Predictor,
        policies: &[],
        load_policy: None,
        dataset_is_name: false,
        #[cfg(feature = "torch")]
        train: train::<crate::irl::medirl_run::MedirlLearner>,
        #[cfg(feature = "torch")]
        predictors: Some(crate::irl::source::MEDIRL_SOURCE),
    },
];

/// A predictor fitted in closed form inside `eval-predictors` on the training participants,
/// with no training run.
#[derive(Debug, Clone, Copy)]
pub struct Fitted {
    /// Name (its docs page is `docs/algorithms/NAME.md`).
    pub name: &'static str,
    /// One line on what it is.
    pub summary: &'static str,
    /// Its part in the line-up.
    #[cfg(feature = "torch")]
    pub predictors: PredictorSource,
}

/// Every fitted predictor.
pub const FITTED: &[Fitted] = &[Fitted {
    name: "fbip",
    summary: "FBIP [target-pred]: feature-based Bayesian interaction primitives (Gaussian bases of time, an EKF over their weights conditioned on distance, velocity, acceleration and jerk), fitted by eval-predictors on the training participants (no training run); the fbip-goals and fbip-distance variants",
    #[cfg(feature = "torch")]
    predictors: crate::fbip::predictor::SOURCE,
}];

/// The names of [`ALGOS`], in table order.
pub fn names() -> Vec<&'static str> {
    ALGOS.iter().map(|a| a.name).collect()
}

/// The algorithm called `name`, or an error listing the valid ones.
pub fn algo(name: &str) -> Result<&'static Algo, Error> {
    if let Some(why) = renamed(name) {
        return Err(Error::bad("algorithm", why));
    }
    ALGOS.iter().find(|a| a.name == name).ok_or_else(|| {
        Error::bad(
            "algorithm",
            format!("unknown algorithm '{name}'; valid: {}", names().join(", ")),
        )
    })
}

/// Names that were renamed: (old, new, why), so an old name is refused with a message naming
/// the new one rather than as unknown.
pub const RENAMED: &[(&str, &str, &str)] = &[(
    "fbip",
    "bip",
    "the phase-based filters are `bip` and `ebip` (Campbell and Ben Amor's BIP); `fbip` is now [target-pred]'s feature-based FBIP, a reach and walk predictor that eval-predictors fits on the training participants (no training run, no policy)",
)];

/// The refusal of a renamed algorithm, policy or predictor `name`, if it is one.
pub fn renamed(name: &str) -> Option<String> {
    RENAMED
        .iter()
        .find(|(old, _, _)| *old == name)
        .map(|(old, new, why)| format!("'{old}' was renamed '{new}': {why}"))
}

/// The algorithm of run folder `dir` (its `config.toml`'s `algo`).
pub fn run_algo(dir: &Path) -> Result<&'static Algo, Error> {
    algo(&run_algo_name(dir)?)
}

#[cfg(feature = "torch")]
/// Trains algorithm `name` through a run folder; see [`crate::run::train::train`]. A resumed
/// folder whose algorithm this build does not know is an error that lists the ones it does.
pub fn train_algo(name: &str, opts: &TrainOptions) -> Result<RunOutcome, Error> {
    let algo = algo(name)?;
    if let Some(dir) = &opts.resume
        && dir.join("config.toml").is_file()
    {
        run_algo(dir)?;
    }
    (algo.train)(opts)
}
