//! Writing an evaluation report: Markdown, CSV tables and the config that produced them.
//!
//! Contract: [`write_report`] writes `report.md`, `metrics.csv` (one row per method and
//! fraction), `curve.csv` (accuracy on the sensitivity grid), `latency.csv`, `confusion.csv` and
//! `config.toml`, and the PNG plots `accuracy.png` and `latency.png`, into a temporary folder beside `out` and renames it into place.

use std::fmt::Write as _;
use std::fs;
use std::path::Path;

use super::MethodReport;
use crate::grasp_data::DataError;

/// Writes the report; `horizons` are the forecast RMSE's (s), `config_toml` the resolved
/// configuration, `notes` free Markdown.
pub fn write_report(
    out: &Path,
    title: &str,
    reports: &[MethodReport],
    horizons: &[f64],
    config_toml: &str,
    notes: &str,
) -> Result<(), DataError> {
    hrigym_sim::publish::publish_dir(out, DataError::path, |tmp| {
        fill(tmp, title, reports, horizons, config_toml, notes)
    })
}

fn fill(
    tmp: &Path,
    title: &str,
    reports: &[MethodReport],
    horizons: &[f64],
    config_toml: &str,
    notes: &str,
) -> Result<(), DataError> {
    let w = |name: &str, text: &str| {
        fs::write(tmp.join(name), text).map_err(|e| DataError::path(&tmp.join(name), e))
    };

    let mut md = format!("# {title}\n\n{notes}\n\n## Accuracy, availability and scores\n\n");
    md.push_str("| method | observed | availability | accuracy | accuracy (made) | NLL | Brier |");
    let mut metrics = String::from("method,fraction,availability,accuracy,accuracy_made,nll,brier");
    for h in horizons {
        let _ = write!(md, " RMSE @{h} s (m) |");
        let _ = write!(metrics, ",rmse_{h}");
    }
    md.push_str("\n|---|---|---|---|---|---|---|");
    md.push_str(&"---|".repeat(horizons.len()));
    md.push('\n');
    metrics.push('\n');
    for r in reports {
        for a in &r.at {
            let _ = write!(
                md,
                "| {} | {:.0} % | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
                r.method,
                100.0 * a.fraction,
                a.availability,
                a.accuracy,
                a.accuracy_made,
                a.nll,
                a.brier,
            );
            let _ = write!(
                metrics,
                "{},{},{},{},{},{},{}",
                r.method, a.fraction, a.availability, a.accuracy, a.accuracy_made, a.nll, a.brier,
            );
            for v in &a.rmse {
                let _ = write!(md, " {v:.3} |");
                let _ = write!(metrics, ",{v}");
            }
            md.push('\n');
            metrics.push('\n');
        }
    }
    md.push_str("\n## Sensitivity and latency\n\n| method | mean tau* | median tau* | share correct by 70 % | time left at tau* (s) | latency mean / p95 / max (us) |\n|---|---|---|---|---|---|\n");
    let mut latency = String::from("method,mean_us,p95_us,max_us\n");
    let mut curve = String::from("method,fraction,accuracy\n");
    let mut confusion = String::from("method,fraction,true_goal,predicted,count\n");
    for r in reports {
        let _ = writeln!(
            md,
            "| {} | {:.3} | {:.3} | {:.3} | {:.2} | {:.1} / {:.1} / {:.1} |",
            r.method,
            r.tau_star_mean,
            r.tau_star_median,
            r.share_correct_by_70,
            r.time_left_mean,
            r.latency_us[0],
            r.latency_us[1],
            r.latency_us[2]
        );
        let _ = writeln!(
            latency,
            "{},{},{},{}",
            r.method, r.latency_us[0], r.latency_us[1], r.latency_us[2]
        );
        for (tau, acc) in &r.curve {
            let _ = writeln!(curve, "{},{tau},{acc}", r.method);
        }
        for a in &r.at {
            for (g, row) in a.confusion.iter().enumerate() {
                for (p, c) in row.iter().enumerate() {
                    let pred = if p == row.len() - 1 {
                        "none".to_string()
                    } else {
                        p.to_string()
                    };
                    let _ = writeln!(confusion, "{},{},{g},{pred},{c}", r.method, a.fraction);
                }
            }
        }
    }
    md.push_str(
        "\n![accuracy against observed fraction](accuracy.png)\n\n![update latency](latency.png)\n",
    );
    md.push_str("\nConfusion matrices (rows: true goal; columns: predicted goal, then no prediction) are in `confusion.csv`; accuracy on the sensitivity grid in `curve.csv`.\n");
    w("report.md", &md)?;
    w("metrics.csv", &metrics)?;
    w("latency.csv", &latency)?;
    w("curve.csv", &curve)?;
    w("confusion.csv", &confusion)?;
    w("config.toml", config_toml)?;
    super::plots::accuracy_plot(&tmp.join("accuracy.png"), title, reports)?;
    super::plots::latency_plot(&tmp.join("latency.png"), reports)
}
