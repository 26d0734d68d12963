//! Any env Gymnasium can make, run in Python: each copy is a worker process (the interpreter a
//! config names, running `gymnasium_worker.py`) that cinder drives over pipes with a small
//! binary protocol, as Stable-Baselines3's `SubprocVecEnv` drives its copies.
//!
//! Processes, not an interpreter embedded in cinder: Python runs one thread at a time per
//! interpreter, so copies stepped in parallel (`env.threads`) need processes anyway, and the
//! build needs no Python. A request is one write and one read of a pipe (numbers as raw
//! little-endian bytes, no pickling); docs/benchmarks.md measures what it adds to a step.
//!
//! Failure is an error, never a hang: a Python exception comes back as its type, message and
//! innermost frame; a worker that dies is seen when its pipe closes; one that takes longer than
//! the timeout to answer is killed by its watchdog. Resuming a run needs [`Env::snapshot`],
//! which pickles the whole env (wrappers and random stream included): envs holding objects
//! pickle cannot copy (Box2D's world, a simulator handle) refuse it, and their runs cannot be
//! resumed.

use std::cell::RefCell;
use std::io::{BufReader, Read, Write};
use std::path::PathBuf;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use serde::Deserialize;

use super::{Action, ActionSpace, Env, EnvError, EnvKwargs, EnvSpec, Step};

/// The least time `gymnasium.make` is given, whatever the timeout of other requests.
const MAKE_TIMEOUT: Duration = Duration::from_secs(120);

/// The worker's source: run with `python -c`, so nothing is written to disk.
const WORKER_SOURCE: &str = include_str!("gymnasium_worker.py");

/// A Gymnasium env to run: which interpreter, which id, which constructor arguments.
#[derive(Debug, Clone, PartialEq)]
pub struct GymnasiumSource {
    /// The Python interpreter, with gymnasium (and the env's own packages) installed.
    pub python: PathBuf,
    /// Any id `gymnasium.make` takes, `module:Env-v0` included.
    pub id: String,
    /// Keyword arguments of `gymnasium.make` (the env's, and make's own such as
    /// `max_episode_steps`).
    pub kwargs: EnvKwargs,
    /// The longest a worker may take to answer one request (making the env gets at least
    /// 2 minutes).
    pub timeout: Duration,
}

/// An RGB frame of the env's `render()`, row-major, 3 bytes a pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct PythonFrame {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// `height × width × 3` bytes.
    pub rgb: Vec<u8>,
}

/// One copy of a Gymnasium env, stepped in its own Python worker process.
pub struct GymnasiumEnv {
    spec: EnvSpec,
    /// Behind a cell: [`Env::state`] and [`Env::snapshot`] take `&self` but ask the worker.
    worker: RefCell<Worker>,
    render_fps: Option<f64>,
    versions: Versions,
    /// The step request sent ahead by [`Env::send_step`], whose reply `step` collects.
    sent: Option<Vec<u8>>,
}

/// What the worker says about the env once it has made it.
#[derive(Deserialize)]
struct Description {
    observation: SpaceDescription,
    action: SpaceDescription,
    max_episode_steps: Option<usize>,
    render_fps: Option<f64>,
    versions: Versions,
}

/// The versions of Python and Gymnasium a worker runs.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Versions {
    /// e.g. `"3.11.7"`.
    pub python: String,
    /// e.g. `"1.1.1"`.
    pub gymnasium: String,
}

/// A Gymnasium space, as the worker describes it. Box bounds come as Python's `repr` of each
/// float, which Rust parses exactly (JSON has no infinities).
#[derive(Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum SpaceDescription {
    Box { shape: Vec<usize>, low: Vec<String>, high: Vec<String> },
    Discrete { n: usize, start: i64 },
    MultiDiscrete { nvec: Vec<usize>, start: Vec<i64> },
    Other { repr: String },
}

