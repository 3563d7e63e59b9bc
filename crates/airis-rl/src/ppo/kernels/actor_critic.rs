//! The recurrent actor-critic on slices: `obs -> tanh MLP -> cell -> Linear` for
//! the actor, `obs -> tanh MLP -> Linear -> V` for the critic
//! ([`crate::ppo::policy`]): the model of record of every PPO learner. With the
//! `burn` feature it converts to and from the burn module of the same parameters.

#[cfg(feature = "burn")]
use super::mogrifier::MogShape;
use super::{BackIo, DenseCell};
#[cfg(feature = "burn")]
use super::{DenseGru, DenseLstm, DenseMogrifier};
use crate::nn::dense::{Activation, DenseCache, DenseMlp};
use crate::nn::init;
#[cfg(feature = "burn")]
use crate::nn::{Rnn, params};
#[cfg(feature = "burn")]
use crate::ppo::ActorCritic;
use crate::ppo::policy::{ActorKind, LOG_STD_MAX, LOG_STD_MIN, PolicySpec};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The recurrent actor-critic as plain parameters, with its caches and gradients.
#[derive(Debug, Clone)]
pub struct DenseActorCritic {
    /// The actor's tanh body (every layer activated).
    pub pre: DenseMlp,
    /// The recurrent cell (`None` for a feed-forward actor).
    pub cell: Option<DenseCell>,
    /// The mean (and state-dependent log-std) head, or a categorical head's logits
    /// (`[A * bins]`).
    pub head: DenseMlp,
    /// The state-independent log-std, `[A]` (empty for a categorical head).
    pub log_std: Vec<f32>,
    /// The critic: its tanh body and value head as one MLP.
    pub critic: DenseMlp,
    /// The parameter gradients of the last backward, in the module's order.
    pub grads: Vec<Vec<f32>>,
    act_dim: usize,
    bins: usize,
    caches: [DenseCache; 3],
    /// Gradient scratch: the cell's input gradient and its initial states'.
    dz: Vec<f32>,
    dh0: Vec<f32>,
    dc0: Vec<f32>,
    ones: Vec<f32>,
}

/// `(mean, log_std)` of entry `j` of a head row (`[A]`, or `[2 A]` with a
/// state-dependent log-std, then clamped) and the state-independent `log_std` (`[A]`).
pub(crate) fn log_std_split(row: &[f32], log_std: &[f32], j: usize) -> (f32, f32) {
    let ad = log_std.len();
    let ls = if row.len() == 2 * ad { row[ad + j].clamp(LOG_STD_MIN, LOG_STD_MAX) } else { log_std[j] };
    (row[j], ls)
}

/// A `Linear`'s `[in, out]`.
#[cfg(feature = "burn")]
fn dims(l: &burn::nn::Linear) -> [usize; 2] {
    l.weight.dims()
}

/// The MLP of `layers` (each `[W, b]`) from `input`, as widths.
#[cfg(feature = "burn")]
fn widths(input: usize, layers: &[burn::nn::Linear]) -> Vec<usize> {
    std::iter::once(input).chain(layers.iter().map(|l| dims(l)[1])).collect()
}

impl DenseActorCritic {
    /// The actor-critic of `spec`, every weight drawn from `seed` in the order of the
    /// burn module (`crate::ppo::ActorCritic::new`), so that the two hold the same
    /// numbers (a test says so).
    pub fn new(spec: &PolicySpec, seed: u64) -> Self {
        let rng = &mut ChaCha8Rng::seed_from_u64(seed);
        let mut pre_w = vec![spec.obs_dim];
        match spec.actor {
            ActorKind::Mlp => pre_w.extend(&spec.hidden),
            _ => pre_w.extend(spec.hidden.iter().take(1)),
        }
        let pre_p = init::mlp(rng, &pre_w, 1.0);
        let d = *pre_w.last().unwrap_or(&spec.obs_dim);
        let (rounds, rank) = (spec.mogrifier_rounds, spec.mogrifier_rank);
        let cell = DenseCell::new(spec.actor, d, spec.rnn_hidden, rounds, rank, rng);
        let head_in = if cell.is_some() { spec.rnn_hidden } else { d };
        let bins = spec.action_bins;
        let outs = match (bins, spec.state_dependent_std) {
            (0, true) => 2 * spec.act_dim,
            (0, false) => spec.act_dim,
            (b, _) => b * spec.act_dim,
        };
        // The mean head is scaled down (CleanRL's 0.01 gain): near-zero initial means.
        let head_p = init::mlp(rng, &[head_in, outs], 0.01);
        let log_std = if bins > 0 { Vec::new() } else { vec![spec.log_std_init as f32; spec.act_dim] };
        let mut cw = vec![spec.obs_dim];
        cw.extend(&spec.hidden);
        let mut critic_p = init::mlp(rng, &cw, 1.0);
        critic_p.extend(init::mlp(rng, &[*cw.last().unwrap_or(&spec.obs_dim), 1], 1.0));
        cw.push(1);
        // The widths are those the draws were made for, so the shapes always fit.
        let mk =
            |w: Vec<usize>, p, act_last| DenseMlp::new(w, p, Activation::Tanh, act_last).expect("widths fit draws");
        let (pre, head, critic) =
            (mk(pre_w, pre_p, true), mk(vec![head_in, outs], head_p, false), mk(cw, critic_p, false));
        Self::assemble(pre, cell, head, log_std, critic, (spec.act_dim, bins))
    }

