//! Telemanipulation intent datasets: what the robot side sees of the operator's intent, per
//! episode, split by operator (`hrigym data generate --kind telemanip`).
//!
//! Contract: [`generate`] draws a pool of `operators` people (the task's seeded operator pool,
//! `operator_seed = seed`) and `episodes` episodes of each. Each episode runs the task's own glove
//! stream ([`hrigym_sim::task::telemanip::stream`]) at the control rate, with no physics (the
//! robot-side estimate does not depend on the hand), so a row equals the env's observation at
//! that step: row 0 is the reset observation (no packet yet), row k >= 1 the observation after
//! step k. An episode lasts until its operator's last rotation has settled (`task.settle`), at
//! least `window + lookahead + 1` rows, at most the env's 8 s. Operators are split by index:
//! the first `train_share` of them train, the next `validation_share` validate, the rest test (at
//! least one each). The folder, written atomically:
//! - `config.toml`: this config; `manifest.csv`: one row per episode (see [`MANIFEST_HEADER`]);
//! - `episodes/episode_NNNN.csv`: one row per control step (see [`EPISODE_HEADER`]);
//! - `windows_{train,validation,test}.npz`: every complete window of each split for NumPy users:
//!   `inputs` `[N, window]` (the received estimate, oldest first), `targets` `[N, lookahead]` (its
//!   next values), `intent_targets` `[N, lookahead]` (the true intent then), `age` `[N]` (the newest
//!   packet's age at the window's end), `episode` `[N]` and `step` `[N]` (the window's last row).
//!
//! [`load`] reads a folder back, refusing a missing or malformed file by name and line.
//! Every episode's `seed` replays it in the env: a `telemanip` task with `operators`,
//! `operator_seed = seed`, `only_operator = operator`, reset with the episode's seed, observes
//! the same `intent_estimate` and `packet_age` (a test checks it).

use std::fs;
use std::path::{Path, PathBuf};

use hrigym_sim::task::telemanip::TelemanipConfig;
use hrigym_sim::task::telemanip::stream::draw_stream;
use ndarray::{Array1, Array2};
use ndarray_npy::NpzWriter;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::grasp_data::DataError;

/// Columns of `manifest.csv`: episode index, operator index, split, the env seed that replays
/// it, rows, the operator's tempo, the end of the last rotation (s), the mean age of the newest
/// packet over the rows that have one (s) and the share of packets lost.
pub const MANIFEST_HEADER: [&str; 9] = [
    "episode",
    "operator",
    "split",
    "seed",
    "steps",
    "tempo",
    "plan_end",
    "mean_age",
    "loss_share",
];

/// Columns of an episode file: row index, observation time (s), the intent estimated from the
/// newest received packet (rad; 0 before the first), that packet's age (s, capped at 1), whether a
/// newer packet arrived at this step (0/1), packets sent and lost so far, the true intent (rad,
/// ground truth) and the estimate from the undelayed glove (rad, ground truth).
pub const EPISODE_HEADER: [&str; 9] = [
    "step",
    "time",
    "estimate",
    "age",
    "new_packet",
    "sent",
    "lost",
    "intent",
    "estimate_now",
];

/// Settings of a telemanipulation intent dataset (TOML; every field documented and defaulted).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IntentDataConfig {
    /// Operators (people) in the dataset.
    pub operators: usize,
    /// Episodes per operator.
    pub episodes: usize,
    /// Master seed: the operator pool (`operator_seed`) and every episode's seed.
    pub seed: u64,
    /// Share of the operators (by index, first) that train.
    pub train_share: f64,
    /// Share of the operators (next by index) that validate; the rest test.
    pub validation_share: f64,
    /// Samples a predictor sees ([glove-telemanip]: r = 20).
    pub window: usize,
    /// Future samples a window's targets hold ([glove-telemanip]: m up to 20).
    pub lookahead: usize,
    /// Control period (s): the env's step (`frame_skip` 10 x 2 ms).
    pub dt: f64,
    /// Longest episode (s): the env's time limit.
    pub time_limit: f64,
    /// The task's settings (operator model, network); its operator-pool fields are set by the
    /// generator.
    pub task: TelemanipConfig,
}

impl Default for IntentDataConfig {
    fn default() -> Self {
        Self {
            operators: 10,
            episodes: 20,
            seed: 0,
            train_share: 0.6,
            validation_share: 0.2,
            window: 20,
            lookahead: 20,
            dt: 0.02,
            time_limit: 8.0,
            task: TelemanipConfig::default(),
        }
    }
}

