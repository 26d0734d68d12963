//! Replays the Gymnasium 1.1.1 v4 suite traces (`tests/fixtures/REFERENCE_SUITE.md`) on a cinder
//! MuJoCo env, compared bit for bit: every env of the suite is checked by the same replay.
//!
//! No tolerance is used anywhere: the same MuJoCo build runs the same arithmetic on the same
//! inputs, so every f64 (observation, reward, info, qpos, qvel) must have Gymnasium's bits.
//! NumPy's random streams are not reproduced, so each episode starts from the `init` state the
//! trace recorded.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use cinder::envs::Env;
use cinder::envs::mujoco::{MujocoEnv, MujocoModel, MujocoTask};
use serde::Deserialize;

#[derive(Deserialize)]
struct Header {
    env: String,
    mujoco: String,
    seed: u64,
    init: Init,
    obs0: Vec<f64>,
    n_steps: usize,
    /// `"terminated"`, `"truncated"`, or `"capped"` (stopped by the recorder).
    end: String,
}

#[derive(Deserialize)]
struct Init {
    qpos: Vec<f64>,
    qvel: Vec<f64>,
    qacc_warmstart: Vec<f64>,
    time: f64,
}

#[derive(Deserialize)]
struct TraceStep {
    t: usize,
    action: Vec<f64>,
    obs: Vec<f64>,
    reward: f64,
    terminated: bool,
    truncated: bool,
    info: BTreeMap<String, f64>,
    qpos: Vec<f64>,
    qvel: Vec<f64>,
}

/// One recorded episode.
pub struct Trace {
    name: String,
    header: Header,
    steps: Vec<TraceStep>,
}

/// How a replay puts the env into the trace's initial state.
#[derive(Clone, Copy, Debug)]
pub enum Start {
    /// [`MujocoEnv::set_sim_state`]: qpos, qvel, qacc_warmstart and time as recorded.
    SimState,
    /// [`Env::set_state`] after a reset, the way Gymnasium's own `set_state` is used.
    EnvSetState,
}

fn load_trace(path: &Path, env_id: &str) -> Trace {
    let file = File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = BufReader::new(file).lines().map(|line| line.expect("readable trace line"));
    let header: Header = serde_json::from_str(&lines.next().expect("a header line")).unwrap();
    let steps: Vec<TraceStep> =
        lines.map(|line| serde_json::from_str(&line).expect("a step line")).collect();
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    assert_eq!(header.env, env_id, "{name}");
    assert_eq!(header.mujoco, "3.17.0", "{name}");
    assert_eq!(steps.len(), header.n_steps, "{name}: step lines");
    Trace { name, header, steps }
}

/// The traces `tests/fixtures/<prefix>_*.jsonl`, of which there must be `count`, in name order.
pub fn traces(prefix: &str, env_id: &str, count: usize) -> Vec<Trace> {
    let fixtures = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&fixtures)
        .expect("tests/fixtures")
        .map(|entry| entry.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy();
            name.starts_with(&format!("{prefix}_")) && name.ends_with(".jsonl")
        })
        .collect();
    paths.sort();
    assert_eq!(paths.len(), count, "the {env_id} reference traces");
    paths.iter().map(|p| load_trace(p, env_id)).collect()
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

/// Replays `trace` from its initial state, comparing every step with Gymnasium's.
pub fn replay<T: MujocoTask>(model: &MujocoModel<T>, trace: &Trace, start: Start) {
    let name = &trace.name;
    let init = &trace.header.init;
    let mut env = MujocoEnv::new(model);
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

    let nq = init.qpos.len();
    for step in &trace.steps {
        let at = format!("{name} ({start:?}) t={}", step.t);
        let out = env.step(&step.action).unwrap();
        let state = env.state();
        assert_bits(&format!("{at} qpos"), &state[..nq], &step.qpos);
        assert_bits(&format!("{at} qvel"), &state[nq..], &step.qvel);
        assert_bits(&format!("{at} obs"), &out.obs, &step.obs);
        assert_bits(&format!("{at} reward"), &[out.reward], &[step.reward]);
        assert_eq!(out.terminated, step.terminated, "{at} terminated");
        assert_eq!(out.truncated, step.truncated, "{at} truncated");
        let info: BTreeMap<String, f64> =
            env.info().into_iter().map(|(k, v)| (k.to_owned(), v)).collect();
        assert_eq!(info.keys().collect::<Vec<_>>(), step.info.keys().collect::<Vec<_>>(), "{at}");
        for (key, want) in &step.info {
            assert_bits(&format!("{at} info.{key}"), &[info[key]], &[*want]);
        }
    }
    let last = trace.steps.last().expect("at least one step");
    assert_eq!(last.terminated, trace.header.end == "terminated", "{name} end");
    assert_eq!(last.truncated, trace.header.end == "truncated", "{name} end");
}
