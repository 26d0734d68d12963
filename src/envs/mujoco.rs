//! The MuJoCo environment core: what every Gymnasium MuJoCo task shares, so that a task is
//! one small file with its constants, observation, reward, termination and reset distribution.
//!
//! The split follows Gymnasium 1.1.1's `gymnasium/envs/mujoco/mujoco_env.py`, whose `MujocoEnv`
//! base owns the model, the data, the frame skip (`dt = timestep × frame_skip`), the initial
//! pose `init_qpos`/`init_qvel`, `do_simulation` (set `ctrl`, `frame_skip` × `mj_step`, then
//! `mj_rnePostConstraint`) and `set_state` (qpos, qvel, `mj_forward`), while each task writes
//! `step`, `_get_obs` and `reset_model`. Here:
//!
//! - [`MujocoModel`] loads a task's model file once (found by [`model_path`]) and shares it
//!   between env copies through an `Arc`.
//! - [`MujocoSim`] is the base's simulation part, which a task reads and steps.
//! - [`MujocoTask`] is what a task defines.
//! - [`MujocoEnv`] implements [`Env`] for any task: action checks, the step counter and time
//!   limit, MuJoCo warnings turned into truncation, `set_state`, and snapshots for resumed runs.
//!
//! MuJoCo's log goes to `tracing` (target `mujoco`) rather than to stdout and `MUJOCO_LOG.TXT`.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Once};

use mujoco_rs::prelude::{
    MjData, MjLogMessage, MjModel, MjtLogLevel, MjtObjBase, MjtState, MjtWarning, set_log_handler,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

pub use super::kwargs::{check_arg, check_noise_scale, check_range, check_weights, parse_kwargs};
use super::{Action, ActionSpace, Env, EnvError, EnvKwargs, EnvSpec, Step, parse_snapshot};

/// What a MuJoCo task defines on top of [`MujocoEnv`]: Gymnasium's task file, minus what its
/// `MujocoEnv` base does. A task value holds its env's constructor arguments (Gymnasium's
/// keyword arguments, [`Default`] being Gymnasium's defaults; a task without arguments is a
/// unit struct); its methods get the simulation.
pub trait MujocoTask: Clone + Default + fmt::Debug + Send + Sync + 'static {
    /// Gymnasium id, e.g. `"Walker2d-v4"`.
    const ID: &'static str;
    /// File name of the default model in `.mujoco/` (installed by `scripts/setup_mujoco.sh`);
    /// see [`model_path`] for the environment variable that overrides its location.
    const MODEL_FILE: &'static str;
    /// `(nq, nv, nu)` the model must have.
    const SIZES: (usize, usize, usize);
    /// `mj_step` calls per env step, by default.
    const FRAME_SKIP: usize;
    /// Steps after which an episode is truncated.
    const MAX_EPISODE_STEPS: usize;
    /// Length of an observation, by default.
    const OBS_DIM: usize;
    /// Bodies the task reads by index, with the names Gymnasium reads them by (e.g. Ant's
    /// `("torso", 1)`): loading the model checks that each name has that index.
    const BODIES: &'static [(&'static str, usize)] = &[];
    /// Gymnasium's `DEFAULT_CAMERA_CONFIG` of the env, which its `rgb_array` frames are drawn
    /// with ([`render`](super::render)), by default.
    const CAMERA: CameraConfig = CameraConfig::NONE;

    /// What a step reports through [`Env::info`], kept in snapshots.
    type Info: Copy + fmt::Debug + Send + Sync + Serialize + DeserializeOwned;

    /// The task with the constructor arguments `kwargs` (Gymnasium's names), or why not: an
    /// unknown name, a value of the wrong type or out of range. Tasks without arguments take
    /// an empty table only.
    fn from_kwargs(kwargs: &EnvKwargs) -> Result<Self, String> {
        match kwargs.keys().next() {
            None => Ok(Self::default()),
            Some(key) => Err(format!("it takes no constructor arguments (got `{key}`)")),
        }
    }

    /// The model file: a name in `.mujoco/` ([`Self::MODEL_FILE`]), or a path of the user's
    /// (Gymnasium's `xml_file`).
    fn model_file(&self) -> &str {
        Self::MODEL_FILE
    }

    /// `mj_step` calls per env step (Gymnasium's `frame_skip`).
    fn frame_skip(&self) -> usize {
        Self::FRAME_SKIP
    }

    /// Length of an observation.
    fn obs_dim(&self) -> usize {
        Self::OBS_DIM
    }

    /// The camera its frames are drawn with (Gymnasium's `default_camera_config`).
    fn camera(&self) -> CameraConfig {
        Self::CAMERA
    }

    /// Checks what the task's arguments need of a model beyond [`Self::SIZES`] and
    /// [`Self::BODIES`] (e.g. a body named by an argument), when the model is loaded; an
    /// error is a bad argument ([`EnvError::BadKwargs`]).
    fn check_model(&self, _model: &MjModel) -> Result<(), String> {
        Ok(())
    }

    /// The initial `(qpos, qvel)` of an episode (Gymnasium's `reset_model`), drawn from `rng`
    /// around [`MujocoSim::init_qpos`] and [`MujocoSim::init_qvel`].
    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>);

    /// The observation of the current state (Gymnasium's `_get_obs`), [`Self::obs_dim`] long.
    fn observe(&self, sim: &MujocoSim) -> Vec<f64>;

    /// Applies a checked action through [`MujocoSim::do_simulation`] and scores the result.
    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info>;

    /// The named values of a step's info, in Gymnasium's order.
    fn info(&self, info: &Self::Info) -> Vec<(&'static str, f64)>;

    /// The info of a reset, of the state it left (Gymnasium's `_get_reset_info`; none for the
    /// v4 envs).
    fn reset_info(&self, _sim: &MujocoSim) -> Vec<(&'static str, f64)> {
        Vec::new()
    }
}

/// Checks a v5 task's `frame_skip`: at least 1.
pub fn check_frame_skip(frame_skip: usize) -> Result<(), String> {
    check_arg(frame_skip >= 1, "frame_skip", frame_skip, ">= 1")
}

/// The arguments most v5 MuJoCo tasks take from Gymnasium's `MujocoEnv` and their own class,
/// checked.
pub fn check_common_args(frame_skip: usize, reset_noise_scale: f64) -> Result<(), String> {
    check_frame_skip(frame_skip)?;
    check_noise_scale(reset_noise_scale)
}