/// Which part of the data an operator belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Split {
    /// Training operators.
    Train,
    /// Validation operators (early stopping, model choice).
    Validation,
    /// Test operators (reported only).
    Test,
}

impl Split {
    /// All splits, in file order.
    pub const ALL: [Split; 3] = [Split::Train, Split::Validation, Split::Test];

    /// Name in files.
    pub fn name(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Validation => "validation",
            Split::Test => "test",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|x| x.name() == s)
    }
}

impl IntentDataConfig {
    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> Result<(), DataError> {
        let bad = |field: &str, msg: String| Err(DataError::path(Path::new(field), msg));
        if self.operators < 3 {
            return bad(
                "operators",
                format!(
                    "{}: expected at least 3 (train, validation, test)",
                    self.operators
                ),
            );
        }
        if self.episodes == 0 {
            return bad("episodes", "0: expected at least 1".into());
        }
        for (f, v) in [
            ("train_share", self.train_share),
            ("validation_share", self.validation_share),
        ] {
            if !(0.0..1.0).contains(&v) {
                return bad(f, format!("{v}: expected 0 <= share < 1"));
            }
        }
        if self.train_share + self.validation_share >= 1.0 {
            return bad(
                "validation_share",
                format!(
                    "train_share + validation_share = {}: expected below 1 (test needs operators)",
                    self.train_share + self.validation_share
                ),
            );
        }
        if self.window == 0 || self.window > 200 {
            return bad("window", format!("{}: expected 1..200", self.window));
        }
        if self.lookahead == 0 || self.lookahead > 100 {
            return bad("lookahead", format!("{}: expected 1..100", self.lookahead));
        }
        if !(1e-3..=0.5).contains(&self.dt) {
            return bad("dt", format!("{} s: expected 0.001..0.5", self.dt));
        }
        if !(self.time_limit > 0.0 && self.time_limit.is_finite()) {
            return bad(
                "time_limit",
                format!("{}: expected a positive time", self.time_limit),
            );
        }
        let rows = (self.time_limit / self.dt).round() as usize;
        if rows < self.window + self.lookahead + 1 {
            return bad(
                "time_limit",
                format!(
                    "{} s holds {rows} steps: fewer than window + lookahead + 1",
                    self.time_limit
                ),
            );
        }
        self.task
            .validate()
            .map_err(|e| DataError::path(Path::new("task"), e.to_string()))
    }

    /// The split of operator `k`.
    pub fn split_of(&self, k: usize) -> Split {
        let n = self.operators;
        let train = ((self.train_share * n as f64).round() as usize).clamp(1, n - 2);
        let val = ((self.validation_share * n as f64).round() as usize).clamp(1, n - 1 - train);
        if k < train {
            Split::Train
        } else if k < train + val {
            Split::Validation
        } else {
            Split::Test
        }
    }

    /// The task config that replays operator `k`'s episodes.
    pub fn task_for(&self, k: usize) -> TelemanipConfig {
        let mut t = self.task.clone();
        t.operators = self.operators;
        t.operator_seed = self.seed;
        t.only_operator = Some(k);
        t
    }
}

/// One recorded episode.
#[derive(Debug, Clone, PartialEq)]
pub struct IntentEpisode {
    /// Index in the dataset.
    pub index: usize,
    /// Operator index.
    pub operator: usize,
    /// The operator's split.
    pub split: Split,
    /// The env seed that replays it.
    pub seed: u64,
    /// The received estimate per row (rad).
    pub estimate: Vec<f64>,
    /// Age of the newest packet per row (s).
    pub age: Vec<f64>,
    /// The true intent per row (rad; ground truth).
    pub intent: Vec<f64>,
    /// The estimate from the undelayed glove per row (rad; ground truth).
    pub estimate_now: Vec<f64>,
    /// A newer packet arrived at this row.
    pub new_packet: Vec<bool>,
    /// Packets sent and lost so far, per row.
    pub packets: Vec<(u64, u64)>,
    /// The operator's tempo factor.
    pub tempo: f64,
    /// End of the last rotation (s).
    pub plan_end: f64,
}

/// A dataset folder read back.
#[derive(Debug, Clone)]
pub struct IntentDataset {
    /// The folder.
    pub dir: PathBuf,
    /// How it was made.
    pub config: IntentDataConfig,
    /// Every episode, in order.
    pub episodes: Vec<IntentEpisode>,
}

