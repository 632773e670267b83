//! Calibration of a dataset against the published human-motion statistics.
//!
//! Contract: [`calibrate`] reads a dataset folder made by [`super::dataset::generate`] (its
//! manifest, `truth/` and, where present, `truth/variation.csv`; for walks its `paths/`) and
//! returns the statistics a study of human reaching or walking reports, each beside its
//! published value and source ([`Statistic`]); [`Calibration::markdown`] prints them as a table.
//! Measurements come from the recorded kinematics (60 Hz truth of the wrist; the walk's
//! detections), not from the generator's parameters, so they show what a user of the data sees.

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::{SimError, SimResult};

/// One measured statistic beside its published value.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Statistic {
    /// What is measured.
    pub name: String,
    /// Our value.
    pub ours: f64,
    /// The published value or range, as text.
    pub published: String,
    /// Its source (`human-study.md` section, tag, paper).
    pub source: String,
}

/// The statistics of one dataset.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Calibration {
    /// Dataset kind (`grasp` or `walk`).
    pub kind: String,
    /// Level the dataset was made at.
    pub level: String,
    /// Movements or paths read.
    pub trials: usize,
    /// The statistics.
    pub stats: Vec<Statistic>,
}

impl Calibration {
    /// A Markdown table of the statistics.
    pub fn markdown(&self) -> String {
        let mut s = format!(
            "{} data, level {} ({} trials)\n\n| statistic | ours | published | source |\n|---|---|---|---|\n",
            self.kind, self.level, self.trials
        );
        for st in &self.stats {
            s.push_str(&format!(
                "| {} | {} | {} | {} |\n",
                st.name,
                show(st.ours),
                st.published,
                st.source
            ));
        }
        s
    }
}

fn show(x: f64) -> String {
    if x.is_nan() {
        "n/a".into()
    } else if x.abs() >= 100.0 || x == 0.0 {
        format!("{x:.0}")
    } else if x.abs() >= 1.0 {
        format!("{x:.2}")
    } else {
        format!("{x:.3}")
    }
}

fn bad(path: &Path, message: impl std::fmt::Display) -> SimError {
    SimError::bad("dataset", format!("{}: {message}", path.display()))
}

/// Rows of a CSV file as maps from column name to text.
fn read_csv(path: &Path) -> SimResult<Vec<BTreeMap<String, String>>> {
    let mut r = csv::Reader::from_path(path).map_err(|e| bad(path, e))?;
    let headers = r.headers().map_err(|e| bad(path, e))?.clone();
    r.records()
        .map(|rec| {
            let rec = rec.map_err(|e| bad(path, e))?;
            Ok(headers
                .iter()
                .zip(rec.iter())
                .map(|(h, v)| (h.to_string(), v.to_string()))
                .collect())
        })
        .collect()
}

fn num(path: &Path, row: &BTreeMap<String, String>, col: &str) -> SimResult<f64> {
    let v = row
        .get(col)
        .ok_or_else(|| bad(path, format!("has no column {col:?}")))?;
    v.parse()
        .map_err(|_| bad(path, format!("column {col:?}: {v:?} is not a number")))
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.iter().sum::<f64>() / v.len() as f64
}

fn sd(v: &[f64]) -> f64 {
    if v.len() < 2 {
        return f64::NAN;
    }
    let m = mean(v);
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
}

/// Least-squares line y = a + b x and its r^2.
pub fn fit_line(x: &[f64], y: &[f64]) -> (f64, f64, f64) {
    let (mx, my) = (mean(x), mean(y));
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let syy: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
    let b = sxy / sxx;
    (my - b * mx, b, sxy * sxy / (sxx * syy))
}

/// Speeds of a sampled path (central differences over one sample each side): (t, speed).
pub fn speeds(samples: &[(f64, [f64; 3])]) -> Vec<(f64, f64)> {
    samples
        .windows(3)
        .map(|w| {
            let dt = w[2].0 - w[0].0;
            let d: f64 = (0..3).map(|k| (w[2].1[k] - w[0].1[k]).powi(2)).sum();
            (w[1].0, d.sqrt() / dt.max(1e-9))
        })
        .collect()
}

/// Whether a speed profile has more than one peak: a dip below half of the lower of two
/// surrounding speeds that both exceed 30 % of the peak speed.
pub fn has_extra_peak(speed: &[f64]) -> bool {
    let peak = speed.iter().copied().fold(0.0, f64::max);
    let mut best_before = 0.0f64;
    let mut low_since = f64::INFINITY;
    for &v in speed {
        if best_before >= 0.3 * peak && v >= 0.3 * peak && low_since < 0.5 * best_before.min(v) {
            return true;
        }
        if v > best_before {
            best_before = v;
            low_since = f64::INFINITY;
        } else {
            low_since = low_since.min(v);
        }
    }
    false
}

