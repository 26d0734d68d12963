//! Walker2d-v4 stepped through cinder's registry and VecEnv, with the `mujoco` feature: the
//! binary finds libmujoco through the rpath `build.rs` embeds.

use std::process::ExitCode;

use cinder::envs::{EnvError, VecEnv, make_many};

const COPIES: usize = 2;
const STEPS: usize = 500;

/// Steps the copies with smooth deterministic actions; returns the reward sum and the number of
/// finished episodes.
fn run() -> Result<(f64, usize), EnvError> {
    let mut venv = VecEnv::new(make_many("Walker2d-v4", COPIES)?, 1)?;
    venv.reset(0)?;
    let act_dim = venv.spec().act_dim();
    let (mut reward_sum, mut episodes) = (0.0, 0);
    for t in 0..STEPS {
        let actions: Vec<f64> =
            (0..COPIES * act_dim).map(|k| ((t * 7 + k) as f64 * 0.1).sin()).collect();
        let step = venv.step(&actions)?;
        reward_sum += step.rewards.iter().sum::<f64>();
        episodes += step.episodes.len();
    }
    Ok((reward_sum, episodes))
}

fn main() -> ExitCode {
    match run() {
        Ok((reward_sum, episodes)) if reward_sum.is_finite() => {
            println!(
                "Walker2d-v4: {STEPS} steps of {COPIES} copies, reward sum {reward_sum:.2}, \
                 {episodes} episodes ended"
            );
            ExitCode::SUCCESS
        }
        Ok((reward_sum, _)) => {
            eprintln!("cinder_downstream_walker2d: reward sum {reward_sum}");
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("cinder_downstream_walker2d: {e}");
            ExitCode::FAILURE
        }
    }
}