    fn assemble(
        pre: DenseMlp,
        cell: Option<DenseCell>,
        head: DenseMlp,
        log_std: Vec<f32>,
        critic: DenseMlp,
        (act_dim, bins): (usize, usize),
    ) -> Self {
        let mut s = Self {
            pre,
            cell,
            head,
            log_std,
            critic,
            grads: Vec::new(),
            act_dim,
            bins,
            caches: Default::default(),
            dz: Vec::new(),
            dh0: Vec::new(),
            dc0: Vec::new(),
            ones: Vec::new(),
        };
        s.grads = s.params().iter().map(|p| vec![0.0; p.len()]).collect();
        s
    }

    /// The parameters of the burn module `m`, copied; or why they do not fit.
    #[cfg(feature = "burn")]
    pub fn from_module(m: &ActorCritic) -> Result<Self, String> {
        let mut flat = params::flatten(m)?.into_iter();
        let mut take = |n: usize| -> Vec<Vec<f32>> { flat.by_ref().take(n).collect() };
        let obs_dim = m.critic.layers.first().map_or_else(|| dims(&m.value_head)[0], |l| dims(l)[0]);
        let pre_w = widths(obs_dim, &m.pre.layers);
        let pre = DenseMlp::new(pre_w.clone(), take(2 * m.pre.layers.len()), Activation::Tanh, true)?;
        let d = *pre_w.last().unwrap_or(&obs_dim);
        let cell = m.rnn.as_ref().map(|rnn| {
            let hidden = rnn.hidden_size();
            match rnn {
                Rnn::Lstm(_) => DenseCell::Lstm(DenseLstm { input: d, hidden, p: take(3), tape: Default::default() }),
                Rnn::Gru(_) => DenseCell::Gru(DenseGru { input: d, hidden, p: take(4), tape: Default::default() }),
                Rnn::Mogrifier(c) => {
                    let mut first = 3;
                    let mut shapes: Vec<MogShape> =
                        c.q.iter()
                            .chain(&c.r)
                            .map(|mm| {
                                let [from, k] = dims(&mm.a);
                                let (to, rank) = mm.b.as_ref().map_or((k, None), |b| (dims(b)[1], Some(k)));
                                let s = MogShape { from, to, rank, first };
                                first += if rank.is_some() { 3 } else { 2 };
                                s
                            })
                            .collect();
                    // Round i uses Q^{i/2} (even i) or R^{i/2} (odd i).
                    let rs = shapes.split_off(c.q.len());
                    let rounds = (0..c.rounds()).map(|i| if i % 2 == 0 { shapes[i / 2] } else { rs[i / 2] }).collect();
                    let p = take(first);
                    DenseCell::Mogrifier(DenseMogrifier { input: d, hidden, p, rounds, tape: Default::default() })
                }
            }
        });
        let [hi, ho] = dims(&m.head);
        let head = DenseMlp::new(vec![hi, ho], take(2), Activation::Tanh, false)?;
        let log_std = take(1).pop().unwrap_or_default();
        let mut cw = widths(obs_dim, &m.critic.layers);
        cw.push(1);
        let critic = DenseMlp::new(cw, take(2 * m.critic.layers.len() + 2), Activation::Tanh, false)?;
        let act_dim = log_std.len();
        Ok(Self::assemble(pre, cell, head, log_std, critic, (act_dim, 0)))
    }

