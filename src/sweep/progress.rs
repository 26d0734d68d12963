//! One progress display for a whole sweep (runs done, env steps of all runs, ETA) instead of a
//! bar per run: on a terminal an indicatif bar, elsewhere (logs, Slurm output) plain lines.

use std::io::IsTerminal as _;

use super::pool::{Job, PoolOptions};
use super::spec::SweepSpec;
use super::state::RunState;

/// The sweep's progress: a bar over the env steps of every run of the sweep.
pub struct SweepProgress {
    bar: Option<indicatif::ProgressBar>,
    total_runs: usize,
    steps_per_run: u64,
}

impl SweepProgress {
    /// A bar if stderr is a terminal, starting at the runs already done.
    pub fn new(spec: &SweepSpec, options: &PoolOptions) -> Self {
        let steps_per_run = spec.total_steps;
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = indicatif::ProgressBar::new(steps_per_run * options.total_runs as u64);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:30}] {pos}/{len} env steps, ETA {eta} {msg}",
                )
                .expect("valid template")
                .progress_chars("=> "),
            );
            bar.set_position(steps_per_run * options.done_before as u64);
            bar
        });
        SweepProgress { bar, total_runs: options.total_runs, steps_per_run }
    }

    /// Runs in the whole sweep.
    pub fn total_runs(&self) -> usize {
        self.total_runs
    }

    /// Moves the bar: `done` runs finished, `active` in progress.
    pub fn tick<'a>(&self, active: impl Iterator<Item = &'a Job>, done: usize) {
        let Some(bar) = &self.bar else { return };
        let (mut running, mut steps) = (0, 0);
        for job in active {
            running += 1;
            steps += RunState::steps_in(&job.dir).min(self.steps_per_run);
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
