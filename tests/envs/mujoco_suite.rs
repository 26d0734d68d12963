//! Replays the Gymnasium 1.1.1 v4 suite traces (`tests/fixtures/REFERENCE_SUITE.md`) on a cinder
//! MuJoCo env, compared bit for bit: every env of the suite is checked by the same replay.
//!
//! No tolerance is used anywhere: the same MuJoCo build runs the same arithmetic on the same
//! inputs, so every f64 (observation, reward, info, qpos, qvel) must have Gymnasium's bits.
//! NumPy's random streams are not reproduced, so each episode starts from the `init` state the
//! trace recorded; the reset distribution is checked statistically instead
//! ([`assert_reset_distribution`]).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use cinder::envs::mujoco::{MujocoEnv, MujocoModel, MujocoTask};
use cinder::envs::{Action, Env};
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
    /// Constructor arguments the episode's env was made with (none: the defaults).
    #[serde(default)]
    kwargs: serde_json::Map<String, serde_json::Value>,
    /// The info `reset` returned (v5 episodes that start from the reset's state).
    #[serde(default, deserialize_with = "flat_info_option")]
    reset_info: Option<BTreeMap<String, f64>>,
}

#[derive(Deserialize)]
struct Init {
    qpos: Vec<f64>,
    qvel: Vec<f64>,
    qacc_warmstart: Vec<f64>,
    time: f64,
    /// The episode started with Gymnasium's `set_state` after its reset.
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
    /// Numbers, or arrays of numbers (Humanoid-v5's tendons), which cinder names `key[i]`.
    #[serde(deserialize_with = "flat_info")]
    info: BTreeMap<String, f64>,
    qpos: Vec<f64>,
    qvel: Vec<f64>,
}

/// [`flat_info`] of a header entry that may be missing.
fn flat_info_option<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<Option<BTreeMap<String, f64>>, D::Error> {
    flat_info(d).map(Some)
}

/// A step's info with each array entry under its own key, `key[i]`.
fn flat_info<'de, D: serde::Deserializer<'de>>(d: D) -> Result<BTreeMap<String, f64>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Value {
        Number(f64),
        Array(Vec<f64>),
    }
    let mut flat = BTreeMap::new();
    for (key, value) in BTreeMap::<String, Value>::deserialize(d)? {
        match value {
            Value::Number(v) => {
                flat.insert(key, v);
            }
            Value::Array(values) => {
                flat.extend(
                    values.into_iter().enumerate().map(|(i, v)| (format!("{key}[{i}]"), v)),
                );
            }
        }
    }
    Ok(flat)
}

/// One recorded episode.
pub struct Trace {
    name: String,
    header: Header,
    steps: Vec<TraceStep>,
}

impl Trace {
    /// The episode ran to the time limit.
    pub fn is_truncated(&self) -> bool {
        self.header.end == "truncated"
    }

    /// The episode started with Gymnasium's `set_state` after its reset.
    pub fn starts_with_set_state(&self) -> bool {
        self.header.init.set_state
    }

