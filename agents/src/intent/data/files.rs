//! The files of an intent dataset: `manifest.csv`, the episode CSVs and the windows' `.npz`, written
//! and read back.
//!
//! Contract: the CSV schemas are [`MANIFEST_HEADER`] and [`EPISODE_HEADER`]; [`load`] reads a
//! folder back and refuses a missing or malformed file by name and line (a wrong header names
//! the column).

use std::fs;
use std::path::Path;

use ndarray::{Array1, Array2};
use ndarray_npy::NpzWriter;

use crate::grasp_data::DataError;
use crate::intent::data::config::{IntentDataConfig, Split};
use crate::intent::data::episode::{IntentDataset, IntentEpisode};
use crate::intent::data::windows::window_ends;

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

pub(super) fn episode_file(index: usize) -> String {
    format!("episode_{index:04}.csv")
}

fn csv_err(path: &Path, e: impl std::fmt::Display) -> DataError {
    DataError::path(path, e)
}

pub(super) fn write_manifest(path: &Path, episodes: &[IntentEpisode]) -> Result<(), DataError> {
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

pub(super) fn write_episode(path: &Path, ep: &IntentEpisode, dt: f64) -> Result<(), DataError> {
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

pub(super) fn write_windows(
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
