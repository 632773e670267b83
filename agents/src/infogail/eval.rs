//! [infogail-thesis]'s evaluation of a trained InfoGAIL (section 5.3), beside the paper's numbers and a
//! supervised baseline.
//!
//! Contract: [`evaluate`] takes a trained learner and its data folder and measures, on the
//! test split (never seen in training):
//! - the target posterior's per-pair accuracy on the expert pairs of the training split
//!   (tables 5.1 / 5.2, which the thesis reports on training pairs) and of the test split;
//! - for every test trajectory and start (0, 20, 40, 60, 80 %): one generated trajectory per
//!   code (mean actions, as long as the expert's rest), the one with the lowest action RMSE to
//!   the expert's actions from that start is chosen, and the predicted size is the argmax of
//!   the target posterior's mean probability over its pairs (tables 5.3-5.12);
//! - the [`super::baseline`] regression on the same trajectories and starts: the argmax of its
//!   mean probability over the expert's pairs from the start (the pairs InfoGAIL's choice saw).
//!
//! [`Scores`] are per-class precision, recall, F1 and support, accuracy and macro averages
//! (a class never predicted has precision 0). [`PAPER_MACRO_F1`] and [`PAPER_EXPERT`] are the
//! thesis's published values for the side-by-side tables. [`write_report`] writes `report.md`,
//! `infogail_eval.json`, `scores.csv` and PNGs of generated against expert trajectories.

use std::fmt::Write as _;
use std::path::Path;

use tch::{Kind, Tensor};

use super::baseline::{Baseline, BaselineConfig};
use super::data::{DatasetId, FeatureSet, GraspSet};
use super::generate::{Spec, generate};
use super::nets::Nets;
use super::plots::{Series, lines_png};
use crate::error::Error;
use crate::grasp_data::mdp::START_FRACTIONS;
use crate::infogail::learner::InfoGailLearner;

/// [infogail-thesis]'s macro-average F1 per start (0-80 %): tables 5.3-5.7 (A) and 5.8-5.12 (B),
/// columns "All" and "Aper.".
pub const PAPER_MACRO_F1: [(DatasetId, FeatureSet, [f64; 5]); 4] = [
    (
        DatasetId::A,
        FeatureSet::All,
        [0.50, 0.45, 0.46, 0.55, 0.56],
    ),
    (
        DatasetId::A,
        FeatureSet::Aperture,
        [0.54, 0.59, 0.63, 0.63, 0.54],
    ),
    (
        DatasetId::B,
        FeatureSet::All,
        [0.86, 0.86, 0.91, 0.87, 0.76],
    ),
    (
        DatasetId::B,
        FeatureSet::Aperture,
        [0.83, 0.85, 0.88, 0.87, 0.73],
    ),
];

/// [infogail-thesis]'s posterior accuracy and macro F1 on the training expert pairs (tables 5.1, 5.2).
pub const PAPER_EXPERT: [(DatasetId, FeatureSet, f64, f64); 4] = [
    (DatasetId::A, FeatureSet::All, 0.46, 0.44),
    (DatasetId::A, FeatureSet::Aperture, 0.43, 0.41),
    (DatasetId::B, FeatureSet::All, 0.68, 0.68),
    (DatasetId::B, FeatureSet::Aperture, 0.64, 0.64),
];

/// Classification scores.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Scores {
    /// Precision per class.
    pub precision: Vec<f64>,
    /// Recall per class.
    pub recall: Vec<f64>,
    /// F1 per class.
    pub f1: Vec<f64>,
    /// Samples per class.
    pub support: Vec<usize>,
    /// Share correct.
    pub accuracy: f64,
    /// Macro-average precision.
    pub macro_precision: f64,
    /// Macro-average recall.
    pub macro_recall: f64,
    /// Macro-average F1.
    pub macro_f1: f64,
}

