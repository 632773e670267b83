//! Reading the grasp study's files: the per-movement OpenPose CSV and the manifest.
//!
//! Contract: [`read_movement`] accepts exactly the layout of [infogail-thesis]'s Table 4.2 (sequence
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

/// Largest magnitude a pixel coordinate may have (px): anything larger is a corrupt cell, not an
/// image point.
pub const MAX_PIXEL: f64 = 1e6;
/// Largest timestamp (s) and sequence number a movement may have.
pub const MAX_TIME: f64 = 1e6;

/// Parses cell `col` (0-based; `name` from the header) as a finite number within `range`.
fn parse_cell(
    file: &Path,
    line: usize,
    col: usize,
    name: &str,
    cell: &str,
    range: std::ops::RangeInclusive<f64>,
) -> Result<f64, DataError> {
    let at =
        |what: String| DataError::at(file, line, format!("column {} ({name}): {what}", col + 1));
    let c = cell.trim();
    if c.is_empty() {
        return Err(at("empty cell (a cut or truncated row?)".into()));
    }
    let v = c
        .parse::<f64>()
        .map_err(|_| at(format!("'{cell}' is not a number")))?;
    if !v.is_finite() {
        return Err(at(format!("'{cell}' is not a finite number")));
    }
    if !range.contains(&v) {
        return Err(at(format!(
            "{v} is outside {}..{}",
            range.start(),
            range.end()
        )));
    }
    Ok(v)
}

/// Reads one movement CSV.
pub fn read_movement(file: &Path) -> Result<Vec<RawFrame>, DataError> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_path(file)
        .map_err(|e| DataError::path(file, e))?;
    let mut frames = Vec::new();
    let mut names: Vec<String> = Vec::new();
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
            names = rec.iter().map(|h| h.trim().to_string()).collect();
            // The columns are read by position: a file whose header names them otherwise (a
            // swapped or renamed keypoint) would be read as the wrong points.
            let want = hrigym_sim::human::dataset::movement_header();
            if let Some(k) = (0..COLUMNS).find(|&k| names[k] != want[k]) {
                return Err(DataError::at(
                    file,
                    1,
                    format!(
                        "column {}: header '{}' where '{}' was expected ([infogail-thesis]'s keypoint layout)",
                        k + 1,
                        names[k],
                        want[k]
                    ),
                ));
            }
            continue;
        }
        let seq = parse_cell(file, line, 0, &names[0], &rec[0], 0.0..=MAX_TIME)?;
        if seq.fract() != 0.0 {
            return Err(DataError::at(
                file,
                line,
                format!("column 1: sequence number '{}' is not an integer", &rec[0]),
            ));
        }
        let t = parse_cell(file, line, 1, &names[1], &rec[1], 0.0..=MAX_TIME)?;
        let mut points = [[0.0; 3]; KEYPOINTS];
        for (k, p) in points.iter_mut().enumerate() {
            for (j, v) in p.iter_mut().enumerate() {
                let col = 2 + 3 * k + j;
                let range = if j == 0 {
                    0.0..=1.0
                } else {
                    -MAX_PIXEL..=MAX_PIXEL
                };
                *v = parse_cell(file, line, col, &names[col], &rec[col], range)?;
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
/// wrong number of cells, a value of the first column (the file) listed twice.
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
    let mut rows: Vec<ManifestRow> = Vec::new();
    let mut seen = std::collections::HashMap::new();
    for (i, rec) in reader.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| DataError::at(&file, line, e.to_string()))?;
        if let Some(first) = seen.insert(rec[idx[0]].trim().to_string(), line)
            && rec.len() == headers.len()
        {
            return Err(DataError::at(
                &file,
                line,
                format!(
                    "{} '{}' is listed again (first at line {first}); each movement once",
                    cols[0],
                    rec[idx[0]].trim()
                ),
            ));
        }
        if rec.len() != headers.len() {
            return Err(DataError::at(
                &file,
                line,
                format!("{} columns, expected {}", rec.len(), headers.len()),
            ));
        }
        // A listed file lies inside the dataset's folder: a relative path of plain names.
        let listed = rec[idx[0]].trim();
        let inside = !listed.is_empty()
            && Path::new(listed)
                .components()
                .all(|c| matches!(c, std::path::Component::Normal(_)));
        if !inside {
            return Err(DataError::at(
                &file,
                line,
                format!(
                    "{} '{listed}' leaves the dataset's folder: expected a relative path such as movements/NAME.csv",
                    cols[0]
                ),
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
            object_size: r[2]
                .parse::<f64>()
                .ok()
                .filter(|s| s.is_finite() && *s > 0.0 && *s < 1.0)
                .ok_or_else(|| {
                    DataError::at(
                        &file,
                        line,
                        format!(
                            "object_size '{}': expected an object's size in metres, above 0 and below 1",
                            r[2]
                        ),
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