impl IntentDataset {
    /// The episodes of `split`.
    pub fn split(&self, split: Split) -> Vec<&IntentEpisode> {
        self.episodes.iter().filter(|e| e.split == split).collect()
    }
}

/// What [`generate`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct GenerateSummary {
    /// Episodes.
    pub episodes: usize,
    /// Rows over all episodes.
    pub rows: usize,
    /// Complete windows per split (train, validation, test).
    pub windows: [usize; 3],
}

/// Records one episode of operator `k` with env seed `seed`.
pub fn record(
    cfg: &IntentDataConfig,
    index: usize,
    k: usize,
    seed: u64,
) -> Result<IntentEpisode, DataError> {
    let task = cfg.task_for(k);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut stream, _) =
        draw_stream(&task, &mut rng).map_err(|e| DataError::path(Path::new("task"), e))?;
    let plan_end = stream.glove().plan.end();
    let max_rows = (cfg.time_limit / cfg.dt).round() as usize;
    let rows = (((plan_end + task.settle) / cfg.dt).ceil() as usize + 1)
        .max(cfg.window + cfg.lookahead + 1)
        .min(max_rows);
    let mut ep = IntentEpisode {
        index,
        operator: k,
        split: cfg.split_of(k),
        seed,
        estimate: Vec::with_capacity(rows),
        age: Vec::with_capacity(rows),
        intent: Vec::with_capacity(rows),
        estimate_now: Vec::with_capacity(rows),
        new_packet: Vec::with_capacity(rows),
        packets: Vec::with_capacity(rows),
        tempo: stream.glove().operator.tempo,
        plan_end,
    };
    let mut last_sent = None;
    for row in 0..rows {
        let t = row as f64 * cfg.dt;
        if row > 0 {
            // The env advances the stream at the step's start, then observes at its end.
            stream.advance((row - 1) as f64 * cfg.dt);
        }
        let sent = stream.received().map(|p| p.sent);
        ep.new_packet.push(sent.is_some() && sent != last_sent);
        last_sent = sent;
        ep.estimate.push(stream.estimate_received());
        ep.age.push(stream.age(t));
        ep.intent.push(stream.glove().plan.at(t));
        ep.estimate_now.push(stream.estimate_now());
        let s = stream.stats();
        ep.packets.push((s.sent as u64, s.lost as u64));
    }
    Ok(ep)
}

/// The env seeds of every episode, operator-major (episode `k * episodes + e`).
pub fn episode_seeds(cfg: &IntentDataConfig) -> Vec<u64> {
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    rng.set_stream(u64::MAX);
    (0..cfg.operators * cfg.episodes)
        .map(|_| rng.random())
        .collect()
}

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

/// Writes the dataset; see the module docs. `progress` is called with the episodes done.
pub fn generate(
    cfg: &IntentDataConfig,
    out: &Path,
    progress: &dyn Fn(usize),
) -> Result<GenerateSummary, DataError> {
    cfg.validate()?;
    let seeds = episode_seeds(cfg);
    let mut episodes = Vec::with_capacity(seeds.len());
    for (i, &seed) in seeds.iter().enumerate() {
        episodes.push(record(cfg, i, i / cfg.episodes, seed)?);
        progress(i + 1);
    }
    hrigym_sim::publish::publish_dir(out, DataError::path, |tmp| {
        let text = toml::to_string_pretty(cfg).map_err(|e| DataError::path(tmp, e))?;
        fs::write(tmp.join("config.toml"), text).map_err(|e| DataError::path(tmp, e))?;
        write_manifest(&tmp.join("manifest.csv"), &episodes)?;
        let dir = tmp.join("episodes");
        fs::create_dir_all(&dir).map_err(|e| DataError::path(&dir, e))?;
        let mut rows = 0;
        for ep in &episodes {
            write_episode(&dir.join(episode_file(ep.index)), ep, cfg.dt)?;
            rows += ep.estimate.len();
        }
        let mut windows = [0; 3];
        for (i, split) in Split::ALL.into_iter().enumerate() {
            let eps: Vec<&IntentEpisode> = episodes.iter().filter(|e| e.split == split).collect();
            let path = tmp.join(format!("windows_{}.npz", split.name()));
            windows[i] = write_windows(&path, &eps, cfg.window, cfg.lookahead)?;
        }
        Ok(GenerateSummary {
            episodes: episodes.len(),
            rows,
            windows,
        })
    })
}

fn episode_file(index: usize) -> String {
    format!("episode_{index:04}.csv")
}

