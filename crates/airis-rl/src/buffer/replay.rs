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

    /// The capacity in transitions.
    pub fn capacity(&self) -> usize {
        self.cap
    }

    /// The size in bytes of [`ReplayBuffer::to_bytes`] for a full buffer: the most a
    /// checkpoint's `buffer.bin` for this buffer can hold.
    pub fn max_bytes(&self) -> u64 {
        let (o, a, c) = (self.obs_dim as u64, self.act_dim as u64, self.cap as u64);
        5 * 8 + 5 * 8 + 4 * c * (2 * o + a + 2)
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

impl ReplayBuffer {
    /// The stored transitions as bytes: `obs_dim, act_dim, capacity, len, pos` as
    /// little-endian `u64`, then the first `len` rows of each array (see
    /// [`crate::checkpoint`]). A full buffer of capacity `C` takes
    /// `40 + 5 x 8 + C (2 O + A + 2) x 4` bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let (o, a, n) = (self.obs_dim, self.act_dim, self.len);
        let mut buf = Vec::with_capacity(80 + 4 * n * (2 * o + a + 2));
        for v in [o, a, self.cap, n, self.pos] {
            buf.extend_from_slice(&(v as u64).to_le_bytes());
        }
        for (arr, w) in [(&self.obs, o), (&self.next_obs, o), (&self.act, a), (&self.rew, 1), (&self.term, 1)] {
            crate::checkpoint::put_f32s(&mut buf, &arr[..n * w]);
        }
        buf
    }

    /// Restores what [`ReplayBuffer::to_bytes`] wrote from a buffer of the same widths
    /// and capacity, or says what does not fit; `self` is unchanged on error. Every
    /// value must be finite and every `terminated` flag 0 or 1.
    pub fn restore_bytes(&mut self, bytes: &[u8]) -> Result<(), String> {
        let mut pos = 0;
        let mut head = [0usize; 5];
        for h in &mut head {
            *h = crate::checkpoint::get_u64(bytes, &mut pos).ok_or("the replay buffer file ends early")? as usize;
        }
        let [o, a, cap, len, p] = head;
        if (o, a, cap) != (self.obs_dim, self.act_dim, self.cap) {
            return Err(format!(
                "replay buffer of widths {o}/{a} and capacity {cap}, the run needs {}/{} and {}",
                self.obs_dim, self.act_dim, self.cap
            ));
        }
        if len > cap || p >= cap || (len < cap && p != len) {
            return Err(format!("replay buffer position {p} and length {len} do not fit capacity {cap}"));
        }
        let mut arrays = Vec::with_capacity(5);
        for w in [o, o, a, 1, 1] {
            let v = crate::checkpoint::get_f32s(bytes, &mut pos).ok_or("the replay buffer file ends early")?;
            if v.len() != len * w {
                return Err(format!("replay buffer array of {} values, expected {}", v.len(), len * w));
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(format!("replay buffer: value {i} of an array of width {w} is not finite"));
            }
            arrays.push(v);
        }
        if let Some(i) = arrays[4].iter().position(|t| *t != 0.0 && *t != 1.0) {
            return Err(format!("replay buffer: terminated flag {i} is {}, not 0 or 1", arrays[4][i]));
        }
        for (dst, src) in
            [&mut self.obs, &mut self.next_obs, &mut self.act, &mut self.rew, &mut self.term].into_iter().zip(arrays)
        {
            dst[..src.len()].copy_from_slice(&src);
        }
        (self.len, self.pos) = (len, p);
        Ok(())
    }
}