/// `np.clip(value, low, high)` of a scalar (NaN stays NaN): the humanoids' cost ranges.
pub fn clip_to(value: f64, (low, high): (f64, f64)) -> f64 {
    if value < low {
        low
    } else if high < value {
        high
    } else {
        value
    }
}

/// The [`MujocoTask`] accessors of the arguments every v5 task takes from Gymnasium's
/// `MujocoEnv` (`xml_file`, `frame_skip`, `default_camera_config`), as fields of that name.
macro_rules! mujoco_env_args {
    () => {
        fn model_file(&self) -> &str {
            &self.xml_file
        }

        fn frame_skip(&self) -> usize {
            self.frame_skip
        }

        fn camera(&self) -> $crate::envs::mujoco::CameraConfig {
            self.default_camera_config
        }
    };
}
pub(super) use mujoco_env_args;

/// The constructor arguments of Gymnasium's `MujocoEnv` that only its renderer reads (every
/// MuJoCo env takes them): `cinder render` draws with them, training ignores them.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RenderArgs {
    /// Frame width in pixels (`cinder render --width` overrides it).
    pub width: u32,
    /// Frame height in pixels (`cinder render --height` overrides it).
    pub height: u32,
    /// The camera by index: -1 the free camera, else a camera of the model.
    pub camera_id: Option<i32>,
    /// The camera by name (not with `camera_id`); neither: the model's `"track"` camera if it
    /// has one, else the free camera.
    pub camera_name: Option<String>,
    /// Geoms the scene holds at most.
    pub max_geom: usize,
    /// MuJoCo's visualisation flags to set (`mjtVisFlag` index, e.g. `"2"` for
    /// `mjVIS_JOINT`, to on or off), as Gymnasium's `visual_options`.
    pub visual_options: std::collections::BTreeMap<String, bool>,
}

impl Default for RenderArgs {
    fn default() -> Self {
        RenderArgs {
            width: 480,
            height: 480,
            camera_id: None,
            camera_name: None,
            max_geom: 1000,
            visual_options: Default::default(),
        }
    }
}

/// The names of [`RenderArgs`]' fields.
const RENDER_ARG_NAMES: [&str; 6] =
    ["width", "height", "camera_id", "camera_name", "max_geom", "visual_options"];

/// MuJoCo's number of visualisation flags (`mjNVISFLAG`).
const VIS_FLAGS: usize = mujoco_rs::mujoco_c::mjtVisFlag::mjNVISFLAG as usize;

/// Splits a MuJoCo env's constructor arguments into the task's and the renderer's, checking
/// the renderer's (`render_mode` is refused: `cinder render` draws RGB frames).
pub fn split_render_args(kwargs: &EnvKwargs) -> Result<(EnvKwargs, RenderArgs), String> {
    if kwargs.contains_key("render_mode") {
        return Err("`render_mode`: cinder's envs draw rgb_array frames, with `cinder render`; \
                    leave it out"
            .into());
    }
    let (render, task): (EnvKwargs, EnvKwargs) = kwargs
        .iter()
        .map(|(k, v)| (k.clone(), v.clone()))
        .partition(|(k, _)| RENDER_ARG_NAMES.contains(&k.as_str()));
    let args: RenderArgs = parse_kwargs(&render)?;
    check_arg(args.width >= 1, "width", args.width, ">= 1")?;
    check_arg(args.height >= 1, "height", args.height, ">= 1")?;
    if let (Some(id), Some(name)) = (args.camera_id, &args.camera_name) {
        return Err(format!(
            "`camera_id` = {id} and `camera_name` = {name:?}: give one or the other (Gymnasium \
             refuses both)"
        ));
    }
    for flag in args.visual_options.keys() {
        let index = flag.parse::<usize>().ok().filter(|&i| i < VIS_FLAGS);
        let allowed = format!("keys mjtVisFlag indices, 0 to {}", VIS_FLAGS - 1);
        check_arg(index.is_some(), "visual_options", flag, &allowed)?;
    }
    Ok((task, args))
}

impl RenderArgs {
    /// Checks that the camera these arguments name is one of `model`'s, and that the scene
    /// holds the model's geoms.
    pub fn check_model(&self, model: &MjModel) -> Result<(), String> {
        // Gymnasium's scene drops the geoms beyond `max_geom`; cinder's holds them all.
        let ngeom = model.ffi().ngeom as usize;
        let allowed = format!(">= the model's {ngeom} geoms");
        check_arg(self.max_geom >= ngeom, "max_geom", self.max_geom, &allowed)?;
        let ncam = model.ffi().ncam;
        if let Some(id) = self.camera_id {
            check_arg(
                -1 <= id && i64::from(id) < ncam,
                "camera_id",
                id,
                &format!("-1 to {}", ncam - 1),
            )?;
        }
        if let Some(name) = &self.camera_name
            && model.name_to_id(MjtObjBase::mjOBJ_CAMERA, name).is_none()
        {
            return Err(format!("`camera_name` = {name:?}: the model has no such camera"));
        }
        Ok(())
    }

    /// The visualisation flags to set, as `(mjtVisFlag index, on)`.
    pub fn vis_flags(&self) -> impl Iterator<Item = (usize, bool)> + '_ {
        self.visual_options.iter().filter_map(|(k, &on)| Some((k.parse().ok()?, on)))
    }
}

/// The fields of MuJoCo's free camera that an env's `DEFAULT_CAMERA_CONFIG` sets in Gymnasium
/// (`mujoco_rendering.py`, `_set_cam_config`), after the viewer has aimed the camera at the
/// median geom position from `model.stat.extent` away. `None` leaves a field as that left it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraConfig {
    /// `trackbodyid`: read by tracking cameras only, so by none of Gymnasium's frames.
    pub trackbodyid: Option<i32>,
    /// `distance` from `lookat`.
    pub distance: Option<f64>,
    /// `lookat` point.
    pub lookat: Option<[f64; 3]>,
    /// `elevation` in degrees.
    pub elevation: Option<f64>,
    /// `azimuth` in degrees.
    pub azimuth: Option<f64>,
}

impl CameraConfig {
    /// No field set (an env without `DEFAULT_CAMERA_CONFIG`).
    pub const NONE: CameraConfig = CameraConfig {
        trackbodyid: None,
        distance: None,
        lookat: None,
        elevation: None,
        azimuth: None,
    };
}

