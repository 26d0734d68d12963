//! Pruners: whether a trial stops at an evaluation, from its own intermediate values and those
//! of the other trials at the same point. `median` is Optuna's `MedianPruner` (prune when the
//! trial's best value so far is below the median of the complete trials' values at this
//! point, once `startup_trials` trials are complete and after `warmup_evals` evaluations);
//! `halving` is Optuna's `SuccessiveHalvingPruner` (rungs at `min_resource · ηᵏ`
//! evaluations; at a rung a trial goes on only if it is in the top 1/η of all trials that
//! reached it). A trial's seeds run one after another, and values are compared seed for seed:
//! a point is (seed, evaluation number), as Optuna's step is the report's number (trials whose
//! rollouts differ in length evaluate a few env steps apart).

use serde::{Deserialize, Serialize};

use super::trial::{Report, TrialState};

/// How trials are pruned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Pruner {
    /// Never.
    #[default]
    None,
    /// Below the median of the complete trials at the same point.
    Median {
        /// Complete trials needed before any pruning (Optuna: 5).
        startup_trials: usize,
        /// Evaluations of each run never pruned at (its first ones).
        warmup_evals: u32,
    },
    /// Successive halving.
    Halving {
        /// Evaluations at the first rung.
        min_resource: u32,
        /// η: a rung keeps the top 1/η.
        reduction_factor: u32,
    },
}

/// Another trial's state and intermediate values, as a pruner sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialReports {
    /// Its state.
    pub state: TrialState,
    /// Its intermediate values.
    pub reports: Vec<Report>,
}

impl Pruner {
    /// Parses `none`, `median` or `halving` (with the defaults above).
    pub fn parse(s: &str) -> Result<Pruner, String> {
        match s {
            "none" => Ok(Pruner::None),
            "median" => Ok(Pruner::Median { startup_trials: 5, warmup_evals: 1 }),
            "halving" => Ok(Pruner::Halving { min_resource: 1, reduction_factor: 3 }),
            other => Err(format!("--pruner {other}: allowed are none, median, halving")),
        }
    }

    /// Its name on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            Pruner::None => "none",
            Pruner::Median { .. } => "median",
            Pruner::Halving { .. } => "halving",
        }
    }

    /// Whether the trial whose intermediate values are `own` (the last one just reported)
    /// stops there, given the other trials.
    pub fn should_prune(&self, own: &[Report], others: &[TrialReports]) -> bool {
        let Some(now) = own.last() else { return false };
        match *self {
            Pruner::None => false,
            Pruner::Median { startup_trials, warmup_evals } => {
                let complete: Vec<&TrialReports> =
                    others.iter().filter(|t| t.state == TrialState::Complete).collect();
                if complete.len() < startup_trials.max(1) || now.eval_index <= warmup_evals {
                    return false;
                }
                let mut at: Vec<f64> = complete
                    .iter()
                    .filter_map(|t| t.reports.iter().find(|r| same_point(r, now)))
                    .map(|r| r.value)
                    .collect();
                if at.is_empty() {
                    return false;
                }
                at.sort_by(f64::total_cmp);
                let n = at.len();
                let median = if n % 2 == 1 { at[n / 2] } else { 0.5 * (at[n / 2 - 1] + at[n / 2]) };
                let best = own.iter().filter(|r| r.seed == now.seed).map(|r| r.value);
                best.fold(f64::NEG_INFINITY, f64::max) < median
            }
            Pruner::Halving { min_resource, reduction_factor } => {
                halving_prunes(now, others, min_resource, reduction_factor)
            }
        }
    }
}

/// Whether two reports are at the same point: same seed, same evaluation number.
fn same_point(a: &Report, b: &Report) -> bool {
    a.seed == b.seed && a.eval_index == b.eval_index
}

/// Successive halving at `now`, if `now` is a rung.
fn halving_prunes(now: &Report, others: &[TrialReports], min_resource: u32, eta: u32) -> bool {
    let (min_resource, eta) = (min_resource.max(1) as u64, eta.max(2) as u64);
    let mut rung = min_resource;
    while rung < now.eval_index as u64 {
        rung *= eta;
    }
    if rung != now.eval_index as u64 {
        return false;
    }
    let mut competing: Vec<f64> = others
        .iter()
        .filter_map(|t| t.reports.iter().find(|r| same_point(r, now)))
        .map(|r| r.value)
        .collect();
    competing.push(now.value);
    competing.sort_by(|a, b| b.total_cmp(a));
    // Optuna: the top ⌊n/η⌋ go on, and always at least one.
    let keep = (competing.len() as u64 / eta).max(1) as usize;
    now.value < competing[keep - 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(eval_index: u32, value: f64) -> Report {
        Report { seed: 0, eval_index, env_steps: 1000 * eval_index as u64, value }
    }

    fn trial(state: TrialState, values: &[f64]) -> TrialReports {
        let reports = values.iter().enumerate().map(|(i, &v)| report(i as u32 + 1, v)).collect();
        TrialReports { state, reports }
    }

    #[test]
    fn the_median_pruner_stops_trials_below_the_median() {
        let pruner = Pruner::Median { startup_trials: 3, warmup_evals: 1 };
        let others: Vec<TrialReports> = [[-500.0, -300.0], [-400.0, -200.0], [-450.0, -100.0]]
            .iter()
            .map(|v| trial(TrialState::Complete, v))
            .collect();
        // At the second evaluation the median is -200.
        assert!(pruner.should_prune(&[report(1, -600.0), report(2, -250.0)], &others));
        assert!(!pruner.should_prune(&[report(1, -600.0), report(2, -150.0)], &others));
        // The best value so far counts, as in Optuna.
        assert!(!pruner.should_prune(&[report(1, -100.0), report(2, -900.0)], &others));
        // Warm-up: never at the first evaluation.
        assert!(!pruner.should_prune(&[report(1, -9999.0)], &others));
        // Too few complete trials: running and pruned ones do not count.
        let mut few = others.clone();
        few[0].state = TrialState::Pruned;
        few[1].state = TrialState::Running;
        assert!(!pruner.should_prune(&[report(1, -600.0), report(2, -250.0)], &few));
        // Another seed's values are not compared.
        let mut seed1 = report(2, -250.0);
        seed1.seed = 1;
        assert!(!pruner.should_prune(&[seed1], &others));
    }

    #[test]
    fn successive_halving_keeps_the_top_third_at_each_rung() {
        let pruner = Pruner::Halving { min_resource: 1, reduction_factor: 3 };
        // Rung 1 with no one else: the first trial goes on.
        assert!(!pruner.should_prune(&[report(1, -900.0)], &[]));
        let others: Vec<TrialReports> = [-100.0, -200.0, -300.0, -400.0, -500.0]
            .iter()
            .map(|&v| trial(TrialState::Running, &[v]))
            .collect();
        // Six values at rung 1: the top 2 (-100 and the trial's own) go on.
        assert!(!pruner.should_prune(&[report(1, -150.0)], &others));
        assert!(pruner.should_prune(&[report(1, -250.0)], &others));
        // Evaluation 2 is no rung (rungs at 1, 3, 9, ...).
        assert!(!pruner.should_prune(&[report(1, -100.0), report(2, -9999.0)], &others));
        assert_eq!(Pruner::parse("halving").unwrap().name(), "halving");
        assert!(Pruner::parse("hyperband").unwrap_err().contains("none, median, halving"));
    }
}
