//! Run folders: how every learner is trained, logged, checkpointed and resumed.
//!
//! Contract: [`train`] makes (or, with `resume`, continues) a run folder holding
//! - `config.toml`: the resolved config (`algo`, `[run]`, `[learner]`), written before training;
//! - `metrics.jsonl`: one JSON object per iteration (`iteration` and the learner's metrics),
//!   flushed every line; only deterministic values go here, so two runs with the same seed give
//!   byte-identical files (wall-clock rates go to TensorBoard only, under `perf/`);
//! - `tb/events.out.tfevents.*`: TensorBoard scalars of every metric (a new file per
//!   invocation, as TensorBoard expects);
//! - `checkpoint.safetensors`: the learner's whole state ([`crate::run::checkpoint`]), written
//!   atomically every `checkpoint_every` iterations, at the end, on Ctrl-C and at `stop_after`;
//! - `plots/*.png`: each metric's curve, redrawn at the end;
//! - `best/`: the best evaluation's checkpoint, a run folder of its own, for learners that rank
//!   their evaluations (ppo, trpo; [`crate::run::best`]) unless `[run] keep_best = false`;
//! - `hosts.jsonl`: the machine of each invocation ([`crate::run::host`]); a resume on a machine
//!   whose kernels may round otherwise prints a note on stderr (the same seed is bit-identical
//!   on one machine, not across CPUs);
//! - `.lock`: held by the invocation writing the run ([`crate::run::lock`]): one writer at a time.
//!
//! A learner that converges early ([`Learner::converged`], e.g. early stopping) ends the run
//! there, evaluated and checkpointed; resuming it trains no further.
//!
//! A new run refuses a non-empty `out` folder unless `force` is set. A resumed run takes its
//! config from the folder (a `--config` or `--seed` beside `--resume` is an error), restores the
//! checkpoint, drops `metrics.jsonl` lines after the checkpoint's iteration (a crash may have
//! logged iterations it never saved) and continues: a run of 2N iterations and a run stopped at
//! N and resumed give bit-identical weights and metrics. Resuming a folder that is not a run, a
//! truncated or foreign checkpoint or one of another algorithm is an error that changes nothing.
//! A new run that fails before its first iteration is logged (its first checkpoint, an
//! evaluation, its artifacts) removes its folder; a run whose state turns non-finite stops with
//! an error and keeps its last finite checkpoint.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

use crate::error::Error;
use crate::run::best::{Best, SELECTION, best_dir, offer, read_best};
use crate::run::checkpoint::write_checkpoint;
pub use crate::run::folder::{
    RunConfig, RunFile, checkpoint_path, read_run, read_run_file, read_run_raw, write_atomic,
};
use crate::run::lock::RunLock;
use crate::run::{CliInputs, Learner, Metrics};

/// What `hrigym train` was asked.
#[derive(Debug, Clone, Default)]
pub struct TrainOptions {
    /// `--config FILE`.
    pub config: Option<PathBuf>,
    /// `--out DIR` (default `runs/ALGO-seedSEED`).
    pub out: Option<PathBuf>,
    /// `--resume DIR`.
    pub resume: Option<PathBuf>,
    /// `--seed S`.
    pub seed: Option<u64>,
    /// `--force`: a new run may replace a non-empty `out`.
    pub force: bool,
    /// Inputs for the learner (`--dataset`, `--task`).
    pub cli: CliInputs,
    /// Stop after this many iterations of this invocation (checkpoint written), as an
    /// interruption would.
    pub stop_after: Option<usize>,
    /// Show a progress bar.
    pub progress: bool,
    /// Set (by a Ctrl-C handler) to stop after the current iteration with a checkpoint.
    pub interrupt: Option<Arc<AtomicBool>>,
}

/// How a [`train`] call ended.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutcome {
    /// The run folder.
    pub dir: PathBuf,
    /// Iterations completed (all invocations).
    pub iteration: usize,
    /// Iterations of the whole run.
    pub total: usize,
    /// Stopped by an interrupt.
    pub interrupted: bool,
    /// The last iteration's metrics.
    pub last: Metrics,
    /// The learner stopped early ([`Learner::converged`]).
    pub converged: bool,
    /// The best evaluation so far (`RUN/best/`), for learners that keep one.
    pub best: Option<Best>,
    /// Where this invocation's wall time went ([`Learner::perf`]; empty for learners that do
    /// not say).
    pub perf: Metrics,
    /// Iterations this invocation trained (a resume counts from its checkpoint).
    pub trained: usize,
    /// Wall time of this invocation from its first iteration to its plots and artifacts
    /// written, evaluations and checkpoints included (s; other jobs on the machine count in it).
    pub wall_s: f64,
}