    /// Recurrent hidden width (0 for a feed-forward actor).
    pub fn rnn_hidden(&self) -> usize {
        self.cell.as_ref().map_or(0, DenseCell::hidden)
    }

    /// Action width.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// Bins per action entry of a categorical head (0 for the Gaussian head).
    pub fn bins(&self) -> usize {
        self.bins
    }

    /// Whether the head also gives the log-std (`2 A` outputs of a Gaussian head).
    pub fn state_dependent_std(&self) -> bool {
        self.bins == 0 && self.head.sizes()[1] == 2 * self.act_dim
    }

    /// Every parameter, in the order `[pre, cell, head, log_std, critic]` (the burn
    /// module's visiting order).
    pub fn params(&self) -> Vec<Vec<f32>> {
        let mut v: Vec<Vec<f32>> = self.pre.params().to_vec();
        v.extend_from_slice(self.cell.as_ref().map_or(&[][..], |c| c.params()));
        v.extend_from_slice(self.head.params());
        v.push(self.log_std.clone());
        v.extend_from_slice(self.critic.params());
        v
    }

    /// Replaces every parameter by `flat` (the module's order, as `params::flatten`
    /// of a module of this shape gives), or says which does not fit.
    pub fn load(&mut self, flat: Vec<Vec<f32>>) -> Result<(), String> {
        if flat.len() != self.grads.len() {
            return Err(format!("{} parameter tensors, the network has {}", flat.len(), self.grads.len()));
        }
        if let Some(i) = flat.iter().zip(&self.grads).position(|(a, b)| a.len() != b.len()) {
            return Err(format!(
                "parameter {i} has {} values, the network needs {}",
                flat[i].len(),
                self.grads[i].len()
            ));
        }
        let mut it = flat.into_iter();
        for dst in self.split().0.into_iter().flatten() {
            if let Some(src) = it.next() {
                *dst = src;
            }
        }
        Ok(())
    }

    /// The parameter groups (pre, cell, head, log-std, critic), mutable, in order,
    /// and the gradients.
    fn split(&mut self) -> ([&mut [Vec<f32>]; 5], &[Vec<f32>]) {
        let groups = [
            self.pre.params_mut(),
            self.cell.as_mut().map_or(&mut [][..], |c| c.params_mut()),
            self.head.params_mut(),
            std::slice::from_mut(&mut self.log_std),
            self.critic.params_mut(),
        ];
        (groups, &self.grads)
    }

    /// The parameter groups with their gradients, for [`crate::optim::SliceAdam::step_groups`].
    pub fn groups(&mut self) -> [crate::optim::ParamGroup<'_>; 5] {
        let (groups, grads) = self.split();
        let mut start = 0;
        groups.map(|p| {
            let n = p.len();
            start += n;
            (p, &grads[start - n..start])
        })
    }

    /// Forward of the actor over `len` steps of `batch` rows (time-major `obs`
    /// `[len * batch, O]`, `keep` `[len * batch]`, initial states `[batch, H]`) and
    /// of the critic on every row: the head is [`DenseActorCritic::head_out`], the
    /// values [`DenseActorCritic::values`].
    pub fn forward(&mut self, obs: &[f32], keep: &[f32], h0: &[f32], c0: &[f32], len: usize, batch: usize) {
        self.forward_actor(obs, keep, h0, c0, len, batch);
        self.critic.forward(obs, &mut self.caches[2]);
    }

    /// [`DenseActorCritic::forward`] of the actor alone (the head is
    /// [`DenseActorCritic::head_out`]; the critic's part is left as it was).
    pub fn forward_actor(&mut self, obs: &[f32], keep: &[f32], h0: &[f32], c0: &[f32], len: usize, batch: usize) {
        let [pc, hc, _] = &mut self.caches;
        self.pre.forward(obs, pc);
        match &mut self.cell {
            Some(cell) => {
                cell.forward(pc.output(), keep, h0, c0, len, batch);
                self.head.forward(cell.hs(), hc);
            }
            None => self.head.forward(pc.output(), hc),
        }
    }

