//! Running mean and variance, for observation and reward normalisation.
//!
//! Contract: [`RunningMeanStd`] merges batches with the parallel (Chan et al.) update that
//! Stable-Baselines3's `RunningMeanStd` uses, starting from count 1e-4 as it does, in f64.
//! [`RunningMeanStd::normalize_into`] maps `x` to `clip((x - mean) / sqrt(var + 1e-8), -clip, clip)`.
//! [`RewardScaler`] is SB3 `VecNormalize`'s reward side: each env's discounted return
//! `ret = gamma * ret + r` feeds a scalar running variance and rewards are divided by its
//! standard deviation (not centred), clipped; an env's return restarts at 0 after its episode
//! ends. Both save and restore their whole state as f64 values (bit-exact through JSON, which
//! writes the shortest round-trip form).

/// Running statistics of vectors of a fixed length.
#[derive(Debug, Clone, PartialEq)]
pub struct RunningMeanStd {
    /// Per-component mean.
    pub mean: Vec<f64>,
    /// Per-component variance.
    pub var: Vec<f64>,
    /// Samples merged (starts at 1e-4).
    pub count: f64,
}

/// Added to the variance before the square root.
const EPS: f64 = 1e-8;

impl RunningMeanStd {
    /// Zero mean, unit variance, count 1e-4, for vectors of `len` values.
    pub fn new(len: usize) -> Self {
        Self {
            mean: vec![0.0; len],
            var: vec![1.0; len],
            count: 1e-4,
        }
    }

    /// Merges a batch of `rows` back to back (each of `mean.len()` values).
    pub fn update(&mut self, rows: &[f64]) {
        let d = self.mean.len();
        if d == 0 || rows.is_empty() {
            return;
        }
        let n = (rows.len() / d) as f64;
        let mut bmean = vec![0.0; d];
        for r in rows.chunks_exact(d) {
            for (m, v) in bmean.iter_mut().zip(r) {
                *m += v;
            }
        }
        bmean.iter_mut().for_each(|m| *m /= n);
        let mut bvar = vec![0.0; d];
        for r in rows.chunks_exact(d) {
            for ((s, v), m) in bvar.iter_mut().zip(r).zip(&bmean) {
                *s += (v - m) * (v - m);
            }
        }
        bvar.iter_mut().for_each(|s| *s /= n);
        let total = self.count + n;
        for i in 0..d {
            let delta = bmean[i] - self.mean[i];
            let m2 =
                self.var[i] * self.count + bvar[i] * n + delta * delta * self.count * n / total;
            self.mean[i] += delta * n / total;
            self.var[i] = m2 / total;
        }
        self.count = total;
    }

    /// `x` normalised into `out` and clipped to `[-clip, clip]`.
    pub fn normalize_into(&self, x: &[f64], clip: f64, out: &mut Vec<f32>) {
        let d = self.mean.len();
        for r in x.chunks_exact(d) {
            for ((v, m), s) in r.iter().zip(&self.mean).zip(&self.var) {
                out.push(((v - m) / (s + EPS).sqrt()).clamp(-clip, clip) as f32);
            }
        }
    }

    /// `x`, components `offset..offset + x.len()` of a vector, normalised with those
    /// components' statistics into `out` and clipped to `[-clip, clip]`.
    pub fn normalize_part_into(&self, x: &[f64], offset: usize, clip: f64, out: &mut Vec<f32>) {
        let (m, s) = (&self.mean[offset..], &self.var[offset..]);
        for ((v, m), s) in x.iter().zip(m).zip(s) {
            out.push(((v - m) / (s + EPS).sqrt()).clamp(-clip, clip) as f32);
        }
    }

    /// The state as JSON.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({"mean": self.mean, "var": self.var, "count": self.count})
    }

    /// Restores a state saved by [`RunningMeanStd::to_json`]; the length must match.
    pub fn from_json(&mut self, v: &serde_json::Value) -> Result<(), String> {
        let vec = |k: &str| -> Result<Vec<f64>, String> {
            let a = v[k].as_array().ok_or(format!("no {k}"))?;
            a.iter()
                .map(|x| x.as_f64().ok_or(format!("{k}: not a number")))
                .collect()
        };
        let (mean, var) = (vec("mean")?, vec("var")?);
        if mean.len() != self.mean.len() || var.len() != self.var.len() {
            return Err(format!(
                "statistics of {} values, expected {}",
                mean.len(),
                self.mean.len()
            ));
        }
        self.mean = mean;
        self.var = var;
        self.count = v["count"].as_f64().ok_or("no count")?;
        Ok(())
    }
}

/// Reward scaling by the running standard deviation of the discounted return.
#[derive(Debug, Clone, PartialEq)]
pub struct RewardScaler {
    /// Statistics of the discounted returns.
    pub stats: RunningMeanStd,
    /// Each env's discounted return so far.
    pub returns: Vec<f64>,
    /// Discount.
    pub gamma: f64,
    /// Clip of the scaled reward.
    pub clip: f64,
}

impl RewardScaler {
    /// A scaler for `n` envs.
    pub fn new(n: usize, gamma: f64, clip: f64) -> Self {
        Self {
            stats: RunningMeanStd::new(1),
            returns: vec![0.0; n],
            gamma,
            clip,
        }
    }

    /// Scales one step's rewards of all envs (`active[i]` false: env `i` took no step and is
    /// left out), then restarts the returns of the envs whose episode ended.
    pub fn scale(&mut self, rewards: &[f64], active: &[bool], ended: &[bool]) -> Vec<f64> {
        let mut seen = Vec::new();
        for i in 0..rewards.len() {
            if active[i] {
                self.returns[i] = self.returns[i] * self.gamma + rewards[i];
                seen.push(self.returns[i]);
            }
        }
        self.stats.update(&seen);
        let sd = (self.stats.var[0] + EPS).sqrt();
        let out = rewards
            .iter()
            .map(|r| (r / sd).clamp(-self.clip, self.clip))
            .collect();
        for (r, e) in self.returns.iter_mut().zip(ended) {
            if *e {
                *r = 0.0;
            }
        }
        out
    }

    /// The state as JSON.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({"stats": self.stats.to_json(), "returns": self.returns})
    }

    /// Restores a state saved by [`RewardScaler::to_json`].
    pub fn from_json(&mut self, v: &serde_json::Value) -> Result<(), String> {
        self.stats.from_json(&v["stats"])?;
        let r: Option<Vec<f64>> = v["returns"]
            .as_array()
            .map(|a| a.iter().filter_map(|x| x.as_f64()).collect());
        match r {
            Some(r) if r.len() == self.returns.len() => {
                self.returns = r;
                Ok(())
            }
            _ => Err(format!("returns: expected {} values", self.returns.len())),
        }
    }
}
