//! The trust-region step of TRPO (Schulman et al. 2015), for any differentiable Gaussian policy.
//!
//! Contract: [`natural_step`] takes the policy's parameters, a surrogate objective `L(theta)` to
//! maximise and the mean KL(old || new) of the policy at the current parameters (both closures
//! re-evaluated after each change of the parameters), and takes one step: the gradient `g` of
//! `L`, the search direction `x = F^-1 g` by [`conjugate_gradient`] on Fisher-vector products
//! ([`Fisher`]: the Hessian of the KL times a vector by double back-propagation through the
//! KL's gradient, taken once per step, plus `cg_damping` v), the full step `sqrt(2 target_kl / x^T F x) x`, and a backtracking line
//! search (shrinking by `shrink`, at most `max_iter` tries) that accepts the first step whose KL
//! is at most `target_kl` and whose surrogate gain is positive. An accepted step stays applied;
//! otherwise the old parameters are written back bit for bit. Non-positive or non-finite
//! curvature `x^T F x` (an indefinite Fisher estimate) or a non-finite direction takes no step.
//! The [`StepReport`] says what happened.

use tch::{Kind, Tensor};

/// Settings of one trust-region step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrustRegion {
    /// The largest mean KL of an accepted step.
    pub target_kl: f64,
    /// Conjugate-gradient iterations.
    pub cg_max_steps: usize,
    /// Added to the Fisher-vector product (times the vector).
    pub cg_damping: f64,
    /// Line-search shrink factor per try.
    pub shrink: f64,
    /// Line-search tries.
    pub max_iter: usize,
}

/// What one [`natural_step`] did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepReport {
    /// A step was accepted and applied.
    pub accepted: bool,
    /// The surrogate before the step.
    pub surrogate: f64,
    /// Its gain of the accepted step (0 when none).
    pub gain: f64,
    /// KL of the accepted step (0 when none).
    pub kl: f64,
    /// Scale of the accepted step relative to the full step (0 when none).
    pub coef: f64,
    /// Line-search tries made (0 when the curvature guard stopped the step).
    pub tries: usize,
    /// `x^T F x` of the search direction.
    pub curvature: f64,
}

/// Mean KL(old || new) of diagonal Gaussians over a batch.
pub fn gaussian_kl(
    old_mean: &Tensor,
    old_log_std: &Tensor,
    mean: &Tensor,
    log_std: &Tensor,
) -> Tensor {
    let var_old = (old_log_std * 2.0).exp();
    let var_new = (log_std * 2.0).exp();
    let per =
        log_std - old_log_std + (var_old + (old_mean - mean).square()) / (var_new * 2.0) - 0.5;
    per.sum_dim_intlist(-1, false, Kind::Float)
        .mean(Kind::Float)
}

/// The parameters (or their gradients) as one flat vector.
pub fn flat(ts: &[Tensor]) -> Tensor {
    Tensor::cat(&ts.iter().map(|t| t.reshape([-1])).collect::<Vec<_>>(), 0)
}

/// Gradients as one flat vector; a parameter the output does not depend on counts as zeros.
fn flat_grads(grads: Vec<Tensor>, params: &[Tensor]) -> Tensor {
    let full: Vec<Tensor> = grads
        .into_iter()
        .zip(params)
        .map(|(g, p)| if g.defined() { g } else { p.zeros_like() })
        .collect();
    flat(&full)
}

/// Writes the flat vector `v` into `params` (no gradient).
pub fn assign(params: &[Tensor], v: &Tensor) {
    tch::no_grad(|| {
        let mut at = 0i64;
        for p in params {
            let n = p.numel() as i64;
            let mut p = p.shallow_clone();
            p.copy_(&v.narrow(0, at, n).view_as(&p));
            at += n;
        }
    });
}

