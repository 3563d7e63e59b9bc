//! One PPO gradient step of the actor-critic (feed-forward or recurrent) on the
//! kernels: forward, the loss gradient, BPTT, the global gradient-norm clip and
//! Adam (CleanRL's details 6 to 9), with the state that carries between steps.
//!
//! Implementation details:
//! 1. The native network is the model of record: it is drawn from the seed
//!    ([`DenseActorCritic::new`]), trains, rolls out, evaluates and is what a
//!    checkpoint saves. [`PpoEngine::sync_from`] and [`PpoEngine::write_to`]
//!    convert to and from the burn module, for the tests that check gradients
//!    against burn's autodiff.
//! 2. The clip scales every gradient by `max_norm / (norm + 1e-6)` when the global
//!    norm exceeds `max_norm`.
//! 3. Adam is [`SliceAdam`], the arithmetic of burn's Adam pass for pass; its
//!    moments are checkpointed as JSON beside the model.

use super::DenseActorCritic;
use super::loss::{LossGrads, ppo_loss};
use crate::error::RlError;
#[cfg(feature = "burn")]
use crate::nn::params;
use crate::optim::SliceAdam;
#[cfg(feature = "burn")]
use crate::ppo::ActorCritic;
use crate::ppo::config::{PPO_CAUSES, PpoConfig};
use crate::ppo::minibatch::Minibatch;
use crate::ppo::policy::PolicySpec;

/// The actor-critic on the kernels, its Adam and its loss buffers.
#[derive(Debug, Clone)]
pub struct PpoEngine {
    /// The network.
    pub net: DenseActorCritic,
    /// Adam's state.
    pub adam: SliceAdam,
    loss: LossGrads,
}

#[cfg(feature = "burn")]
fn state_err(e: String) -> RlError {
    RlError::State(format!("recurrent actor-critic: {e}"))
}

impl PpoEngine {
    /// A fresh network of `spec` drawn from `seed`, with a fresh Adam of `eps`.
    pub fn new(spec: &PolicySpec, seed: u64, eps: f32) -> Self {
        Self { net: DenseActorCritic::new(spec, seed), adam: SliceAdam::new(eps), loss: LossGrads::default() }
    }

    /// The engine of the burn module `model`, with a fresh Adam of `eps`.
    #[cfg(feature = "burn")]
    pub fn from_module(model: &ActorCritic, eps: f32) -> Result<Self, RlError> {
        let net = DenseActorCritic::from_module(model).map_err(state_err)?;
        Ok(Self { net, adam: SliceAdam::new(eps), loss: LossGrads::default() })
    }

    /// Copies `model`'s parameters in.
    #[cfg(feature = "burn")]
    pub fn sync_from(&mut self, model: &ActorCritic) -> Result<(), RlError> {
        self.net.load(params::flatten(model).map_err(state_err)?).map_err(state_err)
    }

    /// `model` with this engine's parameters.
    #[cfg(feature = "burn")]
    pub fn write_to(&self, model: ActorCritic) -> Result<ActorCritic, RlError> {
        params::load(model, self.net.params()).map_err(state_err)
    }

    /// The parameter lengths, in the order Adam runs through them.
    pub fn param_lens(&self) -> Vec<usize> {
        self.net.grads.iter().map(Vec::len).collect()
    }

