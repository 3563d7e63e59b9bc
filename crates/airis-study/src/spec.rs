//! A study: runs of (algorithm variant, scenario, seed).

use crate::error::{StudyError, file_err};
use airis_env::{PhaseMode, UavIrsConfig};
use airis_rl::{OffPolicyConfig, PpoConfig};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// An algorithm variant: a name, the env's phase mode, and either a PPO-family
/// config (`[ppo]`: actor, NECSA, hyperparameters) or an off-policy one
/// (`[offpolicy]`: DDPG, TD3 or SAC). The paper's variants are files under `configs/`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    /// Display name, e.g. `EPPO`.
    pub name: String,
    /// Phase control by the env (`control`) or learned by the agent (`learned`).
    pub phase_mode: PhaseMode,
    /// The PPO-family config.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ppo: Option<PpoConfig>,
    /// The off-policy config.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offpolicy: Option<OffPolicyConfig>,
}

impl Variant {
    /// Parses a variant TOML document.
    pub fn from_toml_str(s: &str) -> Result<Self, StudyError> {
        let v: Self =
            toml::from_str(s).map_err(|e| StudyError::Invalid { field: "variant".into(), reason: e.to_string() })?;
        match (&v.ppo, &v.offpolicy) {
            (Some(p), None) => p.validate()?,
            (None, Some(o)) => o.validate()?,
            _ => {
                return Err(StudyError::Invalid {
                    field: "variant".into(),
                    reason: "exactly one of the tables [ppo] and [offpolicy] is required".into(),
                });
            }
        }
        Ok(v)
    }

    /// Reads a variant TOML file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, StudyError> {
        let p = path.as_ref();
        let text = std::fs::read_to_string(p).map_err(|e| file_err(p, e))?;
        Self::from_toml_str(&text).map_err(|e| match e {
            StudyError::Invalid { reason, .. } => file_err(p, reason),
            other => other,
        })
    }

    /// A file-system-safe slug of the name.
    pub fn slug(&self) -> String {
        slug(&self.name)
    }
}

/// A lower-case slug of `s`: letters and digits kept, everything else `_`.
pub fn slug(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect()
}

/// One run of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSpec {
    /// The variant.
    pub variant: Variant,
    /// Scenario label, e.g. `single_user` or `M=64`.
    pub scenario_name: String,
    /// The scenario (its `phase_mode` is set from the variant).
    pub scenario: UavIrsConfig,
    /// Seed of the run (training and env).
    pub seed: u64,
    /// Training episodes.
    pub episodes: usize,
}

impl RunSpec {
    /// The run's directory name.
    pub fn dir_name(&self) -> String {
        format!("{}__{}__s{}", self.variant.slug(), slug(&self.scenario_name), self.seed)
    }

    /// The PPO config of this run: the variant's, with the seed and the step
    /// budget (`episodes` episodes of the scenario's horizon, rounded up to whole
    /// rollouts) filled in.
    pub fn ppo_config(&self) -> Option<PpoConfig> {
        let mut c = self.variant.ppo.clone()?;
        c.seed = self.seed;
        let per_rollout = c.n_envs * c.n_steps;
        let steps = self.episodes * self.scenario.horizon;
        c.total_steps = steps.div_ceil(per_rollout) * per_rollout;
        Some(c)
    }

    /// The off-policy config of this run, with the seed and `episodes x horizon` steps.
    pub fn offpolicy_config(&self) -> Option<OffPolicyConfig> {
        let mut c = self.variant.offpolicy.clone()?;
        c.seed = self.seed;
        c.total_steps = self.episodes * self.scenario.horizon;
        Some(c)
    }

    /// The scenario with the variant's phase mode.
    pub fn env_config(&self) -> UavIrsConfig {
        UavIrsConfig { phase_mode: self.variant.phase_mode, ..self.scenario.clone() }
    }
}

/// The cross product `variants x scenarios x seeds`, in that order.
pub fn grid(
    variants: &[Variant],
    scenarios: &[(String, UavIrsConfig)],
    seeds: &[u64],
    episodes: usize,
) -> Vec<RunSpec> {
    let mut v = Vec::new();
    for var in variants {
        for (name, sc) in scenarios {
            for &seed in seeds {
                v.push(RunSpec {
                    variant: var.clone(),
                    scenario_name: name.clone(),
                    scenario: sc.clone(),
                    seed,
                    episodes,
                });
            }
        }
    }
    v
}
