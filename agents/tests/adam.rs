//! The saveable Adam is libtorch's Adam: bit-identical parameters to `tch::nn::Adam` after
//! hundreds of steps, and a state saved and restored mid-way continues bit-identically.

use hrigym_agents::nn::adam::{Adam, AdamConfig};
use hrigym_agents::nn::mlp::Mlp;
use tch::nn::{self, OptimizerConfig};
use tch::{Device, Kind, Tensor};

/// libtorch's generator is global: tests that seed it run one at a time.
static SEEDED: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn data() -> (Tensor, Tensor) {
    tch::manual_seed(1);
    let x = Tensor::randn([256, 3], (Kind::Float, Device::Cpu));
    let y = x
        .sum_dim_intlist([1i64].as_slice(), true, Kind::Float)
        .gt(0.0)
        .to_kind(Kind::Float);
    (x, y)
}

fn loss(net: &Mlp, x: &Tensor, y: &Tensor) -> Tensor {
    net.forward(x)
        .binary_cross_entropy_with_logits::<Tensor>(y, None, None, tch::Reduction::Mean)
}

fn fresh() -> (nn::VarStore, Mlp) {
    tch::manual_seed(0);
    let vs = nn::VarStore::new(Device::Cpu);
    let net = Mlp::new(&vs.root(), &[3, 7, 5, 1]);
    (vs, net)
}

#[test]
fn matches_tch_adam_bit_for_bit() {
    // One libtorch (and MKL) thread, as every learner runs: bit-identity across runs of the
    // same ops must not depend on how many threads a busy machine grants a reduction.
    hrigym_agents::init_torch(None);
    let _one_at_a_time = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let (x, y) = data();
    let (vs, net) = fresh();
    let mut opt = nn::Adam::default().build(&vs, 1e-2).unwrap();
    for _ in 0..300 {
        opt.backward_step(&loss(&net, &x, &y));
    }
    let (vs2, net2) = fresh();
    let params = vs2.trainable_variables();
    let mut mine = Adam::new(
        &params,
        AdamConfig {
            lr: 1e-2,
            ..Default::default()
        },
    );
    for _ in 0..300 {
        mine.backward_step(&params, &loss(&net2, &x, &y));
    }
    assert_eq!(mine.steps(), 300);
    for (a, b) in vs.trainable_variables().iter().zip(&params) {
        assert!(a.equal(b), "parameters differ by {}", (a - b).abs().max());
    }
}

#[test]
fn a_restored_state_continues_exactly() {
    // One libtorch (and MKL) thread, as every learner runs: bit-identity across runs of the
    // same ops must not depend on how many threads a busy machine grants a reduction.
    hrigym_agents::init_torch(None);
    let _one_at_a_time = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let (x, y) = data();
    let cfg = AdamConfig {
        lr: 5e-3,
        ..Default::default()
    };
    let (vs, net) = fresh();
    let p = vs.trainable_variables();
    let mut straight = Adam::new(&p, cfg.clone());
    for _ in 0..40 {
        straight.backward_step(&p, &loss(&net, &x, &y));
    }
    let (vs2, net2) = fresh();
    let p2 = vs2.trainable_variables();
    let mut first = Adam::new(&p2, cfg.clone());
    for _ in 0..20 {
        first.backward_step(&p2, &loss(&net2, &x, &y));
    }
    let saved: Vec<(String, Tensor)> = first.state_tensors();
    let mut second = Adam::new(&p2, cfg);
    second
        .load_state(&|n| saved.iter().find(|(k, _)| k == n).map(|(_, t)| t.copy()))
        .unwrap();
    for _ in 0..20 {
        second.backward_step(&p2, &loss(&net2, &x, &y));
    }
    for (a, b) in p.iter().zip(&p2) {
        assert!(a.equal(b));
    }
    let e = second.load_state(&|_| None).unwrap_err();
    assert!(e.contains("adam.step"), "{e}");
}