/// What a task's [`MujocoTask::step`] decides: the core adds the time limit and truncation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition<I> {
    /// Reward for the step.
    pub reward: f64,
    /// The task reached a terminal state (e.g. the robot fell).
    pub terminated: bool,
    /// The step's info.
    pub info: I,
}

/// Environment variable that overrides where `model_file` is read from:
/// `walker2d.xml` → `CINDER_WALKER2D_XML`.
pub fn model_path_var(model_file: &str) -> String {
    let stem = model_file.strip_suffix(".xml").unwrap_or(model_file);
    format!("CINDER_{}_XML", stem.to_ascii_uppercase())
}

/// Where the model file of a task is: the file [`model_path_var`] names if that variable is
/// set, else `.mujoco/<model_file>` in this crate (what `scripts/setup_mujoco.sh` installs).
/// Errors if the file does not exist, saying how to install it.
pub fn model_path(env_id: &str, model_file: &str) -> Result<PathBuf, EnvError> {
    let var = model_path_var(model_file);
    match std::env::var_os(&var) {
        Some(path) => {
            let path = PathBuf::from(path);
            if !path.is_file() {
                return Err(EnvError::Setup(format!("{var}={} is not a file", path.display())));
            }
            Ok(path)
        }
        None => {
            let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(".mujoco").join(model_file);
            if !path.is_file() {
                return Err(EnvError::Setup(format!(
                    "the {env_id} model {} is missing: run scripts/setup_mujoco.sh \
                     (or set {var} to Gymnasium 1.1.1's {model_file})",
                    path.display()
                )));
            }
            Ok(path)
        }
    }
}

/// Where a task's [`MujocoTask::model_file`] is: as Gymnasium resolves `xml_file`, a path
/// starting with `/`, `.` or `~` is the user's own file; any other name is one of the models
/// `scripts/setup_mujoco.sh` installs ([`model_path`]).
pub fn task_model_path(env_id: &str, model_file: &str) -> Result<PathBuf, EnvError> {
    let own = if let Some(rest) = model_file.strip_prefix("~/") {
        let home = std::env::var_os("HOME").ok_or_else(|| {
            EnvError::Setup(format!("{env_id}: xml_file {model_file:?}: HOME is not set"))
        })?;
        Some(PathBuf::from(home).join(rest))
    } else if model_file.starts_with('/') || model_file.starts_with('.') {
        Some(PathBuf::from(model_file))
    } else {
        None
    };
    match own {
        Some(path) if path.is_file() => Ok(path),
        Some(path) => Err(EnvError::BadKwargs(format!(
            "env.kwargs of {env_id}: `xml_file` = {model_file:?}: {} is not a file",
            path.display()
        ))),
        None => model_path(env_id, model_file),
    }
}

/// A task's MuJoCo model, loaded once and shared by all env copies (cloning is cheap), with
/// the task (its constructor arguments) it was loaded for.
pub struct MujocoModel<T> {
    model: Arc<MjModel>,
    task: T,
}

impl<T: Clone> Clone for MujocoModel<T> {
    fn clone(&self) -> Self {
        MujocoModel { model: Arc::clone(&self.model), task: self.task.clone() }
    }
}

impl<T: MujocoTask> fmt::Debug for MujocoModel<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("MujocoModel").field("task", &T::ID).finish_non_exhaustive()
    }
}

impl<T: MujocoTask> MujocoModel<T> {
    /// Loads the model of the task at its default arguments from where [`model_path`] finds it.
    pub fn load_default() -> Result<Self, EnvError> {
        Self::for_task(T::default())
    }

    /// Loads the model `task` names ([`task_model_path`]), checking it as [`Self::load`] does.
    pub fn for_task(task: T) -> Result<Self, EnvError> {
        let path = task_model_path(T::ID, task.model_file())?;
        let own = task.model_file() != T::MODEL_FILE;
        Self::load_with(path, task).map_err(|e| match e {
            // A model of the user's that does not fit the task is a bad argument.
            EnvError::Setup(why) if own => {
                EnvError::BadKwargs(format!("env.kwargs of {}: `xml_file`: {why}", T::ID))
            }
            e => e,
        })
    }

