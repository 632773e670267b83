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
//!
//! [`Adam::new_flat`] also makes the parameters and both moments views of one contiguous
//! buffer each ([`Flat`], every parameter padded to 64 bytes as its own allocation would be,
//! since the matrix kernels' results can depend on alignment); [`Adam::clip_and_step`] (and
//! [`Adam::step_flat`], without clipping) then steps every parameter in a handful of tensor ops
//! instead of ~10 per parameter, with the same ops element for element (bit-identical to
//! [`clip_grad_norm`] then [`Adam::step`]: tests check it), whenever every parameter has a
//! gradient and all have taken the same number of steps (otherwise it takes the per-parameter
//! path). The per-tensor path was about a third of a PPO update (`hrigym bench ppo-update`).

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
    flat: Option<Flat>,
}

/// The contiguous buffers of [`Adam::new_flat`]: every parameter, first moment and second
/// moment is a view of one of them, in parameter order.
#[derive(Debug)]
pub struct Flat {
    params: Tensor,
    m: Tensor,
    v: Tensor,
    sizes: Vec<i64>,
    /// Each parameter's zero padding to a multiple of [`ALIGN`] values (its gradient is
    /// gathered with it).
    pads: Vec<Tensor>,
}

/// Values each parameter's segment of a flat buffer is padded to a multiple of: 64 bytes of
/// f32, the alignment libtorch gives a tensor of its own, which the matrix kernels' results can
/// depend on.
pub const ALIGN: i64 = 16;

/// libtorch's Adam step of parameter `p` (its moments `m` and `v`, in place) from gradient `g`,
/// at its `t`-th step: one code path for a parameter tensor and for the flat buffers alike.
fn update(c: &AdamConfig, t: i64, p: &Tensor, m: &Tensor, v: &Tensor, mut g: Tensor) {
    let bias1 = 1.0 - c.beta1.powi(t as i32);
    let bias2 = 1.0 - c.beta2.powi(t as i32);
    if c.weight_decay != 0.0 {
        g = &g + p * c.weight_decay;
    }
    let (mut m, mut v) = (m.shallow_clone(), v.shallow_clone());
    let _ = m.g_mul_scalar_(c.beta1);
    let _ = m.addcmul_(&g, &Tensor::from(1.0 - c.beta1).to_kind(g.kind()));
    let _ = v.g_mul_scalar_(c.beta2);
    let _ = v.addcmul_(&g, &(&g * (1.0 - c.beta2)));
    let denom = v.sqrt() / bias2.sqrt() + c.eps;
    let step_size = c.lr / bias1;
    let mut p = p.shallow_clone();
    let _ = p.addcdiv_(&(m * (-step_size)), &denom);
}

