//! Playing a checkpoint's evaluation episodes and keeping what each step looked like: the
//! library's [`cinder::record::play`] on the run's built-in env.

use std::path::Path;

use cinder::checkpoint::Checkpoint;
use cinder::policy::Policy;
pub use cinder::record::Played;

/// Plays `episodes` deterministic evaluation episodes of the checkpoint in `dir` (opened as
/// `ckpt`) from `seed`, exactly as `cinder eval --episodes N --seed S` does.
pub fn play(dir: &Path, ckpt: &Checkpoint, episodes: usize, seed: u64) -> Result<Played, String> {
    let config = &ckpt.config;
    let envs = config.env.make_copies(episodes).map_err(|e| e.to_string())?;
    let spec = envs[0].spec().clone();
    let mut policy = Policy::load_for(dir, &spec).map_err(|e| format!("{}: {e}", dir.display()))?;
    cinder::record::play(&mut policy, envs, config.env.resolved_threads(), seed)
        .map_err(|e| e.to_string())
}