    /// One rollout step of `batch` rows from states `(h, c)` (already zeroed where an
    /// episode starts): the forward with `len = 1`; the new states are
    /// [`DenseCell::hs`] and [`DenseCell::cs`] of [`DenseActorCritic::cell`].
    pub fn step(&mut self, obs: &[f32], h: &[f32], c: &[f32], batch: usize) {
        self.actor_step(obs, h, c, batch);
        self.critic.forward(obs, &mut self.caches[2]);
    }

    /// [`DenseActorCritic::step`] of the actor alone (inference needs no value).
    pub fn actor_step(&mut self, obs: &[f32], h: &[f32], c: &[f32], batch: usize) {
        let mut ones = std::mem::take(&mut self.ones);
        ones.resize(batch, 1.0);
        self.forward_actor(obs, &ones, h, c, 1, batch);
        self.ones = ones;
    }

    /// The head's output of the last forward, `[rows, A]` or `[rows, 2 A]` (a
    /// categorical head's: `[rows, A * bins]`).
    pub fn head_out(&self) -> &[f32] {
        self.caches[1].output()
    }

    /// `(mean, log_std)` of action entry `j` in one row of [`DenseActorCritic::head_out`]
    /// (the log-std clamped as [`crate::ppo::policy::LOG_STD_MIN`] says, or the
    /// state-independent parameter).
    pub fn mean_log_std(&self, row: &[f32], j: usize) -> (f32, f32) {
        log_std_split(row, &self.log_std, j)
    }

    /// The critic's values of the last forward, `[rows]`.
    pub fn values(&self) -> &[f32] {
        self.caches[2].output()
    }

    /// The critic alone on the rows of `obs` (`[rows, O]`): its values, `[rows]`. It
    /// overwrites the critic's part of the last forward.
    pub fn value_of(&mut self, obs: &[f32]) -> &[f32] {
        self.critic.forward(obs, &mut self.caches[2]);
        self.caches[2].output()
    }

    /// Backward of the last forward from `dout = dL/d head`, `dls = dL/d log_std`
    /// (the parameter) and `dv = dL/dV`: fills [`DenseActorCritic::grads`], and
    /// returns the initial states' gradients `(dh0, dc0)`.
    /// With `obs_grad`, the observation gradient is kept too
    /// ([`DenseActorCritic::obs_grad`]).
    #[allow(clippy::too_many_arguments)]
    pub fn backward(
        &mut self,
        dout: &[f32],
        dls: &[f32],
        dv: &[f32],
        keep: &[f32],
        len: usize,
        batch: usize,
        obs_grad: bool,
    ) -> (&[f32], &[f32]) {
        let n_cell = self.cell.as_ref().map_or(0, |c| c.params().len());
        let n = [self.pre.params().len(), n_cell, self.head.params().len(), 1];
        let (gp, rest) = self.grads.split_at_mut(n[0]);
        let (gc, rest) = rest.split_at_mut(n[1]);
        let (gh, rest) = rest.split_at_mut(n[2]);
        let (gl, gv) = rest.split_at_mut(n[3]);
        let [pc, hc, cc] = &mut self.caches;
        self.head.backward(hc, dout, Some(gh), true);
        match &mut self.cell {
            Some(cell) => {
                let (rows, hd) = (len * batch, cell.hidden());
                self.dz.resize(rows * cell.input(), 0.0);
                self.dh0.resize(batch * hd, 0.0);
                self.dc0.resize(batch * hd, 0.0);
                let io = BackIo {
                    dhs: hc.input_grad(),
                    grads: gc,
                    dx: &mut self.dz,
                    dh: &mut self.dh0,
                    dc: &mut self.dc0,
                    keep,
                };
                cell.backward(io, len, batch);
                self.pre.backward(pc, &self.dz, Some(gp), obs_grad);
            }
            None => self.pre.backward(pc, hc.input_grad(), Some(gp), obs_grad),
        }
        gl[0].copy_from_slice(dls);
        self.critic.backward(cc, dv, Some(gv), obs_grad);
        (&self.dh0, &self.dc0)
    }

    /// `dL/d obs` (through the actor and the critic) of the last backward that asked
    /// for it.
    pub fn obs_grad(&self) -> Vec<f32> {
        let (a, c) = (self.caches[0].input_grad(), self.caches[2].input_grad());
        a.iter().zip(c).map(|(a, c)| a + c).collect()
    }
}