    /// The model of the env the episode was recorded on: `T` with the trace's constructor
    /// arguments.
    pub fn model<T: MujocoTask>(&self) -> MujocoModel<T> {
        let json = serde_json::Value::Object(self.header.kwargs.clone());
        let kwargs = match toml::Value::try_from(json).expect("TOML-able kwargs") {
            toml::Value::Table(table) => table,
            other => panic!("{}: kwargs {other}", self.name),
        };
        let task = T::from_kwargs(&kwargs).unwrap_or_else(|e| panic!("{}: {e}", self.name));
        MujocoModel::for_task(task).expect("run scripts/setup_mujoco.sh")
    }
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
            // `hopper_00_...` is Hopper-v4's, `hopper_v5_00_...` Hopper-v5's.
            let name = p.file_name().unwrap().to_string_lossy();
            let numbered = name
                .strip_prefix(&format!("{prefix}_"))
                .is_some_and(|rest| rest.starts_with(|c: char| c.is_ascii_digit()));
            numbered && name.ends_with(".jsonl")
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

/// Asserts that an env's info has Gymnasium's keys and bits.
fn assert_info(at: &str, got: &[(&'static str, f64)], want: &BTreeMap<String, f64>) {
    let got: BTreeMap<String, f64> = got.iter().map(|&(k, v)| (k.to_owned(), v)).collect();
    assert_eq!(got.keys().collect::<Vec<_>>(), want.keys().collect::<Vec<_>>(), "{at} info");
    for (key, want) in want {
        assert_bits(&format!("{at} info.{key}"), &[got[key]], &[*want]);
    }
}

/// Replays `trace` from its initial state, comparing every step with Gymnasium's (and, where
/// the trace has it, the reset's info).
pub fn replay<T: MujocoTask>(model: &MujocoModel<T>, trace: &Trace, start: Start) {
    let name = &trace.name;
    let init = &trace.header.init;
    let mut env = MujocoEnv::new(model);
    env.reset(Some(trace.header.seed)).unwrap();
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
    assert_eq!(env.spec().obs_dim, obs0.len(), "{name}: the spec's obs_dim");
    let v5 = trace.header.env.ends_with("-v5");
    match &trace.header.reset_info {
        Some(want) => assert_info(&format!("{name} ({start:?}) reset"), &env.info(), want),
        None => assert!(!v5 || init.set_state, "{name}: a v5 trace from its reset has reset_info"),
    }

    let nq = init.qpos.len();
    for step in &trace.steps {
        let at = format!("{name} ({start:?}) t={}", step.t);
        let out = env.step(Action::Box(&step.action)).unwrap();
        let state = env.state();
        assert_bits(&format!("{at} qpos"), &state[..nq], &step.qpos);
        assert_bits(&format!("{at} qvel"), &state[nq..], &step.qvel);
        assert_bits(&format!("{at} obs"), &out.obs, &step.obs);
        assert_bits(&format!("{at} reward"), &[out.reward], &[step.reward]);
        assert_eq!(out.terminated, step.terminated, "{at} terminated");
        assert_eq!(out.truncated, step.truncated, "{at} truncated");
        assert_info(&at, &env.info(), &step.info);
    }
    let last = trace.steps.last().expect("at least one step");
    assert_eq!(last.terminated, trace.header.end == "terminated", "{name} end");
    assert_eq!(last.truncated, trace.header.end == "truncated", "{name} end");
}

/// The distribution of one coordinate of a reset state around its initial value.
#[derive(Clone, Copy, Debug)]
pub enum Noise {
    /// `U(-s, s)`.
    Uniform(f64),
    /// `N(0, σ²)`.
    Normal(f64),
    /// One coordinate of a point uniform in the open disc of radius `r` (Reacher's goal).
    Disc(f64),
    /// None: always exactly the initial value.
    Exact,
}

/// `Uniform(s)` for each of `n` coordinates.
pub fn uniform(n: usize, s: f64) -> Vec<Noise> {
    vec![Noise::Uniform(s); n]
}

/// `Normal(σ)` for each of `n` coordinates.
pub fn normal(n: usize, sigma: f64) -> Vec<Noise> {
    vec![Noise::Normal(sigma); n]
}

/// Share of N(0, 1) outside ±2 (`erfc(√2)`).
const NORMAL_BEYOND_2_SIGMA: f64 = 0.04550026389635842;

/// Tolerance of every estimate, in standard errors: a correct distribution fails with
/// probability ~1e-6 per check, a wrong one (another scale or kind) is far outside.
const STANDARD_ERRORS: f64 = 5.0;

impl Noise {
    /// `(E[u²], Var[u²])` of the distribution: the second moment and its sampling spread.
    fn second_moment(self) -> (f64, f64) {
        match self {
            Noise::Uniform(s) => (s * s / 3.0, 4.0 * s.powi(4) / 45.0),
            Noise::Normal(sigma) => (sigma * sigma, 2.0 * sigma.powi(4)),
            // x = ρ cos θ with ρ² ~ U(0, r²): E[x²] = r²/4, E[x⁴] = r⁴/8.
            Noise::Disc(r) => (r * r / 4.0, r.powi(4) / 16.0),
            Noise::Exact => (0.0, 0.0),
        }
    }

    /// Checks one coordinate's deviations `u` from its initial value.
    pub fn check(self, what: &str, u: &[f64]) {
        let n = u.len() as f64;
        if let Noise::Exact = self {
            assert!(u.iter().all(|&u| u == 0.0), "{what}: not exactly the initial value");
            return;
        }
        let (m2, var_m2) = self.second_moment();
        let mean = u.iter().sum::<f64>() / n;
        let second = u.iter().map(|u| u * u).sum::<f64>() / n;
        let mean_tol = STANDARD_ERRORS * (m2 / n).sqrt();
        assert!(mean.abs() < mean_tol, "{what}: mean {mean:e}, expected 0 ± {mean_tol:e}");
        let m2_tol = STANDARD_ERRORS * (var_m2 / n).sqrt();
        assert!(
            (second - m2).abs() < m2_tol,
            "{what}: E[u²] = {second:e}, expected {m2:e} ± {m2_tol:e}"
        );
        // Adding the noise to the initial value and subtracting it again rounds a little.
        let eps = 1e-12;
        match self {
            Noise::Uniform(s) | Noise::Disc(s) => {
                let max = u.iter().fold(0.0f64, |max, u| max.max(u.abs()));
                assert!(max < s + eps, "{what}: |u| up to {max:e}, beyond {s:e}");
                if let Noise::Uniform(_) = self {
                    // A fraction 1 % from each edge is empty with probability 0.99ⁿ.
                    let (lo, hi) = u.iter().fold((s, -s), |(lo, hi), &u| (lo.min(u), hi.max(u)));
                    assert!(lo < -0.99 * s && hi > 0.99 * s, "{what}: range [{lo:e}, {hi:e}]");
                }
            }
            Noise::Normal(sigma) => {
                let p = NORMAL_BEYOND_2_SIGMA;
                let beyond = u.iter().filter(|u| u.abs() > 2.0 * sigma).count() as f64 / n;
                let tol = STANDARD_ERRORS * (p * (1.0 - p) / n).sqrt();
                assert!(
                    (beyond - p).abs() < tol,
                    "{what}: {beyond} beyond 2σ, expected {p} ± {tol}"
                );
            }
            Noise::Exact => unreachable!(),
        }
    }
}

/// Resets `env` from `n` seeds and checks that each coordinate of the state (`qpos ++ qvel`)
/// minus `init` follows its `noise`, and that neighbouring noisy coordinates are uncorrelated.
pub fn assert_reset_distribution(env: &mut dyn Env, init: &[f64], noise: &[Noise], n: usize) {
    let id = env.spec().id.clone();
    assert_eq!(init.len(), noise.len(), "{id}: one noise per state coordinate");
    let deviations: Vec<Vec<f64>> = (0..n as u64)
        .map(|seed| {
            env.reset(Some(1000 + seed)).unwrap();
            let state = env.state();
            assert_eq!(state.len(), init.len(), "{id}: state length");
            state.iter().zip(init).map(|(s, i)| s - i).collect()
        })
        .collect();
    let column = |k: usize| -> Vec<f64> { deviations.iter().map(|d| d[k]).collect() };
    for (k, kind) in noise.iter().enumerate() {
        kind.check(&format!("{id} reset, state[{k}] ({kind:?})"), &column(k));
    }
    for k in 1..noise.len() {
        let (a, b) = (noise[k - 1].second_moment().0, noise[k].second_moment().0);
        if a == 0.0 || b == 0.0 {
            continue;
        }
        let (x, y) = (column(k - 1), column(k));
        let corr = x.iter().zip(&y).map(|(x, y)| x * y).sum::<f64>() / n as f64 / (a * b).sqrt();
        let tol = STANDARD_ERRORS / (n as f64).sqrt();
        assert!(corr.abs() < tol, "{id} reset: state[{}], state[{k}] correlate ({corr})", k - 1);
    }
}