#[test]
fn a_parameter_without_gradients_keeps_its_own_step_count_as_libtorch_does() {
    // Two scalars: `a` learns for 50 steps while `b` gets no gradient, then `b`'s first step
    // is a fresh Adam's first step (lr * sign(g), the bias correction of one step).
    let a = Tensor::from(1.0f32).set_requires_grad(true);
    let b = Tensor::from(1.0f32).set_requires_grad(true);
    let params = [a.shallow_clone(), b.shallow_clone()];
    let mut opt = Adam::new(
        &params,
        AdamConfig {
            lr: 0.1,
            ..Default::default()
        },
    );
    for _ in 0..50 {
        opt.backward_step(&params, &(&a * &a));
    }
    assert_eq!(
        f64::try_from(&b).unwrap(),
        1.0,
        "b moved without a gradient"
    );
    opt.backward_step(&params, &(&b * 3.0));
    let moved = 1.0 - f64::try_from(&b).unwrap();
    assert!(
        (moved - 0.1).abs() < 1e-6,
        "b's first step was {moved}, not lr"
    );
    // The counts survive a checkpoint.
    let saved = opt.state_tensors();
    let mut back = Adam::new(&params, AdamConfig::default());
    back.load_state(&|n| saved.iter().find(|(k, _)| k == n).map(|(_, t)| t.copy()))
        .unwrap();
    let counts = |o: &Adam| {
        let t = o.state_tensors();
        Vec::<i64>::try_from(&t.iter().find(|(k, _)| k == "adam.param_steps").unwrap().1).unwrap()
    };
    assert_eq!(counts(&back), [51, 1]);
    assert_eq!(counts(&opt), counts(&back));
}

#[test]
fn the_flat_clip_and_step_is_bit_identical_to_clipping_then_stepping_each_parameter() {
    // The 3-7-5-1 network's parameters (21, 7, 35, 5, 5, 1 values) are padded in the buffer.
    hrigym_agents::init_torch(None);
    let _one_at_a_time = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let (x, y) = data();
    let cfg = AdamConfig {
        lr: 1e-2,
        eps: 1e-5,
        ..Default::default()
    };
    let (vs, net) = fresh();
    let p = vs.trainable_variables();
    let mut each = Adam::new(&p, cfg.clone());
    let (vs2, net2) = fresh();
    let p2 = vs2.trainable_variables();
    let mut flat = Adam::new_flat(&p2, cfg.clone());
    for (a, b) in p.iter().zip(&p2) {
        assert!(a.equal(b), "new_flat changed a parameter's value");
    }
    let (mut clipped, mut n) = (0, 0);
    for step in 0..300 {
        // Half the steps clip (a limit below the norm), half do not.
        let max = if step % 2 == 0 { 1e-3 } else { 1e3 };
        for (params, net) in [(&p, &net), (&p2, &net2)] {
            for q in params.iter() {
                let mut g = q.grad();
                if g.defined() {
                    let _ = g.detach_().zero_();
                }
            }
            loss(net, &x, &y).backward();
        }
        let before = hrigym_agents::nn::adam::clip_grad_norm(&p, max);
        each.step(&p);
        let after = flat.clip_and_step(&p2, max);
        assert_eq!(before.to_bits(), after.to_bits(), "step {step}: norms");
        clipped += usize::from(before > max);
        n += 1;
    }
    assert!(
        clipped > 50 && clipped < n,
        "{clipped} of {n} steps clipped"
    );
    for (a, b) in p.iter().zip(&p2) {
        assert!(a.equal(b), "parameters differ by {}", (a - b).abs().max());
    }
    // The moments are views of the flat buffers, so a checkpoint of either is the same.
    let (sa, sb) = (each.state_tensors(), flat.state_tensors());
    for ((ka, ta), (kb, tb)) in sa.iter().zip(&sb) {
        assert_eq!(ka, kb);
        assert!(ta.equal(tb), "{ka} differs");
    }
    // Restored into a fresh flat optimiser, the state continues the same way.
    let mut back = Adam::new_flat(&p2, cfg);
    back.load_state(&|k| sb.iter().find(|(n, _)| n == k).map(|(_, t)| t.copy()))
        .unwrap();
    for ((_, ta), (_, tb)) in back.state_tensors().iter().zip(&sb) {
        assert!(ta.equal(tb));
    }
}

#[test]
fn the_flat_step_without_clipping_is_bit_identical_to_stepping_each_parameter() {
    hrigym_agents::init_torch(None);
    let _one_at_a_time = SEEDED.lock().unwrap_or_else(|e| e.into_inner());
    let (x, y) = data();
    let (vs, net) = fresh();
    let p = vs.trainable_variables();
    let mut each = Adam::new(&p, AdamConfig::default());
    let (vs2, net2) = fresh();
    let p2 = vs2.trainable_variables();
    let mut flat = Adam::new_flat(&p2, AdamConfig::default());
    for _ in 0..100 {
        each.backward_step(&p, &loss(&net, &x, &y));
        for q in &p2 {
            let mut g = q.grad();
            if g.defined() {
                let _ = g.detach_().zero_();
            }
        }
        loss(&net2, &x, &y).backward();
        flat.step_flat(&p2);
    }
    for (a, b) in p.iter().zip(&p2) {
        assert!(a.equal(b), "parameters differ by {}", (a - b).abs().max());
    }
}
