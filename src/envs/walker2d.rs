//! Walker2d-v4, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/walker2d_v4.py`), on
//! MuJoCo 3.17.0 through mujoco-rs.
//!
//! The arithmetic follows Gymnasium's expression order in f64, so that a replay from the same
//! physical state matches its traces bit for bit (same MuJoCo build).

use std::path::{Path, PathBuf};
use std::sync::{Arc, Once};

use mujoco_rs::prelude::{
    MjData, MjLogMessage, MjModel, MjtLogLevel, MjtState, MjtWarning, set_log_handler,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{Env, EnvError, EnvSpec, Step, check_action, parse_snapshot};

/// Generalised coordinates (rootx, rootz, rooty, 6 hinges).
const NQ: usize = 9;
/// Degrees of freedom.
const NV: usize = 9;
/// Motors.
const NU: usize = 6;
const FORWARD_REWARD_WEIGHT: f64 = 1.0;
const CTRL_COST_WEIGHT: f64 = 1e-3;
const HEALTHY_REWARD: f64 = 1.0;
/// Healthy iff `HEALTHY_Z.0 < z < HEALTHY_Z.1` and likewise for the torso angle (open bounds).
const HEALTHY_Z: (f64, f64) = (0.8, 2.0);
const HEALTHY_ANGLE: (f64, f64) = (-1.0, 1.0);
/// Reset noise: U(-scale, scale) on every qpos and qvel entry.
const RESET_NOISE_SCALE: f64 = 5e-3;
/// Observed velocities are clipped to ±this.
const OBS_VELOCITY_CLIP: f64 = 10.0;
const MAX_EPISODE_STEPS: usize = 1000;

/// Overrides the model file [`Walker2dModel::load_default`] reads.
const WALKER2D_XML_ENV_VAR: &str = "CINDER_WALKER2D_XML";

/// The Walker2d-v4 MuJoCo model, loaded once and shared by all env copies (cloning is cheap).
#[derive(Debug, Clone)]
pub struct Walker2dModel {
    model: Arc<MjModel>,
}

impl Walker2dModel {
    /// Loads the model file `scripts/setup_mujoco.sh` installs (`.mujoco/walker2d.xml` in the
    /// crate), or the file the environment variable `CINDER_WALKER2D_XML` names.
    pub fn load_default() -> Result<Self, EnvError> {
        match std::env::var_os(WALKER2D_XML_ENV_VAR) {
            Some(path) => {
                let path = PathBuf::from(path);
                if !path.is_file() {
                    return Err(EnvError::Setup(format!(
                        "{WALKER2D_XML_ENV_VAR}={} is not a file",
                        path.display()
                    )));
                }
                Self::load(&path)
            }
            None => {
                let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(".mujoco/walker2d.xml");
                if !path.is_file() {
                    return Err(EnvError::Setup(format!(
                        "the Walker2d-v4 model {} is missing: run scripts/setup_mujoco.sh \
                         (or set {WALKER2D_XML_ENV_VAR} to Gymnasium 1.1.1's walker2d.xml)",
                        path.display()
                    )));
                }
                Self::load(&path)
            }
        }
    }

    /// Loads a Walker2d model from an MJCF file, checking that it has Walker2d's sizes.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, EnvError> {
        let path = path.as_ref();
        let setup_error = |why: String| EnvError::Setup(format!("{}: {why}", path.display()));
        // mujoco-rs panics on a path holding NUL.
        if path.as_os_str().as_encoded_bytes().contains(&0) {
            return Err(setup_error("the path contains a NUL byte".into()));
        }
        route_mujoco_log_to_tracing();
        let model = MjModel::from_xml(path).map_err(|e| setup_error(e.to_string()))?;
        let sizes = (model.nq() as usize, model.nv() as usize, model.nu() as usize);
        if sizes != (NQ, NV, NU) {
            return Err(setup_error(format!(
                "(nq, nv, nu) = {sizes:?}, Walker2d has ({NQ}, {NV}, {NU})"
            )));
        }
        Ok(Walker2dModel { model: Arc::new(model) })
    }

    /// The loaded MuJoCo model.
    pub fn mj_model(&self) -> &MjModel {
        &self.model
    }

    /// A new handle on the shared model, for an `MjData` of its own.
    pub fn shared(&self) -> Arc<MjModel> {
        Arc::clone(&self.model)
    }
}

