//! Reading the grasp study's files: the per-movement OpenPose CSV and the manifest.
//!
//! Contract: [`read_movement`] accepts exactly the layout of seed 001's Table 4.2 (sequence
//! number, timestamp, then probability, x, y for each of the 22 keypoints, with a header row) and
//! fails with [`DataError`] naming the file and the 1-based line for a missing or wrong header, a
//! wrong column count or a non-numeric cell. It does not care who wrote the file: real recordings
//! in the same layout read the same way.

use std::path::{Path, PathBuf};

/// Number of keypoints per frame.
pub const KEYPOINTS: usize = 22;
/// Columns of a movement CSV.
pub const COLUMNS: usize = 2 + 3 * KEYPOINTS;

/// A data-reading or -writing failure, with where it happened.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    /// A problem at a file and line.
    #[error("{}:{line}: {message}", file.display())]
    At {
        /// The file.
        file: PathBuf,
        /// 1-based line (0 when not line-specific).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A problem with a folder or a whole file.
    #[error("{}: {message}", path.display())]
    Path {
        /// The file or folder.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

impl DataError {
    pub(crate) fn at(file: &Path, line: usize, message: impl Into<String>) -> Self {
        Self::At {
            file: file.to_path_buf(),
            line,
            message: message.into(),
        }
    }

    pub(crate) fn path(path: &Path, message: impl std::fmt::Display) -> Self {
        Self::Path {
            path: path.to_path_buf(),
            message: message.to_string(),
        }
    }
}

/// One frame of a movement CSV.
#[derive(Debug, Clone, PartialEq)]
pub struct RawFrame {
    /// Sequence number.
    pub seq: i64,
    /// Timestamp (s).
    pub t: f64,
    /// (probability, x, y) per keypoint.
    pub points: [[f64; 3]; KEYPOINTS],
}

fn parse_cell(file: &Path, line: usize, col: usize, cell: &str) -> Result<f64, DataError> {
    cell.trim().parse::<f64>().map_err(|_| {
        DataError::at(
            file,
            line,
            format!("column {}: '{cell}' is not a number", col + 1),
        )
    })
}

/// Reads one movement CSV.
pub fn read_movement(file: &Path) -> Result<Vec<RawFrame>, DataError> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_path(file)
        .map_err(|e| DataError::path(file, e))?;
    let mut frames = Vec::new();
    for (i, rec) in reader.records().enumerate() {
        let line = i + 1;
        let rec = rec.map_err(|e| DataError::at(file, line, e.to_string()))?;
        if rec.len() != COLUMNS {
            return Err(DataError::at(
                file,
                line,
                format!(
                    "{} columns, expected {COLUMNS} (sequence, timestamp, 22 x probability/x/y)",
                    rec.len()
                ),
            ));
        }
        if i == 0 {
            let first = rec.get(0).unwrap_or("").trim();
            if first.parse::<f64>().is_ok() {
                return Err(DataError::at(
                    file,
                    1,
                    "missing header row (expected names such as 'sequence,timestamp,RWrist_p,...')",
                ));
            }
            continue;
        }
        let seq = parse_cell(file, line, 0, &rec[0])?;
        if seq.fract() != 0.0 {
            return Err(DataError::at(
                file,
                line,
                format!("column 1: sequence number '{}' is not an integer", &rec[0]),
            ));
        }
        let t = parse_cell(file, line, 1, &rec[1])?;
        let mut points = [[0.0; 3]; KEYPOINTS];
        for (k, p) in points.iter_mut().enumerate() {
            for (j, v) in p.iter_mut().enumerate() {
                let col = 2 + 3 * k + j;
                *v = parse_cell(file, line, col, &rec[col])?;
            }
        }
        frames.push(RawFrame {
            seq: seq as i64,
            t,
            points,
        });
    }
    if frames.is_empty() {
        return Err(DataError::path(file, "has no frames (a header at most)"));
    }
    Ok(frames)
}

/// One manifest row.
#[derive(Debug, Clone, PartialEq)]
pub struct ManifestEntry {
    /// Movement CSV, relative to the dataset folder.
    pub file: String,
    /// Participant id.
    pub participant: String,
    /// Object edge (m).
    pub object_size: f64,
    /// Goal id.
    pub goal: String,
}

/// One manifest row: its 1-based line number and the chosen columns' values.
pub type ManifestRow = (usize, Vec<String>);

/// The rows of `dir/manifest.csv`, each with its 1-based line number, restricted to the
/// columns `cols` in that order (values trimmed; more columns are ignored). Errors name the
/// folder, or the file and line: not a folder, no manifest, a missing column, a row with the
/// wrong number of cells.
pub fn manifest_rows(dir: &Path, cols: &[&str]) -> Result<(PathBuf, Vec<ManifestRow>), DataError> {
    if !dir.is_dir() {
        return Err(DataError::path(dir, "is not a folder"));
    }
    let file = dir.join("manifest.csv");
    if !file.is_file() {
        return Err(DataError::path(
            dir,
            "is not an hrigym dataset: it has no manifest.csv",
        ));
    }
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(&file)
        .map_err(|e| DataError::path(&file, e))?;
    let headers = reader
        .headers()
        .map_err(|e| DataError::at(&file, 1, e.to_string()))?
        .clone();
    let idx = cols
        .iter()
        .map(|name| {
            headers
                .iter()
                .position(|h| h.trim() == *name)
                .ok_or_else(|| {
                    DataError::at(
                        &file,
                        1,
                        format!(
                            "header lacks column '{name}' (expected {})",
                            cols.join(", ")
                        ),
                    )
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut rows = Vec::new();
    for (i, rec) in reader.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| DataError::at(&file, line, e.to_string()))?;
        if rec.len() != headers.len() {
            return Err(DataError::at(
                &file,
                line,
                format!("{} columns, expected {}", rec.len(), headers.len()),
            ));
        }
        rows.push((
            line,
            idx.iter().map(|&k| rec[k].trim().to_string()).collect(),
        ));
    }
    Ok((file, rows))
}

/// Reads `manifest.csv` (columns file, participant, object_size, goal; more are ignored).
pub fn read_manifest(dir: &Path) -> Result<Vec<ManifestEntry>, DataError> {
    let (file, rows) = manifest_rows(dir, &["file", "participant", "object_size", "goal"])?;
    let mut entries = Vec::new();
    for (line, r) in rows {
        entries.push(ManifestEntry {
            file: r[0].clone(),
            participant: r[1].clone(),
            object_size: r[2].parse().map_err(|_| {
                DataError::at(
                    &file,
                    line,
                    format!("object_size '{}' is not a number", r[2]),
                )
            })?,
            goal: r[3].clone(),
        });
    }
    if entries.is_empty() {
        return Err(DataError::path(&file, "lists no movements"));
    }
    Ok(entries)
}
