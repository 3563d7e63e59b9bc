//! One minibatch gathered from a rollout (CleanRL's detail 4 and 5; sb3-contrib's
//! sequence chunks for recurrent actors).

use crate::ppo::rollout::Rollout;

/// One minibatch gathered from a rollout, time-major for recurrent chunks.
pub(crate) struct Minibatch {
    pub(crate) rows: usize,
    pub(crate) act_dim: usize,
    pub(crate) obs: Vec<f32>,
    pub(crate) act: Vec<f32>,
    pub(crate) logp: Vec<f32>,
    pub(crate) adv: Vec<f32>,
    pub(crate) ret: Vec<f32>,
    pub(crate) val: Vec<f32>,
    /// 0 where an episode starts (the recurrent state is zeroed there), else 1.
    pub(crate) keep: Vec<f32>,
    /// Recurrent actors: each chunk's stored `(h, c)` and the hidden width.
    pub(crate) state: Option<(Vec<f32>, Vec<f32>, usize)>,
}

impl Minibatch {
    /// Gathers the samples (MLP) or `seq`-step chunks (recurrent) `mb` of `ro`, with
    /// the advantages normalised over the minibatch when `norm_adv`.
    pub(crate) fn gather(ro: &Rollout, mb: &[usize], seq: usize, norm_adv: bool) -> Self {
        let (od, ad, hd, n) = (ro.obs_dim, ro.act_dim, ro.hidden, ro.n_envs);
        let recurrent = hd > 0;
        let rows = mb.len() * seq;
        let t_len = ro.len() / n;
        let mut b = Self {
            rows,

            act_dim: ad,
            obs: Vec::with_capacity(rows * od),
            act: Vec::with_capacity(rows * ad),
            logp: Vec::with_capacity(rows),
            adv: Vec::with_capacity(rows),
            ret: Vec::with_capacity(rows),
            val: Vec::with_capacity(rows),
            keep: Vec::with_capacity(rows),
            state: recurrent.then(|| (Vec::new(), Vec::new(), hd)),
        };
        // Chunk id k -> env e, chunk start s (recurrent); sample id (MLP).
        let index = |t: usize, k: usize| -> usize {
            if recurrent {
                let chunks_per_env = t_len / seq;
                let e = mb[k] / chunks_per_env;
                let s = (mb[k] % chunks_per_env) * seq;
                (s + t) * n + e
            } else {
                mb[k]
            }
        };
        for t in 0..seq {
            for k in 0..mb.len() {
                let i = index(t, k);
                b.obs.extend_from_slice(&ro.obs[i * od..(i + 1) * od]);
                b.act.extend_from_slice(&ro.actions[i * ad..(i + 1) * ad]);
                b.logp.push(ro.logp[i]);
                b.adv.push(ro.advantages[i]);
                b.ret.push(ro.returns[i]);
                b.val.push(ro.values[i]);
                b.keep.push(if ro.starts[i] { 0.0 } else { 1.0 });
                if let (Some((h0, c0, _)), 0) = (&mut b.state, t) {
                    h0.extend_from_slice(&ro.h[i * hd..(i + 1) * hd]);
                    c0.extend_from_slice(&ro.c[i * hd..(i + 1) * hd]);
                }
            }
        }
        if norm_adv && rows > 1 {
            let m = b.adv.iter().sum::<f32>() / rows as f32;
            let sd = (b.adv.iter().map(|a| (a - m).powi(2)).sum::<f32>() / (rows as f32 - 1.0)).sqrt();
            b.adv.iter_mut().for_each(|a| *a = (*a - m) / (sd + 1e-8));
        }
        b
    }
}