impl GymnasiumEnv {
    /// Starts `n` workers (in parallel: each makes its env while the others do) and returns
    /// the copies.
    pub fn make_many(source: &GymnasiumSource, n: usize) -> Result<Vec<Box<dyn Env>>, EnvError> {
        let envs = Self::start(source, n, false)?;
        Ok(envs.into_iter().map(|env| Box::new(env) as Box<dyn Env>).collect())
    }

    /// One copy.
    pub fn new(source: &GymnasiumSource) -> Result<GymnasiumEnv, EnvError> {
        Ok(Self::start(source, 1, false)?.remove(0))
    }

    /// One copy made with `render_mode = "rgb_array"`, whose [`GymnasiumEnv::frame`] draws it.
    pub fn for_frames(source: &GymnasiumSource) -> Result<GymnasiumEnv, EnvError> {
        Ok(Self::start(source, 1, true)?.remove(0))
    }

    fn start(
        source: &GymnasiumSource,
        n: usize,
        render: bool,
    ) -> Result<Vec<GymnasiumEnv>, EnvError> {
        let mut workers = (0..n).map(|_| Worker::spawn(source)).collect::<Result<Vec<_>, _>>()?;
        let request = serde_json::json!({
            "id": source.id,
            "kwargs": kwargs_json(&source.kwargs),
            "render": render,
        })
        .to_string();
        // Imports can be slow on a busy machine: making the env gets at least MAKE_TIMEOUT.
        for worker in &mut workers {
            worker.send(b'I', request.as_bytes(), "gymnasium.make", MAKE_TIMEOUT)?;
        }
        let mut envs = Vec::with_capacity(n);
        for mut worker in workers {
            let what = "gymnasium.make";
            let reply = worker.receive(what)?.map_err(|raised| worker.raised(&raised, what))?;
            let description: Description = serde_json::from_slice(&reply).map_err(|e| {
                worker.fail(format!("its description of the env is not readable ({e})"))
            })?;
            let spec = spec_of(&source.id, &description)?;
            let Description { render_fps, versions, .. } = description;
            let worker = RefCell::new(worker);
            envs.push(GymnasiumEnv { spec, worker, render_fps, versions, sent: None });
        }
        Ok(envs)
    }

    /// The env's `render_fps` (its metadata), if it says.
    pub fn render_fps(&self) -> Option<f64> {
        self.render_fps
    }

    /// The Python and Gymnasium versions the worker runs.
    pub fn versions(&self) -> &Versions {
        &self.versions
    }

    /// What `steps` steps of the env cost in Python alone, timed inside the worker: actions of
    /// `action_space.sample()` drawn beforehand, resets not timed. The env is reset (seed 0)
    /// first and left where the steps end.
    pub fn time_own_steps(&mut self, steps: u64) -> Result<Duration, EnvError> {
        let reply = self.worker.get_mut().call(b'B', &steps.to_le_bytes(), "timed steps")?;
        let seconds = reply.get(..8).map(|b| f64::from_le_bytes(b.try_into().unwrap()));
        seconds.map(Duration::from_secs_f64).ok_or_else(|| EnvError::Python {
            env_id: self.spec.id.clone(),
            detail: format!("the timed steps' reply has {} bytes", reply.len()),
        })
    }

    /// The env's `render()` of its current state (a copy made by
    /// [`GymnasiumEnv::for_frames`]).
    pub fn frame(&mut self) -> Result<PythonFrame, EnvError> {
        let reply = self.worker.get_mut().call(b'F', &[], "render")?;
        let bad = || EnvError::Python {
            env_id: self.spec.id.clone(),
            detail: format!("render() sent {} bytes, not a frame", reply.len()),
        };
        let (size, rgb) = reply.split_at_checked(8).ok_or_else(bad)?;
        let height = u32::from_le_bytes(size[..4].try_into().unwrap()) as usize;
        let width = u32::from_le_bytes(size[4..].try_into().unwrap()) as usize;
        if rgb.len() != width * height * 3 {
            return Err(bad());
        }
        Ok(PythonFrame { width, height, rgb: rgb.to_vec() })
    }
}

