//! The off-policy networks: a ReLU MLP (actor or critic) and a set of Q critics.

use super::init::linear;
use burn::module::Module;
use burn::nn::Linear;
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor};
use rand_chacha::ChaCha8Rng;

/// A ReLU MLP: `Linear` layers with ReLU between them and none after the last.
///
/// # Shapes
/// `forward`: `[batch, sizes[0]] -> [batch, sizes.last()]`.
#[derive(Module, Debug)]
pub struct ReluMlp {
    /// The layers.
    pub layers: Vec<Linear>,
}

impl ReluMlp {
    /// `sizes[0] -> ... -> sizes[k]`, the last layer scaled by `last_scale`, weights
    /// drawn from `rng` (PyTorch's default init).
    pub fn new(sizes: &[usize], last_scale: f32, rng: &mut ChaCha8Rng, device: &Device) -> Self {
        let n = sizes.len() - 1;
        let layers = (0..n)
            .map(|i| linear(rng, sizes[i], sizes[i + 1], true, if i + 1 == n { last_scale } else { 1.0 }, device))
            .collect();
        Self { layers }
    }

    /// Forward.
    pub fn forward(&self, mut x: Tensor<2>) -> Tensor<2> {
        let n = self.layers.len();
        for (i, l) in self.layers.iter().enumerate() {
            x = l.forward(x);
            if i + 1 < n {
                x = relu(x);
            }
        }
        x
    }

    /// The network, moved out of `self` (left empty until it is put back), so that
    /// an optimiser holds the only reference to its parameters.
    pub fn take(&mut self) -> Self {
        Self { layers: std::mem::take(&mut self.layers) }
    }
}
