//! What running an env in Python costs cinder: a Gymnasium env's own step time (timed inside
//! its worker), the same steps driven by cinder over the worker's pipes (the difference is the
//! bridge's overhead per step), and a VecEnv of the config's copies on 1 and 2 threads.

use std::fmt;
use std::path::Path;
use std::time::{Duration, Instant};

use cinder::config::{Config, EnvBackend};
use cinder::envs::gymnasium::GymnasiumEnv;
use cinder::envs::{Action, ActionSpace, Env, EnvSpec, VecEnv};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// What [`gymnasium_bench`] measured.
#[derive(Debug, Clone)]
pub struct GymnasiumBenchReport {
    env_id: String,
    versions: String,
    steps: u64,
    /// One step in Python alone.
    own: Duration,
    /// One step driven by cinder.
    bridged: Duration,
    /// `(copies, threads, env steps per second)` of VecEnv batches, auto-resets included.
    vec: Vec<(usize, usize, f64)>,
}

impl fmt::Display for GymnasiumBenchReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let us = |d: Duration| d.as_secs_f64() * 1e6;
        writeln!(f, "{} in Python {} ({} steps each)", self.env_id, self.versions, self.steps)?;
        writeln!(f, "  env.step in Python alone     {:8.1} µs", us(self.own))?;
        writeln!(f, "  the same, driven by cinder   {:8.1} µs", us(self.bridged))?;
        let overhead = us(self.bridged) - us(self.own);
        writeln!(f, "  bridge overhead per step     {overhead:8.1} µs")?;
        for &(copies, threads, sps) in &self.vec {
            writeln!(f, "  VecEnv {copies} copies, {threads} thread(s) {sps:10.0} env steps/s")?;
        }
        Ok(())
    }
}

/// Times the env of the config at `config_path` (`backend = "gymnasium"`): `steps` steps of
/// one copy in Python alone and driven by cinder, then VecEnvs of `env.n_envs` copies.
pub fn gymnasium_bench(
    config_path: &Path,
    steps: u64,
    overrides: &[String],
) -> Result<GymnasiumBenchReport, String> {
    let config = Config::load(config_path, overrides).map_err(|e| e.to_string())?;
    if config.env.backend != EnvBackend::Gymnasium {
        return Err(format!("{}: env.backend is not \"gymnasium\"", config_path.display()));
    }
    let source = config.env.gymnasium_source();
    let error = |e: cinder::envs::EnvError| e.to_string();
    let mut env = GymnasiumEnv::new(&source).map_err(error)?;
    let own = env.time_own_steps(steps).map_err(error)? / steps as u32;
    let bridged = time_bridged(&mut env, steps).map_err(error)? / steps as u32;
    let versions = format!("{}, gymnasium {}", env.versions().python, env.versions().gymnasium);
    let mut vec = Vec::new();
    let copies = config.env.n_envs;
    for threads in [1, 2] {
        let envs = GymnasiumEnv::make_many(&source, copies).map_err(error)?;
        let mut venv = VecEnv::new(envs, threads).map_err(error)?;
        venv.reset(0).map_err(error)?;
        let spec = venv.spec().clone();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let batches = (steps as usize).div_ceil(copies).max(1);
        let pool: Vec<Vec<f64>> =
            (0..64).map(|_| (0..copies).flat_map(|_| row(&spec, &mut rng)).collect()).collect();
        let start = Instant::now();
        for i in 0..batches {
            venv.step(&pool[i % pool.len()]).map_err(error)?;
        }
        vec.push((copies, threads, (batches * copies) as f64 / start.elapsed().as_secs_f64()));
    }
    Ok(GymnasiumBenchReport { env_id: source.id, versions, steps, own, bridged, vec })
}

/// Wall time of `steps` steps of random actions, resets not timed.
fn time_bridged(env: &mut GymnasiumEnv, steps: u64) -> Result<Duration, cinder::envs::EnvError> {
    let spec = env.spec().clone();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    env.reset(Some(0))?;
    let mut elapsed = Duration::ZERO;
    for _ in 0..steps {
        let values = row(&spec, &mut rng);
        let starts = match &spec.action_space {
            ActionSpace::Discrete { start, .. } => vec![*start],
            ActionSpace::MultiDiscrete { start, .. } => start.clone(),
            ActionSpace::Box { .. } => Vec::new(),
        };
        let discrete: Vec<i64> = values.iter().zip(&starts).map(|(&v, s)| s + v as i64).collect();
        let action = match &spec.action_space {
            ActionSpace::Box { .. } => Action::Box(&values),
            ActionSpace::Discrete { .. } => Action::Discrete(discrete[0]),
            ActionSpace::MultiDiscrete { .. } => Action::MultiDiscrete(&discrete),
        };
        let start = Instant::now();
        let step = env.step(action)?;
        elapsed += start.elapsed();
        if step.terminated || step.truncated {
            env.reset(None)?;
        }
    }
    Ok(elapsed)
}

/// A random policy action: uniform in a Box, a uniform index per discrete component.
fn row(spec: &EnvSpec, rng: &mut ChaCha8Rng) -> Vec<f64> {
    match &spec.action_space {
        ActionSpace::Box { low, high } => {
            low.iter().zip(high).map(|(&l, &h)| rng.random_range(l..=h)).collect()
        }
        ActionSpace::Discrete { n, .. } => vec![rng.random_range(0..*n) as f64],
        ActionSpace::MultiDiscrete { nvec, .. } => {
            nvec.iter().map(|&n| rng.random_range(0..n) as f64).collect()
        }
    }
}
