//! `hrigym train bip`: Bayesian interaction primitives learned from `oracle` handovers.
//!
//! Contract: one iteration runs one demonstration episode of the privileged `oracle` in a
//! non-privileged env of `task` ([`crate::bip::demos::collect`]; episode k uses seed
//! `first_seed + k - 1`) with the demonstrators drawn from population `population_seed`, so
//! the participants of an evaluation on the task's own population (seed 0 by default) are not
//! in the demonstrations. Metrics: `demo/success`, `demo/samples`, `demo/kept` (demonstrations
//! so far). An evaluation fits a primitive on all but the last `validation_share` of the kept
//! demonstrations and conditions an EKF on the first 0 % (the prior), 50 % and 80 % of each
//! held-out one's human samples: `val/palm_error_P` is the mean distance (m) between the
//! predicted and the demonstrated palm position at the movement's end, `val/handover_error_P`
//! the same for where the handover happens (h2r: the human's cube; r2h: the robot's palm),
//! `val/phase_error_P` the phase error; then the run's primitive is fitted on every kept demonstration. The checkpoint holds
//! the demonstrations (so a resume is exact) and the primitive fitted on them (mean, covariance,
//! phase-velocity prior, noise; checked against a refit when loaded); `plots/primitive.png` shows
//! each DoF's learned distribution (prior mean +- 2 sd over phase, with the demonstrations) and
//! `demonstrations.csv` each demonstration's seed, samples and duration.
//! `eval-controllers --policy RUN` runs `bip` on it; `--controller ebip --policy-run RUN`
//! runs the ensemble variant.

use std::path::Path;
use std::sync::Arc;

use hrigym_sim::env::{Env, EnvConfig, TaskConfig};
use hrigym_sim::handles::SceneHandles;
use hrigym_sim::policy::Driver;
use hrigym_sim::registry::make_controller;
use hrigym_sim::scene::load_model;
#[cfg(feature = "torch")]
use tch::Tensor;

#[cfg(feature = "torch")]
use crate::bip::demos::collect;
use crate::bip::dofs::{DofLayout, Side};
use crate::bip::{BasisConfig, Demo, FilterConfig, Primitive};
#[cfg(feature = "torch")]
use crate::bip::{BipEkf, PhaseFilter, Sample};
use crate::error::Error;
#[cfg(feature = "torch")]
use crate::run::{CliInputs, Learner, Metrics};

/// Settings of a BIP run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BipRunConfig {
    /// Handover task (`--task`): `handover-h2r` or `handover-r2h`.
    pub task: String,
    /// Demonstration episodes (`--episodes`), one per iteration (600: success stopped rising
    /// beyond it, `reports/2026-12-17-bip-handover.md`).
    pub episodes: usize,
    /// Seed of the first demonstration episode; unset: 100 000 + 10 000 x the run's seed.
    pub first_seed: Option<u64>,
    /// Seed of the demonstrators' participant population (evaluations use the task's own,
    /// 0 by default, so their participants are not in the demonstrations).
    pub population_seed: u64,
    /// Share of the demonstrations held out for the validation metrics.
    pub validation_share: f64,
    /// Basis functions of phase.
    pub basis: BasisConfig,
    /// The filters' settings.
    pub filter: FilterConfig,
}

impl Default for BipRunConfig {
    fn default() -> Self {
        Self {
            task: "handover-h2r".into(),
            episodes: 600,
            first_seed: None,
            population_seed: 1,
            validation_share: 0.1,
            basis: BasisConfig::default(),
            filter: FilterConfig::default(),
        }
    }
}

/// The BIP learner.
pub struct BipLearner {
    cfg: BipRunConfig,
    // The demonstration episodes' env and demonstrator (training only).
    #[cfg_attr(not(feature = "torch"), allow(dead_code))]
    env: Env,
    dofs: DofLayout,
    #[cfg_attr(not(feature = "torch"), allow(dead_code))]
    oracle: Driver,
    demos: Vec<(u64, Demo)>,
    prim: Option<Primitive>,
}

impl std::fmt::Debug for BipLearner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "BipLearner({}, {} demos)",
            self.cfg.task,
            self.demos.len()
        )
    }
}

fn bip(e: crate::bip::BipError) -> Error {
    Error::bad("learner", e.to_string())
}

