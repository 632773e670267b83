//! Scoring intent predictors per lookahead ([glove-telemanip]'s Table 1 / Fig. 6).
//!
//! Contract: [`mse_per_lookahead`] is the mean over windows of the squared error of the j-th
//! predicted value, for j = 1..m (rad^2, the paper's unit for an angle in rad). [`model_mse`]
//! scores an [`IntentModel`] on [`Windows`] in batches; [`hold_mse`] scores the hold-last-value
//! baseline (what the naive controller effectively assumes). [`SEED_LOOKAHEADS`] with
//! [`PAPER_ATTENTION`] and [`PAPER_LSTM`] are the paper's published test MSEs, for the table beside
//! ours. [`IntentReport`] scores shared networks (one network, all m outputs) and, as the paper
//! trains them, per-lookahead networks (one network of output width m per m, scored at its m-th
//! output), all on the windows of the largest lookahead, so every column sees the same windows.

use super::data::Windows;
use super::model::IntentModel;

/// The lookaheads [glove-telemanip] reports.
pub const SEED_LOOKAHEADS: [usize; 12] = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 15, 20];

/// [glove-telemanip]'s attention test MSE at [`SEED_LOOKAHEADS`].
pub const PAPER_ATTENTION: [f64; 12] = [
    0.00047, 0.00047, 0.0013, 0.0007, 0.0016, 0.00415, 0.0025, 0.00346, 0.0026, 0.0040, 0.0138,
    0.0184,
];

/// [glove-telemanip]'s LSTM test MSE (its earlier work) at [`SEED_LOOKAHEADS`].
pub const PAPER_LSTM: [f64; 12] = [
    0.018, 0.06, 0.12, 0.11, 0.26, 0.42, 0.30, 0.54, 0.71, 0.40, 0.68, 0.78,
];

/// Mean squared error per lookahead of `pred` against `targets` (both `n * m`).
pub fn mse_per_lookahead(pred: &[f64], targets: &[f64], m: usize) -> Vec<f64> {
    let mut sums = vec![0.0; m];
    let n = targets.len() / m.max(1);
    for (p, t) in pred.chunks_exact(m).zip(targets.chunks_exact(m)) {
        for j in 0..m {
            let d = p[j] - t[j];
            sums[j] += d * d;
        }
    }
    sums.into_iter().map(|s| s / n.max(1) as f64).collect()
}

/// Predictions of `model` for every window (batches of 4096).
pub fn predict_all(model: &IntentModel, w: &Windows) -> Vec<f64> {
    let mut out = Vec::with_capacity(w.n * w.lookahead);
    for chunk in w.inputs.chunks(4096 * w.window) {
        out.extend(model.predict_batch(chunk));
    }
    out
}

/// `model`'s MSE per lookahead on `w` (its lookahead must be `w`'s).
pub fn model_mse(model: &IntentModel, w: &Windows) -> Vec<f64> {
    mse_per_lookahead(&predict_all(model, w), &w.targets, w.lookahead)
}

/// The hold-last-value baseline's MSE per lookahead on `w`.
pub fn hold_mse(w: &Windows) -> Vec<f64> {
    let pred: Vec<f64> = w
        .inputs
        .chunks_exact(w.window)
        .flat_map(|win| std::iter::repeat_n(win[w.window - 1], w.lookahead))
        .collect();
    mse_per_lookahead(&pred, &w.targets, w.lookahead)
}

/// One predictor's MSE per lookahead on each split.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SplitScores {
    /// Name (the run folder's, or `hold`).
    pub name: String,
    /// MSE per lookahead 1..m on the training operators.
    pub train: Vec<f64>,
    /// On the validation operators.
    pub validation: Vec<f64>,
    /// On the test operators.
    pub test: Vec<f64>,
}

/// A group of per-lookahead networks ([glove-telemanip]'s protocol): each of output width m,
/// scored at its m-th output.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PerLookahead {
    /// The group's name (e.g. `attention per m`).
    pub name: String,
    /// The lookaheads the group has a network for, ascending.
    pub m: Vec<usize>,
    /// MSE of each network at its m on the training operators.
    pub train: Vec<f64>,
    /// On the validation operators.
    pub validation: Vec<f64>,
    /// On the test operators.
    pub test: Vec<f64>,
}

impl PerLookahead {
    fn at(&self, m: usize, split: usize) -> Option<f64> {
        let i = self.m.iter().position(|k| *k == m)?;
        Some([&self.train, &self.validation, &self.test][split][i])
    }
}

/// A per-lookahead network to score: its group's name, and the network.
pub type GroupedModel<'a> = (String, &'a IntentModel);

/// Scores of runs (and the hold baseline) on a dataset's three splits.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct IntentReport {
    /// The dataset folder.
    pub data: String,
    /// Windows per split (train, validation, test).
    pub windows: [usize; 3],
    /// The hold-last-value baseline first, then each shared run.
    pub predictors: Vec<SplitScores>,
    /// Per-lookahead groups.
    pub per_lookahead: Vec<PerLookahead>,
}

