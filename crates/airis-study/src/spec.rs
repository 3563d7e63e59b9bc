//! A study: runs of (algorithm variant, scenario, seed).

use crate::error::{StudyError, file_err};
use crate::teacher::TeacherConfig;
use airis_env::{PhaseMode, UavIrsConfig};
use airis_rl::AlgoConfig;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// An algorithm variant: a name, the env's phase mode, and the learner's config in a
/// `[learner]` table tagged by `algo` (`"ppo"`, `"ddpg"`, `"td3"` or `"sac"`; see
/// [`AlgoConfig`]). The paper's variants are files under `configs/`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    /// Display name, e.g. `EPPO`.
    pub name: String,
    /// Phase control by the env (`control`) or learned by the agent (`learned`).
    pub phase_mode: PhaseMode,
    /// The learner's config.
    pub learner: AlgoConfig,
    /// Observation options the variant adds to every scenario it runs on (an airis
    /// extension; default none, the paper's state).
    #[serde(default, skip_serializing_if = "Observation::is_paper")]
    pub observation: Observation,
    /// The variant's teacher, whose flights warm-start the learner (default none:
    /// pure RL).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub teacher: Option<TeacherConfig>,
}

/// Observation options of a variant (`[observation]`), applied over the scenario's
/// own (docs/model.md 4.1): a run sees an extension when either asks for it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Observation {
    /// Each user's position relative to the UAV (the scenario's `obs_relative`;
    /// default false).
    pub relative: bool,
    /// Each user's current line-of-sight flags (the scenario's `obs_los`; default
    /// false).
    pub los: bool,
    /// The last slot's moves of the UAV and the users (the scenario's
    /// `obs_velocity`; default false).
    pub velocity: bool,
}

impl Observation {
    /// Whether this is the paper's state (no extension).
    pub fn is_paper(&self) -> bool {
        *self == Self::default()
    }
}

impl Variant {
    /// Parses a variant TOML document.
    pub fn from_toml_str(s: &str) -> Result<Self, StudyError> {
        let v: Self = toml::from_str(s).map_err(|e| StudyError::Parse { reason: e.to_string() })?;
        v.learner.validate()?;
        if let Some(t) = &v.teacher {
            t.validate()?;
        }
        Ok(v)
    }

    /// Reads a variant TOML file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, StudyError> {
        let p = path.as_ref();
        let text = airis_validate::read_input_file(p).map_err(|e| file_err(p, e))?;
        Self::from_toml_str(&text).map_err(|e| match e {
            StudyError::Parse { reason } => file_err(p, reason),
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

/// The most env steps one run may take (10^10: about a year of this machine's time).
pub const MAX_RUN_STEPS: usize = 10_000_000_000;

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
    /// The evaluation protocol of the run ([`crate::eval`]); runs made before it
    /// read as the default.
    #[serde(default)]
    pub eval: crate::eval::EvalProtocol,
}

impl RunSpec {
    /// The run's directory name.
    pub fn dir_name(&self) -> String {
        format!("{}__{}__s{}", self.variant.slug(), slug(&self.scenario_name), self.seed)
    }

    /// The learner config of this run: the variant's, with the seed and a budget of
    /// `episodes` episodes of the scenario's horizon (PPO rounds it up to whole
    /// rollouts).
    pub fn learner_config(&self) -> Result<AlgoConfig, StudyError> {
        let steps =
            self.episodes.checked_mul(self.scenario.horizon).filter(|s| *s <= MAX_RUN_STEPS).ok_or_else(|| {
                crate::error::invalid(
                    "episodes",
                    self.episodes,
                    format!("episodes x horizon ({}) at most {MAX_RUN_STEPS} env steps", self.scenario.horizon),
                )
            })?;
        let cfg = self.variant.learner.for_run(self.seed, steps);
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks everything a run of this spec needs before it writes anything: the
    /// evaluation protocol, the learner's config for the budget, the env (built
    /// once), and the teacher's fit with the env and the learner. A run refused here
    /// leaves no folder behind, so the corrected command starts clean.
    pub fn validate(&self) -> Result<(), StudyError> {
        self.eval.validate()?;
        let algo = self.learner_config()?;
        let env = airis_env::UavIrsEnv::new(self.env_config())?;
        if let Some(t) = &self.variant.teacher {
            t.check_run(&env, &algo)?;
        }
        Ok(())
    }

    /// The scenario with the variant's phase mode and observation options.
    pub fn env_config(&self) -> UavIrsConfig {
        let obs = self.variant.observation;
        UavIrsConfig {
            phase_mode: self.variant.phase_mode,
            obs_relative: self.scenario.obs_relative || obs.relative,
            obs_los: self.scenario.obs_los || obs.los,
            obs_velocity: self.scenario.obs_velocity || obs.velocity,
            ..self.scenario.clone()
        }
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
                    eval: crate::eval::EvalProtocol::default(),
                });
            }
        }
    }
    v
}
