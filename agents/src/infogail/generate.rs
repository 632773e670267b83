//! InfoGAIL's environment ([infogail-thesis], section 4.3): generated reaches from expert initial states.
//!
//! Contract: a generated trajectory is given by a [`Spec`] (expert trajectory, start pair,
//! code). It starts from the expert's state at that pair and runs for as many steps as the
//! expert has pairs left; each step the generator's action (its mean, plus the fixed Gaussian
//! noise when a generator is given) is added to the newest frame, which becomes the state's
//! newest frame (the oldest drops out): deterministic transitions, actions the frame
//! differences. [`generate`] runs any number of trajectories as one batch, step by step, and
//! returns their pairs trajectory by trajectory. Noise comes only from the caller's generator.

use rand::Rng;
use rand_distr::StandardNormal;
use tch::Tensor;

use super::data::GraspSet;
use super::nets::{Nets, one_hot};
use crate::rl::actor_critic::to_vec;

/// One generated trajectory to produce.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Spec {
    /// Expert trajectory index.
    pub expert: usize,
    /// Start pair index.
    pub start: usize,
    /// Code (class index).
    pub code: usize,
}

/// Generated pairs, trajectory by trajectory.
#[derive(Debug, Clone, Default)]
pub struct Rollouts {
    /// What was generated.
    pub specs: Vec<Spec>,
    /// States, `state_len` per pair.
    pub states: Vec<f32>,
    /// Actions, `dims` per pair.
    pub actions: Vec<f32>,
    /// Code per pair.
    pub codes: Vec<i64>,
    /// Pair offsets of the trajectories (`specs.len() + 1`).
    pub offsets: Vec<usize>,
}

impl Rollouts {
    /// Pairs.
    pub fn len(&self) -> usize {
        self.codes.len()
    }

    /// No pairs.
    pub fn is_empty(&self) -> bool {
        self.codes.is_empty()
    }

    /// The pairs as tensors (each call copies them: build them once and pass them on).
    pub fn tensors(&self, codes: usize) -> PairTensors {
        let n = self.len() as i64;
        PairTensors {
            s: Tensor::from_slice(&self.states).view([n, -1]),
            a: Tensor::from_slice(&self.actions).view([n, -1]),
            one_hot: one_hot(&self.codes, codes),
            codes: Tensor::from_slice(&self.codes),
        }
    }
}

/// Generated pairs as tensors.
#[derive(Debug)]
pub struct PairTensors {
    /// States `[n, state_len]`.
    pub s: Tensor,
    /// Actions `[n, dims]`.
    pub a: Tensor,
    /// One-hot codes `[n, codes]`.
    pub one_hot: Tensor,
    /// Code indices `[n]`.
    pub codes: Tensor,
}

/// Runs `specs` on `set`'s experts; see the module docs. `noise`: the generator of the
/// Gaussian action noise, or `None` for the mean actions.
pub fn generate(
    nets: &Nets,
    set: &GraspSet,
    specs: &[Spec],
    mut noise: Option<&mut dyn rand::RngCore>,
) -> Rollouts {
    let (d, sl) = (set.dims, set.state_len());
    let b = specs.len();
    let lens: Vec<usize> = specs
        .iter()
        .map(|s| set.experts[s.expert].len - s.start.min(set.experts[s.expert].len))
        .collect();
    let mut state: Vec<Vec<f64>> = specs
        .iter()
        .map(|s| set.experts[s.expert].states[s.start * sl..(s.start + 1) * sl].to_vec())
        .collect();
    let codes = one_hot(
        &specs.iter().map(|s| s.code as i64).collect::<Vec<_>>(),
        set.classes,
    );
    let std: Vec<f64> = to_vec(&tch::no_grad(|| nets.log_std().exp()))
        .into_iter()
        .map(f64::from)
        .collect();
    let mut per: Vec<(Vec<f32>, Vec<f32>)> = vec![(Vec::new(), Vec::new()); b];
    let steps = lens.iter().copied().max().unwrap_or(0);
    for t in 0..steps {
        let flat: Vec<f32> = state.iter().flatten().map(|v| *v as f32).collect();
        let mean = tch::no_grad(|| {
            nets.mean(
                &Tensor::from_slice(&flat).view([b as i64, sl as i64]),
                &codes,
            )
        });
        let mean = to_vec(&mean);
        for i in 0..b {
            if t >= lens[i] {
                continue;
            }
            let a: Vec<f64> = (0..d)
                .map(|k| {
                    let e: f64 = match noise.as_deref_mut() {
                        Some(r) => r.sample(StandardNormal),
                        None => 0.0,
                    };
                    mean[i * d + k] as f64 + std[k] * e
                })
                .collect();
            let (ps, pa) = &mut per[i];
            ps.extend(state[i].iter().map(|v| *v as f32));
            pa.extend(a.iter().map(|v| *v as f32));
            let s = &mut state[i];
            let last: Vec<f64> = s[sl - d..].iter().zip(&a).map(|(f, x)| f + x).collect();
            s.drain(..d);
            s.extend(last);
        }
    }
    let mut out = Rollouts {
        specs: specs.to_vec(),
        offsets: vec![0],
        ..Default::default()
    };
    for (spec, (ps, pa)) in specs.iter().zip(per) {
        out.codes
            .extend(std::iter::repeat_n(spec.code as i64, pa.len() / d.max(1)));
        out.states.extend(ps);
        out.actions.extend(pa);
        out.offsets.push(out.codes.len());
    }
    out
}
