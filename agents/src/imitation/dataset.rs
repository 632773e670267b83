//! The aggregated dataset of an imitation run: every visited state with the teacher's label.
//!
//! Contract: a [`Dataset`] holds rows of equal widths: the raw observation (f32, what the
//! student's input is normalised from), the teacher's action at that state (the label, in
//! [-1, 1]), the action the env executed there (the teacher's or the student's, clipped), and
//! where the row came from: the iteration that collected it, the episode's seed, the step in that
//! episode and whether the student acted. Replaying an episode's executed actions from its seed
//! reproduces its rows (a test does). Rows are appended, never changed; [`Dataset::check`] refuses
//! widths that disagree, which is how a foreign checkpoint is caught.

/// Rows of (observation, teacher label) with their provenance.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Dataset {
    /// Observation values per row.
    pub obs_len: usize,
    /// Action values per row.
    pub act_len: usize,
    /// Raw observations, `obs_len` per row.
    pub obs: Vec<f32>,
    /// The teacher's action at each row's state, `act_len` per row.
    pub labels: Vec<f32>,
    /// The action executed at each row's state (clipped to [-1, 1]), `act_len` per row.
    pub executed: Vec<f32>,
    /// The iteration that collected each row (1-based).
    pub iteration: Vec<u32>,
    /// The seed of each row's episode.
    pub episode_seed: Vec<u64>,
    /// Each row's step in its episode (0: the state after reset).
    pub step: Vec<u32>,
    /// The student's action was executed (else the teacher's).
    pub by_student: Vec<bool>,
}

/// Where one row came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Origin {
    /// Iteration (1-based).
    pub iteration: u32,
    /// Episode seed.
    pub episode_seed: u64,
    /// Step in the episode.
    pub step: u32,
    /// The student acted.
    pub by_student: bool,
}

impl Dataset {
    /// An empty dataset of these widths.
    pub fn new(obs_len: usize, act_len: usize) -> Self {
        Self {
            obs_len,
            act_len,
            ..Default::default()
        }
    }

    /// Rows held.
    pub fn len(&self) -> usize {
        self.iteration.len()
    }

    /// No rows.
    pub fn is_empty(&self) -> bool {
        self.iteration.is_empty()
    }

    /// Appends one row.
    pub fn push(&mut self, obs: &[f64], label: &[f64], executed: &[f64], at: Origin) {
        self.obs.extend(obs.iter().map(|v| *v as f32));
        self.labels.extend(label.iter().map(|v| *v as f32));
        self.executed.extend(executed.iter().map(|v| *v as f32));
        self.iteration.push(at.iteration);
        self.episode_seed.push(at.episode_seed);
        self.step.push(at.step);
        self.by_student.push(at.by_student);
    }

    /// Appends every row of `other` (same widths, checked by the caller's construction).
    pub fn append(&mut self, other: &Dataset) {
        self.obs.extend_from_slice(&other.obs);
        self.labels.extend_from_slice(&other.labels);
        self.executed.extend_from_slice(&other.executed);
        self.iteration.extend_from_slice(&other.iteration);
        self.episode_seed.extend_from_slice(&other.episode_seed);
        self.step.extend_from_slice(&other.step);
        self.by_student.extend_from_slice(&other.by_student);
    }

    /// Row `i`'s observation.
    pub fn obs_row(&self, i: usize) -> &[f32] {
        &self.obs[i * self.obs_len..(i + 1) * self.obs_len]
    }

    /// Row `i`'s label.
    pub fn label_row(&self, i: usize) -> &[f32] {
        &self.labels[i * self.act_len..(i + 1) * self.act_len]
    }

    /// Row `i`'s executed action.
    pub fn executed_row(&self, i: usize) -> &[f32] {
        &self.executed[i * self.act_len..(i + 1) * self.act_len]
    }

    /// Every column has one entry per row, or an error naming the first that has not.
    pub fn check(&self) -> Result<(), String> {
        let n = self.len();
        let cols = [
            ("obs", self.obs.len(), n * self.obs_len),
            ("labels", self.labels.len(), n * self.act_len),
            ("executed", self.executed.len(), n * self.act_len),
            ("episode_seed", self.episode_seed.len(), n),
            ("step", self.step.len(), n),
            ("by_student", self.by_student.len(), n),
        ];
        for (name, got, want) in cols {
            if got != want {
                return Err(format!(
                    "dataset column {name} has {got} values, expected {want} ({n} rows)"
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_append_and_a_short_column_is_named() {
        let mut d = Dataset::new(2, 1);
        let at = Origin {
            iteration: 1,
            episode_seed: 9,
            step: 0,
            by_student: false,
        };
        d.push(&[1.0, 2.0], &[0.5], &[0.5], at);
        let mut e = Dataset::new(2, 1);
        e.push(&[3.0, 4.0], &[-1.0], &[0.25], Origin { step: 1, ..at });
        d.append(&e);
        assert_eq!(d.len(), 2);
        assert_eq!(d.obs_row(1), &[3.0, 4.0]);
        assert_eq!(d.label_row(1), &[-1.0]);
        assert_eq!(d.executed_row(1), &[0.25]);
        assert!(d.check().is_ok());
        d.labels.pop();
        assert!(d.check().unwrap_err().contains("labels"));
    }
}
