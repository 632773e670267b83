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
//!
//! The settings are [`config`], the files [`files`], the windows [`mod@windows`].

pub mod config;
pub mod episode;
pub mod files;
pub mod windows;

pub use config::{IntentDataConfig, Split};
pub use episode::{GenerateSummary, IntentDataset, IntentEpisode};
pub use files::{EPISODE_HEADER, MANIFEST_HEADER, load};
pub use windows::{Windows, window_ends, windows};

use std::fs;
use std::path::Path;

use hrigym_sim::task::telemanip::stream::draw_stream;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::grasp_data::DataError;

use files::{episode_file, write_episode, write_manifest, write_windows};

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

/// Writes the dataset; see the module docs. `progress` is called with the episodes done.
pub fn generate(
    cfg: &IntentDataConfig,
    out: &Path,
    progress: &dyn Fn(usize),
) -> Result<GenerateSummary, DataError> {
    cfg.validate()?;
    let steps = (cfg.operators * cfg.episodes) as u64 * (cfg.time_limit / cfg.dt).round() as u64;
    hrigym_sim::human::dataset::check_free_space(
        out,
        steps * config::BYTES_PER_STEP,
        &format!("{} episodes", cfg.operators * cfg.episodes),
    )
    .map_err(|e| DataError::path(out, e))?;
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
