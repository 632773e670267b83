//! tch is linked and trains: a tiny MLP fits a smooth function and its loss falls.

use hrigym_agents::init_torch;
use hrigym_agents::nn::mlp::Mlp;
use tch::nn::{self, OptimizerConfig};
use tch::{Device, Kind, Tensor};

#[test]
fn torch_defaults_to_one_thread() {
    assert_eq!(init_torch(None), 1);
}

#[test]
fn tiny_mlp_loss_falls() {
    init_torch(None);
    tch::manual_seed(0);
    let vs = nn::VarStore::new(Device::Cpu);
    let net = Mlp::new(&vs.root(), &[2, 32, 32, 1]);
    let mut opt = nn::Adam::default().build(&vs, 1e-2).unwrap();
    let x = Tensor::rand([256, 2], (Kind::Float, Device::Cpu)) * 2.0 - 1.0;
    let y = (x.select(1, 0) * 3.0).sin().unsqueeze(1) * x.select(1, 1).unsqueeze(1);
    let loss_of = |net: &Mlp| {
        (net.forward(&x) - &y)
            .square()
            .mean(Kind::Float)
            .double_value(&[])
    };
    let initial = loss_of(&net);
    for _ in 0..300 {
        let loss = (net.forward(&x) - &y).square().mean(Kind::Float);
        opt.backward_step(&loss);
    }
    let fin = loss_of(&net);
    assert!(
        fin < 0.2 * initial,
        "loss {initial} -> {fin} did not fall 5x"
    );
}