/// Solves `A x = b` by conjugate gradients with `steps` iterations, `A` given as a product.
pub fn conjugate_gradient(avp: &dyn Fn(&Tensor) -> Tensor, b: &Tensor, steps: usize) -> Tensor {
    let mut x = b.zeros_like();
    let mut r = b.copy();
    let mut p = b.copy();
    let mut rr = r.dot(&r).double_value(&[]);
    for _ in 0..steps {
        if rr < 1e-10 {
            break;
        }
        let ap = avp(&p);
        let pap = p.dot(&ap).double_value(&[]);
        if !(pap > 0.0 && pap.is_finite()) {
            // Non-positive curvature along p: stop with what has been solved so far.
            break;
        }
        let alpha = rr / pap;
        x = &x + &p * alpha;
        r = &r - &ap * alpha;
        let rr_new = r.dot(&r).double_value(&[]);
        p = &r + &p * (rr_new / rr);
        rr = rr_new;
    }
    x
}

/// `(H + damping I) v` with `H` the Hessian of `kl()` over `params` (double back-propagation).
pub fn fisher_vector_product(
    kl: &dyn Fn() -> Tensor,
    params: &[Tensor],
    v: &Tensor,
    damping: f64,
) -> Tensor {
    Fisher::new(kl, params, damping).apply(v)
}

/// The Fisher-vector product as an operator: the KL's gradient is taken once, with its graph,
/// and each product back-propagates only `grad . v` through it (as sb3-contrib does), which
/// saves a forward and a backward pass per conjugate-gradient iteration.
pub struct Fisher<'a> {
    grad: Option<Tensor>,
    params: &'a [Tensor],
    damping: f64,
}

impl<'a> Fisher<'a> {
    /// The operator of `kl` at the current parameters.
    pub fn new(kl: &dyn Fn() -> Tensor, params: &'a [Tensor], damping: f64) -> Self {
        let k = kl();
        let grad = k
            .requires_grad()
            .then(|| flat_grads(Tensor::run_backward(&[&k], params, true, true), params));
        Self {
            grad: grad.filter(|g| g.requires_grad()),
            params,
            damping,
        }
    }

    /// `(H + damping I) v`.
    pub fn apply(&self, v: &Tensor) -> Tensor {
        match &self.grad {
            Some(g) => {
                let gv = (g * v.detach()).sum(Kind::Float);
                let hv = Tensor::run_backward(&[&gv], self.params, true, false);
                flat_grads(hv, self.params) + v * self.damping
            }
            // The KL does not depend on the parameters (or only linearly): only the damping.
            None => v * self.damping,
        }
    }
}

/// One trust-region step on `params`; see the module docs.
pub fn natural_step(
    params: &[Tensor],
    surrogate: &dyn Fn() -> Tensor,
    kl: &dyn Fn() -> Tensor,
    tr: &TrustRegion,
) -> StepReport {
    let l0 = surrogate();
    let g = flat_grads(Tensor::run_backward(&[&l0], params, false, false), params);
    let mut report = StepReport {
        surrogate: l0.double_value(&[]),
        ..StepReport::default()
    };
    let fisher = Fisher::new(kl, params, tr.cg_damping);
    let fvp = |v: &Tensor| fisher.apply(v);
    let x = conjugate_gradient(&fvp, &g, tr.cg_max_steps);
    let xfx = x.dot(&fvp(&x)).double_value(&[]);
    drop(fisher);
    report.curvature = xfx;
    if !(xfx > 0.0 && xfx.is_finite()) {
        return report;
    }
    let step = &x * (2.0 * tr.target_kl / xfx).sqrt();
    let old = tch::no_grad(|| flat(params).copy());
    let mut coef = 1.0;
    for t in 0..tr.max_iter.max(1) {
        assign(params, &(&old + &step * coef));
        let (l, k) = tch::no_grad(|| (surrogate().double_value(&[]), kl().double_value(&[])));
        report.tries = t + 1;
        if k <= tr.target_kl && l - report.surrogate > 0.0 && l.is_finite() {
            report.accepted = true;
            report.gain = l - report.surrogate;
            report.kl = k;
            report.coef = coef;
            return report;
        }
        coef *= tr.shrink;
    }
    assign(params, &old);
    report
}
