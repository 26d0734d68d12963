//! One progress display for a whole sweep (runs done, env steps of all runs, ETA) instead of a
//! bar per run: on a terminal an indicatif bar, elsewhere (logs, Slurm output) plain lines.

use std::io::IsTerminal as _;

use std::path::Path;

use super::state::RunState;

/// The sweep's progress: a bar over the env steps of every run of the sweep.
pub struct SweepProgress {
    bar: Option<indicatif::ProgressBar>,
    total_runs: usize,
    steps_per_run: u64,
}

impl SweepProgress {
    /// A bar over `total_runs` runs of `steps_per_run` env steps each if stderr is a
    /// terminal, starting at the `done_before` runs already done.
    pub fn new(steps_per_run: u64, total_runs: usize, done_before: usize) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = indicatif::ProgressBar::new(steps_per_run * total_runs as u64);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:30}] {pos}/{len} env steps, ETA {eta} {msg}",
                )
                .expect("valid template")
                .progress_chars("=> "),
            );
            bar.set_position(steps_per_run * done_before as u64);
            bar
        });
        SweepProgress { bar, total_runs, steps_per_run }
    }

    /// Runs in the whole sweep.
    pub fn total_runs(&self) -> usize {
        self.total_runs
    }

    /// Moves the bar: `done` runs finished, those in the `active` run directories in progress.
    pub fn tick<'a>(&self, active: impl Iterator<Item = &'a Path>, done: usize) {
        let Some(bar) = &self.bar else { return };
        let (mut running, mut steps) = (0, 0);
        for dir in active {
            running += 1;
            // The files of a run under way may be read mid-write: the bar just waits a tick.
            steps += RunState::steps_in(dir).unwrap_or(0).min(self.steps_per_run);
        }
        bar.set_position(done as u64 * self.steps_per_run + steps);
        bar.set_message(format!("({done} of {} runs done, {running} running)", self.total_runs));
    }

    /// A line above the bar (or on stderr).
    pub fn line(&self, text: &str) {
        match &self.bar {
            Some(bar) => bar.println(text),
            None => eprintln!("cinder sweep: {text}"),
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