impl Env for GymnasiumEnv {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, EnvError> {
        self.check_nothing_sent("reset")?;
        let mut request = [0u8; 9];
        if let Some(seed) = seed {
            request[0] = 1;
            request[1..].copy_from_slice(&seed.to_le_bytes());
        }
        Ok(floats(&self.worker.get_mut().call(b'R', &request, "reset")?))
    }

    fn send_step(&mut self, action: Action<'_>) -> Result<(), EnvError> {
        self.check_nothing_sent("send_step")?;
        let request = self.step_request(action)?;
        self.worker.get_mut().send(b'S', &request, "step", Duration::ZERO)?;
        self.sent = Some(request);
        Ok(())
    }

    fn step(&mut self, action: Action<'_>) -> Result<Step, EnvError> {
        let request = self.step_request(action)?;
        let worker = self.worker.get_mut();
        match self.sent.take() {
            None => worker.send(b'S', &request, "step", Duration::ZERO)?,
            Some(sent) if sent == request => {}
            Some(_) => {
                return Err(worker.fail(
                    "step was called with another action than the one send_step sent ahead".into(),
                ));
            }
        }
        let reply = worker.receive("step")?.map_err(|raised| worker.raised(&raised, "step"))?;
        let Some((head, obs)) = reply.split_at_checked(10) else {
            return Err(worker.fail(format!("its step reply has {} bytes", reply.len())));
        };
        Ok(Step {
            obs: floats(obs),
            reward: f64::from_le_bytes(head[..8].try_into().unwrap()),
            terminated: head[8] != 0,
            truncated: head[9] != 0,
        })
    }

    /// What Gymnasium's own envs hold as their physical state: MuJoCo's `qpos ++ qvel`, a
    /// classic-control env's `state`; empty for an env that has neither, or when the worker
    /// fails (which the next step reports).
    fn state(&self) -> Vec<f64> {
        match self.worker.borrow_mut().call(b'T', &[], "state") {
            Ok(reply) => floats(&reply),
            Err(e) => {
                tracing::warn!("{e}");
                Vec::new()
            }
        }
    }

    fn set_state(&mut self, _state: &[f64]) -> Result<Vec<f64>, EnvError> {
        Err(EnvError::BadState(format!(
            "{}: a Gymnasium env run in Python cannot be set to a state",
            self.spec.id
        )))
    }

    /// The whole env pickled (its wrappers, time limit and random stream included), as hex.
    fn snapshot(&self) -> Result<serde_json::Value, EnvError> {
        let mut worker = self.worker.borrow_mut();
        worker.send(b'P', &[], "pickle.dumps", Duration::ZERO)?;
        match worker.receive("pickle.dumps")? {
            Ok(pickled) => Ok(serde_json::json!({ "pickle": hex(&pickled) })),
            // The env holds what pickle cannot copy: the reason goes with the refusal.
            Err(raised) => {
                Err(EnvError::NoSnapshot(format!("{} (pickle: {raised})", self.spec.id)))
            }
        }
    }

    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), EnvError> {
        let bad =
            || EnvError::BadSnapshot(format!("{}: not a pickled Gymnasium env", self.spec.id));
        let pickled = snapshot.get("pickle").and_then(|v| v.as_str()).ok_or_else(bad)?;
        let bytes = unhex(pickled).ok_or_else(bad)?;
        self.worker.get_mut().call(b'L', &bytes, "pickle.loads").map(drop)
    }
}

impl GymnasiumEnv {
    /// The step request of `action`: its values as raw bytes.
    fn step_request(&self, action: Action<'_>) -> Result<Vec<u8>, EnvError> {
        self.spec.check_action(action)?;
        Ok(match action {
            Action::Box(values) => values.iter().flat_map(|v| v.to_le_bytes()).collect(),
            Action::Discrete(a) => a.to_le_bytes().to_vec(),
            Action::MultiDiscrete(values) => values.iter().flat_map(|v| v.to_le_bytes()).collect(),
        })
    }

