//! Loading evaluation trials from hrigym datasets.
//!
//! Contract: both loaders split by participant: the first half (rounded up) is the training /
//! calibration set, the rest the evaluation set, so nothing a method learns comes from the
//! trials it is scored on. [`load_walk`] reads a walking dataset (`manifest.csv` with file,
//! participant and destination, `paths/*.csv` of t, x, y, and `config.toml` with the
//! destinations). [`load_reach`] reads a grasp or handover dataset's ground-truth wrist paths
//! (`truth/*.csv`, metres) from movement onset on; its goals are the mean final wrist positions
//! per goal of the training participants, and, where the dataset has `gaze/`, each movement's
//! eye-tracker samples ([`read_gaze`]; the true fixation columns are never read). Errors name the
//! file and line.

use std::path::Path;

use super::Trial;
use crate::error::Error;
use crate::trial::GazeObs;

/// Training and evaluation trials and the candidate goals.
#[derive(Debug, Clone, PartialEq)]
pub struct Split {
    /// Trials of the training participants.
    pub train: Vec<Trial>,
    /// Trials of the evaluation participants.
    pub eval: Vec<Trial>,
    /// Candidate goals.
    pub goals: Vec<Vec<f64>>,
    /// The reach trials are a 3-D pose detector's wrist (the dataset's `detections/`), not the
    /// truth; false for walks (their positions are a person detector's at every level, which
    /// the walking settings assume).
    pub detections: bool,
}

fn by_participant(
    all: Vec<(usize, Trial)>,
    dir: &Path,
) -> Result<(Vec<Trial>, Vec<Trial>), DataError> {
    let max_p = all.iter().map(|(p, _)| *p).max().unwrap_or(0);
    let calib = max_p.div_ceil(2).max(1);
    let (train, eval): (Vec<_>, Vec<_>) = all.into_iter().partition(|(p, _)| *p < calib);
    if train.is_empty() || eval.is_empty() {
        return Err(DataError::path(
            dir,
            "needs at least 2 participants (training and evaluation halves)",
        ));
    }
    Ok((
        train.into_iter().map(|(_, t)| t).collect(),
        eval.into_iter().map(|(_, t)| t).collect(),
    ))
}
use crate::grasp_data::DataError;
use crate::grasp_data::io::manifest_rows;

/// Positions of the named columns in a header row, or an error naming the first missing one.
fn column_indices(
    file: &Path,
    headers: &csv::StringRecord,
    cols: &[&str],
) -> Result<Vec<usize>, DataError> {
    cols.iter()
        .map(|c| {
            headers
                .iter()
                .position(|h| h == *c)
                .ok_or_else(|| DataError::at(file, 1, format!("no column '{c}'")))
        })
        .collect()
}

fn read_rows(file: &Path, cols: &[&str]) -> Result<Vec<Vec<f64>>, DataError> {
    let mut r = csv::Reader::from_path(file).map_err(|e| DataError::path(file, e))?;
    let headers = r
        .headers()
        .map_err(|e| DataError::at(file, 1, e.to_string()))?
        .clone();
    let idx = column_indices(file, &headers, cols)?;
    let mut rows = Vec::new();
    for (i, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| DataError::at(file, i + 2, e.to_string()))?;
        let row = idx
            .iter()
            .map(|&k| {
                let cell = rec.get(k).unwrap_or("").trim();
                match cell.parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    _ => Err(DataError::at(
                        file,
                        i + 2,
                        format!(
                            "column '{}': '{cell}' is not a finite number",
                            headers.get(k).unwrap_or("?")
                        ),
                    )),
                }
            })
            .collect::<Result<Vec<f64>, _>>()?;
        rows.push(row);
    }
    Ok(rows)
}

fn config(dir: &Path) -> Result<hrigym_sim::human::dataset::DatasetConfig, DataError> {
    let file = dir.join("config.toml");
    let text = std::fs::read_to_string(&file).map_err(|e| DataError::path(&file, e))?;
    toml::from_str(&text).map_err(|e| DataError::path(&file, e))
}