impl RunOutcome {
    /// All iterations are done, or the learner converged.
    pub fn finished(&self) -> bool {
        self.iteration >= self.total || self.converged
    }
}

/// Loads the config and checkpoint of a finished (or stopped) run of learner `L`.
pub fn load_run<L: Learner>(dir: &Path) -> Result<(RunFile<L::Config>, L, usize), Error> {
    let (file, ckpt) = read_run::<L::Config>(dir, L::ALGO)?;
    file.run
        .check()
        .map_err(|e| Error::path(&dir.join("config.toml"), e.to_string()))?;
    crate::init_torch(Some(file.run.torch_threads));
    let mut learner = L::new(&file.learner, file.run.seed)?;
    learner
        .restore(&|n| ckpt.tensor(n), &ckpt.state)
        .map_err(|e| Error::path(&checkpoint_path(dir), e.to_string()))?;
    Ok((file, learner, ckpt.iteration))
}

fn prepare_new_dir(dir: &Path, force: bool) -> Result<(), Error> {
    if dir.exists() {
        if !dir.is_dir() {
            return Err(Error::path(dir, "exists and is not a folder"));
        }
        let non_empty = std::fs::read_dir(dir)
            .map_err(|e| Error::path(dir, e.to_string()))?
            .next()
            .is_some();
        if non_empty {
            if !force {
                return Err(Error::path(
                    dir,
                    "is not empty; choose another --out, --resume it, or pass --force to replace it",
                ));
            }
            std::fs::remove_dir_all(dir).map_err(|e| Error::path(dir, e.to_string()))?;
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::path(dir, e.to_string()))
}

/// Keeps the lines of `metrics.jsonl` up to `iteration`.
fn truncate_metrics(path: &Path, iteration: usize) -> Result<(), Error> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(_) => return write_atomic(path, ""),
    };
    let mut kept = String::new();
    for (i, line) in text.lines().enumerate() {
        let v: serde_json::Value = serde_json::from_str(line)
            .map_err(|e| Error::path(path, format!("line {}: not JSON: {e}", i + 1)))?;
        let it = v["iteration"]
            .as_u64()
            .ok_or_else(|| Error::path(path, format!("line {}: no iteration", i + 1)))?;
        if it as usize <= iteration {
            kept.push_str(line);
            kept.push('\n');
        }
    }
    write_atomic(path, &kept)
}

fn metrics_line(iteration: usize, metrics: &Metrics) -> String {
    let mut m = serde_json::Map::new();
    m.insert("iteration".into(), iteration.into());
    for (k, v) in metrics {
        m.insert(k.clone(), serde_json::Value::from(*v));
    }
    serde_json::Value::Object(m).to_string()
}

/// The name of the first tensor of `state` with a NaN or an infinite value.
fn non_finite(state: &[(String, tch::Tensor)]) -> Option<String> {
    state
        .iter()
        .find(|(_, t)| t.isfinite().all().int64_value(&[]) != 1)
        .map(|(n, _)| n.clone())
}

fn save<L: Learner>(dir: &Path, learner: &L, iteration: usize) -> Result<(), Error> {
    write_checkpoint(&checkpoint_path(dir), learner, iteration)
}

fn tb_err(dir: &Path, e: impl std::fmt::Display) -> Error {
    Error::path(&dir.join("tb"), format!("TensorBoard events: {e}"))
}

/// Removes a new run's folder on drop while armed; see [`train`].
struct FreshRun {
    dir: PathBuf,
    armed: bool,
}