    /// One gradient step on a minibatch of chunks; with `stats`, returns
    /// `[pg_loss, v_loss, entropy, approx_kl, clip_frac, std]`.
    pub(crate) fn step(
        &mut self,
        b: &Minibatch,
        lr: f64,
        cfg: &PpoConfig,
        stats: bool,
        update: usize,
    ) -> Result<Option<[f64; 6]>, RlError> {
        let net = &mut self.net;
        let (h0, c0, chunks) = match &b.state {
            Some((h0, c0, hd)) if net.cell.is_some() => (&h0[..], &c0[..], h0.len() / hd),
            None if net.cell.is_none() => (&[][..], &[][..], b.rows),
            _ => return Err(RlError::State("a minibatch with recurrent states for another actor".into())),
        };
        let len = b.rows / chunks.max(1);
        net.forward(&b.obs, &b.keep, h0, c0, len, chunks);
        let [pg, vl, ent, sd] =
            ppo_loss(net.head_out(), &net.log_std, net.values(), b, cfg, net.bins(), &mut self.loss);
        if !(pg.is_finite() && vl.is_finite()) {
            return Err(RlError::NonFinite { what: "loss", update, causes: PPO_CAUSES });
        }
        let l = &self.loss;
        net.backward(&l.dout, &l.dls, &l.dv, &b.keep, len, chunks, false);
        let norm = net.grads.iter().flatten().map(|g| (*g as f64) * (*g as f64)).sum::<f64>().sqrt();
        if norm > cfg.max_grad_norm {
            let f = (cfg.max_grad_norm / (norm + 1e-6)) as f32;
            net.grads.iter_mut().flatten().for_each(|g| *g *= f);
        }
        self.adam.step_groups(lr, &mut net.groups());
        if !stats {
            return Ok(None);
        }
        let n = l.log_ratio.len().max(1) as f64;
        let kl = l.log_ratio.iter().map(|l| ((*l as f64).exp() - 1.0) - *l as f64).sum::<f64>() / n;
        let cf = l.log_ratio.iter().filter(|l| ((**l as f64).exp() - 1.0).abs() > cfg.clip_coef).count() as f64 / n;
        Ok(Some([pg, vl, ent, kl, cf, sd]))
    }
}

#[cfg(all(test, feature = "burn"))]
mod tests {
    use super::*;
    use crate::nn::{RnnState, gaussian_entropy, gaussian_log_prob};
    use crate::ppo::ActorKind;
    use crate::ppo::loss::{clipped_surrogate, value_loss};
    use crate::tensor::tensor2;
    use burn::module::{Module, ModuleVisitor, Param};
    use burn::tensor::{Device, Gradients, Tensor};

    fn fill(n: usize, k: usize, scale: f32) -> Vec<f32> {
        (0..n).map(|i| scale * (((i * 7 + k * 13) as f32) * 0.377).sin()).collect()
    }

