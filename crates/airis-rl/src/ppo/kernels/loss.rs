//! PPO's loss and its gradient with respect to the network outputs, written out
//! (Schulman et al. 2017, Eq. 7 and 9; CleanRL's details 6 to 8): the same terms as
//! `crate::ppo::loss` and [`crate::nn::gaussian`], in one pass over the rows.

use crate::nn::LN_2PI;
use crate::ppo::PpoConfig;
use crate::ppo::kernels::actor_critic::log_std_split;
use crate::ppo::minibatch::Minibatch;
use crate::ppo::policy::{LOG_STD_MAX, LOG_STD_MIN};

/// The loss gradients of one minibatch, sized once and reused.
#[derive(Debug, Clone, Default)]
pub struct LossGrads {
    /// `dL/d head`, `[rows, A]` or `[rows, 2 A]`.
    pub dout: Vec<f32>,
    /// `dL/d log_std` of the state-independent parameter, `[A]`.
    pub dls: Vec<f32>,
    /// `dL/dV`, `[rows]`.
    pub dv: Vec<f32>,
    /// `log pi(a) - log pi_old(a)` per row.
    pub log_ratio: Vec<f32>,
}

/// The loss terms of one minibatch: `[pg_loss, v_loss, entropy, mean std]`.
pub type LossTerms = [f64; 4];

/// PPO's loss on the head outputs `out` (`[rows, w]`, `w = A` or `2 A`), the
/// state-independent `log_std` and the values `v`; writes its gradients into `g`
/// and returns the terms. With `bins > 0` the head is a categorical's logits (`w = A
/// bins`, [`categorical_loss`]).
pub(crate) fn ppo_loss(
    out: &[f32],
    log_std: &[f32],
    v: &[f32],
    b: &Minibatch,
    cfg: &PpoConfig,
    bins: usize,
    g: &mut LossGrads,
) -> LossTerms {
    if bins > 0 {
        return categorical_loss(out, v, b, cfg, bins, g);
    }
    let (rows, ad) = (b.rows, b.act_dim);
    let w = out.len() / rows.max(1);
    let sd = w == 2 * ad;
    g.dout.resize(rows * w, 0.0);
    g.dls.resize(ad, 0.0);
    g.dls.fill(0.0);
    g.dv.resize(rows, 0.0);
    g.log_ratio.resize(rows, 0.0);
    let n = rows as f32;
    let (eps, ent) = (cfg.clip_coef as f32, cfg.ent_coef as f32);
    let (mut pg, mut entropy, mut std) = (0.0f64, 0.0f64, 0.0f64);
    #[allow(clippy::needless_range_loop)]
    for i in 0..rows {
        let o = &out[i * w..(i + 1) * w];
        let mut logp = -0.5 * ad as f32 * LN_2PI as f32;
        for j in 0..ad {
            let (m, ls) = log_std_split(o, log_std, j);
            let z = (b.act[i * ad + j] - m) / ls.exp();
            logp += -0.5 * z * z - ls;
            entropy += (ls as f64) + 0.5 * (LN_2PI + 1.0);
            std += (ls as f64).exp();
        }
        let lr = logp - b.logp[i];
        g.log_ratio[i] = lr;
        let (dlogp, term) = surrogate(lr, b.adv[i], eps, n);
        pg += term as f64;
        let d = &mut g.dout[i * w..(i + 1) * w];
        for j in 0..ad {
            let (m, ls) = log_std_split(o, log_std, j);
            let sig = ls.exp();
            let z = (b.act[i * ad + j] - m) / sig;
            d[j] = dlogp * z / sig;
            let dls = dlogp * (z * z - 1.0) - ent / n;
            if sd {
                d[ad + j] = if (LOG_STD_MIN..=LOG_STD_MAX).contains(&o[ad + j]) { dls } else { 0.0 };
            } else {
                g.dls[j] += dls;
            }
        }
    }
    let vl = value_grad(v, b, cfg, &mut g.dv);
    let cells = (rows * ad).max(1) as f64;
    [pg / n as f64, vl, entropy / n as f64, std / cells]
}

/// `(d loss / d log pi)` of one row's clipped surrogate (per-row mean scaling),
/// and its surrogate term.
fn surrogate(lr: f32, a: f32, eps: f32, n: f32) -> (f32, f32) {
    let r = lr.exp();
    let (pg1, pg2) = (-a * r, -a * r.clamp(1.0 - eps, 1.0 + eps));
    // burn's max_pair sends ties to the unclipped term; the clamp passes the
    // gradient inside its range.
    let pass = pg1 >= pg2 || (1.0 - eps..=1.0 + eps).contains(&r);
    (if pass { -a * r / n } else { 0.0 }, pg1.max(pg2))
}

/// PPO's loss on a categorical head's logits (`[rows, A bins]`; `b.act` holds bin
/// indices): the same surrogate, value and entropy terms as [`ppo_loss`], with the
/// categorical's log-density and entropy ([`crate::nn::categorical`]); the fourth
/// term is the mean spread of the bin positions.
fn categorical_loss(
    out: &[f32],
    v: &[f32],
    b: &Minibatch,
    cfg: &PpoConfig,
    bins: usize,
    g: &mut LossGrads,
) -> LossTerms {
    use crate::nn::categorical as cat;
    let (rows, ad) = (b.rows, b.act_dim);
    let w = ad * bins;
    g.dout.resize(rows * w, 0.0);
    g.dls.clear();
    g.dv.resize(rows, 0.0);
    g.log_ratio.resize(rows, 0.0);
    let n = rows as f32;
    let (eps, ent) = (cfg.clip_coef as f32, cfg.ent_coef as f32);
    let (mut pg, mut entropy, mut spread) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..rows {
        let o = &out[i * w..(i + 1) * w];
        let idx = &b.act[i * ad..(i + 1) * ad];
        let lr = cat::log_prob(o, idx, bins) as f32 - b.logp[i];
        g.log_ratio[i] = lr;
        let (dlogp, term) = surrogate(lr, b.adv[i], eps, n);
        pg += term as f64;
        entropy += cat::entropy(o, bins);
        spread += cat::position_std(o, bins);
        // The loss subtracts ent_coef * mean entropy.
        cat::grad(o, idx, bins, dlogp, -ent / n, &mut g.dout[i * w..(i + 1) * w]);
    }
    let vl = value_grad(v, b, cfg, &mut g.dv);
    let n = rows.max(1) as f64;
    [pg / n, vl, entropy / n, spread / n]
}

/// The value loss `vf_coef`-scaled gradient into `dv`; returns the loss itself.
fn value_grad(v: &[f32], b: &Minibatch, cfg: &PpoConfig, dv: &mut [f32]) -> f64 {
    let n = b.rows as f32;
    let c = cfg.vf_coef as f32;
    let mut loss = 0.0f64;
    for i in 0..b.rows {
        let (vi, r, old) = (v[i], b.ret[i], b.val[i]);
        let a = (vi - r) * (vi - r);
        dv[i] = c * (vi - r) / n;
        if cfg.clip_vloss {
            let e = cfg.clip_coef as f32;
            let vc = old + (vi - old).clamp(-e, e);
            let cc = (vc - r) * (vc - r);
            if a < cc {
                let inside = (-e..=e).contains(&(vi - old));
                dv[i] = if inside { c * (vc - r) / n } else { 0.0 };
                loss += 0.5 * cc as f64;
                continue;
            }
        }
        loss += 0.5 * a as f64;
    }
    loss / n as f64
}