    /// Loads a model from an MJCF file for the task at its default arguments, checking that
    /// it has the task's sizes.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, EnvError> {
        Self::load_with(path, T::default())
    }

    /// Loads a model from an MJCF file for `task`, checking that it has the task's sizes and
    /// the bodies it reads by index.
    pub fn load_with(path: impl AsRef<Path>, task: T) -> Result<Self, EnvError> {
        let path = path.as_ref();
        let setup_error = |why: String| EnvError::Setup(format!("{}: {why}", path.display()));
        // mujoco-rs panics on a path holding NUL.
        if path.as_os_str().as_encoded_bytes().contains(&0) {
            return Err(setup_error("the path contains a NUL byte".into()));
        }
        route_mujoco_log_to_tracing();
        let model = MjModel::from_xml(path).map_err(|e| setup_error(e.to_string()))?;
        let sizes = (model.nq() as usize, model.nv() as usize, model.nu() as usize);
        if sizes != T::SIZES {
            return Err(setup_error(format!(
                "(nq, nv, nu) = {sizes:?}, {} has {:?}",
                T::ID,
                T::SIZES
            )));
        }
        for &(name, index) in T::BODIES {
            let found = model.name_to_id(MjtObjBase::mjOBJ_BODY, name);
            if found != Some(index) {
                return Err(setup_error(format!(
                    "{} reads body {name:?} as body {index}, the model has it at {found:?}",
                    T::ID
                )));
            }
        }
        task.check_model(&model).map_err(|why| {
            EnvError::BadKwargs(format!("env.kwargs of {}: {why} (in {})", T::ID, path.display()))
        })?;
        Ok(MujocoModel { model: Arc::new(model), task })
    }

    /// The task (its constructor arguments) the model was loaded for.
    pub fn task(&self) -> &T {
        &self.task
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

/// The simulation of one env copy: Gymnasium's `MujocoEnv` base without the task.
#[derive(Debug)]
pub struct MujocoSim {
    data: MjData<Arc<MjModel>>,
    init_qpos: Vec<f64>,
    init_qvel: Vec<f64>,
    frame_skip: usize,
    dt: f64,
}

impl MujocoSim {
    /// A simulation of `model` at its default pose, stepped `frame_skip` × `mj_step` per env
    /// step. As in Gymnasium, the initial pose is the model's `qpos0` and zero velocities.
    fn new(model: Arc<MjModel>, frame_skip: usize) -> Self {
        let init_qpos = model.qpos0().to_vec();
        let init_qvel = vec![0.0; model.nv() as usize];
        let dt = model.opt().timestep * frame_skip as f64;
        MujocoSim { data: MjData::new(model), init_qpos, init_qvel, frame_skip, dt }
    }

    /// The MuJoCo data, for what the accessors below do not cover (contact forces, sites...).
    pub fn data(&self) -> &MjData<Arc<MjModel>> {
        &self.data
    }

    /// Generalised positions.
    pub fn qpos(&self) -> &[f64] {
        self.data.qpos()
    }

    /// Generalised velocities.
    pub fn qvel(&self) -> &[f64] {
        self.data.qvel()
    }

    /// The model being simulated.
    pub fn model(&self) -> &MjModel {
        self.data.model()
    }

    /// The model's `opt.timestep` (one `mj_step`).
    pub fn timestep(&self) -> f64 {
        self.model().opt().timestep
    }

    /// Cartesian position of a body's frame (`xpos`; Gymnasium's `get_body_com`).
    pub fn body_xpos(&self, body: usize) -> [f64; 3] {
        self.data.xpos()[body]
    }

    /// Cartesian positions of the bodies' centres of mass (`xipos`), one row per body.
    pub fn xipos(&self) -> &[[f64; 3]] {
        self.data.xipos()
    }

    /// Cartesian position of a site (`site_xpos`).
    pub fn site_xpos(&self, site: usize) -> [f64; 3] {
        self.data.site_xpos()[site]
    }

    /// Com-based body inertias and masses (`cinert`), 10 per body, flat.
    pub fn cinert(&self) -> &[f64] {
        self.data.cinert().as_flattened()
    }

    /// Com-based body velocities (`cvel`, rotation then translation), 6 per body, flat.
    pub fn cvel(&self) -> &[f64] {
        self.data.cvel().as_flattened()
    }

    /// Actuator forces in joint space (`qfrc_actuator`).
    pub fn qfrc_actuator(&self) -> &[f64] {
        self.data.qfrc_actuator()
    }

    /// Constraint forces in joint space (`qfrc_constraint`).
    pub fn qfrc_constraint(&self) -> &[f64] {
        self.data.qfrc_constraint()
    }

    /// Com-based external forces on the bodies (`cfrc_ext`), 6 per body, flat. Filled by
    /// `mj_rnePostConstraint`, so after a step; a reset leaves it zero.
    pub fn cfrc_ext(&self) -> &[f64] {
        self.data.cfrc_ext().as_flattened()
    }

    /// Tendon lengths (`ten_length`), as the last `mj_step` left them.
    pub fn ten_length(&self) -> &[f64] {
        self.data.ten_length()
    }

    /// Tendon velocities (`ten_velocity`), as the last `mj_step` left them.
    pub fn ten_velocity(&self) -> &[f64] {
        self.data.ten_velocity()
    }

    /// The pose episodes start around (the model's `qpos0`).
    pub fn init_qpos(&self) -> &[f64] {
        &self.init_qpos
    }

    /// The velocities episodes start around (zero).
    pub fn init_qvel(&self) -> &[f64] {
        &self.init_qvel
    }

    /// Simulated time of one env step: timestep × frame skip.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Gymnasium's `do_simulation`: sets the controls, runs the frame skip's `mj_step` calls,
    /// then `mj_rnePostConstraint` (which fills `cacc`, `cfrc_int` and `cfrc_ext`).
    pub fn do_simulation(&mut self, ctrl: &[f64]) {
        self.data.ctrl_mut().copy_from_slice(ctrl);
        for _ in 0..self.frame_skip {
            self.data.step();
        }
        self.data.rne_post_constraint();
    }

    /// Writes qpos and qvel and runs `mj_forward`, as Gymnasium's `set_state`; clears the
    /// warnings that raises (MuJoCo resets the data itself on an unstable state).
    fn set_qpos_qvel(&mut self, qpos: &[f64], qvel: &[f64]) {
        self.data.qpos_mut().copy_from_slice(qpos);
        self.data.qvel_mut().copy_from_slice(qvel);
        self.data.forward();
        self.take_warnings();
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

/// A locomotion step's progress along x, Gymnasium's `(x_position, x_velocity)` info: the root's
/// `qpos[0]` after the step, and its mean velocity over the step.
pub type XProgress = (f64, f64);

/// [`MujocoSim::do_simulation`] for a task rewarded for moving its root (`qpos[0]`) along x.
pub fn step_along_x(sim: &mut MujocoSim, action: &[f64]) -> XProgress {
    let x_before = sim.qpos()[0];
    sim.do_simulation(action);
    let x_after = sim.qpos()[0];
    (x_after, (x_after - x_before) / sim.dt())
}

/// The named values of an [`XProgress`], as [`MujocoTask::info`] returns them.
pub fn x_progress_info(&(x_position, x_velocity): &XProgress) -> Vec<(&'static str, f64)> {
    vec![("x_position", x_position), ("x_velocity", x_velocity)]
}

/// The reward weights of a v5 planar walker (Walker2d-v5, Hopper-v5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkerWeights {
    /// `forward_reward_weight`.
    pub forward: f64,
    /// `ctrl_cost_weight`.
    pub ctrl: f64,
    /// `healthy_reward`: paid on healthy steps only (v4 paid it on the terminating step too).
    pub healthy: f64,
}

/// The info of a v5 planar walker's step, in Gymnasium's order ([`WALKER_V5_INFO`]).
pub type WalkerV5Info = [f64; 6];

/// The names of a [`WalkerV5Info`].
pub const WALKER_V5_INFO: [&str; 6] = [
    "x_position",
    "z_distance_from_origin",
    "x_velocity",
    "reward_forward",
    "reward_ctrl",
    "reward_survive",
];

/// A v4 task's healthy reward: `float(is_healthy or terminate_when_unhealthy) * healthy_reward`,
/// paid on the terminating step too (v5 pays it on healthy steps only).
pub fn v4_healthy_reward(
    healthy: bool,
    terminate_when_unhealthy: bool,
    healthy_reward: f64,
) -> f64 {
    f64::from(u8::from(healthy || terminate_when_unhealthy)) * healthy_reward
}

/// A v5 planar walker's step (`walker2d_v5.py`, `hopper_v5.py`): forward speed plus the healthy
/// reward while `is_healthy` holds, minus the control cost; terminated once it does not, if
/// `terminate_when_unhealthy`.
pub fn walker_v5_step(
    sim: &mut MujocoSim,
    action: &[f64],
    weights: WalkerWeights,
    is_healthy: impl Fn(&MujocoSim) -> bool,
    terminate_when_unhealthy: bool,
) -> Transition<WalkerV5Info> {
    let (x_position, x_velocity) = step_along_x(sim, action);
    let healthy = is_healthy(sim);
    let forward_reward = weights.forward * x_velocity;
    // Gymnasium's `is_healthy * healthy_reward`.
    let healthy_reward = f64::from(u8::from(healthy)) * weights.healthy;
    let ctrl_cost = weights.ctrl * sum_of_squares(action);
    let reward = (forward_reward + healthy_reward) - ctrl_cost;
    let z_distance = sim.qpos()[1] - sim.init_qpos()[1];
    let info = [x_position, z_distance, x_velocity, forward_reward, -ctrl_cost, healthy_reward];
    Transition { reward, terminated: !healthy && terminate_when_unhealthy, info }
}

/// A v5 planar walker's reset info: `x_position` and `z_distance_from_origin`.
pub fn walker_v5_reset_info(sim: &MujocoSim) -> Vec<(&'static str, f64)> {
    let qpos = sim.qpos();
    vec![("x_position", qpos[0]), ("z_distance_from_origin", qpos[1] - sim.init_qpos()[1])]
}

/// Names paired with their values, as [`MujocoTask::info`] returns them.
pub fn named(names: &[&'static str], values: &[f64]) -> Vec<(&'static str, f64)> {
    debug_assert_eq!(names.len(), values.len(), "a name per value");
    names.iter().copied().zip(values.iter().copied()).collect()
}

/// `qpos[skip..]` ++ `clip(qvel, ±velocity_clip)`: a planar walker's observation, with the x
/// position (`skip` 0) or without it (`skip` 1).
pub fn obs_walker(sim: &MujocoSim, velocity_clip: f64, skip: usize) -> Vec<f64> {
    let mut obs = Vec::with_capacity(sim.qpos().len() - skip + sim.qvel().len());
    obs.extend_from_slice(&sim.qpos()[skip..]);
    obs.extend(sim.qvel().iter().map(|v| v.clamp(-velocity_clip, velocity_clip)));
    obs
}

/// `qpos[skip..]` ++ `qvel`, unclipped: the observation of the tasks that observe their state
/// as it is, without the first `skip` positions (the root's x, or x and y).
pub fn obs_state_from(sim: &MujocoSim, skip: usize) -> Vec<f64> {
    [&sim.qpos()[skip..], sim.qvel()].concat()
}

/// `qpos[skip..]` ++ `qvel` ++ `cinert` ++ `cvel` ++ `qfrc_actuator` ++ `cfrc_ext`, each flat:
/// the v4 humanoids' observation (`skip` 2 leaves out x and y), read as the last `mj_step` and
/// `mj_rnePostConstraint` left them.
pub fn obs_state_and_body_dynamics(sim: &MujocoSim, skip: usize) -> Vec<f64> {
    let qpos = &sim.qpos()[skip..];
    [qpos, sim.qvel(), sim.cinert(), sim.cvel(), sim.qfrc_actuator(), sim.cfrc_ext()].concat()
}

/// Which parts the v5 humanoids observe (their `exclude_current_positions_from_observation`
/// and `include_*_in_observation` arguments).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BodyDynamicsParts {
    /// Leave the root's x and y (`qpos[0..2]`) out.
    pub exclude_xy: bool,
    /// `cinert` of every body but the world.
    pub cinert: bool,
    /// `cvel` of every body but the world.
    pub cvel: bool,
    /// `qfrc_actuator` but the free joint's 6 entries.
    pub qfrc_actuator: bool,
    /// `cfrc_ext` of every body but the world.
    pub cfrc_ext: bool,
}

impl BodyDynamicsParts {
    /// Whether the observation holds per-body values (`cinert`, `cvel` or `cfrc_ext`), whose
    /// count depends on the model's bodies.
    pub fn per_body(&self) -> bool {
        self.cinert || self.cvel || self.cfrc_ext
    }

    /// Length of the observation of a model with `(nq, nv)` and `nbody` bodies (the world
    /// included).
    pub fn obs_dim(&self, (nq, nv): (usize, usize), nbody: usize) -> usize {
        let bodies = nbody - 1;
        nq - 2 * usize::from(self.exclude_xy)
            + nv
            + 10 * bodies * usize::from(self.cinert)
            + 6 * bodies * usize::from(self.cvel)
            + (nv - 6) * usize::from(self.qfrc_actuator)
            + 6 * bodies * usize::from(self.cfrc_ext)
    }
}

/// The v5 humanoids' observation: `qpos` (without x and y by default), `qvel`, then the parts
/// `parts` includes of [`obs_state_and_body_dynamics`] without the world body's rows of
/// `cinert`, `cvel` and `cfrc_ext` and without the free joint's 6 `qfrc_actuator` entries,
/// all of which are always 0.
pub fn obs_state_and_body_dynamics_v5(sim: &MujocoSim, parts: BodyDynamicsParts) -> Vec<f64> {
    fn part(on: bool, values: &[f64], skip: usize) -> &[f64] {
        if on { &values[skip..] } else { &[] }
    }
    [
        &sim.qpos()[2 * usize::from(parts.exclude_xy)..],
        sim.qvel(),
        part(parts.cinert, sim.cinert(), 10),
        part(parts.cvel, sim.cvel(), 6),
        part(parts.qfrc_actuator, sim.qfrc_actuator(), 6),
        part(parts.cfrc_ext, sim.cfrc_ext(), 6),
    ]
    .concat()
}

/// Checks that a model has the `nbody` bodies (the world included) an observation of per-body
/// values is sized for.
pub fn check_body_count(model: &MjModel, env_id: &str, nbody: usize) -> Result<(), String> {
    let has = model.ffi().nbody as usize;
    match has == nbody {
        true => Ok(()),
        false => Err(format!(
            "{env_id} observes per-body values of {nbody} bodies (the world included), the model \
             has {has}"
        )),
    }
}

/// `x_position`, `y_position` (the root's `qpos[0..2]`) and `distance_from_origin` (their norm):
/// the v5 info of the tasks that move in the plane.
pub fn root_xy_info(sim: &MujocoSim) -> [f64; 3] {
    let xy = [sim.qpos()[0], sim.qpos()[1]];
    [xy[0], xy[1], norm(&xy)]
}

/// A step's progress in the ground plane, Gymnasium's `xy_position_after` and `xy_velocity`:
/// a position after the step and its mean velocity over the step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct XyProgress {
    /// Position after the step.
    pub xy: [f64; 2],
    /// `(xy_after - xy_before) / dt`.
    pub velocity: [f64; 2],
}

/// [`MujocoSim::do_simulation`] for a task rewarded for moving in the plane, with the point it
/// tracks read by `position` before and after (the kinematics as they are: no `mj_forward`).
pub fn step_in_plane(
    sim: &mut MujocoSim,
    action: &[f64],
    position: impl Fn(&MujocoSim) -> [f64; 2],
) -> XyProgress {
    let before = position(sim);
    sim.do_simulation(action);
    let xy = position(sim);
    let dt = sim.dt();
    XyProgress { xy, velocity: [(xy[0] - before[0]) / dt, (xy[1] - before[1]) / dt] }
}

/// `x_position`, `y_position` and `distance_from_origin` of the root, named: the v5 reset info
/// of Swimmer and Ant.
pub fn root_xy_reset_info(sim: &MujocoSim) -> Vec<(&'static str, f64)> {
    named(&["x_position", "y_position", "distance_from_origin"], &root_xy_info(sim))
}

/// The named values of an [`XyProgress`] in Gymnasium's order: `x_position`, `y_position`,
/// `distance_from_origin` (`np.linalg.norm(xy)`), `x_velocity`, `y_velocity`.
pub fn xy_progress_info(progress: &XyProgress) -> [(&'static str, f64); 5] {
    let XyProgress { xy, velocity } = *progress;
    [
        ("x_position", xy[0]),
        ("y_position", xy[1]),
        ("distance_from_origin", norm(&xy)),
        ("x_velocity", velocity[0]),
        ("y_velocity", velocity[1]),
    ]
}

/// `clip(v, -limit, limit)` of every entry, as `np.clip` (NaN stays NaN).
pub fn clipped(values: &[f64], limit: f64) -> impl Iterator<Item = f64> + '_ {
    values.iter().map(move |v| v.clamp(-limit, limit))
}

/// `base[i] + U(-scale, scale)` for every entry, drawn in order: Gymnasium's
/// `base + np_random.uniform(low=-scale, high=scale, size=len)` (the reset noise of most tasks).
pub fn uniform_noise(rng: &mut ChaCha8Rng, base: &[f64], scale: f64) -> Vec<f64> {
    // U(-0, 0) is an empty range to rand; Gymnasium's `reset_noise_scale = 0` means no noise.
    if scale == 0.0 {
        return base.to_vec();
    }
    base.iter().map(|b| b + rng.random_range(-scale..scale)).collect()
}

/// The initial state `init_qpos + U(±scale)`, `init_qvel + U(±scale)` on every entry, all qpos
/// noise drawn before all qvel noise, as Gymnasium's `reset_model` of Hopper, Walker2d, Swimmer,
/// InvertedPendulum, Humanoid and HumanoidStandup.
pub fn uniform_reset(sim: &MujocoSim, rng: &mut ChaCha8Rng, scale: f64) -> (Vec<f64>, Vec<f64>) {
    let qpos = uniform_noise(rng, sim.init_qpos(), scale);
    let qvel = uniform_noise(rng, sim.init_qvel(), scale);
    (qpos, qvel)
}

/// The initial state `init_qpos + U(±scale)` on every qpos entry, then `init_qvel + scale ×
/// N(0, 1)` on every qvel entry, as Gymnasium's `reset_model` of HalfCheetah, Ant and
/// InvertedDoublePendulum.
pub fn uniform_normal_reset(
    sim: &MujocoSim,
    rng: &mut ChaCha8Rng,
    scale: f64,
) -> (Vec<f64>, Vec<f64>) {
    let qpos = uniform_noise(rng, sim.init_qpos(), scale);
    let qvel = normal_noise(rng, sim.init_qvel(), scale);
    (qpos, qvel)
}

/// `base[i] + scale × N(0, 1)` for every entry, drawn in order: Gymnasium's
/// `base + scale * np_random.standard_normal(len)` (the velocity noise of HalfCheetah, Ant and
/// InvertedDoublePendulum).
pub fn normal_noise(rng: &mut ChaCha8Rng, base: &[f64], scale: f64) -> Vec<f64> {
    base.iter().map(|b| b + scale * rng.sample::<f64, _>(StandardNormal)).collect()
}

/// Values numpy's pairwise summation adds with 8 accumulators before it splits in halves.
const PAIRWISE_BLOCK: usize = 128;

/// `np.sum(values)` of float64, bit for bit: numpy's pairwise summation. Fewer than 8 values
/// are added left to right (from 0); up to 128 go into 8 interleaved partial sums, which are
/// combined as a tree, then the leftovers beyond the last multiple of 8 are added in order;
/// longer slices are split in two at a multiple of 8 near the middle.
pub fn pairwise_sum(values: &[f64]) -> f64 {
    let n = values.len();
    if n < 8 {
        return values.iter().fold(0.0, |sum, v| sum + v);
    }
    if n > PAIRWISE_BLOCK {
        let half = n / 2 - (n / 2) % 8;
        return pairwise_sum(&values[..half]) + pairwise_sum(&values[half..]);
    }
    let whole = n - n % 8;
    let mut r: [f64; 8] = values[..8].try_into().expect("8 values");
    for block in values[8..whole].chunks_exact(8) {
        for (acc, v) in r.iter_mut().zip(block) {
            *acc += v;
        }
    }
    let tree = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    values[whole..].iter().fold(tree, |sum, v| sum + v)
}

/// `np.sum(np.square(values))`, bit for bit ([`pairwise_sum`] of the squares): Gymnasium's
/// control and contact costs.
pub fn sum_of_squares(values: &[f64]) -> f64 {
    if values.len() < 8 {
        // The same sum without the buffer: the common case of a few actions.
        return values.iter().fold(0.0, |sum, v| sum + v * v);
    }
    let squares: Vec<f64> = values.iter().map(|v| v * v).collect();
    pairwise_sum(&squares)
}

/// `np.linalg.norm(v)` of a vector, bit for bit as Gymnasium's NumPy computes it: the square
/// root of `v · v`, which its BLAS forms as a chain of fused multiply-adds
/// (`fma(v2, v2, fma(v1, v1, v0 * v0))`). Matches on CPUs with FMA, where the reference ran.
pub fn norm(values: &[f64]) -> f64 {
    match values.split_first() {
        None => 0.0,
        Some((first, rest)) => rest.iter().fold(first * first, |acc, v| v.mul_add(*v, acc)).sqrt(),
    }
}

/// The MuJoCo state a snapshot holds: `mjSTATE_INTEGRATION`, MuJoCo's own definition of
/// everything `mj_step` reads (time, qpos, qvel, act, warm start, ctrl, applied forces,
/// mocap, user data, plugin state).
const SNAPSHOT_STATE: MjtState = MjtState::mjSTATE_INTEGRATION;

/// What [`Env::snapshot`] records of a MuJoCo env.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MujocoSnapshot<I> {
    /// `mj_getState(SNAPSHOT_STATE)`.
    mj_state: Vec<f64>,
    elapsed: usize,
    rng: ChaCha8Rng,
    last_info: Option<I>,
    /// What tasks read of the kinematics before their next `mj_step` recomputes it (absent in
    /// snapshots of cinder before 2026-12-21).
    #[serde(default)]
    kinematics: Option<Kinematics>,
}