    /// Refuses a request while a step sent ahead is not collected.
    fn check_nothing_sent(&mut self, what: &str) -> Result<(), EnvError> {
        match self.sent {
            None => Ok(()),
            Some(_) => Err(self.worker.get_mut().fail(format!(
                "{what} was called while a step sent ahead (send_step) was not collected"
            ))),
        }
    }
}

/// The spec of the env a worker described, or why cinder cannot drive it.
fn spec_of(id: &str, description: &Description) -> Result<EnvSpec, EnvError> {
    let unsupported = |what: &str, repr: &str, takes: &str| {
        EnvError::Setup(format!("{id}: its {what} space {repr} is not supported ({takes})"))
    };
    let obs_dim = match &description.observation {
        SpaceDescription::Box { shape, .. } => shape.iter().product(),
        other => {
            return Err(unsupported(
                "observation",
                &other.repr(),
                "cinder takes Box observations; wrap the env, e.g. in \
                 gymnasium.wrappers.FlattenObservation",
            ));
        }
    };
    let action_space = match &description.action {
        SpaceDescription::Box { low, high, .. } => {
            let parse = |values: &[String]| -> Result<Vec<f64>, EnvError> {
                values
                    .iter()
                    .map(|v| {
                        v.parse().map_err(|_| {
                            EnvError::Setup(format!("{id}: action bound {v:?} is not a number"))
                        })
                    })
                    .collect()
            };
            ActionSpace::Box { low: parse(low)?, high: parse(high)? }
        }
        SpaceDescription::Discrete { n, start } => ActionSpace::Discrete { n: *n, start: *start },
        SpaceDescription::MultiDiscrete { nvec, start } => {
            ActionSpace::MultiDiscrete { nvec: nvec.clone(), start: start.clone() }
        }
        SpaceDescription::Other { repr } => {
            return Err(unsupported(
                "action",
                repr,
                "cinder takes Box, Discrete and MultiDiscrete actions",
            ));
        }
    };
    let max_episode_steps = description.max_episode_steps.ok_or_else(|| {
        EnvError::Setup(format!(
            "{id} has no time limit (its spec's max_episode_steps is None): give it one with \
             [env.kwargs] max_episode_steps = N"
        ))
    })?;
    let spec = EnvSpec { id: id.into(), obs_dim, action_space, max_episode_steps };
    spec.validate()?;
    Ok(spec)
}

impl SpaceDescription {
    fn repr(&self) -> String {
        match self {
            SpaceDescription::Box { shape, .. } => format!("Box{shape:?}"),
            SpaceDescription::Discrete { n, .. } => format!("Discrete({n})"),
            SpaceDescription::MultiDiscrete { nvec, .. } => format!("MultiDiscrete({nvec:?})"),
            SpaceDescription::Other { repr } => repr.clone(),
        }
    }
}

/// A worker process, its pipes and its watchdog.
struct Worker {
    env_id: String,
    pid: u32,
    child: Arc<Mutex<Child>>,
    /// `None` once closed (on drop).
    requests: Option<ChildStdin>,
    replies: BufReader<ChildStdout>,
    watchdog: Watchdog,
    timeout: Duration,
    /// The time the request in flight was given.
    armed_for: Duration,
    /// Why the worker cannot be used any more (it died, was stopped or broke the protocol).
    dead: Option<String>,
}

