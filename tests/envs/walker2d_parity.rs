//! Walker2d-v4 against Gymnasium 1.1.1 + MuJoCo 3.17.0: the 7 reference traces in
//! `tests/fixtures/` (the shared reference set) and one recorded with non-default constructor
//! arguments by `scripts/reference/make_traces.py`, replayed from their recorded initial state
//! and compared bit for bit.
//!
//! No tolerance is used anywhere: the same MuJoCo build runs the same arithmetic on the same
//! inputs, and the env's own arithmetic follows Gymnasium's expression order, so every f64
//! (observation, reward, info, qpos, qvel) must have exactly Gymnasium's bits.
//!
//! NumPy's random streams are not reproduced, so the reset noise is not replayed: each episode
//! starts from the `init` state the trace recorded (the reset distribution is tested
//! statistically in `walker2d_env.rs`).

use crate::mujoco_suite::{Start, Trace, replay, traces};
use cinder::envs::Walker2dTask;

fn walker2d_traces() -> Vec<Trace> {
    traces("walker2d", "Walker2d-v4", 8)
}

#[test]
fn walker2d_matches_gymnasium_traces_bit_for_bit() {
    let traces = walker2d_traces();
    assert!(traces.iter().any(Trace::is_truncated), "a trace runs to the time limit");
    for trace in &traces {
        replay(&trace.model::<Walker2dTask>(), trace, Start::SimState);
    }
}

#[test]
fn walker2d_set_state_after_reset_matches_gymnasium() {
    let traces = walker2d_traces();
    let set_state = traces.iter().filter(|t| t.starts_with_set_state()).count();
    assert_eq!(set_state, 1, "trace 06 starts with set_state");
    // Every trace starts from a reset state followed by mj_forward, so the Env::set_state path
    // must reproduce all of them, not only the one recorded with set_state.
    for trace in &traces {
        replay(&trace.model::<Walker2dTask>(), trace, Start::EnvSetState);
    }
}