/// Maximum horizontal distance of a path from the line through its ends, over the horizontal
/// distance between its ends (the lift of a reach is left out: curvature is measured in the
/// plane of the table).
pub fn max_lateral_ratio(points: &[[f64; 3]]) -> f64 {
    let (a, b) = (points[0], points[points.len() - 1]);
    let d: [f64; 3] = [b[0] - a[0], b[1] - a[1], 0.0];
    let len = (d.iter().map(|x| x * x).sum::<f64>()).sqrt().max(1e-9);
    let u = d.map(|x| x / len);
    points
        .iter()
        .map(|p| {
            let r: [f64; 3] = [p[0] - a[0], p[1] - a[1], 0.0];
            let along: f64 = (0..3).map(|k| r[k] * u[k]).sum();
            let perp: f64 = (0..3).map(|k| (r[k] - along * u[k]).powi(2)).sum();
            perp.sqrt()
        })
        .fold(0.0, f64::max)
        / len
}

/// Reads the dataset in `dir` and measures it; see the module docs.
pub fn calibrate(dir: &Path) -> SimResult<Calibration> {
    let cfg_path = dir.join("config.toml");
    let text = std::fs::read_to_string(&cfg_path).map_err(|e| bad(&cfg_path, e))?;
    let cfg = super::dataset::DatasetConfig::from_toml(&text, &cfg_path.display().to_string())?;
    match cfg.kind {
        super::dataset::DatasetKind::Walk => walk_stats(dir, &cfg),
        _ => reach_stats(dir, &cfg),
    }
}

fn stat(name: &str, ours: f64, published: &str, source: &str) -> Statistic {
    Statistic {
        name: name.into(),
        ours,
        published: published.into(),
        source: source.into(),
    }
}

/// Between- and within-participant coefficients of variation of `value` over cells
/// (participant, condition): within = mean over cells of sd/mean; between = sd of the
/// participants' means over the grand mean.
fn cvs(rows: &[(usize, String, f64)]) -> (f64, f64) {
    let mut cells: BTreeMap<(usize, String), Vec<f64>> = BTreeMap::new();
    let mut people: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
    for (p, c, v) in rows {
        cells.entry((*p, c.clone())).or_default().push(*v);
        people.entry(*p).or_default().push(*v);
    }
    let within: Vec<f64> = cells
        .values()
        .filter(|v| v.len() > 1)
        .map(|v| sd(v) / mean(v))
        .collect();
    let means: Vec<f64> = people.values().map(|v| mean(v)).collect();
    (mean(&within), sd(&means) / mean(&means))
}