/// Sends MuJoCo's log messages to `tracing` (target `mujoco`) instead of its default handler,
/// which prints to stdout and appends to `MUJOCO_LOG.TXT` in the working directory.
fn route_mujoco_log_to_tracing() {
    static INSTALL: Once = Once::new();
    INSTALL.call_once(|| {
        // SAFETY: cinder reaches MuJoCo only through a model loaded here, and every load waits
        // for this `call_once` to finish, so no other thread uses MuJoCo while it runs.
        unsafe { set_log_handler(log_mujoco_message) };
    });
}

/// The log handler: runs inside MuJoCo, so it must not panic (MuJoCo's own texts are ASCII).
fn log_mujoco_message(message: &MjLogMessage) {
    let text = match message.body() {
        Some(body) if !body.is_empty() => format!("{}\n{body}", message.subject()),
        _ => message.subject().to_owned(),
    };
    match message.level() {
        MjtLogLevel::mjLOG_ERROR => tracing::error!(target: "mujoco", "{text}"),
        MjtLogLevel::mjLOG_WARNING => tracing::warn!(target: "mujoco", "{text}"),
        // MuJoCo reports e.g. model compile times at INFO: detail, not news.
        MjtLogLevel::mjLOG_INFO => tracing::debug!(target: "mujoco", "{text}"),
        MjtLogLevel::mjLOG_DEBUG => tracing::debug!(target: "mujoco", "{text}"),
    }
}

/// MuJoCo's warning kinds, in `mjtWarning` order, named for messages.
const WARNING_NAMES: [&str; MjtWarning::mjNWARNING as usize] = [
    "inertia",
    "contact buffer full",
    "constraint buffer full",
    "bad qpos",
    "bad qvel",
    "bad qacc",
    "bad ctrl",
];

/// The MuJoCo state a snapshot holds: `mjSTATE_INTEGRATION`, MuJoCo's own definition of
/// everything `mj_step` reads (time, qpos, qvel, act, warm start, ctrl, applied forces,
/// mocap, user data, plugin state).
const SNAPSHOT_STATE: MjtState = MjtState::mjSTATE_INTEGRATION;

/// What [`Env::snapshot`] records of a Walker2d.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Walker2dSnapshot {
    /// `mj_getState(SNAPSHOT_STATE)`.
    mj_state: Vec<f64>,
    elapsed: usize,
    rng: ChaCha8Rng,
    last_info: Option<(f64, f64)>,
}

/// Walker2d-v4: a planar biped rewarded for forward speed.
///
/// Observation (17): `qpos[1..9]` (torso height and angle, six joint angles) ++
/// `clip(qvel, ±10)`. Action (6): motor commands, sent raw to MuJoCo, which clamps them to
/// [-1, 1]; the control cost uses the raw action. The episode terminates when the torso leaves
/// `0.8 < z < 2.0` or `-1 < angle < 1`, and is truncated at the 1000th step, or early when
/// MuJoCo reports a warning (instability), with a `tracing` warning.
#[derive(Debug)]
pub struct Walker2d {
    spec: EnvSpec,
    data: MjData<Arc<MjModel>>,
    init_qpos: [f64; NQ],
    /// Gymnasium's `dt`: timestep × frame skip.
    dt: f64,
    rng: ChaCha8Rng,
    /// Steps since the last reset.
    elapsed: usize,
    /// `(x_position, x_velocity)` of the last step; `None` after a reset, whose info is empty.
    last_info: Option<(f64, f64)>,
}

impl Walker2d {
    /// `mj_step` calls per env step (Gymnasium's `frame_skip`).
    pub const FRAME_SKIP: usize = 4;

