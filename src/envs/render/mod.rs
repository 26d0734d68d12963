//! Envs drawn as Gymnasium 1.1.1's `rgb_array` mode draws them: the [`Frame`] a state becomes,
//! the [`Scene`] that draws an env's states, and the [`RenderEntry`] each drawable env carries in
//! the [`REGISTRY`](super::REGISTRY) (its frame size, frame rate and scene), so that whoever
//! shows episodes (`cinder render`) needs to know nothing of any env.
//!
//! The scenes themselves need the `render` cargo feature (Pendulum-v1 and the classic-control
//! envs in pure Rust with tiny-skia, the latter through pygame's drawing calls; MuJoCo envs
//! through MuJoCo's own renderer when `mujoco` is on too); without it the entries still say what
//! an env looks like, and that it needs the feature to be drawn.

#[cfg(feature = "render")]
pub(super) mod acrobot;
#[cfg(feature = "render")]
pub(super) mod cartpole;
#[cfg(feature = "render")]
pub(super) mod mountain_car;
#[cfg(all(feature = "render", feature = "mujoco"))]
pub mod mujoco;
#[cfg(feature = "render")]
pub(super) mod pendulum;
#[cfg(feature = "render")]
mod pygame;

use std::fmt;

use super::EnvKwargs;

/// An 8-bit RGB image, rows top to bottom, 3 bytes a pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `height × width × 3` bytes.
    pub rgb: Vec<u8>,
}

impl Frame {
    /// A black frame.
    pub fn new(width: u32, height: u32) -> Self {
        Frame { width, height, rgb: vec![0; width as usize * height as usize * 3] }
    }
}

/// Why a scene could not be made or could not draw.
#[derive(Debug, Clone, PartialEq)]
pub enum RenderError {
    /// No frame of this size can be drawn.
    FrameSize {
        /// Asked width.
        width: u32,
        /// Asked height.
        height: u32,
    },
    /// A state of the wrong length.
    State {
        /// The env.
        env: &'static str,
        /// Values its state has.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// The drawing backend failed (MuJoCo's renderer, EGL), with its message and what to do.
    Backend(String),
    /// This build lacks the cargo features that draw the env.
    FeatureDisabled {
        /// The env.
        env: String,
        /// The features it needs.
        features: &'static str,
    },
}

impl fmt::Display for RenderError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RenderError::FrameSize { width, height } => {
                write!(f, "cannot draw {width}x{height} frames: give a size above 0")
            }
            RenderError::State { env, expected, got } => {
                write!(f, "a {env} state has {expected} values, got {got}")
            }
            RenderError::Backend(message) => f.write_str(message),
            RenderError::FeatureDisabled { env, features } => write!(
                f,
                "{env} frames need the {features} cargo feature(s): build cinder with them \
                 (on by default)"
            ),
        }
    }
}

impl std::error::Error for RenderError {}

/// Draws states of one env into frames of one size.
pub trait Scene {
    /// Draws the env in `state` ([`Env::state`](super::Env::state)) right after a step with
    /// `action` (`None` for the state a reset started) into `out`, a frame of the scene's size.
    fn draw(
        &mut self,
        state: &[f64],
        action: Option<&[f64]>,
        out: &mut Frame,
    ) -> Result<(), RenderError>;

    /// The frame rate of one frame per env step, where the env's arguments change it from its
    /// registry entry's (a MuJoCo env's `frame_skip` or model timestep); `None`: the entry's.
    fn fps(&self) -> Option<f64> {
        None
    }
}

/// What a scene is asked to draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SceneOptions {
    /// Frame width in pixels.
    pub width: u32,
    /// Frame height in pixels.
    pub height: u32,
    /// Trade quality for speed where the scene can (MuJoCo: a smaller shadow map, no
    /// multisampling); scenes that are fast as they are ignore it.
    pub fast: bool,
}

/// The frame size an env's constructor arguments ask for (a MuJoCo env's `width` and
/// `height`, each if given), which `cinder render`'s own flags override.
pub fn kwargs_frame_size(kwargs: &EnvKwargs) -> (Option<u32>, Option<u32>) {
    let size = |key: &str| {
        kwargs.get(key).and_then(|v| v.as_integer()).and_then(|n| u32::try_from(n).ok())
    };
    (size("width"), size("height"))
}

/// Makes a scene of an env with these constructor arguments (which a MuJoCo env's model and
/// camera depend on; the envs that take none ignore them).
pub type MakeScene = fn(&SceneOptions, &EnvKwargs) -> Result<Box<dyn Scene>, RenderError>;

/// Whether this build can draw a registered env.
#[derive(Debug, Clone, Copy)]
pub enum SceneBuild {
    /// It can, with this function.
    Ready(MakeScene),
    /// It needs these cargo features, which the build lacks.
    FeatureDisabled(&'static str),
}

/// How an env looks, as its registry entry says.
#[derive(Debug, Clone, Copy)]
pub struct RenderEntry {
    /// Gymnasium's `rgb_array` frame width in pixels.
    pub width: u32,
    /// Gymnasium's frame height in pixels.
    pub height: u32,
    /// Gymnasium's `render_fps`: frames per second of simulated time, one frame a step.
    pub fps: f64,
    /// The scene that draws it in this build.
    pub scene: SceneBuild,
}

impl RenderEntry {
    /// A scene of this env at its default constructor arguments drawing frames as `options`
    /// ask.
    pub fn scene(
        &self,
        env_id: &str,
        options: &SceneOptions,
    ) -> Result<Box<dyn Scene>, RenderError> {
        self.scene_with(env_id, options, &EnvKwargs::new())
    }

    /// A scene of this env with the constructor arguments `kwargs` (`[env.kwargs]`).
    pub fn scene_with(
        &self,
        env_id: &str,
        options: &SceneOptions,
        kwargs: &EnvKwargs,
    ) -> Result<Box<dyn Scene>, RenderError> {
        match self.scene {
            SceneBuild::Ready(make) => make(options, kwargs),
            SceneBuild::FeatureDisabled(features) => {
                Err(RenderError::FeatureDisabled { env: env_id.to_string(), features })
            }
        }
    }
}

/// The registry entry's render part of an env this build draws with `make`, else one saying
/// which `features` it needs.
macro_rules! render_entry {
    ($width:expr, $height:expr, $fps:expr, $features:literal, $cfg:meta, $make:expr) => {
        Some($crate::envs::render::RenderEntry {
            width: $width,
            height: $height,
            fps: $fps,
            #[cfg($cfg)]
            scene: $crate::envs::render::SceneBuild::Ready($make),
            #[cfg(not($cfg))]
            scene: $crate::envs::render::SceneBuild::FeatureDisabled($features),
        })
    };
}
pub(super) use render_entry;

/// Boxes a scene constructor's result, for [`MakeScene`].
#[cfg(feature = "render")]
pub(super) fn boxed<S: Scene + 'static>(
    scene: Result<S, RenderError>,
) -> Result<Box<dyn Scene>, RenderError> {
    scene.map(|s| Box::new(s) as Box<dyn Scene>)
}
