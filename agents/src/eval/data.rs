//! Loading evaluation trials from hrigym datasets.
//!
//! Contract: [`load_walk`] reads a walking dataset (`manifest.csv` with file and destination,
//! `paths/*.csv` of t, x, y, and `config.toml` with the destinations). [`load_reach`] reads a
//! grasp or handover dataset's ground-truth wrist paths (`truth/*.csv`, metres) from movement onset
//! on; its goals are the mean final wrist positions per goal of the calibration participants
//! (the first half), and the trials are the other participants' movements, so no trial's own
//! end informs the goals. Errors name the file and line.

use std::path::Path;

use super::Trial;
use crate::grasp_data::DataError;

fn read_rows(file: &Path, cols: &[&str]) -> Result<Vec<Vec<f64>>, DataError> {
    let mut r = csv::Reader::from_path(file).map_err(|e| DataError::path(file, e))?;
    let headers = r
        .headers()
        .map_err(|e| DataError::at(file, 1, e.to_string()))?
        .clone();
    let idx: Vec<usize> = cols
        .iter()
        .map(|c| {
            headers
                .iter()
                .position(|h| h == *c)
                .ok_or_else(|| DataError::at(file, 1, format!("no column '{c}'")))
        })
        .collect::<Result<_, _>>()?;
    let mut rows = Vec::new();
    for (i, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| DataError::at(file, i + 2, e.to_string()))?;
        let row = idx
            .iter()
            .map(|&k| {
                rec.get(k).unwrap_or("").trim().parse::<f64>().map_err(|_| {
                    DataError::at(
                        file,
                        i + 2,
                        format!("column '{}' is not a number", headers.get(k).unwrap_or("?")),
                    )
                })
            })
            .collect::<Result<Vec<f64>, _>>()?;
        rows.push(row);
    }
    Ok(rows)
}

fn read_manifest(dir: &Path, cols: &[&str]) -> Result<Vec<Vec<String>>, DataError> {
    if !dir.is_dir() {
        return Err(DataError::path(dir, "is not a folder"));
    }
    let file = dir.join("manifest.csv");
    let mut r = csv::Reader::from_path(&file)
        .map_err(|_| DataError::path(dir, "is not an hrigym dataset: no manifest.csv"))?;
    let headers = r
        .headers()
        .map_err(|e| DataError::at(&file, 1, e.to_string()))?
        .clone();
    let idx: Vec<usize> = cols
        .iter()
        .map(|c| {
            headers
                .iter()
                .position(|h| h == *c)
                .ok_or_else(|| DataError::at(&file, 1, format!("no column '{c}'")))
        })
        .collect::<Result<_, _>>()?;
    r.records()
        .enumerate()
        .map(|(i, rec)| {
            let rec = rec.map_err(|e| DataError::at(&file, i + 2, e.to_string()))?;
            Ok(idx
                .iter()
                .map(|&k| rec.get(k).unwrap_or("").to_string())
                .collect())
        })
        .collect()
}

fn config(dir: &Path) -> Result<hrigym_sim::human::dataset::DatasetConfig, DataError> {
    let file = dir.join("config.toml");
    let text = std::fs::read_to_string(&file).map_err(|e| DataError::path(&file, e))?;
    toml::from_str(&text).map_err(|e| DataError::path(&file, e))
}

fn parse_index(file: &Path, line: usize, v: &str) -> Result<usize, DataError> {
    v.trim()
        .parse()
        .map_err(|_| DataError::at(file, line, format!("'{v}' is not an index")))
}

/// Walking trials and the 9 destinations.
pub fn load_walk(dir: &Path) -> Result<(Vec<Trial>, Vec<Vec<f64>>), DataError> {
    let rows = read_manifest(dir, &["file", "destination"])?;
    let goals: Vec<Vec<f64>> = config(dir)?
        .walk
        .destinations
        .iter()
        .map(|d| d.to_vec())
        .collect();
    let manifest = dir.join("manifest.csv");
    let mut trials = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        let goal = parse_index(&manifest, i + 2, &r[1])?;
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
        trials.push(Trial {
            id: r[0].clone(),
            goal,
            samples,
        });
    }
    if trials.is_empty() {
        return Err(DataError::path(&manifest, "lists no paths"));
    }
    Ok((trials, goals))
}

/// Reach trials (evaluation participants) and calibrated goals.
pub fn load_reach(dir: &Path) -> Result<(Vec<Trial>, Vec<Vec<f64>>), DataError> {
    let rows = read_manifest(dir, &["file", "participant", "goal"])?;
    let manifest = dir.join("manifest.csv");
    let mut all = Vec::new();
    let mut max_p = 0;
    for (i, r) in rows.iter().enumerate() {
        let p = parse_index(&manifest, i + 2, &r[1])?;
        let goal = parse_index(&manifest, i + 2, &r[2])?;
        max_p = max_p.max(p);
        let name = Path::new(&r[0])
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let file = dir.join("truth").join(&name);
        let rows = read_rows(
            &file,
            &["timestamp", "wrist_x", "wrist_y", "wrist_z", "phase"],
        )?;
        let samples: Vec<(f64, Vec<f64>)> = rows
            .iter()
            .filter(|v| v[4] > 0.0)
            .map(|v| (v[0], vec![v[1], v[2], v[3]]))
            .collect();
        if samples.len() < 2 {
            return Err(DataError::path(
                &file,
                "has fewer than 2 samples after onset",
            ));
        }
        all.push((
            p,
            Trial {
                id: name,
                goal,
                samples,
            },
        ));
    }
    let ngoals = all.iter().map(|(_, t)| t.goal + 1).max().unwrap_or(0);
    let calib = max_p.div_ceil(2).max(1);
    let mut goals = vec![vec![0.0; 3]; ngoals];
    let mut counts = vec![0usize; ngoals];
    for (p, t) in &all {
        if *p < calib {
            let end = &t.samples[t.samples.len() - 1].1;
            for k in 0..3 {
                goals[t.goal][k] += end[k];
            }
            counts[t.goal] += 1;
        }
    }
    for (g, c) in goals.iter_mut().zip(&counts) {
        if *c == 0 {
            return Err(DataError::path(
                dir,
                "a goal has no calibration movement (need at least 2 participants)",
            ));
        }
        g.iter_mut().for_each(|v| *v /= *c as f64);
    }
    let trials: Vec<Trial> = all
        .into_iter()
        .filter(|(p, _)| *p >= calib)
        .map(|(_, t)| t)
        .collect();
    if trials.is_empty() {
        return Err(DataError::path(
            dir,
            "no evaluation participants (need at least 2 participants)",
        ));
    }
    Ok((trials, goals))
}
