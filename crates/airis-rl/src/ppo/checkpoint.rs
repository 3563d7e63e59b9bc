//! PPO's checkpoint: the shared envelope ([`crate::checkpoint`]) with two payloads,
//! `model.bpk` (the actor-critic, burnpack) and `optim.bpk` (burn's Adam state),
//! and for a recurrent actor a third, `adam.json` (the Adam state of the kernels,
//! [`crate::ppo::kernels::RecurrentEngine`]).

use crate::checkpoint::{Checkpoint, all_finite, err, write};
use crate::error::RlError;
use crate::ppo::policy::ActorCritic;
use crate::ppo::{PpoConfig, PpoLearner};
use burn::module::Module;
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
    let model = learner.model.clone().into_record().into_bytes().map_err(|e| err(dir, format!("model: {e:?}")))?;
    let optim = learner.optim.into_bytes().map_err(|e| err(dir, format!("optimiser: {e:?}")))?;
    let adam = learner.engine.as_ref().map(|e| serde_json::to_vec(&e.adam)).transpose();
    let adam = adam.map_err(|e| err(dir, format!("adam.json: {e}")))?;
    let mut payloads: Vec<(&str, &[u8])> = vec![("model.bpk", &model), ("optim.bpk", &optim)];
    payloads.extend(adam.as_deref().map(|a| ("adam.json", a)));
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
    let mut learner = PpoLearner::new(cfg.clone(), obs_dim, act_dim)?;
    // burnpack stores each float once (4 bytes), Adam two moments per float; the
    // allowance covers the headers and names.
    let floats = learner.model.num_params() as u64;
    let model_bytes = ck.read("model.bpk", (1 << 20) + 8 * floats)?;
    let optim_bytes = ck.read("optim.bpk", (1 << 20) + 16 * floats)?;
    let record = burn::store::ModuleRecord::from_bytes(burn::tensor::Bytes::from_bytes_vec(model_bytes))
        .map_err(|e| err(&dir, format!("model.bpk: {e:?}")))?;
    let model: ActorCritic = learner.model.clone();
    learner.model = model.try_load_record(record).map_err(|e| err(&dir, format!("model.bpk: {e:?}")))?;
    if let Some(i) = crate::nn::params::flatten(&learner.model).iter().position(|t| !all_finite(t)) {
        return Err(err(&dir, format!("model.bpk: parameter tensor {i} holds a non-finite value")));
    }
    let optim = PpoLearner::make_optim(&cfg);
    learner.optim = optim
        .from_bytes(burn::tensor::Bytes::from_bytes_vec(optim_bytes))
        .map_err(|e| err(&dir, format!("optim.bpk: {e:?}")))?;
    if let Some(engine) = &mut learner.engine {
        // JSON of two moments per float: at most about 30 bytes per float each.
        let bytes = ck.read("adam.json", (1 << 20) + 64 * floats)?;
        let adam: crate::optim::SliceAdam =
            serde_json::from_slice(&bytes).map_err(|e| err(&dir, format!("adam.json: {e}")))?;
        adam.check("adam.json", &engine.param_lens()).map_err(|e| err(&dir, e))?;
        engine.adam = adam;
        engine.sync_from(&learner.model)?;
    }
    Ok((learner, ck))
}