impl Worker {
    fn spawn(source: &GymnasiumSource) -> Result<Worker, EnvError> {
        let mut child = Command::new(&source.python)
            .arg("-c")
            .arg(WORKER_SOURCE)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| {
                EnvError::Setup(format!(
                    "{}: cannot start the Python interpreter {:?} ({e}); env.python names it",
                    source.id,
                    source.python.display().to_string()
                ))
            })?;
        let pid = child.id();
        let requests = child.stdin.take().expect("piped");
        let replies = BufReader::new(child.stdout.take().expect("piped"));
        let child = Arc::new(Mutex::new(child));
        Ok(Worker {
            env_id: source.id.clone(),
            pid,
            watchdog: Watchdog::start(Arc::clone(&child), source.timeout),
            child,
            requests: Some(requests),
            replies,
            timeout: source.timeout,
            armed_for: source.timeout,
            dead: None,
        })
    }

    /// One request and its reply's payload.
    fn call(&mut self, op: u8, payload: &[u8], what: &str) -> Result<Vec<u8>, EnvError> {
        self.send(op, payload, what, Duration::ZERO)?;
        self.receive(what)?.map_err(|raised| self.raised(&raised, what))
    }

    fn raised(&self, message: &str, what: &str) -> EnvError {
        self.error(format!("the Python env raised {message}, in {what}"))
    }

    /// Sends a request and arms the watchdog for its reply, due within the worker's timeout or
    /// `at_least`, whichever is longer.
    fn send(
        &mut self,
        op: u8,
        payload: &[u8],
        what: &str,
        at_least: Duration,
    ) -> Result<(), EnvError> {
        if let Some(why) = &self.dead {
            return Err(self.error(why.clone()));
        }
        let mut frame = Vec::with_capacity(5 + payload.len());
        frame.push(op);
        frame.extend((payload.len() as u32).to_le_bytes());
        frame.extend(payload);
        let stdin = self.requests.as_mut().expect("open while the worker is used");
        self.armed_for = self.timeout.max(at_least);
        self.watchdog.arm(self.armed_for);
        if stdin.write_all(&frame).and_then(|()| stdin.flush()).is_err() {
            return Err(self.lost(what));
        }
        Ok(())
    }

    /// The reply to the request sent last: its payload, or the exception the env raised
    /// (inside); an error if the worker is gone.
    fn receive(&mut self, what: &str) -> Result<Result<Vec<u8>, String>, EnvError> {
        let mut header = [0u8; 5];
        let read = self.replies.read_exact(&mut header).and_then(|()| {
            let mut body = vec![0; u32::from_le_bytes(header[1..].try_into().unwrap()) as usize];
            self.replies.read_exact(&mut body).map(|()| body)
        });
        self.watchdog.disarm();
        match (read, header[0]) {
            (Ok(body), b'K') => Ok(Ok(body)),
            (Ok(body), b'E') => Ok(Err(String::from_utf8_lossy(&body).into_owned())),
            (Ok(_), status) => Err(self.fail(format!("unknown reply status {status:#04x}"))),
            (Err(_), _) => Err(self.lost(what)),
        }
    }

    /// The worker is gone: killed by its watchdog, or dead on its own.
    fn lost(&mut self, what: &str) -> EnvError {
        let why = if self.watchdog.fired() {
            format!(
                "it gave no answer to {what} within {:?} and was stopped (env.python_timeout \
                 sets the limit)",
                self.armed_for
            )
        } else {
            format!("it exited ({}) during {what}; its stderr is above", self.exit_status())
        };
        self.fail(why)
    }

    /// Marks the worker unusable, for `why`.
    fn fail(&mut self, why: String) -> EnvError {
        self.dead = Some(why.clone());
        self.error(why)
    }

    fn error(&self, detail: String) -> EnvError {
        EnvError::Python {
            env_id: self.env_id.clone(),
            detail: format!("Python worker (pid {}): {detail}", self.pid),
        }
    }

    /// The exit status, once the process has ended (it closed its pipe, so it is ending).
    fn exit_status(&self) -> String {
        match wait_for_exit(&mut self.child.lock().unwrap_or_else(PoisonError::into_inner)) {
            Ok(Some(status)) => status.to_string(),
            Ok(None) => "still running, its output closed".into(),
            Err(e) => format!("status unknown: {e}"),
        }
    }
}