fn csv_err(path: &Path, e: impl std::fmt::Display) -> DataError {
    DataError::path(path, e)
}

fn write_manifest(path: &Path, episodes: &[IntentEpisode]) -> Result<(), DataError> {
    let mut w = csv::Writer::from_path(path).map_err(|e| csv_err(path, e))?;
    w.write_record(MANIFEST_HEADER)
        .map_err(|e| csv_err(path, e))?;
    for ep in episodes {
        let (sent, lost) = ep.packets.last().copied().unwrap_or((0, 0));
        // Over the rows that have a packet (before the first, the age reads 1 s).
        let ages: Vec<f64> = ep.age.iter().copied().filter(|a| *a < 1.0).collect();
        let mean_age = ages.iter().sum::<f64>() / ages.len().max(1) as f64;
        w.write_record([
            ep.index.to_string(),
            ep.operator.to_string(),
            ep.split.name().to_string(),
            ep.seed.to_string(),
            ep.estimate.len().to_string(),
            ep.tempo.to_string(),
            ep.plan_end.to_string(),
            mean_age.to_string(),
            (lost as f64 / sent.max(1) as f64).to_string(),
        ])
        .map_err(|e| csv_err(path, e))?;
    }
    w.flush().map_err(|e| csv_err(path, e))
}

fn write_episode(path: &Path, ep: &IntentEpisode, dt: f64) -> Result<(), DataError> {
    let mut w = csv::Writer::from_path(path).map_err(|e| csv_err(path, e))?;
    w.write_record(EPISODE_HEADER)
        .map_err(|e| csv_err(path, e))?;
    for k in 0..ep.estimate.len() {
        w.write_record([
            k.to_string(),
            (k as f64 * dt).to_string(),
            ep.estimate[k].to_string(),
            ep.age[k].to_string(),
            u8::from(ep.new_packet[k]).to_string(),
            ep.packets[k].0.to_string(),
            ep.packets[k].1.to_string(),
            ep.intent[k].to_string(),
            ep.estimate_now[k].to_string(),
        ])
        .map_err(|e| csv_err(path, e))?;
    }
    w.flush().map_err(|e| csv_err(path, e))
}

fn write_windows(
    path: &Path,
    episodes: &[&IntentEpisode],
    window: usize,
    lookahead: usize,
) -> Result<usize, DataError> {
    let (mut inputs, mut targets, mut truth) = (Vec::new(), Vec::new(), Vec::new());
    let (mut age, mut episode, mut step) = (Vec::new(), Vec::new(), Vec::new());
    for ep in episodes {
        for k in window_ends(ep, window, lookahead) {
            inputs.extend_from_slice(&ep.estimate[k + 1 - window..=k]);
            targets.extend_from_slice(&ep.estimate[k + 1..=k + lookahead]);
            truth.extend_from_slice(&ep.intent[k + 1..=k + lookahead]);
            age.push(ep.age[k]);
            episode.push(ep.index as i64);
            step.push(k as i64);
        }
    }
    let n = age.len();
    let arr = |v: Vec<f64>, w: usize| Array2::from_shape_vec((n, w), v).expect("sized");
    let file = fs::File::create(path).map_err(|e| DataError::path(path, e))?;
    let mut npz = NpzWriter::new(file);
    let res: Result<(), ndarray_npy::WriteNpzError> = (|| {
        npz.add_array("inputs", &arr(inputs, window))?;
        npz.add_array("targets", &arr(targets, lookahead))?;
        npz.add_array("intent_targets", &arr(truth, lookahead))?;
        npz.add_array("age", &Array1::from(age))?;
        npz.add_array("episode", &Array1::from(episode))?;
        npz.add_array("step", &Array1::from(step))?;
        npz.finish()?;
        Ok(())
    })();
    res.map_err(|e| DataError::path(path, e))?;
    Ok(n)
}