/// A non-privileged env of `task` on the shipped scene with `population_seed`'s participants.
fn task_env(task: &str, population_seed: Option<u64>) -> Result<Env, Error> {
    let model = Arc::new(load_model(Path::new(hrigym_sim::DEFAULT_SCENE))?);
    let handles = Arc::new(SceneHandles::resolve(&model)?);
    if Side::of_task(task).is_none() {
        return Err(Error::bad(
            "learner.task",
            format!("'{task}': bip learns handover-h2r or handover-r2h"),
        ));
    }
    let mut cfg = TaskConfig::default_for(task)?;
    cfg.settings_mut().set_privileged(false);
    if let Some(s) = population_seed {
        let mut o = toml::Table::new();
        o.insert("population_seed".into(), toml::Value::Integer(s as i64));
        cfg = cfg.with_overrides(task, &o, "learner.population_seed")?;
    }
    Ok(Env::new(model, handles, task, cfg, EnvConfig::default())?)
}

impl BipLearner {
    /// A learner with no demonstrations yet, for `cfg` (checked).
    pub fn build(cfg: &BipRunConfig) -> Result<Self, Error> {
        cfg.basis.validate("learner.basis").map_err(bip)?;
        cfg.filter.validate("learner.filter").map_err(bip)?;
        if cfg.episodes < 3 {
            return Err(Error::bad(
                "learner.episodes",
                format!(
                    "{}: expected at least 3 demonstration episodes",
                    cfg.episodes
                ),
            ));
        }
        if !(0.0..0.9).contains(&cfg.validation_share) {
            return Err(Error::bad(
                "learner.validation_share",
                format!("{}: expected 0 <= share < 0.9", cfg.validation_share),
            ));
        }
        let env = task_env(&cfg.task, Some(cfg.population_seed))?;
        let dofs = DofLayout::new(&env)?;
        let oracle = Driver::Privileged(make_controller("oracle", env.task())?);
        Ok(Self {
            cfg: cfg.clone(),
            env,
            dofs,
            oracle,
            demos: Vec::new(),
            prim: None,
        })
    }

    /// Restores the state [`Learner::tensors`] and [`Learner::state`] saved, reading each
    /// tensor's values through `get` (libtorch's tensors or a [`RawCheckpoint`](crate::run::checkpoint::RawCheckpoint)'s).
    pub fn restore_values(
        &mut self,
        get: &dyn Fn(&str) -> Result<Vec<f64>, Error>,
        state: &serde_json::Value,
    ) -> Result<(), Error> {
        if state.get("dofs") != Some(&serde_json::json!(self.dofs.names())) {
            return Err(Error::bad(
                "checkpoint",
                format!(
                    "its DoFs {:?} are not {:?}",
                    state.get("dofs"),
                    self.dofs.names()
                ),
            ));
        }
        let nd = self.dofs.names().len();
        let values = get("demos.values")?;
        let times = get("demos.times")?;
        let lengths = get("demos.lengths")?;
        let seeds = get("demos.seeds")?;
        if lengths.iter().sum::<f64>() as usize != times.len() || values.len() != times.len() * nd {
            return Err(Error::bad(
                "checkpoint",
                "demonstration tensors disagree in size",
            ));
        }
        self.demos.clear();
        let mut at = 0;
        for (len, seed) in lengths.iter().zip(&seeds) {
            let len = *len as usize;
            self.demos.push((
                *seed as u64,
                Demo {
                    times: times[at..at + len].to_vec(),
                    values: (at..at + len)
                        .map(|i| values[i * nd..(i + 1) * nd].to_vec())
                        .collect(),
                },
            ));
            at += len;
        }
        self.prim = None;
        if state.get("fitted") == Some(&serde_json::json!(true)) {
            // The fit is deterministic: refit from the demonstrations and check that the saved
            // primitive (what the run folder shows a reader) is what they give.
            let p = self.fit(&self.demos)?;
            let saved = [
                ("primitive.mean", p.mean.as_slice().to_vec()),
                ("primitive.cov", p.cov.as_slice().to_vec()),
                ("primitive.velocity", p.velocity.to_vec()),
                ("primitive.noise", p.noise.clone()),
            ];
            for (name, want) in saved {
                if get(name)? != want {
                    return Err(Error::bad(
                        "checkpoint",
                        format!("'{name}' is not what its demonstrations give: was it edited?"),
                    ));
                }
            }
            self.prim = Some(p);
        }
        Ok(())
    }

    /// The learned primitive (after an evaluation).
    pub fn primitive(&self) -> Option<&Primitive> {
        self.prim.as_ref()
    }

    /// The kept demonstrations and their episode seeds.
    pub fn demonstrations(&self) -> &[(u64, Demo)] {
        &self.demos
    }

    fn fit(&self, demos: &[(u64, Demo)]) -> Result<Primitive, Error> {
        let d: Vec<Demo> = demos.iter().map(|(_, d)| d.clone()).collect();
        Primitive::fit(
            &d,
            self.dofs.names(),
            self.dofs.observed(),
            &self.cfg.basis,
            &self.cfg.filter,
        )
        .map_err(bip)
    }
}

