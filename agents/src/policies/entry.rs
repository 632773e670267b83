//! What an observation-only policy is to the registry: a name, the tasks it drives, one line on
//! what it does, and how it is built for an env.
//!
//! Contract: a [`PolicyEntry`] is declared where its policy lives (the baselines in this folder,
//! each algorithm's in its own folder, listed by [`crate::algos::ALGOS`]); its builder gets the
//! env and the run folder of `--policy-run`, and a policy that loads what it learned from a run
//! says how to make one when none is given ([`run_needed`]).

use std::path::Path;

use hrigym_sim::env::Env;
use hrigym_sim::policy::Policy;

use crate::error::Error;

/// Builds a policy for an env, from a run folder where it needs one.
pub type PolicyBuilder = fn(&Env, Option<&Path>) -> Result<Box<dyn Policy>, Error>;

/// One observation-only policy.
#[derive(Debug, Clone, Copy)]
pub struct PolicyEntry {
    /// Name.
    pub name: &'static str,
    /// Tasks it drives.
    pub tasks: &'static [&'static str],
    /// One line on what it does.
    pub summary: &'static str,
    /// How it is built.
    pub build: PolicyBuilder,
}

/// The run folder policy `policy` loads `what` from, or an error saying which command makes one
/// (`train` is the `hrigym train ...` command line).
pub fn run_needed<'a>(
    run: Option<&'a Path>,
    policy: &str,
    what: &str,
    train: &str,
) -> Result<&'a Path, Error> {
    run.ok_or_else(|| {
        Error::bad(
            "policy",
            format!(
                "'{policy}' loads its {what} from a run: pass --policy-run runs/NAME (made by `hrigym train {train}`)"
            ),
        )
    })
}
