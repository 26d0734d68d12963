//! Walker2d-v4 against Gymnasium 1.1.1 + MuJoCo 3.17.0: the 7 reference traces in
//! `tests/fixtures/` replayed from their recorded initial state, compared bit for bit.
//!
//! No tolerance is used anywhere: the same MuJoCo build runs the same arithmetic on the same
//! inputs, and the env's own arithmetic follows Gymnasium's expression order, so every f64
//! (observation, reward, info, qpos, qvel) must have exactly Gymnasium's bits.
//!
//! NumPy's random streams are not reproduced, so the reset noise is not replayed: each episode
//! starts from the `init` state the trace recorded (the reset distribution is tested
//! statistically in `walker2d_env.rs`).

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use cinder::envs::{Action, Env, Walker2d, Walker2dModel};
use serde::Deserialize;

#[derive(Deserialize)]
struct Header {
    env: String,
    mujoco: String,
    seed: u64,
    init: Init,
    obs0: Vec<f64>,
    n_steps: usize,
    end: String,
}

#[derive(Deserialize)]
struct Init {
    qpos: Vec<f64>,
    qvel: Vec<f64>,
    qacc_warmstart: Vec<f64>,
    time: f64,
    set_state: bool,
}

#[derive(Deserialize)]
struct TraceStep {
    t: usize,
    action: Vec<f64>,
    obs: Vec<f64>,
    reward: f64,
    terminated: bool,
    truncated: bool,
    info: Info,
    qpos: Vec<f64>,
    qvel: Vec<f64>,
}

#[derive(Deserialize)]
struct Info {
    x_position: f64,
    x_velocity: f64,
}

struct Trace {
    name: String,
    header: Header,
    steps: Vec<TraceStep>,
}

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

fn load_trace(path: &Path) -> Trace {
    let file = File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = BufReader::new(file).lines().map(|line| line.expect("readable trace line"));
    let header: Header = serde_json::from_str(&lines.next().expect("a header line")).unwrap();
    let steps: Vec<TraceStep> =
        lines.map(|line| serde_json::from_str(&line).expect("a step line")).collect();
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    assert_eq!(header.env, "Walker2d-v4", "{name}");
    assert_eq!(header.mujoco, "3.17.0", "{name}");
    assert_eq!(steps.len(), header.n_steps, "{name}: step lines");
    Trace { name, header, steps }
}

fn walker2d_traces() -> Vec<Trace> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(fixtures())
        .expect("tests/fixtures")
        .map(|entry| entry.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy();
            // Walker2d-v5's traces are `walker2d_v5_*`.
            name.starts_with("walker2d_0") && name.ends_with(".jsonl")
        })
        .collect();
    paths.sort();
    assert_eq!(paths.len(), 7, "the 7 Walker2d reference traces");
    paths.iter().map(|p| load_trace(p)).collect()
}

/// Asserts that two f64 slices hold the same bits, naming the first difference.
fn assert_bits(what: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            g.to_bits() == w.to_bits(),
            "{what}[{i}]: got {g:e}, Gymnasium {w:e} (diff {:e})",
            g - w
        );
    }
}

/// How a replay puts the env into the trace's initial state.
#[derive(Clone, Copy, Debug)]
enum Start {
    /// [`Walker2d::set_sim_state`]: qpos, qvel, qacc_warmstart and time as recorded.
    SimState,
    /// [`Env::set_state`] after a reset, the way Gymnasium's own `set_state` is used.
    EnvSetState,
}

fn replay(model: &Walker2dModel, trace: &Trace, start: Start) {
    let name = &trace.name;
    let init = &trace.header.init;
    let mut env = Walker2d::new(model);
    env.reset(Some(trace.header.seed));
    let obs0 = match start {
        Start::SimState => {
            env.set_sim_state(&init.qpos, &init.qvel, &init.qacc_warmstart, init.time).unwrap()
        }
        Start::EnvSetState => {
            // A reset leaves qacc_warmstart at zero and time at 0, the values Gymnasium had.
            assert!(init.qacc_warmstart.iter().all(|&a| a == 0.0) && init.time == 0.0);
            env.set_state(&[init.qpos.as_slice(), &init.qvel].concat()).unwrap()
        }
    };
    assert_bits(&format!("{name} ({start:?}) obs0"), &obs0, &trace.header.obs0);

    for step in &trace.steps {
        let at = format!("{name} ({start:?}) t={}", step.t);
        let out = env.step(Action::Box(&step.action)).unwrap();
        let state = env.state();
        assert_bits(&format!("{at} qpos"), &state[..9], &step.qpos);
        assert_bits(&format!("{at} qvel"), &state[9..], &step.qvel);
        assert_bits(&format!("{at} obs"), &out.obs, &step.obs);
        assert_bits(&format!("{at} reward"), &[out.reward], &[step.reward]);
        assert_eq!(out.terminated, step.terminated, "{at} terminated");
        assert_eq!(out.truncated, step.truncated, "{at} truncated");
        let info = env.info();
        assert_eq!(info.iter().map(|(k, _)| *k).collect::<Vec<_>>(), ["x_position", "x_velocity"]);
        assert_bits(
            &format!("{at} info"),
            &[info[0].1, info[1].1],
            &[step.info.x_position, step.info.x_velocity],
        );
    }
    let last = trace.steps.last().expect("at least one step");
    assert_eq!(last.terminated, trace.header.end == "terminated", "{name} end");
    assert_eq!(last.truncated, trace.header.end == "truncated", "{name} end");
}

#[test]
fn walker2d_matches_gymnasium_traces_bit_for_bit() {
    let model = Walker2dModel::load_default().unwrap();
    let traces = walker2d_traces();
    assert!(traces.iter().any(|t| t.header.end == "truncated"), "a trace runs to the time limit");
    for trace in &traces {
        replay(&model, trace, Start::SimState);
    }
}

#[test]
fn walker2d_set_state_after_reset_matches_gymnasium() {
    let model = Walker2dModel::load_default().unwrap();
    let traces = walker2d_traces();
    let set_state_traces: Vec<&Trace> = traces.iter().filter(|t| t.header.init.set_state).collect();
    assert_eq!(set_state_traces.len(), 1, "trace 06 starts with set_state");
    // Every trace starts from a reset state followed by mj_forward, so the Env::set_state path
    // must reproduce all of them, not only the one recorded with set_state.
    for trace in &traces {
        replay(&model, trace, Start::EnvSetState);
    }
}
