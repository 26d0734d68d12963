//! What the loop shows while it runs: a progress bar on a terminal, else log lines.

use std::io::IsTerminal;

use crate::checkpoint::EvalPoint;

/// The progress display of one run.
pub(super) struct Progress {
    bar: Option<indicatif::ProgressBar>,
    total: u64,
}

impl Progress {
    /// A bar to `total` env steps if `wanted` and stderr is a terminal, else log lines only.
    pub(super) fn new(wanted: bool, total: u64, position: u64) -> Self {
        let bar = (wanted && std::io::stderr().is_terminal()).then(|| {
            let bar = indicatif::ProgressBar::new(total);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:40}] {pos}/{len} steps ({per_sec}) {msg}",
                )
                .expect("valid template")
                .progress_chars("=> "),
            );
            bar.set_position(position.min(total));
            bar
        });
        Progress { bar, total }
    }

    /// Moves the bar to `env_steps`.
    pub(super) fn set(&self, env_steps: u64) {
        if let Some(bar) = &self.bar {
            bar.set_position(env_steps.min(self.total));
        }
    }

    /// Shows an evaluation: on the bar, or as a log line.
    pub(super) fn eval(&self, point: &EvalPoint, episodes: usize) {
        match &self.bar {
            Some(bar) => bar.set_message(format!("last eval {:.1}", point.return_mean)),
            None => tracing::info!(
                "eval at {} steps: return {:.1} ± {:.1} over {episodes} episodes",
                point.env_steps,
                point.return_mean,
                point.return_std,
            ),
        }
    }

    /// Removes the bar.
    pub(super) fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
