//! PPO's checkpoint: the shared envelope ([`crate::checkpoint`]) with two payloads,
//! `model.bin` (the native actor-critic's parameter tensors, in the order of
//! [`crate::ppo::kernels::DenseActorCritic::params`]) and `adam.json` (its Adam
//! state, [`crate::optim::SliceAdam`]). Format 4; a format-3 checkpoint (burn's
//! `model.bpk` and `optim.bpk`) is refused with an error naming its version.

use crate::checkpoint::{Checkpoint, err, tensors_from_bytes, tensors_max_bytes, tensors_to_bytes, write};
use crate::error::RlError;
use crate::ppo::{PpoConfig, PpoLearner};
use serde::Serialize;
use std::path::Path;

/// The algorithm tag of PPO's checkpoints.
pub const PPO_TAG: &str = "ppo";

/// Saves `learner` and the caller's `extra` state to `dir`, atomically.
pub fn save(
    dir: impl AsRef<Path>,
    learner: &PpoLearner,
    obs_dim: usize,
    act_dim: usize,
    extra: &impl Serialize,
) -> Result<(), RlError> {
    let dir = dir.as_ref();
    let model = tensors_to_bytes(&learner.engine.net.params());
    let adam = serde_json::to_vec(&learner.engine.adam).map_err(|e| err(dir, format!("adam.json: {e}")))?;
    let payloads: [(&str, &[u8]); 2] = [("model.bin", &model), ("adam.json", &adam)];
    write(dir, PPO_TAG, (obs_dim, act_dim), &learner.cfg, extra, &payloads)
}

/// Loads a PPO checkpoint, verifying its envelope and every payload; when `expect` is
/// given the stored config must equal it. Returns the learner and the opened
/// checkpoint, whose [`Checkpoint::extra`] reads the caller's state.
pub fn load(dir: impl AsRef<Path>, expect: Option<&PpoConfig>) -> Result<(PpoLearner, Checkpoint), RlError> {
    let ck = Checkpoint::open(dir.as_ref(), PPO_TAG)?;
    let dir = ck.dir().to_path_buf();
    let cfg: PpoConfig = ck.config(expect)?;
    let (obs_dim, act_dim) = (ck.envelope().obs_dim, ck.envelope().act_dim);
    let mut learner = PpoLearner::new(cfg, obs_dim, act_dim)?;
    let lens = learner.engine.param_lens();
    let floats = lens.iter().sum::<usize>() as u64;
    let model = ck.read("model.bin", tensors_max_bytes(lens.iter().copied()))?;
    let tensors = tensors_from_bytes(&model, "model.bin").map_err(|e| err(&dir, e))?;
    learner.engine.net.load(tensors).map_err(|e| err(&dir, format!("model.bin: {e}")))?;
    // JSON of two moments per float: at most about 30 bytes per float each.
    let bytes = ck.read("adam.json", (1 << 20) + 64 * floats)?;
    let adam: crate::optim::SliceAdam =
        serde_json::from_slice(&bytes).map_err(|e| err(&dir, format!("adam.json: {e}")))?;
    // The step count is bounded here and matched to the updates taken on resume.
    adam.check("adam.json", &lens, &learner.engine.adam, crate::optim::MAX_OPTIMISER_STEPS)
        .map_err(|e| err(&dir, e))?;
    learner.engine.adam = adam;
    Ok((learner, ck))
}