fn parse_index(file: &Path, line: usize, v: &str) -> Result<usize, DataError> {
    v.trim()
        .parse::<usize>()
        .ok()
        .filter(|i| *i <= MAX_INDEX)
        .ok_or_else(|| {
            DataError::at(
                file,
                line,
                format!("'{v}' is not an index in 0..={MAX_INDEX}"),
            )
        })
}

/// Largest participant, goal or destination index a manifest may name: a study has far fewer,
/// and a larger one would only size the tables after it.
const MAX_INDEX: usize = 100_000;

/// Walking trials and the 9 destinations.
pub fn load_walk(dir: &Path) -> Result<Split, DataError> {
    let (_, rows) = manifest_rows(dir, &["file", "participant", "destination"])?;
    let goals: Vec<Vec<f64>> = config(dir)?
        .walk
        .destinations
        .iter()
        .map(|d| d.to_vec())
        .collect();
    let manifest = dir.join("manifest.csv");
    let mut all = Vec::new();
    for (line, r) in &rows {
        let line = *line;
        let p = parse_index(&manifest, line, &r[1])?;
        let goal = parse_index(&manifest, line, &r[2])?;
        if goal >= goals.len() {
            return Err(DataError::at(
                &manifest,
                line,
                format!(
                    "destination {goal} is not among the {} destinations",
                    goals.len()
                ),
            ));
        }
        let samples = read_rows(&dir.join(&r[0]), &["t", "x", "y"])?
            .into_iter()
            .map(|v| (v[0], vec![v[1], v[2]]))
            .collect::<Vec<_>>();
        if samples.len() < 2 {
            return Err(DataError::path(
                &dir.join(&r[0]),
                "has fewer than 2 samples",
            ));
        }
        all.push((
            p,
            Trial {
                id: r[0].clone(),
                participant: p,
                goal,
                samples,
                gaze: Vec::new(),
            },
        ));
    }
    if all.is_empty() {
        return Err(DataError::path(&manifest, "lists no paths"));
    }
    let (train, eval) = by_participant(all, dir)?;
    Ok(Split {
        train,
        eval,
        goals,
        detections: false,
    })
}

/// The eye tracker's columns of a gaze CSV: the timestamp and everything after the ground truth
/// in `hrigym_sim::human::dataset::GAZE_HEADER` (eye position, direction, confidence); the true
/// fixation columns are never read.
fn gaze_columns() -> Vec<&'static str> {
    use hrigym_sim::human::dataset::GAZE_HEADER;
    let first_observed = GAZE_HEADER
        .iter()
        .position(|c| *c == "eye_x")
        .expect("GAZE_HEADER names eye_x");
    std::iter::once("timestamp")
        .chain(GAZE_HEADER[first_observed..].iter().copied())
        .collect()
}

/// The tracker samples of one gaze CSV; a direction of confidence above 0 must be a unit vector.
pub fn read_gaze(file: &Path) -> Result<Vec<GazeObs>, DataError> {
    let rows = read_rows(file, &gaze_columns())?;
    let mut out: Vec<GazeObs> = Vec::with_capacity(rows.len());
    for (i, v) in rows.iter().enumerate() {
        let line = i + 2;
        if !(0.0..=1.0).contains(&v[7]) {
            return Err(DataError::at(
                file,
                line,
                format!("confidence {} is outside [0, 1]", v[7]),
            ));
        }
        if out.last().is_some_and(|g| v[0] < g.t) {
            return Err(DataError::at(file, line, "timestamp goes backwards"));
        }
        let d = [v[4], v[5], v[6]];
        let norm = d.iter().map(|x| x * x).sum::<f64>().sqrt();
        let direction = if v[7] > 0.0 {
            if (norm - 1.0).abs() > 1e-3 {
                return Err(DataError::at(
                    file,
                    line,
                    format!("gaze direction has norm {norm:.4}, expected a unit vector"),
                ));
            }
            Some(d)
        } else {
            None
        };
        out.push(GazeObs {
            t: v[0],
            eye: [v[1], v[2], v[3]],
            direction,
            confidence: v[7],
        });
    }
    Ok(out)
}