/// Conditions a fresh EKF of `prim` on the first `share` of `demo`'s human samples; returns the
/// predicted robot DoFs at phase 1 and the phase error at the last sample.
#[cfg(feature = "torch")]
fn condition(
    prim: &Primitive,
    cfg: &FilterConfig,
    demo: &Demo,
    share: f64,
) -> Result<(Vec<f64>, f64), Error> {
    let mut f = BipEkf::new(prim.clone(), *cfg).map_err(bip)?;
    f.reset(demo.times[0]);
    let n = (demo.times.len() as f64 * share).round() as usize;
    let samples: Vec<Sample> = (0..n)
        .map(|i| Sample {
            t: demo.times[i],
            y: prim.observed.iter().map(|&d| demo.values[i][d]).collect(),
        })
        .collect();
    for c in samples.chunks(cfg.chunk) {
        f.update(c).map_err(bip)?;
    }
    let truth = if n == 0 { 0.0 } else { demo.phase(n - 1) };
    Ok((f.predict(1.0), (f.phase().0 - truth).abs()))
}

#[cfg(feature = "torch")]
fn to_tensor(v: &[f64], shape: &[i64]) -> Tensor {
    Tensor::from_slice(v).reshape(shape)
}

#[cfg(feature = "torch")]
fn from_tensor(tensor: &dyn Fn(&str) -> Option<Tensor>, name: &str) -> Result<Vec<f64>, Error> {
    let t =
        tensor(name).ok_or_else(|| Error::bad("checkpoint", format!("has no tensor '{name}'")))?;
    Vec::<f64>::try_from(t.to_kind(tch::Kind::Double).flatten(0, -1))
        .map_err(|e| Error::bad("checkpoint", format!("'{name}': {e}")))
}

#[cfg(feature = "torch")]
impl Learner for BipLearner {
    const ALGO: &'static str = ALGO;
    const KEY_METRIC: &'static str = "demo/kept";
    type Config = BipRunConfig;

    fn apply_cli(cfg: &mut Self::Config, cli: &CliInputs) -> Result<(), Error> {
        if let Some(t) = &cli.task {
            cfg.task = t.clone();
        }
        if let Some(n) = cli.episodes {
            cfg.episodes = n;
        }
        if cli.dataset.is_some() {
            return Err(Error::bad(
                "--dataset",
                "bip collects its own demonstrations (use --episodes)",
            ));
        }
        Ok(())
    }

    fn resolve(cfg: &mut Self::Config, seed: u64, _given: &toml::Table) {
        cfg.first_seed
            .get_or_insert(100_000u64.saturating_add(seed.saturating_mul(10_000)));
    }

    fn iterations(cfg: &Self::Config) -> usize {
        cfg.episodes
    }

    fn new(cfg: &Self::Config, _seed: u64) -> Result<Self, Error> {
        Self::build(cfg)
    }

    fn train_step(&mut self, iteration: usize) -> Result<Metrics, Error> {
        let seed = self.cfg.first_seed.unwrap_or(100_000) + iteration as u64 - 1;
        let demo = collect(&mut self.env, &self.dofs, &mut self.oracle, seed)?;
        let (ok, n) = (demo.is_some(), demo.as_ref().map_or(0, |d| d.times.len()));
        if let Some(d) = demo {
            self.demos.push((seed, d));
        }
        Ok(vec![
            ("demo/success".into(), f64::from(u8::from(ok))),
            ("demo/samples".into(), n as f64),
            ("demo/kept".into(), self.demos.len() as f64),
        ])
    }