fn reach_stats(dir: &Path, cfg: &super::dataset::DatasetConfig) -> SimResult<Calibration> {
    let manifest = dir.join("manifest.csv");
    let rows = read_csv(&manifest)?;
    let summary_path = dir.join("truth").join("summary.csv");
    let summary: BTreeMap<String, BTreeMap<String, String>> = read_csv(&summary_path)?
        .into_iter()
        .map(|r| (r.get("file").cloned().unwrap_or_default(), r))
        .collect();
    let (mut mt_rows, mut ids, mut mts) = (Vec::new(), Vec::new(), Vec::new());
    let (mut peak_rel, mut peak_speed, mut lateral, mut extra) =
        (Vec::new(), Vec::new(), Vec::new(), 0usize);
    let (mut mga_rel, mut sizes, mut mgas) = (Vec::new(), Vec::new(), Vec::new());
    let mut mga_by_person: BTreeMap<usize, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    let mut mga_cells: BTreeMap<(usize, String), Vec<f64>> = BTreeMap::new();
    for r in &rows {
        let file_col = r
            .get("file")
            .ok_or_else(|| bad(&manifest, "has no column \"file\""))?;
        let name = Path::new(file_col)
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let p = num(&manifest, r, "participant")? as usize;
        let size = num(&manifest, r, "object_size")?;
        let goal = num(&manifest, r, "goal")?;
        let cond = format!("{size}-{goal}");
        let truth_path = dir.join("truth").join(&name);
        let truth = read_csv(&truth_path)?;
        let mut samples = Vec::new();
        for t in &truth {
            if num(&truth_path, t, "phase")? > 0.0 {
                samples.push((
                    num(&truth_path, t, "timestamp")?,
                    [
                        num(&truth_path, t, "wrist_x")?,
                        num(&truth_path, t, "wrist_y")?,
                        num(&truth_path, t, "wrist_z")?,
                    ],
                ));
            }
        }
        if samples.len() < 5 {
            return Err(bad(&truth_path, "has fewer than 5 samples after onset"));
        }
        if let Some(s) = summary.get(&name) {
            let mt = num(&summary_path, s, "movement_time")?;
            let onset = num(&summary_path, s, "onset")?;
            mts.push(mt);
            ids.push(num(&summary_path, s, "index_of_difficulty")?);
            mt_rows.push((p, cond.clone(), mt));
            let v = speeds(&samples);
            let (tp, vp) = v
                .iter()
                .copied()
                .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
            peak_rel.push((tp - onset) / mt);
            peak_speed.push(vp);
            extra += usize::from(has_extra_peak(&v.iter().map(|x| x.1).collect::<Vec<_>>()));
            let pts: Vec<[f64; 3]> = samples.iter().map(|s| s.1).collect();
            lateral.push(max_lateral_ratio(&pts));
            let mga = num(&summary_path, s, "mga")?;
            mga_rel.push((num(&summary_path, s, "t_mga")? - onset) / mt);
            sizes.push(size);
            mgas.push(mga);
            let e = mga_by_person.entry(p).or_default();
            e.0.push(size);
            e.1.push(mga);
            mga_cells.entry((p, cond)).or_default().push(mga);
        }
    }
    let n = mts.len();
    let (within, between) = cvs(&mt_rows);
    let (a, b, r2) = fit_line(&ids, &mts);
    let (_, slope, _) = fit_line(&sizes, &mgas);
    let slopes: Vec<f64> = mga_by_person
        .values()
        .map(|(x, y)| fit_line(x, y).1)
        .collect();
    let mga_within: Vec<f64> = mga_cells
        .values()
        .filter(|v| v.len() > 1)
        .map(|v| sd(v))
        .collect();
    let mut stats = vec![
        stat(
            "movement time, mean (s)",
            mean(&mts),
            "0.6-1.0 for 30-40 cm reach-to-grasp",
            "human-motion.md",
        ),
        stat(
            "MT within-participant CV",
            within,
            "0.05-0.10",
            "human-study.md §1 [A]",
        ),
        stat(
            "MT between-participant CV",
            between,
            "0.15-0.25",
            "human-study.md §1 [A]",
        ),
        stat(
            "Fitts slope b (s/bit)",
            b,
            "~0.1 (stylus 0.095; grasping slower)",
            "Fitts 1954; human-motion.md",
        ),
        stat("Fitts intercept a (s)", a, "-", "-"),
        stat("Fitts r^2 over all reaches", r2, "-", "-"),
        stat(
            "relative time of peak wrist speed",
            mean(&peak_rel),
            "~0.40 (SD 0.05)",
            "human-study.md §1 Jeannerod 1984 [V], value [A]",
        ),
        stat(
            "SD of relative peak-speed time",
            sd(&peak_rel),
            "0.05",
            "human-study.md §1 [A]",
        ),
        stat(
            "peak wrist speed (m/s)",
            mean(&peak_speed),
            "~0.70 for 0.30 m in 0.8 s",
            "human-study.md §1 [D/A]",
        ),
        stat(
            "peak speed between-trial CV",
            sd(&peak_speed) / mean(&peak_speed),
            "0.15-0.20 (between participants)",
            "human-study.md §1 [A]",
        ),
        stat(
            "max horizontal lateral deviation / path length",
            mean(&lateral),
            "0.03-0.10",
            "human-study.md §1 [A]",
        ),
        stat(
            "share of reaches with an extra velocity peak",
            extra as f64 / n.max(1) as f64,
            "~0.10",
            "human-study.md §1-2 [A]",
        ),
        stat(
            "relative time of MGA",
            mean(&mga_rel),
            "~0.67 (SD 0.08)",
            "human-study.md §1 Hu 2005 [V]",
        ),
        stat(
            "MGA slope against size (mm/mm)",
            slope,
            "~0.8 (0.6-1.0)",
            "human-study.md §1 [A]; Smeets & Brenner 1999",
        ),
        stat(
            "between-participant SD of the MGA slope",
            sd(&slopes),
            "0.10",
            "human-study.md §1 [A]",
        ),
        stat(
            "within-participant SD of MGA (mm)",
            1000.0 * mean(&mga_within),
            "3-6, independent of size",
            "human-study.md §1 Ganel 2008 [V qual.], [A]",
        ),
    ];
    let var_path = dir.join("truth").join("variation.csv");
    let switched = if var_path.is_file() {
        let v = read_csv(&var_path)?;
        let mut k = 0.0;
        for r in &v {
            k += num(&var_path, r, "switched")?;
        }
        k / v.len().max(1) as f64
    } else {
        0.0
    };
    stats.push(stat(
        "share of reaches with a mid-reach goal switch",
        switched,
        "0.02-0.05",
        "human-study.md §2 [A]",
    ));
    Ok(Calibration {
        kind: format!("{:?}", cfg.kind).to_lowercase(),
        level: cfg.level.name().into(),
        trials: n,
        stats,
    })
}