/// The derived quantities tasks read between steps, as the last `mj_step` (or `mj_forward`)
/// left them: Ant's and Reacher-v4's body positions and Humanoid's centre of mass before a step,
/// the humanoids' tendons in their reset info. `mj_setState` does not hold them.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Kinematics {
    xpos: Vec<[f64; 3]>,
    xipos: Vec<[f64; 3]>,
    ten_length: Vec<f64>,
    ten_velocity: Vec<f64>,
}

/// A MuJoCo task as an [`Env`], with Gymnasium's `MujocoEnv` and `TimeLimit` semantics.
///
/// Actions are sent raw to MuJoCo, which clamps them to the actuators' `ctrlrange` (also the
/// spec's action bounds). The episode is truncated at the task's time limit, or early when
/// MuJoCo reports a warning (instability), with a `tracing` warning.
#[derive(Debug)]
pub struct MujocoEnv<T: MujocoTask> {
    spec: EnvSpec,
    sim: MujocoSim,
    rng: ChaCha8Rng,
    /// Steps since the last reset.
    elapsed: usize,
    /// The info of the last step; `None` after a reset, whose info is empty.
    last_info: Option<T::Info>,
    task: T,
}

impl<T: MujocoTask> MujocoEnv<T> {
    /// `mj_step` calls per env step at the default arguments (Gymnasium's `frame_skip`).
    pub const FRAME_SKIP: usize = T::FRAME_SKIP;

