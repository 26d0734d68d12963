//! The progress bar of `cinder train` on a terminal: an observer of the run that moves a bar to
//! the env steps trained and shows the last evaluation's return on it.

use cinder::observer::{Observed, Observer, RolloutEnd, RunStart, Signal};
use cinder::run_dir::EvalRow;

/// A bar over the run's planned env steps, from its first call on; cleared when dropped.
#[derive(Default)]
pub struct ProgressBar {
    bar: Option<indicatif::ProgressBar>,
}

impl Observer for ProgressBar {
    fn on_start(&mut self, run: &RunStart<'_>) -> Observed {
        let bar = indicatif::ProgressBar::new(run.planned_steps);
        let rate = |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
            let _ = write!(w, "{} steps/s", grouped(state.per_sec().round() as u64));
        };
        let template = "{elapsed_precise} [{bar:40}] {pos}/{len} steps ({rate}) {msg}";
        bar.set_style(
            indicatif::ProgressStyle::with_template(template)
                .expect("the template is a valid constant")
                .with_key("rate", rate)
                .progress_chars("=> "),
        );
        bar.set_position(run.env_steps.min(run.planned_steps));
        self.bar = Some(bar);
        Ok(Signal::Continue)
    }

    fn on_rollout(&mut self, rollout: &RolloutEnd<'_>) -> Observed {
        if let Some(bar) = &self.bar {
            bar.set_position(rollout.env_steps.min(bar.length().unwrap_or(u64::MAX)));
        }
        Ok(Signal::Continue)
    }

    fn on_eval(&mut self, row: &EvalRow) -> Observed {
        if let Some(bar) = &self.bar {
            bar.set_message(format!("last eval {:.1}", row.point.return_mean));
        }
        Ok(Signal::Continue)
    }
}

impl Drop for ProgressBar {
    fn drop(&mut self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// `n` with a thin space between groups of three digits: `5 782`.
fn grouped(n: u64) -> String {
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
