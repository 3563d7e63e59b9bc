//! PPO's loss terms (Schulman et al. 2017, Eq. 7 and 9; CleanRL's details 6 to 8):
//! the clipped surrogate and the (optionally clipped) value loss.

use burn::tensor::Tensor;

/// PPO's clipped surrogate loss (to minimise):
/// `mean(max(-A r, -A clip(r, 1 - eps, 1 + eps)))`, over `[B, 1]` ratios and advantages.
pub fn clipped_surrogate(ratio: Tensor<2>, adv: Tensor<2>, clip: f64) -> Tensor<1> {
    let pg1 = adv.clone().neg() * ratio.clone();
    let pg2 = adv.neg() * ratio.clamp(1.0 - clip, 1.0 + clip);
    pg1.max_pair(pg2).mean()
}

/// PPO's value loss `0.5 mean((V - R)^2)`; with `clip = Some(eps)`, the larger of it
/// and the loss of the value clipped to `old_v +- eps` (CleanRL's `clip_vloss`).
pub fn value_loss(v: Tensor<2>, ret: Tensor<2>, old_v: Tensor<2>, clip: Option<f64>) -> Tensor<1> {
    match clip {
        Some(eps) => {
            let v_clip = old_v.clone() + (v.clone() - old_v).clamp(-eps, eps);
            let a = (v - ret.clone()).square();
            let c = (v_clip - ret).square();
            a.max_pair(c).mean().mul_scalar(0.5)
        }
        None => (v - ret).square().mean().mul_scalar(0.5),
    }
}