    /// An env on `model`, with the task it was loaded for, at the model's default pose; call
    /// [`Env::reset`] before stepping.
    pub fn new(model: &MujocoModel<T>) -> Self {
        let task = model.task.clone();
        let mj_model = model.mj_model();
        let ctrlrange = mj_model.actuator_ctrlrange();
        MujocoEnv {
            spec: EnvSpec {
                id: T::ID.into(),
                obs_dim: task.obs_dim(),
                action_space: ActionSpace::Box {
                    low: ctrlrange.iter().map(|r| r[0]).collect(),
                    high: ctrlrange.iter().map(|r| r[1]).collect(),
                },
                max_episode_steps: T::MAX_EPISODE_STEPS,
            },
            sim: MujocoSim::new(model.shared(), task.frame_skip()),
            rng: ChaCha8Rng::seed_from_u64(0),
            elapsed: 0,
            last_info: None,
            task,
        }
    }

    /// `n` copies on one model, for the task with the constructor arguments `kwargs` (the
    /// renderer's among them are checked against the model, and left to `cinder render`).
    pub(crate) fn make_many(n: usize, kwargs: &EnvKwargs) -> Result<Vec<Box<dyn Env>>, EnvError> {
        let bad = |e: String| EnvError::BadKwargs(format!("env.kwargs of {}: {e}", T::ID));
        let (task_kwargs, render) = split_render_args(kwargs).map_err(bad)?;
        let task = T::from_kwargs(&task_kwargs).map_err(bad)?;
        let model = MujocoModel::for_task(task)?;
        render.check_model(model.mj_model()).map_err(bad)?;
        Ok((0..n).map(|_| Box::new(Self::new(&model)) as Box<dyn Env>).collect())
    }