    fn evaluate(&mut self) -> Result<Metrics, Error> {
        let n = self.demos.len();
        if n < 3 {
            return Ok(Vec::new());
        }
        let n_val = ((n as f64 * self.cfg.validation_share).round() as usize).min(n - 2);
        let mut m = Vec::new();
        if n_val > 0 {
            let prim = self.fit(&self.demos[..n - n_val])?;
            let r = self.dofs.robot_start();
            // Where the handover happens: h2r the human's cube, r2h the robot's palm.
            let h = match self.dofs.side {
                Side::HumanToRobot => 0,
                Side::RobotToHuman => r,
            };
            for share in [0.0, 0.5, 0.8] {
                let (mut pe, mut he, mut ph) = (0.0, 0.0, 0.0);
                for (_, d) in &self.demos[n - n_val..] {
                    let (pred, phase_err) = condition(&prim, &self.cfg.filter, d, share)?;
                    let last = d.values.last().expect("demos are non-empty");
                    pe += (0..3)
                        .map(|i| (pred[r + i] - last[r + i]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    he += (0..3)
                        .map(|i| (pred[h + i] - last[h + i]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    ph += phase_err;
                }
                let pct = (share * 100.0) as u32;
                m.push((format!("val/palm_error_{pct}"), pe / n_val as f64));
                m.push((format!("val/handover_error_{pct}"), he / n_val as f64));
                m.push((format!("val/phase_error_{pct}"), ph / n_val as f64));
            }
        }
        self.prim = Some(self.fit(&self.demos)?);
        Ok(m)
    }

    fn tensors(&self) -> Vec<(String, Tensor)> {
        let dofs = self.dofs.names().len() as i64;
        let values: Vec<f64> = self
            .demos
            .iter()
            .flat_map(|(_, d)| d.values.iter().flatten().copied())
            .collect();
        let times: Vec<f64> = self
            .demos
            .iter()
            .flat_map(|(_, d)| d.times.clone())
            .collect();
        let lengths: Vec<i64> = self
            .demos
            .iter()
            .map(|(_, d)| d.times.len() as i64)
            .collect();
        let seeds: Vec<i64> = self.demos.iter().map(|(s, _)| *s as i64).collect();
        let mut t = vec![
            (
                "demos.values".into(),
                to_tensor(&values, &[values.len() as i64 / dofs.max(1), dofs]),
            ),
            ("demos.times".into(), Tensor::from_slice(&times)),
            ("demos.lengths".into(), Tensor::from_slice(&lengths)),
            ("demos.seeds".into(), Tensor::from_slice(&seeds)),
        ];
        if let Some(p) = &self.prim {
            let dim = p.mean.len() as i64;
            t.extend([
                (
                    "primitive.mean".into(),
                    Tensor::from_slice(p.mean.as_slice()),
                ),
                (
                    "primitive.cov".into(),
                    to_tensor(p.cov.as_slice(), &[dim, dim]),
                ),
                ("primitive.velocity".into(), Tensor::from_slice(&p.velocity)),
                ("primitive.noise".into(), Tensor::from_slice(&p.noise)),
            ]);
        }
        t
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({ "dofs": self.dofs.names(), "fitted": self.prim.is_some() })
    }

    fn restore(
        &mut self,
        tensor: &dyn Fn(&str) -> Option<Tensor>,
        state: &serde_json::Value,
    ) -> Result<(), Error> {
        self.restore_values(&|name| from_tensor(tensor, name), state)
    }

    fn artifacts(&self, dir: &Path) -> Result<(), Error> {
        let mut csv = String::from("seed,samples,duration_s\n");
        for (s, d) in &self.demos {
            csv.push_str(&format!("{s},{},{:.4}\n", d.times.len(), d.duration()));
        }
        crate::run::train::write_atomic(&dir.join("demonstrations.csv"), &csv)?;
        if let Some(p) = &self.prim {
            crate::bip::plots::primitive_plot(
                p,
                &self.demos,
                &dir.join("plots").join("primitive.png"),
            )?;
        }
        Ok(())
    }
}

/// The algorithm's name in run folders.
pub const ALGO: &str = "bip";

/// The learner of a finished (or stopped) `bip` run folder and its config, read without
/// libtorch.
fn load_finished(dir: &Path) -> Result<(BipRunConfig, BipLearner), Error> {
    let (file, ck) = crate::run::folder::read_run_raw::<BipRunConfig>(dir, ALGO)?;
    let mut learner = BipLearner::build(&file.learner)?;
    let path = crate::run::folder::checkpoint_path(dir);
    learner
        .restore_values(&|name| ck.f64s(&path, name), &ck.state)
        .map_err(|e| Error::path(&path, e.to_string()))?;
    Ok((file.learner, learner))
}

/// The primitive, filter settings and task of a finished `bip` run folder.
pub fn load_primitive(dir: &Path) -> Result<(Primitive, FilterConfig, String), Error> {
    let (cfg, learner) = load_finished(dir)?;
    let prim = learner.prim.ok_or_else(|| {
        Error::path(
            dir,
            "has no primitive yet: the run stopped before its first evaluation",
        )
    })?;
    Ok((prim, cfg.filter, cfg.task))
}

/// The demonstrations (in order) and task of an `bip` run folder.
pub fn load_demonstrations(dir: &Path) -> Result<(Vec<Demo>, String), Error> {
    let (cfg, learner) = load_finished(dir)?;
    Ok((
        learner.demos.into_iter().map(|(_, d)| d).collect(),
        cfg.task,
    ))
}