/// Scores of predictions against the truth over `classes` classes.
pub fn scores(truth: &[usize], pred: &[usize], classes: usize) -> Scores {
    let mut tp = vec![0usize; classes];
    let mut fp = vec![0usize; classes];
    let mut fnn = vec![0usize; classes];
    let mut support = vec![0usize; classes];
    for (&t, &p) in truth.iter().zip(pred) {
        support[t] += 1;
        if t == p {
            tp[t] += 1;
        } else {
            fp[p] += 1;
            fnn[t] += 1;
        }
    }
    let ratio = |a: usize, b: usize| if b == 0 { 0.0 } else { a as f64 / b as f64 };
    let precision: Vec<f64> = (0..classes).map(|i| ratio(tp[i], tp[i] + fp[i])).collect();
    let recall: Vec<f64> = (0..classes).map(|i| ratio(tp[i], tp[i] + fnn[i])).collect();
    let f1: Vec<f64> = (0..classes)
        .map(|i| {
            let (p, r) = (precision[i], recall[i]);
            if p + r > 0.0 {
                2.0 * p * r / (p + r)
            } else {
                0.0
            }
        })
        .collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / classes.max(1) as f64;
    Scores {
        accuracy: ratio(tp.iter().sum(), truth.len()),
        macro_precision: mean(&precision),
        macro_recall: mean(&recall),
        macro_f1: mean(&f1),
        precision,
        recall,
        f1,
        support,
    }
}

/// The evaluation of one run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EvalResult {
    /// Dataset.
    pub dataset: DatasetId,
    /// Features.
    pub features: FeatureSet,
    /// Class names.
    pub classes: Vec<String>,
    /// The target posterior on the training expert pairs (tables 5.1 / 5.2).
    pub expert_train: Scores,
    /// The target posterior on the test expert pairs.
    pub expert_test: Scores,
    /// The baseline on the test expert pairs.
    pub baseline_pairs: Scores,
    /// InfoGAIL per start (0-80 %).
    pub starts: Vec<Scores>,
    /// The baseline per start.
    pub baseline_starts: Vec<Scores>,
    /// Mean action RMSE of the chosen generated trajectories per start.
    pub chosen_rmse: Vec<f64>,
    /// Per start, the share of test trajectories whose lowest-RMSE generated trajectory was
    /// generated with the true code (the choice step alone).
    pub choice_accuracy: Vec<f64>,
    /// Per start, the share whose predicted code equals the code that generated the chosen
    /// trajectory (the posterior step alone).
    pub posterior_agreement: Vec<f64>,
    /// The paper's macro F1 per start.
    pub paper_macro_f1: [f64; 5],
    /// The paper's expert-pair accuracy and macro F1.
    pub paper_expert: (f64, f64),
}

fn posterior_mean(nets: &Nets, s: &[f32], a: &[f32], codes: usize) -> Vec<f64> {
    let n = a.len() / nets.dims;
    if n == 0 {
        return vec![1.0 / codes as f64; codes];
    }
    tch::no_grad(|| {
        let st = Tensor::from_slice(s).view([n as i64, -1]);
        let at = Tensor::from_slice(a).view([n as i64, -1]);
        let p = nets
            .q_log_probs(&st, &at, true)
            .exp()
            .mean_dim(0, false, Kind::Double);
        Vec::<f64>::try_from(&p).unwrap_or_default()
    })
}

fn argmax(v: &[f64]) -> usize {
    v.iter()
        .enumerate()
        .fold(
            (0, f64::NEG_INFINITY),
            |b, (i, x)| if *x > b.1 { (i, *x) } else { b },
        )
        .0
}

fn pair_scores(nets: &Nets, set: &GraspSet) -> Scores {
    let all: Vec<usize> = (0..set.experts.len()).collect();
    let (s, a, c) = set.flat_pairs(&all);
    let n = c.len() as i64;
    let pred: Vec<usize> = tch::no_grad(|| {
        let st = Tensor::from_slice(&s.iter().map(|x| *x as f32).collect::<Vec<_>>()).view([n, -1]);
        let at = Tensor::from_slice(&a.iter().map(|x| *x as f32).collect::<Vec<_>>()).view([n, -1]);
        let am = nets.q_log_probs(&st, &at, true).argmax(-1, false);
        Vec::<i64>::try_from(&am)
            .unwrap_or_default()
            .into_iter()
            .map(|v| v as usize)
            .collect()
    });
    let truth: Vec<usize> = c.iter().map(|v| *v as usize).collect();
    scores(&truth, &pred, set.classes)
}

/// Generated trajectories of test trajectory `i` from start `j`, one per code (for plots).
pub fn per_code(nets: &Nets, test: &GraspSet, i: usize, j: usize) -> super::generate::Rollouts {
    let e = &test.experts[i];
    let specs: Vec<Spec> = (0..test.classes)
        .map(|code| Spec {
            expert: i,
            start: e.starts[j.min(e.starts.len() - 1)],
            code,
        })
        .collect();
    generate(nets, test, &specs, None)
}

/// Runs the evaluation; see the module docs.
pub fn evaluate(l: &InfoGailLearner, data: &Path) -> Result<EvalResult, Error> {
    evaluate_on(l, &test_split(l, data)?)
}