/// Scales the gradients of `params` to a global 2-norm of at most `max` (tch's optimiser has
/// this, but ours is the checkpointable [`Adam`]); returns the norm before. The norm sums each
/// parameter's squares in double precision, in parameter order.
pub fn clip_grad_norm(params: &[Tensor], max: f64) -> f64 {
    tch::no_grad(|| {
        let mut sq = 0.0;
        for p in params {
            let g = p.grad();
            if g.defined() {
                sq += g.square().sum(tch::Kind::Double).double_value(&[]);
            }
        }
        let norm = sq.sqrt();
        let coef = max / (norm + 1e-6);
        if coef < 1.0 {
            for p in params {
                let mut g = p.grad();
                if g.defined() {
                    let _ = g.g_mul_scalar_(coef);
                }
            }
        }
        norm
    })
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
            flat: None,
        }
    }

    /// Fresh state for `params`, which become views of one contiguous buffer (their values
    /// unchanged), as do both moments; see the module docs.
    pub fn new_flat(params: &[Tensor], cfg: AdamConfig) -> Self {
        let sizes: Vec<i64> = params.iter().map(|p| p.numel() as i64).collect();
        let padded = |n: i64| (n + ALIGN - 1) / ALIGN * ALIGN;
        let views = |buf: &Tensor| -> Vec<Tensor> {
            let mut off = 0;
            params
                .iter()
                .zip(&sizes)
                .map(|(p, n)| {
                    let v = buf.narrow(0, off, *n).view(p.size().as_slice());
                    off += padded(*n);
                    v
                })
                .collect()
        };
        let flat = tch::no_grad(|| {
            let pads: Vec<Tensor> = params
                .iter()
                .zip(&sizes)
                .map(|(p, n)| Tensor::zeros([padded(*n) - n], (p.kind(), p.device())))
                .collect();
            let mut parts = Vec::new();
            for (p, pad) in params.iter().zip(&pads) {
                parts.push(p.detach().view([-1]));
                parts.push(pad.shallow_clone());
            }
            let buf = Tensor::cat(&parts, 0);
            for (p, v) in params.iter().zip(views(&buf)) {
                p.shallow_clone().set_data(&v);
            }
            Flat {
                m: buf.zeros_like(),
                v: buf.zeros_like(),
                params: buf,
                sizes: sizes.clone(),
                pads,
            }
        });
        Self {
            cfg,
            step: 0,
            param_steps: vec![0; params.len()],
            exp_avg: views(&flat.m),
            exp_avg_sq: views(&flat.v),
            flat: Some(flat),
        }
    }

    /// [`clip_grad_norm`] of `params` to `max`, then [`Adam::step`]; in a handful of ops on the
    /// flat buffers where it can (see the module docs). Returns the norm before clipping.
    pub fn clip_and_step(&mut self, params: &[Tensor], max: f64) -> f64 {
        self.flat_step(params, Some(max)).unwrap_or(f64::NAN)
    }

    /// [`Adam::step`] without clipping, on the flat buffers where it can (see the module docs).
    pub fn step_flat(&mut self, params: &[Tensor]) {
        self.flat_step(params, None);
    }

    /// One step on the flat buffers, clipped to `max` first where given (returning the norm
    /// before), or the per-parameter path where the flat one does not apply.
    fn flat_step(&mut self, params: &[Tensor], max: Option<f64>) -> Option<f64> {
        let grads: Vec<Tensor> = params.iter().map(Tensor::grad).collect();
        let same_steps = self.param_steps.iter().all(|t| *t == self.param_steps[0]);
        let Some(flat) = self.flat.as_ref().filter(|f| {
            same_steps && grads.iter().all(Tensor::defined) && f.sizes.len() == params.len()
        }) else {
            let norm = max.map(|m| clip_grad_norm(params, m));
            self.step(params);
            return norm;
        };
        self.step += 1;
        let c = &self.cfg;
        tch::no_grad(|| {
            let mut parts = Vec::with_capacity(2 * grads.len());
            for (g, pad) in grads.iter().zip(&flat.pads) {
                parts.push(g.view([-1]));
                parts.push(pad.shallow_clone());
            }
            let mut g = Tensor::cat(&parts, 0);
            let norm = max.map(|max| {
                // The norm as clip_grad_norm sums it: each parameter's squares, then in order.
                let mut off = 0;
                let sums: Vec<Tensor> = flat
                    .sizes
                    .iter()
                    .zip(&flat.pads)
                    .map(|(n, pad)| {
                        let s = g.narrow(0, off, *n).square().sum(tch::Kind::Double);
                        off += n + pad.numel() as i64;
                        s
                    })
                    .collect();
                let sq: Vec<f64> = Vec::try_from(&Tensor::stack(&sums, 0)).unwrap_or_default();
                let norm = sq.iter().sum::<f64>().sqrt();
                let coef = max / (norm + 1e-6);
                if coef < 1.0 {
                    let _ = g.g_mul_scalar_(coef);
                }
                norm
            });
            for t in self.param_steps.iter_mut() {
                *t += 1;
            }
            update(c, self.param_steps[0], &flat.params, &flat.m, &flat.v, g);
            norm
        })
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
                let grad = p.grad();
                if !grad.defined() {
                    continue;
                }
                *t += 1;
                update(c, *t, p, m, v, grad);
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
