//! Smoke test that libtorch is linked and trains: a 2-16-1 MLP fitted to a fixed
//! linear target with Adam must reduce its mean-squared error at least 20-fold
//! within 200 full-batch steps.

use tch::nn::{self, Module, OptimizerConfig};
use tch::{Device, Kind, Tensor};

#[test]
fn tiny_network_loss_falls_twentyfold() {
    tch::manual_seed(7);
    let vs = nn::VarStore::new(Device::Cpu);
    let root = vs.root();
    let net = nn::seq()
        .add(nn::linear(&root / "l1", 2, 16, Default::default()))
        .add_fn(|x| x.tanh())
        .add(nn::linear(&root / "l2", 16, 1, Default::default()));
    let mut opt = nn::Adam::default().build(&vs, 1e-2).expect("optimizer");

    // Fixed problem: y = 3 x0 − 2 x1 + 0.5 on a 16×16 grid in [−1, 1]².
    let g = Tensor::linspace(-1.0, 1.0, 16, (Kind::Float, Device::Cpu));
    let x0 = g.repeat_interleave_self_int(16, 0, None);
    let x1 = g.repeat([16]);
    let x = Tensor::stack(&[&x0, &x1], 1);
    let y = (&x0 * 3.0 - &x1 * 2.0 + 0.5).unsqueeze(1);

    let loss_at = |net: &nn::Sequential| net.forward(&x).mse_loss(&y, tch::Reduction::Mean);
    let initial = loss_at(&net).double_value(&[]);
    for _ in 0..200 {
        let loss = loss_at(&net);
        opt.backward_step(&loss);
    }
    let fin = loss_at(&net).double_value(&[]);
    assert!(initial.is_finite() && fin.is_finite());
    assert!(
        fin * 20.0 < initial,
        "loss fell only from {initial} to {fin}"
    );
}
