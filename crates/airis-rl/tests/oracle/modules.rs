//! The burn modules of the oracle: the clipped objective, the Gaussian
//! log-probability and entropy against the scalar formula, the Mogrifier gates at
//! init, and the exp-based activations.

use super::common::values as to_vec;
use airis_rl::nn::{LstmCell, MogrifierLstm, RnnState};
use airis_rl::nn::{gaussian_entropy, gaussian_log_prob, gaussian_log_prob_scalar};
use airis_rl::ppo::loss::clipped_surrogate;
use airis_rl::tensor::tensor2;
use burn::tensor::Device;

fn dev() -> Device {
    Device::flex()
}

#[test]
fn clipped_objective_clips_the_ratio_on_the_side_the_advantage_favours() {
    let d = dev();
    let ratio = tensor2(vec![1.5, 0.5, 1.5, 0.5, 1.0], 5, 1, &d);
    let adv = tensor2(vec![1.0, 1.0, -1.0, -1.0, 2.0], 5, 1, &d);
    let loss: f32 = clipped_surrogate(ratio, adv, 0.2).into_scalar();
    // per sample: max(-A r, -A clip(r)):
    // (1.5, +1): max(-1.5, -1.2) = -1.2 ; (0.5, +1): max(-0.5, -0.8) = -0.5
    // (1.5, -1): max(1.5, 1.2) = 1.5    ; (0.5, -1): max(0.5, 0.8) = 0.8 ; (1, 2): -2
    let want = (-1.2 - 0.5 + 1.5 + 0.8 - 2.0) / 5.0;
    assert!((loss - want).abs() < 1e-6, "{loss} vs {want}");
}

#[test]
fn gaussian_log_prob_and_entropy_match_the_scalar_formula() {
    let d = dev();
    let a = vec![0.3f32, -1.2, 2.0, 0.0];
    let m = vec![0.0f32, -1.0, 1.0, 0.5];
    let ls = vec![0.0f32, -0.5, 0.7, 0.1];
    let lp = to_vec(gaussian_log_prob(
        tensor2(a.clone(), 2, 2, &d),
        tensor2(m.clone(), 2, 2, &d),
        tensor2(ls.clone(), 2, 2, &d),
    ));
    for row in 0..2 {
        let r = row * 2..row * 2 + 2;
        let want = gaussian_log_prob_scalar(&a[r.clone()], &m[r.clone()], &ls[r.clone()]);
        // Independent check: N(x; mu, s) = exp(-(x-mu)^2 / 2 s^2) / (s sqrt(2 pi)).
        let mut p = 1.0f64;
        for k in r.clone() {
            let s = (ls[k] as f64).exp();
            p *= (-(a[k] as f64 - m[k] as f64).powi(2) / (2.0 * s * s)).exp()
                / (s * (2.0 * std::f64::consts::PI).sqrt());
        }
        assert!((want - p.ln()).abs() < 1e-9);
        assert!((lp[row] as f64 - want).abs() < 1e-5, "{} vs {want}", lp[row]);
    }
    let h = to_vec(gaussian_entropy(tensor2(ls.clone(), 2, 2, &d)));
    let want0 = (0.0 - 0.5) + (1.0 + (2.0 * std::f64::consts::PI).ln());
    assert!((h[0] as f64 - want0).abs() < 1e-5);
}

#[test]
fn mogrifier_with_zero_gate_weights_equals_an_lstm_step_with_the_same_weights() {
    let d = dev();
    let mog = MogrifierLstm::new_zero_gates(5, 7, 5, None, 3, &d);
    let lstm: &LstmCell = &mog.lstm;
    let x = tensor2((0..10).map(|i| (i as f32 * 0.37).sin()).collect(), 2, 5, &d);
    let h = tensor2((0..14).map(|i| (i as f32 * 0.11).cos()).collect(), 2, 7, &d);
    let c = tensor2((0..14).map(|i| (i as f32 * 0.23).sin()).collect(), 2, 7, &d);
    // 2 sigma(0) = 1 in every round.
    let (xm, hm) = mog.mogrify(x.clone(), h.clone());
    assert_eq!(to_vec(xm), to_vec(x.clone()));
    assert_eq!(to_vec(hm), to_vec(h.clone()));
    let a = mog.step(x.clone(), RnnState { h: h.clone(), c: c.clone() });
    let b = lstm.step(x, RnnState { h, c });
    assert_eq!(to_vec(a.h), to_vec(b.h));
    assert_eq!(to_vec(a.c), to_vec(b.c));
    // Low rank too.
    let low = MogrifierLstm::new_zero_gates(5, 7, 4, Some(2), 3, &d);
    assert_eq!(low.rounds(), 4);
}

#[test]
fn mogrifier_rounds_alternate_q_and_r() {
    let d = dev();
    let m = MogrifierLstm::new(4, 6, 5, None, &mut rand::SeedableRng::seed_from_u64(1), &d);
    assert_eq!((m.q.len(), m.r.len()), (3, 2));
    assert_eq!(m.q[0].a.weight.dims(), [6, 4]); // Q: hidden -> input
    assert_eq!(m.r[0].a.weight.dims(), [4, 6]); // R: input -> hidden
}

#[test]
fn exp_based_activations_match_tanh_and_sigmoid() {
    let d = dev();
    let xs: Vec<f32> = (0..401).map(|i| (i as f32 - 200.0) * 0.1).chain([-1e4, 1e4, 0.0]).collect();
    let n = xs.len();
    let t = to_vec(airis_rl::nn::activation::tanh(tensor2(xs.clone(), n, 1, &d)));
    let s = to_vec(airis_rl::nn::activation::sigmoid(tensor2(xs.clone(), n, 1, &d)));
    for ((x, a), b) in xs.iter().zip(&t).zip(&s) {
        assert!((a - x.tanh()).abs() < 1e-6, "tanh({x}) = {a}");
        assert!((b - 1.0 / (1.0 + (-x).exp())).abs() < 1e-6, "sigmoid({x}) = {b}");
        assert!(a.is_finite() && b.is_finite());
    }
}
