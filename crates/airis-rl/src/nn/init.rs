//! Seeded weight initialisation.
//!
//! burn draws initial weights from a device-wide RNG, which concurrent code (tests
//! in parallel, several trainers in one process) shares. To keep "same seed, same
//! network" true everywhere, every weight here is drawn from an explicit
//! `ChaCha8Rng` instead: PyTorch's `nn.Linear` default, `U(-1/sqrt(fan_in), 1/sqrt(fan_in))`
//! for weights and biases, optionally scaled.

#[cfg(feature = "burn")]
use burn::module::Param;
#[cfg(feature = "burn")]
use burn::nn::{Initializer, Linear, LinearConfig};
#[cfg(feature = "burn")]
use burn::tensor::{Device, Tensor, TensorData};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// The weights `[d_in, d_out]` (row-major) and biases `[d_out]` of a `d_in -> d_out`
/// layer, drawn from `U(-1/sqrt(d_in), 1/sqrt(d_in))` and scaled by `scale` (0 gives
/// zeros and draws nothing). The biases are drawn whether or not the layer has one,
/// so that a layer without a bias consumes the stream as one with it.
///
/// ```
/// use rand::SeedableRng;
/// let rng = &mut rand_chacha::ChaCha8Rng::seed_from_u64(1);
/// let (w, b) = airis_rl::nn::init::uniform(rng, 4, 3, 1.0);
/// assert_eq!((w.len(), b.len()), (12, 3));
/// assert!(w.iter().chain(&b).all(|v| v.abs() < 0.5));
/// ```
pub fn uniform(rng: &mut ChaCha8Rng, d_in: usize, d_out: usize, scale: f32) -> (Vec<f32>, Vec<f32>) {
    let bound = 1.0 / (d_in.max(1) as f32).sqrt();
    let mut draw = |n: usize| -> Vec<f32> {
        (0..n).map(|_| if scale == 0.0 { 0.0 } else { rng.random_range(-bound..bound) * scale }).collect()
    };
    let w = draw(d_in * d_out);
    let b = draw(d_out);
    (w, b)
}

/// The parameters `[W_0, b_0, W_1, b_1, ...]` of an MLP of widths `sizes` (input
/// first), each layer drawn by [`uniform`], the last scaled by `last_scale`.
pub fn mlp(rng: &mut ChaCha8Rng, sizes: &[usize], last_scale: f32) -> Vec<Vec<f32>> {
    let n = sizes.len().saturating_sub(1);
    let mut out = Vec::with_capacity(2 * n);
    for l in 0..n {
        let (w, b) = uniform(rng, sizes[l], sizes[l + 1], if l + 1 == n { last_scale } else { 1.0 });
        out.push(w);
        out.push(b);
    }
    out
}

/// A `d_in -> d_out` linear layer with seeded uniform init, scaled by `scale`
/// (0 gives an all-zero layer): the draws of [`uniform`].
#[cfg(feature = "burn")]
pub fn linear(rng: &mut ChaCha8Rng, d_in: usize, d_out: usize, bias: bool, scale: f32, device: &Device) -> Linear {
    let l = LinearConfig::new(d_in, d_out).with_bias(bias).with_initializer(Initializer::Zeros).init(device);
    let (w, b) = uniform(rng, d_in, d_out, scale);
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