    fn grads_of(m: &ActorCritic, g: &Gradients) -> Vec<Vec<f32>> {
        struct V<'a>(&'a Gradients, Vec<Vec<f32>>);
        impl ModuleVisitor for V<'_> {
            fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
                let n = p.val().shape().num_elements();
                let g = p.val().grad(self.0).map(|t| t.into_data().convert::<f32>().try_into_vec::<f32>().unwrap());
                self.1.push(g.unwrap_or(vec![0.0; n]));
            }
        }
        let mut v = V(g, Vec::new());
        m.visit(&mut v);
        v.1
    }

    /// PPO's whole loss (surrogate, value, entropy) differentiated by the kernels
    /// equals burn's autodiff of the burn path ([`crate::ppo::PpoLearner`]'s step).
    #[test]
    fn the_ppo_loss_gradient_equals_burns() {
        let d = Device::flex().autodiff();
        let (len, chunks, od, ad, hd) = (20, 15, 12, 3, 64);
        let rows = len * chunks;
        for (k, (clip_vloss, sd, actor)) in [
            (false, false, ActorKind::Mogrifier),
            (true, true, ActorKind::Lstm),
            (true, false, ActorKind::Gru),
            (true, false, ActorKind::Mlp),
            (false, true, ActorKind::Mlp),
        ]
        .into_iter()
        .enumerate()
        {
            let base = PpoConfig {
                actor,
                rnn_hidden: hd,
                log_std_init: -1.0,
                state_dependent_std: sd,
                ..PpoConfig::default()
            };
            let spec = base.policy_spec(od, ad);
            let cfg = PpoConfig { clip_vloss, ent_coef: 0.01, vf_coef: 0.5, ..PpoConfig::default() };
            let model = ActorCritic::new(&spec, 7 + k as u64, &d);
            // Actions near the means (ratios near 1, some clipped), mixed advantages.
            let recurrent = actor != ActorKind::Mlp;
            let keep: Vec<f32> = (0..rows).map(|i| if i % 41 == 3 { 0.0 } else { 1.0 }).collect();
            let b = Minibatch {
                rows,

                act_dim: ad,
                obs: fill(rows * od, k, 1.0),
                act: fill(rows * ad, k + 1, 0.4),
                logp: fill(rows, k + 2, 0.3).iter().map(|v| v - 1.0).collect(),
                adv: fill(rows, k + 3, 1.5),
                ret: fill(rows, k + 4, 1.0),
                val: fill(rows, k + 5, 0.9),
                keep: keep.clone(),
                state: recurrent.then(|| (fill(chunks * hd, k + 6, 0.5), fill(chunks * hd, k + 7, 0.5), hd)),
            };
            // burn: the loss of PpoLearner's step.
            let obs_t = tensor2(b.obs.clone(), rows, od, &d);
            let (mean, log_std) = match &b.state {
                Some((h0, c0, _)) => {
                    let st =
                        RnnState { h: tensor2(h0.clone(), chunks, hd, &d), c: tensor2(c0.clone(), chunks, hd, &d) };
                    model.actor_seq(obs_t.clone(), tensor2(keep.clone(), rows, 1, &d), st, len)
                }
                None => model.actor(obs_t.clone()),
            };
            let logp = gaussian_log_prob(tensor2(b.act.clone(), rows, ad, &d), mean, log_std.clone());
            let ratio = (logp - tensor2(b.logp.clone(), rows, 1, &d)).exp();
            let pg = clipped_surrogate(ratio, tensor2(b.adv.clone(), rows, 1, &d), cfg.clip_coef);
            let v = model.value(obs_t);
            let old = tensor2(b.val.clone(), rows, 1, &d);
            let vl = value_loss(v, tensor2(b.ret.clone(), rows, 1, &d), old, clip_vloss.then_some(cfg.clip_coef));
            let ent = gaussian_entropy(log_std).mean();
            let loss = pg.clone() - ent.clone().mul_scalar(cfg.ent_coef) + vl.clone().mul_scalar(cfg.vf_coef);
            let (pg_b, vl_b, ent_b): (f32, f32, f32) =
                (pg.clone().into_scalar(), vl.clone().into_scalar(), ent.clone().into_scalar());
            let want = grads_of(&model, &loss.backward());
            // The kernels.
            let mut e = PpoEngine::from_module(&model, 1e-8).unwrap();
            let (h0, c0) = b.state.as_ref().map_or((&[][..], &[][..]), |(h, c, _)| (&h[..], &c[..]));
            let (len, chunks) = if recurrent { (len, chunks) } else { (1, rows) };
            e.net.forward(&b.obs, &b.keep, h0, c0, len, chunks);
            let terms = ppo_loss(e.net.head_out(), &e.net.log_std, e.net.values(), &b, &cfg, 0, &mut e.loss);
            for (got, w, what) in
                [(terms[0], pg_b, "pg_loss"), (terms[1], vl_b, "v_loss"), (terms[2], ent_b, "entropy")]
            {
                assert!((got - w as f64).abs() < 1e-5 * (1.0 + w.abs() as f64), "{actor:?}: {what} {got} vs burn {w}");
            }
            let l = &e.loss;
            e.net.backward(&l.dout, &l.dls, &l.dv, &b.keep, len, chunks, false);
            for (i, (g, w)) in e.net.grads.iter().zip(&want).enumerate() {
                let scale = g.iter().chain(w).fold(1e-6f32, |m, v| m.max(v.abs()));
                let diff = g.iter().zip(w).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max) / scale;
                assert!(diff < 1e-5, "{actor:?} (clip_vloss {clip_vloss}, sd {sd}): parameter {i} differs by {diff:e}");
            }
        }
    }
}
