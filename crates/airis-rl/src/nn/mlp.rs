//! A tanh MLP body.

use super::activation::tanh;
use burn::module::Module;
use burn::nn::Linear;
use burn::tensor::{Device, Tensor};
use rand_chacha::ChaCha8Rng;

/// Hidden layers, each `Linear` followed by `tanh` (CleanRL's PPO body).
/// Weights use PyTorch's `nn.Linear` default init, drawn from a seeded RNG.
///
/// # Shapes
/// `forward`: `[batch, input] -> [batch, hidden.last()]` (the input itself if no layer).
#[derive(Module, Debug)]
pub struct Mlp {
    /// The layers.
    pub layers: Vec<Linear>,
}

impl Mlp {
    /// `input -> hidden[0] -> ... -> hidden[k-1]`, tanh after each.
    pub fn new(input: usize, hidden: &[usize], rng: &mut ChaCha8Rng, device: &Device) -> Self {
        let mut layers = Vec::with_capacity(hidden.len());
        let mut d = input;
        for &h in hidden {
            layers.push(super::init::linear(rng, d, h, true, 1.0, device));
            d = h;
        }
        Self { layers }
    }

    /// Output width.
    pub fn output_dim(&self, input: usize) -> usize {
        self.layers.last().map(|l| l.weight.dims()[1]).unwrap_or(input)
    }

    /// Applies the layers.
    pub fn forward(&self, mut x: Tensor<2>) -> Tensor<2> {
        for l in &self.layers {
            x = tanh(l.forward(x));
        }
        x
    }
}