    /// A Walker2d on `model`, at the model's default pose; call [`Env::reset`] before stepping.
    pub fn new(model: &Walker2dModel) -> Self {
        let data = MjData::new(model.shared());
        let mj_model = model.mj_model();
        let mut init_qpos = [0.0; NQ];
        init_qpos.copy_from_slice(mj_model.qpos0());
        let ctrlrange = mj_model.actuator_ctrlrange();
        Walker2d {
            spec: EnvSpec {
                id: "Walker2d-v4".into(),
                obs_dim: NQ - 1 + NV,
                act_dim: NU,
                action_low: ctrlrange.iter().map(|r| r[0]).collect(),
                action_high: ctrlrange.iter().map(|r| r[1]).collect(),
                max_episode_steps: MAX_EPISODE_STEPS,
            },
            init_qpos,
            dt: mj_model.opt().timestep * Self::FRAME_SKIP as f64,
            data,
            rng: ChaCha8Rng::seed_from_u64(0),
            elapsed: 0,
            last_info: None,
        }
    }

    /// Sets the whole state a Gymnasium trace records (`qpos`, `qvel`, `qacc_warmstart`, `time`)
    /// and runs `mj_forward`, as Gymnasium's `set_state` does; returns the observation. Unlike
    /// [`Env::set_state`], this also sets the solver warm start and the clock, so that a replay
    /// starts from exactly the state Gymnasium had.
    pub fn set_sim_state(
        &mut self,
        qpos: &[f64],
        qvel: &[f64],
        qacc_warmstart: &[f64],
        time: f64,
    ) -> Result<Vec<f64>, EnvError> {
        check_state("qpos", qpos, NQ)?;
        check_state("qvel", qvel, NV)?;
        check_state("qacc_warmstart", qacc_warmstart, NV)?;
        check_state("time", &[time], 1)?;
        self.data.qacc_warmstart_mut().copy_from_slice(qacc_warmstart);
        self.data.set_time(time);
        Ok(self.set_qpos_qvel(qpos, qvel))
    }

    /// Writes qpos and qvel, runs `mj_forward` and returns the observation.
    fn set_qpos_qvel(&mut self, qpos: &[f64], qvel: &[f64]) -> Vec<f64> {
        self.data.qpos_mut().copy_from_slice(qpos);
        self.data.qvel_mut().copy_from_slice(qvel);
        self.data.forward();
        self.take_warnings();
        self.obs()
    }

    fn obs(&self) -> Vec<f64> {
        let mut obs = Vec::with_capacity(self.spec.obs_dim);
        obs.extend_from_slice(&self.data.qpos()[1..]);
        obs.extend(self.data.qvel().iter().map(|v| v.clamp(-OBS_VELOCITY_CLIP, OBS_VELOCITY_CLIP)));
        obs
    }

    /// Walker2d-v4's health test on a qpos: torso height and angle inside their open ranges.
    pub fn is_healthy(qpos: &[f64]) -> bool {
        let (z, angle) = (qpos[1], qpos[2]);
        HEALTHY_Z.0 < z && z < HEALTHY_Z.1 && HEALTHY_ANGLE.0 < angle && angle < HEALTHY_ANGLE.1
    }

    /// Reads and clears MuJoCo's warning counters; returns a description of the warnings
    /// raised since the last call, or `None` if there were none.
    fn take_warnings(&mut self) -> Option<String> {
        let raised: Vec<String> = self
            .data
            .warning()
            .iter()
            .zip(WARNING_NAMES)
            .filter(|(stat, _)| stat.number > 0)
            .map(|(stat, name)| format!("{name} ×{} (info {})", stat.number, stat.lastinfo))
            .collect();
        if raised.is_empty() {
            return None;
        }
        for stat in self.data.warning_mut() {
            stat.number = 0;
            stat.lastinfo = 0;
        }
        Some(raised.join(", "))
    }
}

/// Checks a state part's length and finiteness.
fn check_state(name: &str, values: &[f64], len: usize) -> Result<(), EnvError> {
    if values.len() != len {
        return Err(EnvError::BadState(format!(
            "{name} has {} values, expected {len}",
            values.len()
        )));
    }
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(EnvError::BadState(format!("{name}[{i}] = {} is not finite", values[i]))),
        None => Ok(()),
    }
}

