//! A study's settings, as its database records them: the resolved base config, the search
//! space, the seeds and step budget of each trial, the objective, the pruner and the sampler's
//! seed. A study continued later must have the same ones; each trial's config is the base with
//! the trial's values, seed and step budget as overrides.

use serde::{Deserialize, Serialize};

use super::objective::Objective;
use super::pruner::Pruner;
use super::space::Param;
use crate::config::Config;

/// What a study is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySettings {
    /// The cinder version that made the study (recorded, not compared).
    pub cinder_version: String,
    /// The base config file it was made from (recorded, not compared).
    pub base_config_path: String,
    /// The base config, resolved (`--set` applied), as TOML.
    pub base_config: String,
    /// The searched keys.
    pub space: Vec<Param>,
    /// Each trial's seeds, run one after another.
    pub seeds: Vec<u64>,
    /// Env steps of each run: the budget its schedules (the learning rate's annealing) span.
    pub total_steps: u64,
    /// Stop each run at its first update boundary at or after this many env steps and score
    /// it by its evaluation there, the schedules still spanning `total_steps`: a trial sees
    /// the start of a full run, not a short run annealed to its end. `None`: runs train to
    /// `total_steps`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop_after_steps: Option<u64>,
    /// What trials are scored by.
    pub objective: Objective,
    /// How trials are pruned.
    pub pruner: Pruner,
    /// The sampler's seed.
    pub sampler_seed: u64,
    /// Random trials before TPE starts.
    pub n_startup_trials: usize,
}

impl StudySettings {
    /// The config of `trial_values` (one `--set` override per parameter) with `seed`.
    pub fn trial_config(&self, trial_values: &[String], seed: u64) -> Result<Config, String> {
        let mut overrides = trial_values.to_vec();
        overrides.push(format!("train.seed={seed}"));
        overrides.push(format!("train.total_steps={}", self.total_steps));
        Config::from_toml_str(&self.base_config, "the study's base config", &overrides)
            .map_err(|e| e.to_string())
    }

    /// Checks `stop_after_steps` against the base config: below `total_steps`, and at an
    /// evaluation point, since a trial is scored by its evaluation at the stop.
    pub fn check_stop(&self) -> Result<(), String> {
        let Some(stop) = self.stop_after_steps else { return Ok(()) };
        if stop >= self.total_steps {
            return Err(format!(
                "--stop-after-steps {stop} is not below --total-steps {}: runs would train to their end anyway",
                self.total_steps
            ));
        }
        let base = self.trial_config(&[], self.seeds.first().copied().unwrap_or(0))?;
        match base.eval.every {
            0 => Err(format!(
                "--stop-after-steps {stop}: eval.every = 0 evaluates only at the end of a run, so a stopped run has no score"
            )),
            every if stop % every != 0 => Err(format!(
                "--stop-after-steps {stop} is not a multiple of eval.every ({every}): a trial is scored by its evaluation at the stop"
            )),
            _ => Ok(()),
        }
    }

    /// Where training of a trial's run of `config` stops ([`crate::train::TrainOptions`]'s
    /// `stop_after_steps`): one update past the first boundary at or after
    /// `stop_after_steps`, so that the evaluation due at that boundary, which the stop waits
    /// for, is the run's last.
    pub fn run_stop(&self, config: &Config) -> Option<u64> {
        let batch = (config.agent.n_steps() * config.env.n_envs) as u64;
        self.stop_after_steps.map(|n| n.div_ceil(batch) * batch + 1)
    }

    /// The first difference from the `recorded` settings of the same study, as
    /// `what: the study has X, this command gives Y`.
    pub fn difference(&self, recorded: &StudySettings) -> Option<String> {
        let space =
            |s: &StudySettings| s.space.iter().map(Param::to_arg).collect::<Vec<_>>().join(" ");
        let seeds =
            |s: &StudySettings| s.seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(",");
        let stop = |s: &StudySettings| s.stop_after_steps.map_or("none".into(), |n| n.to_string());
        let fields = [
            ("the base config", recorded.base_config.clone(), self.base_config.clone()),
            ("--space", space(recorded), space(self)),
            ("--seeds", seeds(recorded), seeds(self)),
            ("--total-steps", recorded.total_steps.to_string(), self.total_steps.to_string()),
            ("--stop-after-steps", stop(recorded), stop(self)),
            ("--objective", recorded.objective.name().into(), self.objective.name().into()),
            ("--pruner", recorded.pruner.name().into(), self.pruner.name().into()),
            ("--sampler-seed", recorded.sampler_seed.to_string(), self.sampler_seed.to_string()),
            (
                "--startup-trials",
                recorded.n_startup_trials.to_string(),
                self.n_startup_trials.to_string(),
            ),
        ];
        fields.into_iter().find(|(_, a, b)| a != b).map(|(what, a, b)| {
            if what == "the base config" {
                "the base config (with --set) differs from the study's".to_string()
            } else {
                format!("{what}: the study has {a}, this command gives {b}")
            }
        })
    }
}