    /// The task, with its constructor arguments.
    pub fn task(&self) -> &T {
        &self.task
    }

    /// The simulation, read-only.
    pub fn sim(&self) -> &MujocoSim {
        &self.sim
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
        let (nq, nv, _) = T::SIZES;
        check_state("qpos", qpos, nq)?;
        check_state("qvel", qvel, nv)?;
        check_state("qacc_warmstart", qacc_warmstart, nv)?;
        check_state("time", &[time], 1)?;
        self.sim.data.qacc_warmstart_mut().copy_from_slice(qacc_warmstart);
        self.sim.data.set_time(time);
        self.sim.set_qpos_qvel(qpos, qvel);
        Ok(self.task.observe(&self.sim))
    }

    fn snapshot_error(e: impl fmt::Display) -> EnvError {
        EnvError::BadSnapshot(format!("{}: {e}", T::ID))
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

impl<T: MujocoTask> Env for MujocoEnv<T> {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, EnvError> {
        if let Some(seed) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
        }
        self.sim.data.reset();
        let (qpos, qvel) = self.task.initial_state(&self.sim, &mut self.rng);
        self.elapsed = 0;
        self.last_info = None;
        self.sim.set_qpos_qvel(&qpos, &qvel);
        Ok(self.task.observe(&self.sim))
    }

    fn step(&mut self, action: Action<'_>) -> Result<Step, EnvError> {
        let action = self.spec.box_action(action)?;
        let Transition { reward, terminated, info } = self.task.step(&mut self.sim, action);
        self.elapsed += 1;
        self.last_info = Some(info);
        let mut truncated = self.elapsed >= T::MAX_EPISODE_STEPS;
        if let Some(warnings) = self.sim.take_warnings() {
            tracing::warn!(
                step = self.elapsed,
                time = self.sim.data.time(),
                "{}: MuJoCo warned ({warnings}); the episode is truncated",
                T::ID
            );
            truncated = true;
        }
        Ok(Step { obs: self.task.observe(&self.sim), reward, terminated, truncated })
    }

    fn state(&self) -> Vec<f64> {
        [self.sim.qpos(), self.sim.qvel()].concat()
    }

    fn set_state(&mut self, state: &[f64]) -> Result<Vec<f64>, EnvError> {
        let (nq, nv, _) = T::SIZES;
        check_state("state (qpos ++ qvel)", state, nq + nv)?;
        let (qpos, qvel) = state.split_at(nq);
        self.sim.set_qpos_qvel(qpos, qvel);
        Ok(self.task.observe(&self.sim))
    }

    fn info(&self) -> Vec<(&'static str, f64)> {
        match &self.last_info {
            Some(info) => self.task.info(info),
            None => self.task.reset_info(&self.sim),
        }
    }

    fn snapshot(&self) -> Result<serde_json::Value, EnvError> {
        let snapshot = MujocoSnapshot {
            mj_state: self.sim.data.state(SNAPSHOT_STATE as u32).into_vec(),
            elapsed: self.elapsed,
            rng: self.rng.clone(),
            last_info: self.last_info,
            kinematics: Some(Kinematics {
                xpos: self.sim.data.xpos().to_vec(),
                xipos: self.sim.data.xipos().to_vec(),
                ten_length: self.sim.data.ten_length().to_vec(),
                ten_velocity: self.sim.data.ten_velocity().to_vec(),
            }),
        };
        serde_json::to_value(snapshot).map_err(Self::snapshot_error)
    }

    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), EnvError> {
        let MujocoSnapshot { mj_state, elapsed, rng, last_info, kinematics } =
            parse_snapshot(&self.spec.id, snapshot)?;
        let size = self.sim.data.model().state_size(SNAPSHOT_STATE as u32);
        check_state("mj_state", &mj_state, size)?;
        if let Some(k) = &kinematics {
            let data = &self.sim.data;
            let sizes = [data.xpos().len(), data.xipos().len()];
            let tendons = [data.ten_length().len(), data.ten_velocity().len()];
            if [k.xpos.len(), k.xipos.len()] != sizes
                || [k.ten_length.len(), k.ten_velocity.len()] != tendons
            {
                return Err(EnvError::BadSnapshot(format!(
                    "{}: kinematics of another model",
                    self.spec.id
                )));
            }
        }
        self.sim.data.set_state(&mj_state, SNAPSHOT_STATE as u32).map_err(Self::snapshot_error)?;
        // The rest of the derived quantities need no `mj_forward`: the next `mj_step` computes
        // them before anything reads them.
        if let Some(k) = kinematics {
            let data = &mut self.sim.data;
            data.xpos_mut().copy_from_slice(&k.xpos);
            data.xipos_mut().copy_from_slice(&k.xipos);
            data.ten_length_mut().copy_from_slice(&k.ten_length);
            data.ten_velocity_mut().copy_from_slice(&k.ten_velocity);
        }
        self.elapsed = elapsed;
        self.rng = rng;
        self.last_info = last_info;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_path_var_is_named_after_the_file() {
        assert_eq!(model_path_var("walker2d.xml"), "CINDER_WALKER2D_XML");
        assert_eq!(model_path_var("half_cheetah.xml"), "CINDER_HALF_CHEETAH_XML");
    }

    #[test]
    fn pairwise_sum_adds_as_numpy() {
        // Below 8 values: left to right.
        let few = [1e16, 1.0, -1e16, 1.0];
        assert_eq!(pairwise_sum(&few), ((1e16 + 1.0) - 1e16) + 1.0);
        // 8 values: a tree, which here rounds otherwise than left to right.
        let eight = [1e16, 1.0, 1.0, 1.0, -1e16, 1.0, 1.0, 1.0];
        let sequential = eight.iter().fold(0.0, |s, v| s + v);
        let tree = ((1e16 + 1.0) + (1.0 + 1.0)) + ((-1e16 + 1.0) + (1.0 + 1.0));
        assert_eq!(pairwise_sum(&eight), tree);
        assert_ne!(tree, sequential);
        // 17 values: 8 interleaved partial sums (the 9th value joins the 1st), then the leftover.
        let mut seventeen = [0.0; 17];
        seventeen[0] = 1e16;
        seventeen[8] = 1.0;
        seventeen[16] = 1.0;
        seventeen[1] = -1e16;
        assert_eq!(pairwise_sum(&seventeen), ((1e16 + 1.0) + -1e16) + 1.0);
        // Beyond 128: halves at a multiple of 8.
        let long: Vec<f64> = (0..300).map(|i| f64::from(i) * 0.1).collect();
        assert_eq!(pairwise_sum(&long), pairwise_sum(&long[..144]) + pairwise_sum(&long[144..]));
        assert_eq!(sum_of_squares(&[3.0, 4.0]), 25.0);
        assert_eq!(sum_of_squares(&eight), pairwise_sum(&eight.map(|v| v * v)));
    }

    #[test]
    fn norm_is_a_fused_chain() {
        assert_eq!(norm(&[3.0, 4.0]), 5.0);
        assert_eq!(norm(&[]), 0.0);
        let (x, y, z) = (0.1f64, 0.7f64, -0.3f64);
        assert_eq!(norm(&[x, y, z]), z.mul_add(z, y.mul_add(y, x * x)).sqrt());
    }

    #[test]
    fn uniform_noise_draws_in_order_within_the_scale() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let noisy = uniform_noise(&mut rng, &[1.0, -2.0, 0.0], 0.25);
        let mut again = ChaCha8Rng::seed_from_u64(3);
        let draws: Vec<f64> = (0..3).map(|_| again.random_range(-0.25..0.25)).collect();
        assert_eq!(noisy, [1.0 + draws[0], -2.0 + draws[1], draws[2]]);
        assert!(draws.iter().all(|d| d.abs() < 0.25));
    }
}