impl Env for Walker2d {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Vec<f64> {
        if let Some(seed) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
        }
        self.data.reset();
        let noise = -RESET_NOISE_SCALE..RESET_NOISE_SCALE;
        // Gymnasium draws all qpos noise first, then all qvel noise; init_qvel is zero.
        let qpos: [f64; NQ] =
            std::array::from_fn(|i| self.init_qpos[i] + self.rng.random_range(noise.clone()));
        let qvel: [f64; NV] = std::array::from_fn(|_| 0.0 + self.rng.random_range(noise.clone()));
        self.elapsed = 0;
        self.last_info = None;
        self.set_qpos_qvel(&qpos, &qvel)
    }

    fn step(&mut self, action: &[f64]) -> Result<Step, EnvError> {
        check_action(&self.spec, action)?;
        let x_before = self.data.qpos()[0];
        self.data.ctrl_mut().copy_from_slice(action);
        for _ in 0..Self::FRAME_SKIP {
            self.data.step();
        }
        self.data.rne_post_constraint();
        let x_after = self.data.qpos()[0];
        let x_velocity = (x_after - x_before) / self.dt;

        // numpy's sum of 6 values is sequential (its pairwise blocks start at 8).
        let ctrl_cost = CTRL_COST_WEIGHT * action.iter().fold(0.0, |sum, a| sum + a * a);
        let forward_reward = FORWARD_REWARD_WEIGHT * x_velocity;
        // The healthy reward is paid on every step, the terminating one included.
        let reward = (forward_reward + HEALTHY_REWARD) - ctrl_cost;
        let terminated = !Self::is_healthy(self.data.qpos());

        self.elapsed += 1;
        self.last_info = Some((x_after, x_velocity));
        let mut truncated = self.elapsed >= MAX_EPISODE_STEPS;
        if let Some(warnings) = self.take_warnings() {
            tracing::warn!(
                step = self.elapsed,
                time = self.data.time(),
                "Walker2d: MuJoCo warned ({warnings}); the episode is truncated"
            );
            truncated = true;
        }
        Ok(Step { obs: self.obs(), reward, terminated, truncated })
    }

    fn state(&self) -> Vec<f64> {
        [self.data.qpos(), self.data.qvel()].concat()
    }

    fn set_state(&mut self, state: &[f64]) -> Result<Vec<f64>, EnvError> {
        check_state("state (qpos ++ qvel)", state, NQ + NV)?;
        let (qpos, qvel) = state.split_at(NQ);
        Ok(self.set_qpos_qvel(qpos, qvel))
    }

    fn info(&self) -> Vec<(&'static str, f64)> {
        match self.last_info {
            Some((x_position, x_velocity)) => {
                vec![("x_position", x_position), ("x_velocity", x_velocity)]
            }
            None => Vec::new(),
        }
    }

    fn snapshot(&self) -> Result<serde_json::Value, EnvError> {
        let snapshot = Walker2dSnapshot {
            mj_state: self.data.state(SNAPSHOT_STATE as u32).into_vec(),
            elapsed: self.elapsed,
            rng: self.rng.clone(),
            last_info: self.last_info,
        };
        serde_json::to_value(snapshot)
            .map_err(|e| EnvError::BadSnapshot(format!("Walker2d-v4: {e}")))
    }

    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), EnvError> {
        let Walker2dSnapshot { mj_state, elapsed, rng, last_info } =
            parse_snapshot(&self.spec.id, snapshot)?;
        let size = self.data.model().state_size(SNAPSHOT_STATE as u32);
        check_state("mj_state", &mj_state, size)?;
        self.data
            .set_state(&mj_state, SNAPSHOT_STATE as u32)
            .map_err(|e| EnvError::BadSnapshot(format!("Walker2d-v4: {e}")))?;
        // Derived quantities need no `mj_forward`: the next `mj_step` recomputes them first.
        self.elapsed = elapsed;
        self.rng = rng;
        self.last_info = last_info;
        Ok(())
    }
}
