//! A study's definition: its name, variants, scenarios and budgets.

use crate::spec::{RunSpec, Variant, grid};
use airis_env::UavIrsConfig;

/// A study: its name, variants, scenarios and quick budget.
#[derive(Debug, Clone)]
pub struct StudyDef {
    /// Folder name under `--out`.
    pub name: String,
    /// Variants to compare.
    pub variants: Vec<Variant>,
    /// Scenarios `(label, config)`.
    pub scenarios: Vec<(String, UavIrsConfig)>,
    /// Episodes per run by default.
    pub quick_episodes: usize,
    /// The first seed: `--seeds N` runs seeds `first_seed ..= first_seed + N - 1`
    /// (1 for the studies; the tuning grid uses seeds of its own).
    pub first_seed: u64,
    /// Scenario label -> the names of the variants that run on it; a scenario not
    /// listed runs every variant (e.g. multi-user: five algorithms with 5 users,
    /// EPPO alone with 2 to 4).
    pub only: Vec<(String, Vec<String>)>,
}

impl StudyDef {
    /// A study of `variants` on the paper's single-user scenario, seeds from 1.
    pub fn single_user(name: &str, variants: Vec<Variant>, quick_episodes: usize) -> Self {
        Self {
            name: name.into(),
            variants,
            scenarios: vec![("single_user".into(), UavIrsConfig::single_user())],
            quick_episodes,
            first_seed: 1,
            only: vec![],
        }
    }

    /// The study's runs for `seeds` seeds of `episodes` episodes: the grid of
    /// variants x scenarios x seeds, less the pairs that [`StudyDef::only`] leaves out.
    pub fn runs(&self, seeds: u64, episodes: usize) -> Vec<RunSpec> {
        let seeds: Vec<u64> = (0..seeds).map(|k| self.first_seed.saturating_add(k)).collect();
        let keep = |r: &RunSpec| match self.only.iter().find(|(s, _)| *s == r.scenario_name) {
            Some((_, names)) => names.contains(&r.variant.name),
            None => true,
        };
        grid(&self.variants, &self.scenarios, &seeds, episodes).into_iter().filter(keep).collect()
    }
}

/// Episodes per run with `--full`.
pub const FULL_EPISODES: usize = 3000;