/// The test split of the run's dataset and features under `data`.
pub fn test_split(l: &InfoGailLearner, data: &Path) -> Result<GraspSet, Error> {
    let cfg = l.config();
    Ok(GraspSet::load(data, cfg.dataset, cfg.features, "test")?)
}

/// The baseline's class for test trajectory `i` observed from start `j` of
/// [`START_FRACTIONS`]: the argmax of its mean probability over the pairs from that start.
pub fn baseline_class(baseline: &Baseline, test: &GraspSet, i: usize, j: usize) -> usize {
    let (sl, d, k) = (test.state_len(), test.dims, test.classes);
    let e = &test.experts[i];
    let start = e.starts[j.min(e.starts.len() - 1)];
    let probs = baseline.probabilities(&e.states[start * sl..], &e.actions[start * d..], sl, d);
    let mean: Vec<f64> = (0..k)
        .map(|c| probs.iter().map(|p| p[c]).sum::<f64>() / probs.len().max(1) as f64)
        .collect();
    argmax(&mean)
}

/// [`evaluate`] on a test split already read ([`test_split`]).
pub fn evaluate_on(l: &InfoGailLearner, test: &GraspSet) -> Result<EvalResult, Error> {
    let cfg = l.config();
    let train = l.set();
    if test.dims != train.dims || test.window != train.window || test.classes != train.classes {
        return Err(Error::path(
            &test.file,
            "its features, window or classes differ from the run's training split",
        ));
    }
    let nets = l.nets();
    let baseline =
        Baseline::fit(train, &BaselineConfig::default()).map_err(|e| Error::bad("baseline", e))?;
    let (sl, d, k) = (test.state_len(), test.dims, test.classes);
    let truth: Vec<usize> = test.experts.iter().map(|e| e.class).collect();
    let (mut starts, mut baseline_starts, mut chosen_rmse) = (Vec::new(), Vec::new(), Vec::new());
    let (mut choice_accuracy, mut posterior_agreement) = (Vec::new(), Vec::new());
    for j in 0..START_FRACTIONS.len() {
        let specs: Vec<Spec> = test
            .experts
            .iter()
            .enumerate()
            .flat_map(|(i, e)| {
                let start = e.starts[j.min(e.starts.len() - 1)];
                (0..k).map(move |code| Spec {
                    expert: i,
                    start,
                    code,
                })
            })
            .collect();
        let roll = generate(nets, test, &specs, None);
        let (mut pred, mut base_pred, mut rmse_sum) = (Vec::new(), Vec::new(), 0.0);
        let (mut chose_true, mut agrees) = (0usize, 0usize);
        for (i, e) in test.experts.iter().enumerate() {
            let start = e.starts[j.min(e.starts.len() - 1)];
            let mut best = (f64::INFINITY, 0usize);
            for code in 0..k {
                let t = i * k + code;
                let (a0, a1) = (roll.offsets[t], roll.offsets[t + 1]);
                let mut sq = 0.0;
                for (m, p) in (a0..a1).enumerate() {
                    for q in 0..d {
                        let x = roll.actions[p * d + q] as f64 - e.actions[(start + m) * d + q];
                        sq += x * x;
                    }
                }
                let rmse = (sq / ((a1 - a0) * d).max(1) as f64).sqrt();
                if rmse < best.0 {
                    best = (rmse, t);
                }
            }
            let t = best.1;
            let (a0, a1) = (roll.offsets[t], roll.offsets[t + 1]);
            let pm = posterior_mean(
                nets,
                &roll.states[a0 * sl..a1 * sl],
                &roll.actions[a0 * d..a1 * d],
                k,
            );
            let chosen_code = t % k;
            chose_true += usize::from(chosen_code == e.class);
            agrees += usize::from(argmax(&pm) == chosen_code);
            pred.push(argmax(&pm));
            rmse_sum += best.0;
            base_pred.push(baseline_class(&baseline, test, i, j));
        }
        starts.push(scores(&truth, &pred, k));
        baseline_starts.push(scores(&truth, &base_pred, k));
        let nt = test.experts.len().max(1) as f64;
        chosen_rmse.push(rmse_sum / nt);
        choice_accuracy.push(chose_true as f64 / nt);
        posterior_agreement.push(agrees as f64 / nt);
    }
    let all: Vec<usize> = (0..test.experts.len()).collect();
    let (s, a, c) = test.flat_pairs(&all);
    let probs = baseline.probabilities(&s, &a, sl, d);
    let bp: Vec<usize> = probs.iter().map(|p| argmax(p)).collect();
    let bt: Vec<usize> = c.iter().map(|v| *v as usize).collect();
    let paper_f1 = PAPER_MACRO_F1
        .iter()
        .find(|x| x.0 == cfg.dataset && x.1 == cfg.features)
        .map(|x| x.2)
        .unwrap_or([f64::NAN; 5]);
    let paper_expert = PAPER_EXPERT
        .iter()
        .find(|x| x.0 == cfg.dataset && x.1 == cfg.features)
        .map(|x| (x.2, x.3))
        .unwrap_or((f64::NAN, f64::NAN));
    Ok(EvalResult {
        dataset: cfg.dataset,
        features: cfg.features,
        classes: cfg
            .dataset
            .class_names()
            .iter()
            .map(|s| s.to_string())
            .collect(),
        expert_train: pair_scores(nets, train),
        expert_test: pair_scores(nets, test),
        baseline_pairs: scores(&bt, &bp, k),
        starts,
        baseline_starts,
        chosen_rmse,
        choice_accuracy,
        posterior_agreement,
        paper_macro_f1: paper_f1,
        paper_expert,
    })
}

