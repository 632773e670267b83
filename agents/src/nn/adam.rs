//! Adam whose state can be saved: the optimiser of every learner that checkpoints.
//!
//! Contract: [`Adam::step`] applies libtorch's `torch::optim::Adam` update (no AMSGrad) to a
//! list of parameters, tensor op for tensor op in the same order, so a run gives bit-identical
//! parameters to `tch::nn::Adam` (a test checks it over hundreds of steps). It is written here
//! because tch's optimiser keeps its moments inside libtorch with no way to read or restore
//! them, and an exact resume needs them: [`Adam::state_tensors`] and [`Adam::load_state`] move
//! the step counts and both moments in and out of a checkpoint. As in libtorch, a parameter
//! without a gradient is skipped and keeps its own step count (the bias correction counts the
//! steps that parameter took), so a part of a model frozen for a while (a critic warm-up)
//! starts as a fresh Adam would when it first learns.

use tch::Tensor;

/// Adam settings (tch's `nn::Adam` defaults).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AdamConfig {
    /// Learning rate.
    pub lr: f64,
    /// Decay of the first moment.
    pub beta1: f64,
    /// Decay of the second moment.
    pub beta2: f64,
    /// Added to the denominator.
    pub eps: f64,
    /// L2 penalty added to the gradient (0: none).
    pub weight_decay: f64,
}

impl Default for AdamConfig {
    fn default() -> Self {
        Self {
            lr: 1e-3,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            weight_decay: 0.0,
        }
    }
}

impl AdamConfig {
    /// Every field in its range, or an error naming the first that is not (`prefix` + field).
    pub fn check(&self, prefix: &str) -> Result<(), crate::error::Error> {
        let moment = |b: f64| (0.0..1.0).contains(&b);
        crate::error::check_fields(
            prefix,
            &[
                (
                    "lr",
                    crate::error::rate_ok(self.lr),
                    crate::error::RATE_RANGE,
                ),
                ("beta1", moment(self.beta1), "in [0, 1)"),
                ("beta2", moment(self.beta2), "in [0, 1)"),
                (
                    "eps",
                    self.eps.is_finite() && self.eps > 0.0,
                    "a finite number above 0",
                ),
                (
                    "weight_decay",
                    self.weight_decay.is_finite() && self.weight_decay >= 0.0,
                    "a finite number at least 0",
                ),
            ],
        )
    }
}

/// The optimiser and its state.
#[derive(Debug)]
pub struct Adam {
    /// Settings.
    pub cfg: AdamConfig,
    step: i64,
    /// Steps each parameter took (those with a gradient).
    param_steps: Vec<i64>,
    exp_avg: Vec<Tensor>,
    exp_avg_sq: Vec<Tensor>,
}

impl Adam {
    /// Fresh state for `params`.
    pub fn new(params: &[Tensor], cfg: AdamConfig) -> Self {
        let zeros = || params.iter().map(Tensor::zeros_like).collect::<Vec<_>>();
        Self {
            cfg,
            step: 0,
            param_steps: vec![0; params.len()],
            exp_avg: zeros(),
            exp_avg_sq: zeros(),
        }
    }

    /// Steps taken.
    pub fn steps(&self) -> i64 {
        self.step
    }

    /// Zeroes the gradients, back-propagates `loss` and steps.
    pub fn backward_step(&mut self, params: &[Tensor], loss: &Tensor) {
        for p in params {
            let mut g = p.grad();
            if g.defined() {
                let _ = g.detach_().zero_();
            }
        }
        loss.backward();
        self.step(params);
    }

    /// One update from the parameters' current gradients.
    pub fn step(&mut self, params: &[Tensor]) {
        self.step += 1;
        let c = &self.cfg;
        tch::no_grad(|| {
            for (((p, m), v), t) in params
                .iter()
                .zip(self.exp_avg.iter_mut())
                .zip(self.exp_avg_sq.iter_mut())
                .zip(self.param_steps.iter_mut())
            {
                let mut grad = p.grad();
                if !grad.defined() {
                    continue;
                }
                *t += 1;
                let bias1 = 1.0 - c.beta1.powi(*t as i32);
                let bias2 = 1.0 - c.beta2.powi(*t as i32);
                if c.weight_decay != 0.0 {
                    grad = &grad + p * c.weight_decay;
                }
                let _ = m.g_mul_scalar_(c.beta1);
                let _ = m.addcmul_(&grad, &Tensor::from(1.0 - c.beta1).to_kind(grad.kind()));
                let _ = v.g_mul_scalar_(c.beta2);
                let _ = v.addcmul_(&grad, &(&grad * (1.0 - c.beta2)));
                let denom = v.sqrt() / bias2.sqrt() + c.eps;
                let step_size = c.lr / bias1;
                let mut p = p.shallow_clone();
                let _ = p.addcdiv_(&(m.shallow_clone() * (-step_size)), &denom);
            }
        });
    }

    /// The state as named tensors (`adam.step`, `adam.m.<i>`, `adam.v.<i>`).
    pub fn state_tensors(&self) -> Vec<(String, Tensor)> {
        let mut out = vec![
            ("adam.step".to_string(), Tensor::from(self.step)),
            (
                "adam.param_steps".to_string(),
                Tensor::from_slice(&self.param_steps),
            ),
        ];
        for (i, (m, v)) in self.exp_avg.iter().zip(&self.exp_avg_sq).enumerate() {
            out.push((format!("adam.m.{i}"), m.copy()));
            out.push((format!("adam.v.{i}"), v.copy()));
        }
        out
    }

    /// Restores the state saved by [`Adam::state_tensors`]; errors name what is missing or of
    /// the wrong shape.
    pub fn load_state(&mut self, get: &dyn Fn(&str) -> Option<Tensor>) -> Result<(), String> {
        let step = get("adam.step").ok_or("no adam.step")?;
        self.step = step.int64_value(&[]);
        // Checkpoints from before per-parameter counts stepped every parameter each time.
        self.param_steps = match get("adam.param_steps") {
            Some(t) => {
                let v = Vec::<i64>::try_from(&t.to_kind(tch::Kind::Int64).view([-1]))
                    .map_err(|e| format!("adam.param_steps: {e}"))?;
                if v.len() != self.param_steps.len() {
                    return Err(format!(
                        "adam.param_steps has {} values, expected {}",
                        v.len(),
                        self.param_steps.len()
                    ));
                }
                v
            }
            None => vec![self.step; self.param_steps.len()],
        };
        for (i, (m, v)) in self
            .exp_avg
            .iter_mut()
            .zip(self.exp_avg_sq.iter_mut())
            .enumerate()
        {
            for (name, dst) in [
                (format!("adam.m.{i}"), &mut *m),
                (format!("adam.v.{i}"), &mut *v),
            ] {
                let t = get(&name).ok_or_else(|| format!("no {name}"))?;
                if t.size() != dst.size() {
                    return Err(format!(
                        "{name} has shape {:?}, expected {:?}",
                        t.size(),
                        dst.size()
                    ));
                }
                tch::no_grad(|| dst.copy_(&t));
            }
        }
        Ok(())
    }
}