/// The child's exit status if it ends within 2 s; `None` if it is still running then.
fn wait_for_exit(child: &mut Child) -> std::io::Result<Option<std::process::ExitStatus>> {
    let start = Instant::now();
    loop {
        match child.try_wait()? {
            Some(status) => return Ok(Some(status)),
            None if start.elapsed() >= Duration::from_secs(2) => return Ok(None),
            None => std::thread::sleep(Duration::from_millis(2)),
        }
    }
}

impl Drop for Worker {
    /// Closes the worker's stdin, which ends it; one that does not end within 2 s is killed.
    fn drop(&mut self) {
        self.watchdog.stop();
        drop(self.requests.take());
        let mut child = self.child.lock().unwrap_or_else(PoisonError::into_inner);
        if matches!(wait_for_exit(&mut child), Ok(None)) {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// Kills a worker whose request goes unanswered for its timeout. The stepping thread arms it
/// with an atomic (no lock, no wake-up per step); the watchdog thread looks a few times a
/// second and counts the ticks one request stays armed. Counting its own ticks, not wall time,
/// leaves a cinder stopped by SIGSTOP (Ctrl-Z) its workers when it continues.
struct Watchdog {
    /// The request in flight (each gets the next number), 0 for none.
    armed: Arc<AtomicU64>,
    /// Ticks the request in flight may take.
    limit: Arc<AtomicU64>,
    fired: Arc<AtomicBool>,
    stopped: Arc<AtomicBool>,
    tick: Duration,
    requests: u64,
}

impl Watchdog {
    fn start(child: Arc<Mutex<Child>>, timeout: Duration) -> Watchdog {
        let tick = (timeout / 20).clamp(Duration::from_millis(5), Duration::from_millis(250));
        let armed = Arc::new(AtomicU64::new(0));
        let limit = Arc::new(AtomicU64::new(u64::MAX));
        let fired = Arc::new(AtomicBool::new(false));
        let stopped = Arc::new(AtomicBool::new(false));
        let (a, l, f, s) =
            (Arc::clone(&armed), Arc::clone(&limit), Arc::clone(&fired), Arc::clone(&stopped));
        std::thread::spawn(move || {
            let (mut seen, mut ticks) = (0, 0);
            while !s.load(Ordering::Relaxed) {
                std::thread::sleep(tick);
                let request = a.load(Ordering::Acquire);
                (seen, ticks) =
                    if request != 0 && request == seen { (seen, ticks + 1) } else { (request, 1) };
                if request != 0 && ticks > l.load(Ordering::Acquire) {
                    f.store(true, Ordering::Release);
                    let _ = child.lock().unwrap_or_else(PoisonError::into_inner).kill();
                    return;
                }
            }
        });
        Watchdog { armed, limit, fired, stopped, tick, requests: 0 }
    }

    fn arm(&mut self, timeout: Duration) {
        self.requests += 1;
        let ticks = timeout.as_secs_f64() / self.tick.as_secs_f64();
        self.limit.store(ticks.ceil().min(u64::MAX as f64) as u64, Ordering::Release);
        self.armed.store(self.requests, Ordering::Release);
    }

    fn disarm(&self) {
        self.armed.store(0, Ordering::Release);
    }

    fn fired(&self) -> bool {
        self.fired.load(Ordering::Acquire)
    }

    fn stop(&self) {
        self.stopped.store(true, Ordering::Relaxed);
    }
}

/// TOML values as JSON for `gymnasium.make`'s keyword arguments: floats JSON cannot hold
/// (infinities, NaN) as `{"__float__": "inf"}`, which the worker turns back into floats;
/// dates as strings.
fn kwargs_json(kwargs: &EnvKwargs) -> serde_json::Value {
    fn value(v: &toml::Value) -> serde_json::Value {
        use serde_json::Value as J;
        match v {
            toml::Value::String(s) => J::String(s.clone()),
            toml::Value::Integer(i) => J::from(*i),
            toml::Value::Float(x) if x.is_finite() => J::from(*x),
            toml::Value::Float(x) => serde_json::json!({ "__float__": x.to_string() }),
            toml::Value::Boolean(b) => J::Bool(*b),
            toml::Value::Datetime(d) => J::String(d.to_string()),
            toml::Value::Array(items) => J::Array(items.iter().map(value).collect()),
            toml::Value::Table(table) => {
                J::Object(table.iter().map(|(k, v)| (k.clone(), value(v))).collect())
            }
        }
    }
    value(&toml::Value::Table(kwargs.clone()))
}

fn floats(bytes: &[u8]) -> Vec<f64> {
    bytes.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap())).collect()
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn unhex(text: &str) -> Option<Vec<u8>> {
    if !text.len().is_multiple_of(2) {
        return None;
    }
    (0..text.len()).step_by(2).map(|i| u8::from_str_radix(text.get(i..i + 2)?, 16).ok()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_round_trips_and_refuses_what_is_not_hex() {
        let bytes: Vec<u8> = (0..=255).collect();
        assert_eq!(unhex(&hex(&bytes)), Some(bytes));
        assert_eq!(unhex("abc"), None);
        assert_eq!(unhex("zz"), None);
    }

    #[test]
    fn kwargs_keep_infinities_and_nesting() {
        let kwargs: EnvKwargs =
            toml::from_str("a = inf\nb = -inf\nc = 1.5\nd = [1, 2]\n[e]\nf = true").unwrap();
        assert_eq!(
            kwargs_json(&kwargs),
            serde_json::json!({
                "a": {"__float__": "inf"}, "b": {"__float__": "-inf"}, "c": 1.5,
                "d": [1, 2], "e": {"f": true}
            })
        );
    }

    fn description(observation: SpaceDescription, action: SpaceDescription) -> Description {
        Description {
            observation,
            action,
            max_episode_steps: Some(100),
            render_fps: None,
            versions: Versions { python: "3".into(), gymnasium: "1".into() },
        }
    }

    fn unit_box(n: usize) -> SpaceDescription {
        SpaceDescription::Box {
            shape: vec![n],
            low: vec!["-1.0".into(); n],
            high: vec!["1.0".into(); n],
        }
    }

    #[test]
    fn spaces_map_to_cinders_and_others_are_refused_by_name() {
        let spec = spec_of("X-v0", &description(unit_box(3), unit_box(2))).unwrap();
        assert_eq!((spec.obs_dim, spec.act_dim(), spec.max_episode_steps), (3, 2, 100));
        let discrete = SpaceDescription::Discrete { n: 4, start: -1 };
        let spec = spec_of("X-v0", &description(unit_box(8), discrete)).unwrap();
        assert_eq!(spec.action_space, ActionSpace::Discrete { n: 4, start: -1 });

        let dict = || SpaceDescription::Other { repr: "Dict('a': Discrete(2))".into() };
        let e = spec_of("X-v0", &description(dict(), unit_box(1))).err().unwrap();
        assert!(e.to_string().starts_with("X-v0: its observation space Dict('a': Discrete(2))"));
        let e = spec_of(
            "X-v0",
            &description(SpaceDescription::Discrete { n: 5, start: 0 }, unit_box(1)),
        );
        assert!(
            e.err().unwrap().to_string().contains("observation space Discrete(5) is not supported")
        );
        let e = spec_of("X-v0", &description(unit_box(1), dict())).err().unwrap();
        assert!(e.to_string().contains("action space Dict('a': Discrete(2)) is not supported"));

        let unbounded = SpaceDescription::Box {
            shape: vec![1],
            low: vec!["-inf".into()],
            high: vec!["inf".into()],
        };
        let e = spec_of("X-v0", &description(unit_box(1), unbounded)).err().unwrap();
        assert_eq!(e.to_string(), "X-v0: bad env spec: action low[0] = -inf is not finite");

        let mut endless = description(unit_box(1), unit_box(1));
        endless.max_episode_steps = None;
        let e = spec_of("X-v0", &endless).err().unwrap();
        assert!(e.to_string().contains("max_episode_steps = N"), "{e}");
    }
}