fn class_table(out: &mut String, r: &EvalResult, s: &Scores) {
    let _ = writeln!(
        out,
        "| | precision | recall | F1 | support |\n|---|---|---|---|---|"
    );
    for (i, c) in r.classes.iter().enumerate() {
        let _ = writeln!(
            out,
            "| {c} | {:.2} | {:.2} | {:.2} | {} |",
            s.precision[i], s.recall[i], s.f1[i], s.support[i]
        );
    }
    let n: usize = s.support.iter().sum();
    let _ = writeln!(out, "| accuracy | | | {:.2} | {n} |", s.accuracy);
    let _ = writeln!(
        out,
        "| macro av. | {:.2} | {:.2} | {:.2} | {n} |\n",
        s.macro_precision, s.macro_recall, s.macro_f1
    );
}

/// The markdown section of one evaluation.
pub fn markdown(r: &EvalResult, run: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "## Dataset {}, features {} (run `{run}`)\n",
        r.dataset.name(),
        r.features.name()
    );
    let _ = writeln!(
        out,
        "Size recovery per start (test trajectories; macro F1 and accuracy; \"choice\": the lowest-RMSE trajectory had the true code; \"agreement\": the posterior named the chosen trajectory's code):\n\n| start | InfoGAIL macro F1 | accuracy | baseline macro F1 | baseline accuracy | [infogail-thesis] macro F1 | chosen RMSE | choice | agreement |\n|---|---|---|---|---|---|---|---|---|"
    );
    for (j, f) in START_FRACTIONS.iter().enumerate() {
        let (s, b) = (&r.starts[j], &r.baseline_starts[j]);
        let _ = writeln!(
            out,
            "| {:.0} % | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.3} | {:.2} | {:.2} |",
            f * 100.0,
            s.macro_f1,
            s.accuracy,
            b.macro_f1,
            b.accuracy,
            r.paper_macro_f1[j],
            r.chosen_rmse[j],
            r.choice_accuracy[j],
            r.posterior_agreement[j]
        );
    }
    let _ = writeln!(
        out,
        "\nPosterior on expert pairs: training accuracy {:.2} (thesis {:.2}), macro F1 {:.2} (thesis {:.2}); test accuracy {:.2}; baseline per pair on the test split {:.2}.\n",
        r.expert_train.accuracy,
        r.paper_expert.0,
        r.expert_train.macro_f1,
        r.paper_expert.1,
        r.expert_test.accuracy,
        r.baseline_pairs.accuracy
    );
    let _ = writeln!(out, "Training expert pairs (thesis tables 5.1 / 5.2):\n");
    class_table(&mut out, r, &r.expert_train);
    for (j, f) in START_FRACTIONS.iter().enumerate() {
        let _ = writeln!(out, "Start {:.0} % (thesis tables 5.3-5.12):\n", f * 100.0);
        class_table(&mut out, r, &r.starts[j]);
    }
    out
}

