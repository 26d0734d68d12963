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
            let rate = |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{} steps/s", grouped(state.per_sec().round() as u64));
            };
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:40}] {pos}/{len} steps ({rate}) {msg}",
                )
                .expect("valid template")
                .with_key("rate", rate)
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

/// `n` with a thin space between groups of three digits: `5 782`.
pub(crate) fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push('\u{2009}');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn rates_are_grouped_in_thousands() {
        assert_eq!(super::grouped(5782), "5\u{2009}782");
        assert_eq!(super::grouped(17_586_226), "17\u{2009}586\u{2009}226");
        assert_eq!(super::grouped(999), "999");
    }
}