impl Drop for FreshRun {
    fn drop(&mut self) {
        if self.armed {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// Trains learner `L`; see the module docs.
pub fn train<L: Learner>(opts: &TrainOptions) -> Result<RunOutcome, Error> {
    let (dir, file, mut learner, start, _lock) = match &opts.resume {
        Some(dir) => {
            if opts.config.is_some() || opts.seed.is_some() || opts.cli != CliInputs::default() {
                return Err(Error::bad(
                    "--resume",
                    "a resumed run keeps the config in its folder; drop --config, --seed, --dataset and --task",
                ));
            }
            if dir.join(SELECTION).is_file() {
                return Err(Error::path(
                    dir,
                    "is a run's best checkpoint (RUN/best), which its run rewrites; resume the run",
                ));
            }
            let (file, learner, iteration) = load_run::<L>(dir)?;
            let total = L::iterations(&file.learner);
            if iteration > total {
                return Err(Error::path(
                    &checkpoint_path(dir),
                    format!("says iteration {iteration}, but the run has only {total}"),
                ));
            }
            let lock = RunLock::take(dir)?;
            // A killed invocation may have left partial files; this one replaces them.
            for f in ["checkpoint.safetensors", "metrics.jsonl", "config.toml"] {
                hrigym_sim::partial::sweep_stale(&dir.join(f));
            }
            for f in ["checkpoint.safetensors", "config.toml", SELECTION] {
                hrigym_sim::partial::sweep_stale(&best_dir(dir).join(f));
            }
            truncate_metrics(&dir.join("metrics.jsonl"), iteration)?;
            (dir.clone(), file, learner, iteration, lock)
        }
        None => {
            let (mut file, table) = match &opts.config {
                Some(p) => read_run_file::<L::Config>(p, L::ALGO)?,
                None => (
                    RunFile {
                        algo: None,
                        run: RunConfig::default(),
                        learner: L::Config::default(),
                    },
                    toml::Table::new(),
                ),
            };
            if let Some(s) = opts.seed {
                let in_file = table
                    .get("run")
                    .and_then(|r| r.get("seed"))
                    .and_then(|v| v.as_integer());
                if let Some(f) = in_file.filter(|f| *f as u64 != s) {
                    return Err(Error::bad(
                        "--seed",
                        format!("{s} contradicts run.seed = {f} in the config file"),
                    ));
                }
                file.run.seed = s;
            }
            L::apply_cli(&mut file.learner, &opts.cli)?;
            let given = table.get("learner").and_then(|l| l.as_table());
            L::resolve(
                &mut file.learner,
                file.run.seed,
                given.unwrap_or(&toml::Table::new()),
            );
            file.algo = Some(L::ALGO.to_string());
            file.run.check()?;
            let dir = opts.out.clone().unwrap_or_else(|| {
                PathBuf::from(format!("runs/{}-seed{}", L::ALGO, file.run.seed))
            });
            // The thread count is set before the weights are made: libtorch's initialisers
            // (the orthogonal one's QR) give other last bits on other thread counts.
            crate::init_torch(Some(file.run.torch_threads));
            let learner = L::new(&file.learner, file.run.seed)?;
            // A folder another process is writing is refused, even with --force.
            if dir.join(".lock").is_file() {
                drop(RunLock::take(&dir)?);
            }
            prepare_new_dir(&dir, opts.force)?;
            let lock = RunLock::take(&dir)?;
            // A run that cannot write its first checkpoint (a full disk) leaves no folder: a
            // config and an empty metrics.jsonl without one could not be resumed.
            let first = || -> Result<(), Error> {
                let text = toml::to_string_pretty(&file)
                    .map_err(|e| Error::bad("config", e.to_string()))?;
                write_atomic(&dir.join("config.toml"), &text)?;
                write_atomic(&dir.join("metrics.jsonl"), "")?;
                save(&dir, &learner, 0)
            };
            if let Err(e) = first() {
                drop(lock);
                let _ = std::fs::remove_dir_all(&dir);
                return Err(e);
            }
            (dir, file, learner, 0, lock)
        }
    };
    // A new run that fails before its first iteration is logged (its setup, an evaluation, its
    // artifacts) leaves no folder: an untrained checkpoint and an empty log hold nothing to
    // resume, and a refused config must not leave litter.
    let mut fresh = FreshRun {
        dir: dir.clone(),
        armed: opts.resume.is_none(),
    };
    let threads = crate::init_torch(Some(file.run.torch_threads));
    if let Some(note) =
        crate::run::host::record(&dir, &crate::run::host::Host::current(start, threads))?
    {
        eprintln!("{note}");
    }
    let total = L::iterations(&file.learner);
    let mut tb = tboard::EventWriter::create(dir.join("tb")).map_err(|e| tb_err(&dir, e))?;
    let mut log = std::fs::OpenOptions::new()
        .append(true)
        .open(dir.join("metrics.jsonl"))
        .map_err(|e| Error::path(&dir.join("metrics.jsonl"), e.to_string()))?;
    let bar = if opts.progress {
        ProgressBar::new(total as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix} [{bar:30}] {pos}/{len} it, {per_sec}, eta {eta} {msg}",
        )
        .expect("static template"),
    );
    bar.set_prefix(format!("train {}", L::ALGO));
    bar.set_position(start as u64);
    let keep_best = file.run.keep_best && !L::SELECT_BY.is_empty();
    let mut best = if keep_best {
        read_best(&dir, L::SELECT_BY)?
    } else {
        None
    };
    if best.is_some() {
        // The best evaluation's checkpoint must be whole: a resume would otherwise keep a cut
        // or corrupt best/ as if it were fine.
        crate::run::checkpoint::RawCheckpoint::load(&checkpoint_path(&best_dir(&dir)), L::ALGO)?;
    }
    let mut iteration = start;
    let mut last = Vec::new();
    let mut interrupted = false;
    let mut saved = start;
    let t0 = Instant::now();
    let run = &file.run;
    while iteration < total && !learner.converged() {
        if opts.stop_after.is_some_and(|n| iteration - start >= n) {
            break;
        }
        iteration += 1;
        let mut metrics = learner.train_step(iteration)?;
        if let Some(name) = non_finite(&learner.tensors()) {
            bar.finish_and_clear();
            let kept = if fresh.armed {
                "no iteration completed, so the new run's folder is removed".to_string()
            } else {
                format!("its checkpoint of iteration {saved}, the last finite state, is kept")
            };
            return Err(Error::path(
                &dir,
                format!(
                    "iteration {iteration}: {name} is not finite (NaN or infinite): the run stopped; \
                     {kept} (a smaller learning rate may help)"
                ),
            ));
        }
        let last_one = iteration == total || learner.converged();
        let eval_now = (run.eval_every > 0 && iteration % run.eval_every == 0) || last_one;
        if eval_now {
            let eval = learner.evaluate()?;
            if keep_best {
                offer(&dir, &learner, iteration, &eval, &mut best)?;
            }
            metrics.extend(eval);
        }
        writeln!(log, "{}", metrics_line(iteration, &metrics))
            .and_then(|_| log.flush())
            .map_err(|e| Error::path(&dir.join("metrics.jsonl"), e.to_string()))?;
        fresh.armed = false;
        for (k, v) in &metrics {
            tb.write_scalar(iteration as i64, k, *v as f32)
                .map_err(|e| tb_err(&dir, e))?;
        }
        for (k, v) in learner.perf() {
            tb.write_scalar(iteration as i64, &k, v as f32)
                .map_err(|e| tb_err(&dir, e))?;
        }
        let rate = (iteration - start) as f64 / t0.elapsed().as_secs_f64().max(1e-9);
        tb.write_scalar(iteration as i64, "perf/iterations_per_s", rate as f32)
            .map_err(|e| tb_err(&dir, e))?;
        if let Some(steps) = L::steps_per_iteration(&file.learner) {
            tb.write_scalar(
                iteration as i64,
                "perf/env_steps_per_s",
                (rate * steps as f64) as f32,
            )
            .map_err(|e| tb_err(&dir, e))?;
        }
        tb.flush().map_err(|e| tb_err(&dir, e))?;
        if let Some((_, v)) = metrics.iter().find(|(k, _)| k == L::KEY_METRIC) {
            bar.set_message(format!("{} {v:.4}", L::KEY_METRIC));
        }
        bar.set_position(iteration as u64);
        last = metrics;
        if iteration % run.checkpoint_every == 0 || last_one {
            save(&dir, &learner, iteration)?;
            saved = iteration;
        }
        if opts
            .interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::SeqCst))
        {
            interrupted = true;
            break;
        }
    }
    if saved != iteration {
        save(&dir, &learner, iteration)?;
    }
    bar.finish_and_clear();
    crate::run::plots::metric_plots(&dir.join("metrics.jsonl"), &dir.join("plots"))?;
    learner.artifacts(&dir)?;
    fresh.armed = false;
    Ok(RunOutcome {
        dir,
        iteration,
        total,
        interrupted,
        last,
        converged: learner.converged(),
        best,
        perf: learner.perf(),
        trained: iteration - start,
        wall_s: t0.elapsed().as_secs_f64(),
    })
}