impl IntentReport {
    /// Scores the hold baseline and `models` (name, model) on `ds`; every model must share the
    /// first one's window and lookahead. `per_m` (group, model) are per-lookahead networks of
    /// the same window and a lookahead at most the shared ones' (or, without shared models, any),
    /// at most one per group and m; every column is scored on the windows of the largest
    /// lookahead.
    pub fn score(
        ds: &super::data::IntentDataset,
        models: &[(String, &IntentModel)],
        per_m: &[GroupedModel<'_>],
    ) -> Result<Self, String> {
        let first = models
            .first()
            .map(|m| m.1.config())
            .or_else(|| per_m.first().map(|m| m.1.config()))
            .ok_or("no model to score")?;
        let r = first.window;
        let m = match models.first() {
            Some(_) => first.lookahead,
            None => per_m
                .iter()
                .map(|p| p.1.config().lookahead)
                .max()
                .unwrap_or(1),
        };
        for (name, model) in models {
            let c = model.config();
            if (c.window, c.lookahead) != (r, m) {
                return Err(format!(
                    "{name}: window {} / lookahead {} differ from the first run's {r} / {m}",
                    c.window, c.lookahead
                ));
            }
        }
        for (name, model) in per_m {
            let c = model.config();
            if c.window != r || c.lookahead > m {
                return Err(format!(
                    "{name}: a per-lookahead network of window {} / lookahead {}; expected window {r} and lookahead at most {m}",
                    c.window, c.lookahead
                ));
            }
        }
        let w: Vec<Windows> = super::data::Split::ALL
            .iter()
            .map(|s| super::data::windows(&ds.split(*s), r, m))
            .collect();
        let mut predictors = vec![SplitScores {
            name: "hold".into(),
            train: hold_mse(&w[0]),
            validation: hold_mse(&w[1]),
            test: hold_mse(&w[2]),
        }];
        for (name, model) in models {
            predictors.push(SplitScores {
                name: name.clone(),
                train: model_mse(model, &w[0]),
                validation: model_mse(model, &w[1]),
                test: model_mse(model, &w[2]),
            });
        }
        let mut per_lookahead: Vec<PerLookahead> = Vec::new();
        for (name, model) in per_m {
            let k = model.config().lookahead;
            // The network's k outputs against each window's first k targets (same windows).
            let at = |split: usize| {
                let ws = &w[split];
                let targets: Vec<f64> = ws
                    .targets
                    .chunks_exact(ws.lookahead)
                    .flat_map(|t| t[..k].iter().copied())
                    .collect();
                mse_per_lookahead(&predict_all(model, ws), &targets, k)[k - 1]
            };
            let group = match per_lookahead.iter().position(|g| &g.name == name) {
                Some(i) => &mut per_lookahead[i],
                None => {
                    per_lookahead.push(PerLookahead {
                        name: name.clone(),
                        m: Vec::new(),
                        train: Vec::new(),
                        validation: Vec::new(),
                        test: Vec::new(),
                    });
                    per_lookahead.last_mut().expect("just pushed")
                }
            };
            if group.m.contains(&k) {
                return Err(format!("{name}: two networks of lookahead {k}"));
            }
            let i = group.m.partition_point(|x| *x < k);
            group.m.insert(i, k);
            group.train.insert(i, at(0));
            group.validation.insert(i, at(1));
            group.test.insert(i, at(2));
        }
        Ok(Self {
            data: ds.dir.display().to_string(),
            windows: [w[0].n, w[1].n, w[2].n],
            predictors,
            per_lookahead,
        })
    }

    /// The Markdown table: test MSE at the paper's lookaheads (those within m) for each
    /// shared predictor and per-lookahead group ("-" where a group has no network of that m)
    /// beside the paper's two columns, then train and validation MSE.
    pub fn markdown(&self) -> String {
        let m = self.predictors[0].test.len();
        let rows: Vec<(usize, usize)> = SEED_LOOKAHEADS
            .iter()
            .enumerate()
            .filter(|(_, k)| **k <= m)
            .map(|(i, k)| (i, *k))
            .collect();
        let mut s = format!(
            "Intent lookahead MSE (rad^2) on {} (windows: {} train, {} validation, {} test)\n\n",
            self.data, self.windows[0], self.windows[1], self.windows[2]
        );
        let header = |s: &mut String, paper: bool| {
            s.push_str("| m |");
            for p in &self.predictors {
                s.push_str(&format!(" {} |", p.name));
            }
            for g in &self.per_lookahead {
                s.push_str(&format!(" {} |", g.name));
            }
            let extra = if paper { 2 } else { 0 };
            if paper {
                s.push_str(" paper attention | paper LSTM |");
            }
            s.push_str("\n|---|");
            for _ in 0..self.predictors.len() + self.per_lookahead.len() + extra {
                s.push_str("---|");
            }
            s.push('\n');
        };
        let cells = |s: &mut String, k: usize, split: usize| {
            for p in &self.predictors {
                let v = [&p.train, &p.validation, &p.test][split];
                s.push_str(&format!(" {:.3e} |", v[k - 1]));
            }
            for g in &self.per_lookahead {
                match g.at(k, split) {
                    Some(v) => s.push_str(&format!(" {v:.3e} |")),
                    None => s.push_str(" - |"),
                }
            }
        };
        s.push_str("Test operators:\n\n");
        header(&mut s, true);
        for (i, k) in &rows {
            s.push_str(&format!("| {k} |"));
            cells(&mut s, *k, 2);
            s.push_str(&format!(
                " {:.3e} | {:.3e} |\n",
                PAPER_ATTENTION[*i], PAPER_LSTM[*i]
            ));
        }
        for (label, split) in [("Training operators", 0usize), ("Validation operators", 1)] {
            s.push_str(&format!("\n{label}:\n\n"));
            header(&mut s, false);
            for (_, k) in &rows {
                s.push_str(&format!("| {k} |"));
                cells(&mut s, *k, split);
                s.push('\n');
            }
        }
        s
    }
}
