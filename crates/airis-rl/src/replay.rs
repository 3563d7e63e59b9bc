//! A preallocated replay buffer with seeded uniform sampling.
//!
//! Capacity `C` transitions of observation width `O` and action width `A` take
//! `C (2 O + A + 2) x 4` bytes (f32), allocated once at construction; for
//! Pendulum (O = 3, A = 1) and C = 1e6 that is 48 MB. Pushing overwrites the oldest
//! transition once full (a ring). Sampling draws indices uniformly with
//! replacement from the caller's RNG into caller-owned buffers: no allocation.

use rand::{Rng, RngExt};

/// The replay buffer.
#[derive(Debug, Clone)]
pub struct ReplayBuffer {
    obs_dim: usize,
    act_dim: usize,
    cap: usize,
    len: usize,
    pos: usize,
    obs: Vec<f32>,
    next_obs: Vec<f32>,
    act: Vec<f32>,
    rew: Vec<f32>,
    /// 1 where the transition terminated (no bootstrap); truncation stores 0.
    term: Vec<f32>,
}

/// A sampled minibatch, in buffers reused across calls.
#[derive(Debug, Clone, Default)]
pub struct Batch {
    /// `[B * O]`.
    pub obs: Vec<f32>,
    /// `[B * O]`.
    pub next_obs: Vec<f32>,
    /// `[B * A]`.
    pub act: Vec<f32>,
    /// `[B]`.
    pub rew: Vec<f32>,
    /// `[B]`, 1 = terminated.
    pub term: Vec<f32>,
    /// The sampled indices.
    pub idx: Vec<usize>,
}

impl ReplayBuffer {
    /// A buffer of `capacity` transitions (at least 1).
    pub fn new(capacity: usize, obs_dim: usize, act_dim: usize) -> Self {
        let cap = capacity.max(1);
        Self {
            obs_dim,
            act_dim,
            cap,
            len: 0,
            pos: 0,
            obs: vec![0.0; cap * obs_dim],
            next_obs: vec![0.0; cap * obs_dim],
            act: vec![0.0; cap * act_dim],
            rew: vec![0.0; cap],
            term: vec![0.0; cap],
        }
    }

    /// Bytes held by the storage.
    pub fn memory_bytes(&self) -> usize {
        4 * (self.obs.len() + self.next_obs.len() + self.act.len() + self.rew.len() + self.term.len())
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Stores one transition (`terminated` = no bootstrap; pass false on truncation).
    pub fn push(&mut self, obs: &[f64], act: &[f64], rew: f64, next_obs: &[f64], terminated: bool) {
        let (o, a, p) = (self.obs_dim, self.act_dim, self.pos);
        for (d, s) in self.obs[p * o..(p + 1) * o].iter_mut().zip(obs) {
            *d = *s as f32;
        }
        for (d, s) in self.next_obs[p * o..(p + 1) * o].iter_mut().zip(next_obs) {
            *d = *s as f32;
        }
        for (d, s) in self.act[p * a..(p + 1) * a].iter_mut().zip(act) {
            *d = *s as f32;
        }
        self.rew[p] = rew as f32;
        self.term[p] = if terminated { 1.0 } else { 0.0 };
        self.pos = (p + 1) % self.cap;
        self.len = (self.len + 1).min(self.cap);
    }

    /// Samples `n` transitions uniformly (with replacement) into `b`.
    pub fn sample<R: Rng + ?Sized>(&self, n: usize, rng: &mut R, b: &mut Batch) {
        let (o, a) = (self.obs_dim, self.act_dim);
        b.obs.clear();
        b.next_obs.clear();
        b.act.clear();
        b.rew.clear();
        b.term.clear();
        b.idx.clear();
        if self.len == 0 {
            return;
        }
        for _ in 0..n {
            let i = rng.random_range(0..self.len);
            b.idx.push(i);
            b.obs.extend_from_slice(&self.obs[i * o..(i + 1) * o]);
            b.next_obs.extend_from_slice(&self.next_obs[i * o..(i + 1) * o]);
            b.act.extend_from_slice(&self.act[i * a..(i + 1) * a]);
            b.rew.push(self.rew[i]);
            b.term.push(self.term[i]);
        }
    }
}
