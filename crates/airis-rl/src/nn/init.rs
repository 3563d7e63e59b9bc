//! Seeded weight initialisation.
//!
//! burn draws initial weights from a device-wide RNG, which concurrent code (tests
//! in parallel, several trainers in one process) shares. To keep "same seed, same
//! network" true everywhere, every weight here is drawn from an explicit
//! `ChaCha8Rng` instead: PyTorch's `nn.Linear` default, `U(-1/sqrt(fan_in), 1/sqrt(fan_in))`
//! for weights and biases, optionally scaled.

use burn::module::Param;
use burn::nn::{Initializer, Linear, LinearConfig};
use burn::tensor::{Device, Tensor, TensorData};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// A `d_in -> d_out` linear layer with seeded uniform init, scaled by `scale`
/// (0 gives an all-zero layer).
pub fn linear(rng: &mut ChaCha8Rng, d_in: usize, d_out: usize, bias: bool, scale: f32, device: &Device) -> Linear {
    let l = LinearConfig::new(d_in, d_out).with_bias(bias).with_initializer(Initializer::Zeros).init(device);
    let bound = 1.0 / (d_in.max(1) as f32).sqrt();
    let mut draw = |n: usize| -> Vec<f32> {
        (0..n).map(|_| if scale == 0.0 { 0.0 } else { rng.random_range(-bound..bound) * scale }).collect()
    };
    let w = draw(d_in * d_out);
    let b = draw(d_out);
    // On a training device the new tensors must be graph leaves that track gradients.
    let ad = device.is_autodiff();
    let leaf2 = |v: Vec<f32>| {
        let t = Tensor::<2>::from_data(TensorData::new(v, [d_in, d_out]), device);
        if ad { t.require_grad() } else { t }
    };
    let leaf1 = |v: Vec<f32>| {
        let t = Tensor::<1>::from_data(TensorData::new(v, [d_out]), device);
        if ad { t.require_grad() } else { t }
    };
    Linear { weight: l.weight.map(|_| leaf2(w)), bias: l.bias.map(|p: Param<Tensor<1>>| p.map(|_| leaf1(b))) }
}