fn walk_stats(dir: &Path, cfg: &super::dataset::DatasetConfig) -> SimResult<Calibration> {
    let manifest = dir.join("manifest.csv");
    let rows = read_csv(&manifest)?;
    let (mut speed_rows, mut lengths, mut durations, mut counts) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for r in &rows {
        let p = num(&manifest, r, "participant")? as usize;
        let length = num(&manifest, r, "length")?;
        let duration = num(&manifest, r, "duration")?;
        let file_col = r
            .get("file")
            .ok_or_else(|| bad(&manifest, "has no column \"file\""))?;
        let path = dir.join(file_col);
        counts.push(read_csv(&path)?.len() as f64);
        lengths.push(length);
        durations.push(duration);
        speed_rows.push((
            p,
            num(&manifest, r, "destination")?.to_string(),
            length / duration,
        ));
    }
    let speeds: Vec<f64> = speed_rows.iter().map(|r| r.2).collect();
    let mut people: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
    for (p, _, v) in &speed_rows {
        people.entry(*p).or_default().push(*v);
    }
    let means: Vec<f64> = people.values().map(|v| mean(v)).collect();
    // Destinations whose headings from the source are within 2 degrees of another's.
    let heading = |d: &[f64; 2]| (d[1] - cfg.walk.source[1]).atan2(d[0] - cfg.walk.source[0]);
    let ds = &cfg.walk.destinations;
    let shared = ds
        .iter()
        .filter(|a| {
            ds.iter().any(|b| {
                !std::ptr::eq(*a, b) && (heading(a) - heading(b)).abs() < 2f64.to_radians()
            })
        })
        .count();
    let stats = vec![
        stat(
            "walking speed incl. gait initiation, mean (m/s)",
            mean(&speeds),
            "1.31 usual (95 % CI 1.27-1.35)",
            "human-study.md §5 Murtagh 2020 [V]",
        ),
        stat(
            "between-participant SD of speed (m/s)",
            sd(&means),
            "0.15-0.20 (young adults)",
            "human-study.md §5 [A]",
        ),
        stat("path length, mean (m)", mean(&lengths), "-", "-"),
        stat("walking time, mean (s)", mean(&durations), "-", "-"),
        stat("detections per path, mean", mean(&counts), "-", "-"),
        stat(
            "destinations sharing a heading with another",
            shared as f64,
            "-",
            "issue 43: headings shared",
        ),
    ];
    Ok(Calibration {
        kind: "walk".into(),
        level: cfg.level.name().into(),
        trials: rows.len(),
        stats,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dip_between_two_peaks_is_an_extra_peak_and_a_bell_is_not() {
        let bell: Vec<f64> = (0..50)
            .map(|i| (std::f64::consts::PI * i as f64 / 49.0).sin())
            .collect();
        assert!(!has_extra_peak(&bell));
        let mut two = bell.clone();
        for (i, v) in two.iter_mut().enumerate().take(30).skip(20) {
            *v *= 0.1 + 0.9 * ((i as f64 - 25.0).abs() / 5.0);
        }
        assert!(has_extra_peak(&two));
    }

    #[test]
    fn lines_and_lateral_ratios_by_hand() {
        let (a, b, r2) = fit_line(&[0.0, 1.0, 2.0], &[1.0, 3.0, 5.0]);
        assert!((a - 1.0).abs() < 1e-12 && (b - 2.0).abs() < 1e-12 && (r2 - 1.0).abs() < 1e-12);
        let arc = [[0.0, 0.0, 0.0], [0.5, 0.1, 0.0], [1.0, 0.0, 0.0]];
        assert!((max_lateral_ratio(&arc) - 0.1).abs() < 1e-12);
    }
}
