//! The reusable TRPO step: its Fisher-vector product against the explicit Fisher matrix of a
//! tiny policy, a rejected line search that leaves the parameters bit for bit, the guard on
//! non-positive curvature, and TRPO solving a 1-D linear-quadratic regulator.

use std::sync::Mutex;

use hrigym_agents::rl::actor_critic::{ActorCritic, to_vec};
use hrigym_agents::rl::trust_region::{
    TrustRegion, fisher_vector_product, flat, gaussian_kl, natural_step,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use tch::{Kind, Tensor};

static SEEDED: Mutex<()> = Mutex::new(());

fn tr() -> TrustRegion {
    TrustRegion {
        target_kl: 0.01,
        cg_max_steps: 10,
        cg_damping: 0.1,
        shrink: 0.5,
        max_iter: 10,
    }
}

fn randn(rng: &mut ChaCha8Rng, n: usize) -> Vec<f32> {
    (0..n).map(|_| StandardNormal.sample(rng)).collect()
}

#[test]
fn the_fisher_vector_product_matches_the_explicit_fisher_matrix() {
    hrigym_agents::init_torch(None);
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    tch::manual_seed(3);
    let net = ActorCritic::new(2, 2, &[3], -0.3);
    let params = net.policy_params();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let n = 7i64;
    let obs = Tensor::from_slice(&randn(&mut rng, 14)).view([n, 2]);
    let (m0, s0) = tch::no_grad(|| (net.mean(&obs), net.log_std().copy()));
    let kl = || gaussian_kl(&m0, &s0, &net.mean(&obs), net.log_std());
    // Explicit Fisher of a diagonal Gaussian: (1/N) sum_i J_i^T diag(1/sigma^2) J_i for the
    // mean, 2 per log-std, no cross terms.
    let np = flat(&params).size()[0];
    let mut fisher = vec![0.0f64; (np * np) as usize];
    let sigma2: Vec<f64> = to_vec(&(net.log_std() * 2.0).exp())
        .iter()
        .map(|v| *v as f64)
        .collect();
    for i in 0..n {
        for k in 0..2 {
            let m = net.mean(&obs.narrow(0, i, 1)).get(0).get(k);
            let g = flat(
                &Tensor::run_backward(&[&m], &params, false, true)
                    .into_iter()
                    .zip(&params)
                    .map(|(g, p)| if g.defined() { g } else { p.zeros_like() })
                    .collect::<Vec<_>>(),
            );
            let g: Vec<f64> = to_vec(&g).iter().map(|v| *v as f64).collect();
            for a in 0..np as usize {
                for b in 0..np as usize {
                    fisher[a * np as usize + b] += g[a] * g[b] / sigma2[k as usize] / n as f64;
                }
            }
        }
    }
    // log_std is the first parameter in name order ("log_std" < "pi.*").
    for k in 0..2 {
        fisher[k * np as usize + k] += 2.0;
    }
    let v = randn(&mut rng, np as usize);
    let fv = to_vec(&fisher_vector_product(
        &kl,
        &params,
        &Tensor::from_slice(&v),
        0.0,
    ));
    for a in 0..np as usize {
        let want: f64 = (0..np as usize)
            .map(|b| fisher[a * np as usize + b] * v[b] as f64)
            .sum();
        assert!(
            (fv[a] as f64 - want).abs() < 1e-4 * (1.0 + want.abs()),
            "row {a}: {} vs {want}",
            fv[a]
        );
    }
}

#[test]
fn a_rejected_line_search_and_negative_curvature_leave_the_parameters_bit_for_bit() {
    hrigym_agents::init_torch(None);
    let _g = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    tch::manual_seed(5);
    let net = ActorCritic::new(3, 1, &[8], 0.0);
    let params = net.policy_params();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let obs = Tensor::from_slice(&randn(&mut rng, 60)).view([20, 3]);
    let (m0, s0) = tch::no_grad(|| (net.mean(&obs), net.log_std().copy()));
    let before = to_vec(&flat(&params));
    let theta0 = flat(&params).detach().copy();
    // A surrogate whose gradient promises a gain that every step of the search loses to a
    // steep penalty: every try is rejected.
    let surrogate = || {
        let d = flat(&params) - &theta0;
        let m = net.mean(&obs).mean(Kind::Float);
        m - d.square().sum(Kind::Float) * 1e6
    };
    let kl = || gaussian_kl(&m0, &s0, &net.mean(&obs), net.log_std());
    let cfg = TrustRegion {
        max_iter: 3,
        ..tr()
    };
    let r = natural_step(&params, &surrogate, &kl, &cfg);
    assert!(!r.accepted && r.tries == 3, "{r:?}");
    assert!(r.curvature > 0.0);
    assert_eq!(to_vec(&flat(&params)), before, "restored bit for bit");
    // A "KL" with negative curvature (an indefinite Fisher estimate): no step at all.
    let bad_kl = || -(flat(&params) - &theta0).square().sum(Kind::Float);
    let good = || net.mean(&obs).mean(Kind::Float);
    let r = natural_step(
        &params,
        &good,
        &bad_kl,
        &TrustRegion {
            cg_damping: 0.0,
            ..tr()
        },
    );
    assert!(!r.accepted && r.tries == 0, "{r:?}");
    assert_eq!(to_vec(&flat(&params)), before);
    // The real KL accepts a step inside the bound, and it stays applied.
    let r = natural_step(&params, &good, &kl, &tr());
    assert!(r.accepted && r.kl <= 0.01 && r.gain > 0.0, "{r:?}");
    assert_ne!(to_vec(&flat(&params)), before);
}

/// The 1-D regulator x' = x + a, cost x^2 + a^2 per step: the infinite-horizon optimum is
/// a = -K x with K = (sqrt 5 - 1) / 2 = 0.618 (the Riccati equation P^2 = P + 1, K = P / (1 + P)).
#[test]
fn trpo_solves_a_one_dimensional_linear_quadratic_regulator() {
    hrigym_agents::init_torch(None);
    let gain = tch::Tensor::zeros([1], (Kind::Float, tch::Device::Cpu)).set_requires_grad(true);
    let log_std = Tensor::from_slice(&[0.3f32.ln()]);
    let params = vec![gain.shallow_clone()];
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (episodes, horizon) = (64usize, 30usize);
    let mut first_cost = None;
    let mut cost = 0.0;
    for _ in 0..40 {
        // Roll out with the current gain.
        let k = gain.double_value(&[0]);
        let (mut xs, mut acts, mut rets) = (Vec::new(), Vec::new(), Vec::new());
        cost = 0.0;
        for _ in 0..episodes {
            let mut x: f64 = StandardNormal.sample(&mut rng);
            let mut rewards = Vec::new();
            for _ in 0..horizon {
                let e: f64 = StandardNormal.sample(&mut rng);
                let a = k * x + 0.3 * e;
                xs.push(x as f32);
                acts.push(a as f32);
                rewards.push(-(x * x + a * a));
                x += a;
            }
            let mut g = 0.0;
            let mut r2 = vec![0.0; horizon];
            for t in (0..horizon).rev() {
                g += rewards[t];
                r2[t] = g;
            }
            cost -= rewards.iter().sum::<f64>() / episodes as f64;
            rets.extend(r2);
        }
        first_cost.get_or_insert(cost);
        // Reward-to-go with a per-step baseline, standardised.
        let mut adv: Vec<f64> = rets.clone();
        for t in 0..horizon {
            let b = (0..episodes).map(|e| rets[e * horizon + t]).sum::<f64>() / episodes as f64;
            for e in 0..episodes {
                adv[e * horizon + t] -= b;
            }
        }
        let adv = Tensor::from_slice(&adv.iter().map(|v| *v as f32).collect::<Vec<_>>());
        let adv = (&adv - adv.mean(Kind::Float)) / adv.std(true);
        let x = Tensor::from_slice(&xs).view([-1, 1]);
        let a = Tensor::from_slice(&acts).view([-1, 1]);
        let mean = || &x * &gain;
        let old_mean = tch::no_grad(mean);
        let lp = |m: &Tensor| {
            ((&a - m) / log_std.exp())
                .square()
                .sum_dim_intlist(-1, false, Kind::Float)
                * -0.5
        };
        let old_lp = tch::no_grad(|| lp(&old_mean));
        let surrogate = || ((lp(&mean()) - &old_lp).exp() * &adv).mean(Kind::Float);
        let kl = || gaussian_kl(&old_mean, &log_std, &mean(), &log_std);
        natural_step(&params, &surrogate, &kl, &tr());
    }
    let k = gain.double_value(&[0]);
    let optimum = -(5f64.sqrt() - 1.0) / 2.0;
    assert!(
        (k - optimum).abs() < 0.1,
        "gain {k}, optimum {optimum} (cost {} -> {cost})",
        first_cost.unwrap_or(f64::NAN)
    );
    assert!(
        cost < 0.5 * first_cost.unwrap_or(0.0),
        "cost {first_cost:?} -> {cost}"
    );
}
