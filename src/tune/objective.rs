//! The objective of a trial, from its runs' own evaluations (`eval.csv`): the last
//! evaluation's mean return (`final`), the best one (`best`) or the mean over all evaluation
//! points (`auc`), averaged over the trial's seeds. Higher is better.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::run_dir::{EvalRow, RunDir};

/// What a trial is scored by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// The last evaluation's mean return.
    #[default]
    Final,
    /// The mean of the evaluations' mean returns (the area under the curve, per point).
    Auc,
    /// The best evaluation's mean return.
    Best,
}

impl Objective {
    /// Parses `final`, `auc` or `best`.
    pub fn parse(s: &str) -> Result<Objective, String> {
        match s {
            "final" => Ok(Objective::Final),
            "auc" => Ok(Objective::Auc),
            "best" => Ok(Objective::Best),
            other => Err(format!("--objective {other}: allowed are final, auc, best")),
        }
    }

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Final => "final",
            Objective::Auc => "auc",
            Objective::Best => "best",
        }
    }

    /// The objective of one run's evaluations; `None` without any.
    pub fn of_rows(self, rows: &[EvalRow]) -> Option<f64> {
        let returns = rows.iter().map(|r| r.point.return_mean);
        match self {
            Objective::Final => rows.last().map(|r| r.point.return_mean),
            Objective::Best => returns.reduce(f64::max),
            Objective::Auc if rows.is_empty() => None,
            Objective::Auc => Some(returns.sum::<f64>() / rows.len() as f64),
        }
    }

    /// The objective of a trial: the mean over its run directories of each one's objective.
    pub fn of_runs(self, runs: &[&Path]) -> Result<f64, String> {
        let mut values = Vec::new();
        for run in runs {
            let rows = RunDir::new(*run).read_eval().map_err(|e| e.to_string())?;
            let value = self
                .of_rows(&rows)
                .ok_or_else(|| format!("{}: eval.csv has no evaluation", run.display()))?;
            values.push(value);
        }
        if values.is_empty() {
            return Err("a trial without runs".into());
        }
        Ok(values.iter().sum::<f64>() / values.len() as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run_dir::EvalPoint;

    fn rows(returns: &[f64]) -> Vec<EvalRow> {
        returns
            .iter()
            .enumerate()
            .map(|(i, &r)| EvalRow {
                point: EvalPoint {
                    env_steps: 1000 * (i as u64 + 1),
                    return_mean: r,
                    return_std: 0.0,
                },
                episodes: 2,
            })
            .collect()
    }

    #[test]
    fn objectives_read_the_evaluations() {
        let r = rows(&[-300.0, -100.0, -200.0]);
        assert_eq!(Objective::Final.of_rows(&r), Some(-200.0));
        assert_eq!(Objective::Best.of_rows(&r), Some(-100.0));
        assert_eq!(Objective::Auc.of_rows(&r), Some(-200.0));
        assert_eq!(Objective::Final.of_rows(&[]), None);
        assert_eq!(Objective::parse("auc"), Ok(Objective::Auc));
        assert!(Objective::parse("mean").unwrap_err().contains("final, auc, best"));
    }
}