/// Writes the report of several evaluations into `out`; see the module docs.
pub fn write_report(
    results: &[(String, EvalResult)],
    learners: &[&InfoGailLearner],
    tests: &[&GraspSet],
    out: &Path,
) -> Result<(), Error> {
    std::fs::create_dir_all(out).map_err(|e| Error::path(out, e.to_string()))?;
    let mut md = String::from("# InfoGAIL evaluation ([infogail-thesis], section 5.3)\n\n");
    let _ = writeln!(
        md,
        "| dataset | features | macro F1 0 % | 20 % | 40 % | 60 % | 80 % | baseline 40 % | thesis 40 % |\n|---|---|---|---|---|---|---|---|---|"
    );
    let mut csv =
        String::from("run,dataset,features,start,method,class,precision,recall,f1,support\n");
    for (run, r) in results {
        let f: Vec<String> = r
            .starts
            .iter()
            .map(|s| format!("{:.2}", s.macro_f1))
            .collect();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.2} | {:.2} |",
            r.dataset.name(),
            r.features.name(),
            f.join(" | "),
            r.baseline_starts[2].macro_f1,
            r.paper_macro_f1[2]
        );
        for (method, list) in [("infogail", &r.starts), ("baseline", &r.baseline_starts)] {
            for (j, s) in list.iter().enumerate() {
                for (i, c) in r.classes.iter().enumerate() {
                    let _ = writeln!(
                        csv,
                        "{run},{},{},{:.1},{method},{c},{:.4},{:.4},{:.4},{}",
                        r.dataset.name(),
                        r.features.name(),
                        START_FRACTIONS[j],
                        s.precision[i],
                        s.recall[i],
                        s.f1[i],
                        s.support[i]
                    );
                }
            }
        }
    }
    md.push('\n');
    for (run, r) in results {
        md.push_str(&markdown(r, run));
    }
    for ((_, r), (l, test)) in results.iter().zip(learners.iter().zip(tests)) {
        trajectory_plots(l, test, r, out)?;
    }
    let json =
        serde_json::to_string_pretty(results).map_err(|e| Error::bad("json", e.to_string()))?;
    for (name, text) in [
        ("report.md", md),
        ("scores.csv", csv),
        ("infogail_eval.json", json),
    ] {
        crate::run::train::write_atomic(&out.join(name), &text)?;
    }
    Ok(())
}

/// Generated (one per code) against expert trajectories from the 40 % start, for the first
/// test trajectory of each class: `generated_<dataset>_<features>_<class>.png`.
fn trajectory_plots(
    l: &InfoGailLearner,
    test: &GraspSet,
    r: &EvalResult,
    out: &Path,
) -> Result<(), Error> {
    let names = ["wrist x", "wrist y", "aperture"];
    for (class, cname) in r.classes.iter().enumerate() {
        let Some(i) = test.experts.iter().position(|e| e.class == class) else {
            continue;
        };
        let e = &test.experts[i];
        let start = e.starts[2.min(e.starts.len() - 1)];
        let roll = per_code(l.nets(), test, i, 2);
        let d = test.dims;
        let newest = |frames: &[f32], p: usize| {
            frames[p * test.state_len() + test.state_len() - d..(p + 1) * test.state_len()].to_vec()
        };
        let panels: Vec<(String, String, Vec<Series>)> = (0..d)
            .map(|q| {
                let label = if d == 1 { names[2] } else { names[q] };
                let expert: Vec<(f64, f64)> = (0..e.rows.len())
                    .map(|t| (t as f64, e.rows[t][q]))
                    .collect();
                let mut series: Vec<Series> = vec![("expert".into(), expert, 0)];
                for code in 0..test.classes {
                    let (a0, a1) = (roll.offsets[code], roll.offsets[code + 1]);
                    let mut pts: Vec<(f64, f64)> = Vec::new();
                    for p in a0..a1 {
                        let f = newest(&roll.states, p);
                        pts.push(((start + test.window - 1 + p - a0) as f64, f[q] as f64));
                    }
                    if a1 > a0 {
                        let f = newest(&roll.states, a1 - 1);
                        let last = f[q] as f64 + roll.actions[(a1 - 1) * d + q] as f64;
                        pts.push(((start + test.window + a1 - a0 - 1) as f64, last));
                    }
                    series.push((
                        format!("generated, code {}", r.classes[code]),
                        pts,
                        code + 1,
                    ));
                }
                (
                    format!("{label}: expert ({cname}) and generated from the 40 % start"),
                    "frame".to_string(),
                    series,
                )
            })
            .collect();
        lines_png(
            &out.join(format!(
                "generated_{}_{}_{}.png",
                r.dataset.name(),
                r.features.name(),
                cname.to_lowercase()
            )),
            &panels,
            &[],
        )?;
    }
    Ok(())
}
