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

/// One or two Q critics on `[obs, action]`.
#[derive(Module, Debug)]
pub struct Critics {
    /// The critics.
    pub q: Vec<ReluMlp>,
}

impl Critics {
    /// `n` critics `obs + act -> hidden -> 1`, drawn from `rng` one after another.
    pub fn new(n: usize, obs_dim: usize, act_dim: usize, hidden: &[usize], rng: &mut ChaCha8Rng, dev: &Device) -> Self {
        let mut sizes = vec![obs_dim + act_dim];
        sizes.extend(hidden);
        sizes.push(1);
        Self { q: (0..n).map(|_| ReluMlp::new(&sizes, 1.0, rng, dev)).collect() }
    }

    /// Each critic's Q values, `[B, 1]`.
    pub fn forward(&self, obs: Tensor<2>, act: Tensor<2>) -> Vec<Tensor<2>> {
        let x = Tensor::cat(vec![obs, act], 1);
        self.q.iter().map(|q| q.forward(x.clone())).collect()
    }

    /// `min_k Q_k` (the only critic's Q for a single critic).
    pub fn min(&self, obs: Tensor<2>, act: Tensor<2>) -> Tensor<2> {
        let mut qs = self.forward(obs, act).into_iter();
        let first = qs.next().expect("at least one critic");
        qs.fold(first, |a, b| a.min_pair(b))
    }

    /// The critics, moved out of `self` (see [`ReluMlp::take`]).
    pub fn take(&mut self) -> Self {
        Self { q: std::mem::take(&mut self.q) }
    }
}