/// Reads a dataset folder; see the module docs.
pub fn load(dir: &Path) -> Result<IntentDataset, DataError> {
    let cfg_path = dir.join("config.toml");
    let text = fs::read_to_string(&cfg_path).map_err(|e| {
        DataError::path(
            &cfg_path,
            format!(
                "{e}: not a telemanip dataset (made by `hrigym data generate --kind telemanip`)"
            ),
        )
    })?;
    let config: IntentDataConfig =
        toml::from_str(&text).map_err(|e| DataError::path(&cfg_path, e.to_string()))?;
    config
        .validate()
        .map_err(|e| DataError::path(&cfg_path, e))?;
    let manifest = dir.join("manifest.csv");
    let mut r = csv::Reader::from_path(&manifest).map_err(|e| csv_err(&manifest, e))?;
    check_header(
        &manifest,
        r.headers().map_err(|e| csv_err(&manifest, e))?,
        &MANIFEST_HEADER,
    )?;
    let mut episodes = Vec::new();
    for (i, rec) in r.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| DataError::at(&manifest, line, e.to_string()))?;
        let field = |c: usize| rec.get(c).unwrap_or("");
        let num = |c: usize| -> Result<f64, DataError> {
            field(c).parse::<f64>().map_err(|_| {
                DataError::at(
                    &manifest,
                    line,
                    format!("{}: '{}' is not a number", MANIFEST_HEADER[c], field(c)),
                )
            })
        };
        let index = num(0)? as usize;
        let operator = num(1)? as usize;
        let split = Split::parse(field(2)).ok_or_else(|| {
            DataError::at(
                &manifest,
                line,
                format!("split: '{}': expected train, validation or test", field(2)),
            )
        })?;
        let seed = field(3).parse::<u64>().map_err(|_| {
            DataError::at(
                &manifest,
                line,
                format!("seed: '{}' is not a u64", field(3)),
            )
        })?;
        if index != i || operator >= config.operators || split != config.split_of(operator) {
            return Err(DataError::at(
                &manifest,
                line,
                format!(
                    "episode {index}, operator {operator}, split {}: expected episode {i}, an operator below {} and its split",
                    split.name(),
                    config.operators
                ),
            ));
        }
        let mut ep = read_episode(&dir.join("episodes").join(episode_file(index)))?;
        ep.index = index;
        ep.operator = operator;
        ep.split = split;
        ep.seed = seed;
        ep.tempo = num(5)?;
        ep.plan_end = num(6)?;
        if ep.estimate.len() != num(4)? as usize {
            return Err(DataError::at(
                &manifest,
                line,
                format!(
                    "steps {}: the episode file has {} rows",
                    field(4),
                    ep.estimate.len()
                ),
            ));
        }
        episodes.push(ep);
    }
    if episodes.is_empty() {
        return Err(DataError::path(&manifest, "lists no episodes"));
    }
    Ok(IntentDataset {
        dir: dir.to_path_buf(),
        config,
        episodes,
    })
}

fn check_header(path: &Path, got: &csv::StringRecord, want: &[&str]) -> Result<(), DataError> {
    if got.iter().ne(want.iter().copied()) {
        return Err(DataError::at(
            path,
            1,
            format!(
                "header '{}': expected '{}'",
                got.iter().collect::<Vec<_>>().join(","),
                want.join(",")
            ),
        ));
    }
    Ok(())
}

fn read_episode(path: &Path) -> Result<IntentEpisode, DataError> {
    let mut r = csv::Reader::from_path(path).map_err(|e| csv_err(path, e))?;
    check_header(
        path,
        r.headers().map_err(|e| csv_err(path, e))?,
        &EPISODE_HEADER,
    )?;
    let mut ep = IntentEpisode {
        index: 0,
        operator: 0,
        split: Split::Train,
        seed: 0,
        estimate: Vec::new(),
        age: Vec::new(),
        intent: Vec::new(),
        estimate_now: Vec::new(),
        new_packet: Vec::new(),
        packets: Vec::new(),
        tempo: 1.0,
        plan_end: 0.0,
    };
    for (i, rec) in r.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| DataError::at(path, line, e.to_string()))?;
        let mut v = [0.0; 9];
        for (c, x) in v.iter_mut().enumerate() {
            let f = rec.get(c).unwrap_or("");
            *x = f
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    DataError::at(
                        path,
                        line,
                        format!("{}: '{f}' is not a finite number", EPISODE_HEADER[c]),
                    )
                })?;
        }
        if v[0] as usize != i {
            return Err(DataError::at(
                path,
                line,
                format!("step {}: expected {i}", v[0]),
            ));
        }
        ep.estimate.push(v[2]);
        ep.age.push(v[3]);
        ep.new_packet.push(v[4] != 0.0);
        ep.packets.push((v[5] as u64, v[6] as u64));
        ep.intent.push(v[7]);
        ep.estimate_now.push(v[8]);
    }
    if ep.estimate.is_empty() {
        return Err(DataError::path(path, "has no rows"));
    }
    Ok(ep)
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
