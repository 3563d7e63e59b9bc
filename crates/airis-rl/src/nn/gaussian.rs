//! The diagonal Gaussian's log-density and entropy, shared by PPO's actor and SAC's.
//!
//! Log-probability `-0.5 sum ((a - mu) / sigma)^2 - sum log sigma - (A/2) ln 2 pi` and
//! entropy `sum log sigma + (A/2) ln(2 pi e)`, written by hand (burn has no
//! distributions module) and tested against the scalar formula.

#[cfg(feature = "burn")]
use burn::tensor::Tensor;

/// `ln(2 pi)`.
pub const LN_2PI: f64 = 1.837_877_066_409_345_3;

/// Gaussian log-density of `actions` under `(mean, log_std)`, summed over the action
/// dimension: `[B, A] -> [B, 1]`.
#[cfg(feature = "burn")]
pub fn gaussian_log_prob(actions: Tensor<2>, mean: Tensor<2>, log_std: Tensor<2>) -> Tensor<2> {
    let a = mean.dims()[1] as f64;
    let z = (actions - mean) / log_std.clone().exp();
    (z.square().mul_scalar(-0.5) - log_std).sum_dim(1).sub_scalar(0.5 * a * LN_2PI)
}

/// Gaussian entropy summed over the action dimension: `[B, A] -> [B, 1]`.
#[cfg(feature = "burn")]
pub fn gaussian_entropy(log_std: Tensor<2>) -> Tensor<2> {
    let a = log_std.dims()[1] as f64;
    log_std.sum_dim(1).add_scalar(0.5 * a * (LN_2PI + 1.0))
}

/// Scalar Gaussian log-density, for rollouts on the CPU and for tests.
pub fn gaussian_log_prob_scalar(a: &[f32], mean: &[f32], log_std: &[f32]) -> f64 {
    let mut s = 0.0;
    for ((x, m), l) in a.iter().zip(mean).zip(log_std) {
        let z = (*x as f64 - *m as f64) / (*l as f64).exp();
        s += -0.5 * z * z - *l as f64 - 0.5 * LN_2PI;
    }
    s
}