/// Reach trials and goals calibrated on the training participants: the wrist's truth, or the 3-D
/// detector's wrist where the dataset has one (`detections/`, the `study` level).
pub fn load_reach(dir: &Path) -> Result<Split, DataError> {
    let (_, rows) = manifest_rows(dir, &["file", "participant", "goal"])?;
    let detected = dir.join("detections");
    let manifest = dir.join("manifest.csv");
    let mut all = Vec::new();
    for (line, r) in &rows {
        let line = *line;
        let p = parse_index(&manifest, line, &r[1])?;
        let goal = parse_index(&manifest, line, &r[2])?;
        let name = Path::new(&r[0])
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let file = dir.join("truth").join(&name);
        let rows = read_rows(
            &file,
            &["timestamp", "wrist_x", "wrist_y", "wrist_z", "phase"],
        )?;
        // Where the dataset has a 3-D detector's wrist (`detections/`), the trial is what it
        // detected from movement onset on (the truth's first moving frame); else the truth.
        let samples: Vec<(f64, Vec<f64>)> = if detected.is_dir() {
            let onset = rows
                .iter()
                .find(|v| v[4] > 0.0)
                .map_or(f64::INFINITY, |v| v[0]);
            read_rows(
                &detected.join(&name),
                &["timestamp", "wrist_x", "wrist_y", "wrist_z"],
            )?
            .into_iter()
            .filter(|v| v[0] >= onset)
            .map(|v| (v[0], vec![v[1], v[2], v[3]]))
            .collect()
        } else {
            rows.iter()
                .filter(|v| v[4] > 0.0)
                .map(|v| (v[0], vec![v[1], v[2], v[3]]))
                .collect()
        };
        if samples.len() < 2 {
            return Err(DataError::path(
                &file,
                "has fewer than 2 samples after onset",
            ));
        }
        let gaze = if dir.join("gaze").is_dir() {
            read_gaze(&dir.join("gaze").join(&name))?
        } else {
            Vec::new()
        };
        all.push((
            p,
            Trial {
                id: name,
                participant: p,
                goal,
                samples,
                gaze,
            },
        ));
    }
    if all.is_empty() {
        return Err(DataError::path(&manifest, "lists no movements"));
    }
    let ngoals = all.iter().map(|(_, t)| t.goal + 1).max().unwrap_or(0);
    let (train, eval) = by_participant(all, dir)?;
    let mut goals = vec![vec![0.0; 3]; ngoals];
    let mut counts = vec![0usize; ngoals];
    for t in &train {
        let end = &t.samples[t.samples.len() - 1].1;
        for k in 0..3 {
            goals[t.goal][k] += end[k];
        }
        counts[t.goal] += 1;
    }
    for (g, c) in goals.iter_mut().zip(&counts) {
        if *c == 0 {
            return Err(DataError::path(
                dir,
                "a goal has no movement among the training participants",
            ));
        }
        g.iter_mut().for_each(|v| *v /= *c as f64);
    }
    Ok(Split {
        train,
        eval,
        goals,
        detections: detected.is_dir(),
    })
}

/// Splits `trials` (a training half) by participant: the last `k` participants are held out
/// for validation. Returns (fit, held out); `k` must leave at least one participant to fit.
pub fn hold_out(trials: Vec<Trial>, k: usize) -> Result<(Vec<Trial>, Vec<Trial>), Error> {
    let mut participants: Vec<usize> = trials.iter().map(|t| t.participant).collect();
    participants.sort_unstable();
    participants.dedup();
    if k >= participants.len() {
        return Err(Error::bad(
            "learner.validation_participants",
            format!(
                "{k}: the training half has only {} participants",
                participants.len()
            ),
        ));
    }
    let held = &participants[participants.len() - k..];
    let (val, fit): (Vec<_>, Vec<_>) = trials
        .into_iter()
        .partition(|t| held.contains(&t.participant));
    Ok((fit, val))
}
