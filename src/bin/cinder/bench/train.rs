//! A fixed-size end-to-end training run: what a config's training loop costs per env step,
//! split into env stepping, inference and updates (evaluation, on its own thread, timed apart,
//! with the time training waited for it).

use std::fmt;
use std::path::Path;

use cinder::config::Config;
use cinder::train::{Summary, TrainOptions, train};

/// What [`train_bench`] measured.
#[derive(Debug, Clone)]
pub struct TrainBenchReport {
    /// The config file benchmarked.
    pub config: String,
    /// The run's summary (time breakdown included).
    pub summary: Summary,
}

impl fmt::Display for TrainBenchReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.summary;
        let t = &s.time;
        let train_s = t.env_s + t.inference_s + t.update_s + t.io_s;
        writeln!(
            f,
            "{} on {}: {} env steps ({}), seed {}",
            s.algo, s.env, s.env_steps, self.config, s.seed
        )?;
        writeln!(f, "  training            {train_s:9.1} s   {:9.0} env steps/s", s.train_sps)?;
        writeln!(f, "    env stepping      {:9.1} s", t.env_s)?;
        writeln!(f, "    inference         {:9.1} s", t.inference_s)?;
        writeln!(f, "    updates           {:9.1} s   ({} updates)", t.update_s, s.updates)?;
        writeln!(f, "    logs              {:9.1} s", t.io_s)?;
        writeln!(f, "  evaluation (apart)  {:9.1} s   (at the start and the end)", t.eval_s)?;
        writeln!(f, "    training waited   {:9.1} s   (on the critical path)", t.eval_wait_s)?;
        writeln!(
            f,
            "  per 1M env steps    {:9.1} s   of training",
            train_s / s.env_steps as f64 * 1e6
        )
    }
}

/// Trains `config_path`'s config (seed and any `overrides` applied) for `steps` env steps in
/// a scratch directory that is removed afterwards; no milestone checkpoints, evaluation only
/// at the start and the end.
pub fn train_bench(
    config_path: &Path,
    steps: u64,
    overrides: &[String],
) -> Result<TrainBenchReport, String> {
    let mut all = vec![
        format!("train.total_steps={steps}"),
        "train.checkpoint_steps=[]".to_string(),
        "eval.every=0".to_string(),
    ];
    all.extend(overrides.iter().cloned());
    let config = Config::load(config_path, &all).map_err(|e| e.to_string())?;
    let dir = std::env::temp_dir().join(format!("cinder-bench-train-{}", std::process::id()));
    let result = train(&config, &TrainOptions::new(&dir), &mut []);
    let _ = std::fs::remove_dir_all(&dir);
    let summary = result.map_err(|e| e.to_string())?;
    Ok(TrainBenchReport { config: config_path.display().to_string(), summary })
}
