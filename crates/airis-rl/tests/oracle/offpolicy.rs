//! The off-policy nets against burn: the native init draws the numbers of burn's
//! ReLU MLPs, their forward and gradients equal burn's autodiff, and the one Adam
//! follows burn's Adam.

use super::common::values as to_vec;
use super::common::{rel_diff, values};
use airis_rl::nn::ReluMlp;
use airis_rl::tensor::tensor2;
use burn::module::{Module, ModuleVisitor, Param};
use burn::tensor::{Device, Tensor};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

struct Flat(Vec<f32>);

impl ModuleVisitor for Flat {
    fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
        let v = p.val();
        let n = v.shape().num_elements();
        self.0.extend(to_vec(v.reshape([1, n])));
    }
}

fn flat<M: Module>(m: &M) -> Vec<f32> {
    let mut f = Flat(Vec::new());
    m.visit(&mut f);
    f.0
}

#[test]
fn the_native_off_policy_nets_draw_the_burn_relu_mlps_numbers() {
    use airis_rl::nn::params::flatten;
    for sizes in [vec![3, 5, 2], vec![17, 256, 256, 6], vec![4, 1]] {
        let burn_net = ReluMlp::new(&sizes, 1.0, &mut ChaCha8Rng::seed_from_u64(9), &Device::flex());
        let native = airis_rl::offpolicy::nets::Net::new(&sizes, &mut ChaCha8Rng::seed_from_u64(9));
        assert_eq!(native.flatten(), flatten(&burn_net).unwrap(), "{sizes:?}");
    }
}

/// A small regression problem's loss for `m` (autodiff device).
fn regression_loss(m: &ReluMlp, d: &Device, k: usize) -> Tensor<1> {
    let x: Vec<f32> = (0..24).map(|i| ((i * 7 + k * 3) as f32 * 0.37).sin()).collect();
    let y: Vec<f32> = (0..16).map(|i| ((i + k) as f32 * 0.21).cos()).collect();
    (m.forward(tensor2(x, 8, 3, d)) - tensor2(y, 8, 2, d)).square().mean()
}

#[test]
fn dense_mlp_matches_burn_forward_and_gradients() {
    use airis_rl::nn::{DenseCache, DenseMlp};
    let d = Device::flex().autodiff();
    // The paper's critic shape: [obs 5 + action 103] -> 64 -> 64 -> 1, batch 64, and a
    // wide actor output.
    for sizes in [vec![108, 64, 64, 1], vec![5, 64, 64, 206], vec![3, 7, 2]] {
        let m = ReluMlp::new(&sizes, 1.0, &mut ChaCha8Rng::seed_from_u64(11), &d);
        let dense = DenseMlp::from_relu_mlp(&m).unwrap();
        assert_eq!(dense.sizes(), &sizes[..]);
        let rows = 64;
        let x: Vec<f32> = (0..rows * sizes[0]).map(|i| ((i * 13) as f32 * 0.173).sin()).collect();
        let w: Vec<f32> = (0..rows * sizes[sizes.len() - 1]).map(|i| ((i * 5) as f32 * 0.29).cos()).collect();
        // burn: loss = sum(y * w), so dL/dy = w.
        let xt = tensor2(x.clone(), rows, sizes[0], &d).require_grad();
        let y = m.forward(xt.clone());
        let out = values(y.clone().inner());
        let grads = (y * tensor2(w.clone(), rows, sizes[sizes.len() - 1], &d)).sum().backward();
        let mut cache = DenseCache::default();
        dense.forward(&x, &mut cache);
        assert!(rel_diff(cache.output(), &out) < 1e-5, "forward differs for {sizes:?}");
        let mut g = dense.zero_grads();
        dense.backward(&mut cache, &w, Some(&mut g), true);
        for (l, layer) in m.layers.iter().enumerate() {
            let gw = values(layer.weight.val().grad(&grads).unwrap());
            let gb = values(layer.bias.as_ref().unwrap().val().grad(&grads).unwrap());
            assert!(rel_diff(&g[2 * l], &gw) < 1e-5, "weight gradient of layer {l} differs for {sizes:?}");
            assert!(rel_diff(&g[2 * l + 1], &gb) < 1e-5, "bias gradient of layer {l} differs for {sizes:?}");
        }
        let gx = values(xt.grad(&grads).unwrap());
        assert!(rel_diff(cache.input_grad(), &gx) < 1e-5, "input gradient differs for {sizes:?}");
        // The round trip to burn keeps every parameter.
        let back = dense.to_relu_mlp(ReluMlp::new(&sizes, 1.0, &mut ChaCha8Rng::seed_from_u64(0), &d)).unwrap();
        assert_eq!(flat(&back), flat(&m));
    }
}

#[test]
fn slice_adam_follows_burns_adam_to_float_rounding() {
    use airis_rl::optim::SliceAdam;
    let d = Device::flex().autodiff();
    let mut m = ReluMlp::new(&[3, 16, 2], 1.0, &mut ChaCha8Rng::seed_from_u64(4), &d);
    let mut p = airis_rl::nn::params::flatten(&m).unwrap();
    let start = p.clone();
    let mut burn_adam = burn::optim::AdamConfig::new().with_epsilon(1e-8).init();
    let mut slice = SliceAdam::new(1e-8);
    for k in 0..50 {
        // The gradients at the slice Adam's parameters, from burn's autodiff.
        let at = airis_rl::nn::params::load(m.clone(), p.clone()).unwrap();
        let grads = regression_loss(&at, &d, k).backward();
        let g: Vec<Vec<f32>> = at
            .layers
            .iter()
            .flat_map(|l| {
                [
                    values(l.weight.val().grad(&grads).unwrap()),
                    values(l.bias.as_ref().unwrap().val().grad(&grads).unwrap()),
                ]
            })
            .collect();
        slice.step(3e-3, &mut p, &g);
        let gm = burn::optim::GradientsParams::from_grads(regression_loss(&m, &d, k).backward(), &m);
        m = burn_adam.step(3e-3, m, gm);
    }
    let (fa, fb): (Vec<f32>, Vec<f32>) = (flat(&m), p.concat());
    let moved: f32 = fa.iter().zip(start.concat()).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max);
    let diff: f32 = fa.iter().zip(&fb).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max);
    assert!(moved > 0.05, "the parameters barely moved ({moved})");
    assert!(diff < 1e-4, "the slice Adam drifted {diff} from burn's Adam (parameters moved {moved})");
}
