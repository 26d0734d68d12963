//! Playing a checkpoint's evaluation episodes and keeping what each step looked like: the
//! library's [`cinder::record::play`] on the run's built-in env, or, for a Gymnasium env, on
//! copies that keep the frames the env draws itself.

use std::path::Path;
#[cfg(feature = "gymnasium")]
use std::sync::{Arc, Mutex, PoisonError};

use cinder::checkpoint::Checkpoint;
#[cfg(feature = "gymnasium")]
use cinder::envs::gymnasium::GymnasiumEnv;
#[cfg(feature = "gymnasium")]
use cinder::envs::render::{Frame, RenderError, Scene};
#[cfg(feature = "gymnasium")]
use cinder::envs::{Action, Env, EnvError, EnvSpec, Step};
use cinder::policy::Policy;
pub use cinder::record::Played;

/// Plays `episodes` deterministic evaluation episodes of the checkpoint in `dir` (opened as
/// `ckpt`) from `seed`, exactly as `cinder eval --episodes N --seed S` does.
pub fn play(dir: &Path, ckpt: &Checkpoint, episodes: usize, seed: u64) -> Result<Played, String> {
    let config = &ckpt.config;
    let envs = config.env.make_copies(episodes).map_err(|e| e.to_string())?;
    let spec = envs[0].spec().clone();
    let mut policy = Policy::load_for(dir, &spec).map_err(|e| format!("{}: {e}", dir.display()))?;
    cinder::record::play(&mut policy, envs, config.env.resolved_threads(), seed)
        .map_err(|e| e.to_string())
}

/// The frames a Gymnasium env drew while its episodes were played, in the order drawn, shared
/// by every copy (and every checkpoint) of one `cinder render`.
#[cfg(feature = "gymnasium")]
#[derive(Default)]
pub struct Film(Mutex<Vec<Frame>>);

#[cfg(feature = "gymnasium")]
impl Film {
    fn keep(&self, frame: Frame) -> usize {
        let mut frames = self.0.lock().unwrap_or_else(PoisonError::into_inner);
        frames.push(frame);
        frames.len() - 1
    }

    /// The frames, once the episodes are played.
    pub fn into_frames(self) -> Vec<Frame> {
        self.0.into_inner().unwrap_or_else(PoisonError::into_inner)
    }
}

/// As [`play`], on copies of a Gymnasium env made to draw (`render_mode = "rgb_array"`): every
/// reset and step keeps the env's frame in `film`, and records its index in `film` as its
/// state, which [`FilmScene`] draws. Returns the env's `render_fps` too, if it has one.
#[cfg(feature = "gymnasium")]
pub fn play_filmed(
    dir: &Path,
    ckpt: &Checkpoint,
    episodes: usize,
    seed: u64,
    film: &Arc<Film>,
) -> Result<(Played, Option<f64>), String> {
    let source = ckpt.config.env.gymnasium_source();
    let mut envs: Vec<Box<dyn Env>> = Vec::new();
    let mut fps = None;
    for _ in 0..episodes {
        let env = GymnasiumEnv::for_frames(&source).map_err(|e| e.to_string())?;
        fps = env.render_fps();
        envs.push(Box::new(Filmed { env, film: Arc::clone(film), shown: 0 }));
    }
    let spec = envs[0].spec().clone();
    let mut policy = Policy::load_for(dir, &spec).map_err(|e| format!("{}: {e}", dir.display()))?;
    let played = cinder::record::play(&mut policy, envs, ckpt.config.env.resolved_threads(), seed)
        .map_err(|e| e.to_string())?;
    Ok((played, fps))
}

/// A Gymnasium env copy that keeps each frame it shows; its "state" is the frame's index.
#[cfg(feature = "gymnasium")]
struct Filmed {
    env: GymnasiumEnv,
    film: Arc<Film>,
    shown: usize,
}

#[cfg(feature = "gymnasium")]
impl Filmed {
    fn shoot(&mut self) -> Result<(), EnvError> {
        let frame = self.env.frame()?;
        let (width, height) = (frame.width as u32, frame.height as u32);
        self.shown = self.film.keep(Frame { width, height, rgb: frame.rgb });
        Ok(())
    }
}

#[cfg(feature = "gymnasium")]
impl Env for Filmed {
    fn spec(&self) -> &EnvSpec {
        self.env.spec()
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, EnvError> {
        let obs = self.env.reset(seed)?;
        self.shoot()?;
        Ok(obs)
    }

    fn step(&mut self, action: Action<'_>) -> Result<Step, EnvError> {
        let step = self.env.step(action)?;
        self.shoot()?;
        Ok(step)
    }

    fn state(&self) -> Vec<f64> {
        vec![self.shown as f64]
    }

    fn set_state(&mut self, state: &[f64]) -> Result<Vec<f64>, EnvError> {
        self.env.set_state(state)
    }
}

/// Shows the frame of a [`Film`] a recorded state names.
#[cfg(feature = "gymnasium")]
pub struct FilmScene {
    frames: Arc<Vec<Frame>>,
}

#[cfg(feature = "gymnasium")]
impl FilmScene {
    pub fn new(frames: Arc<Vec<Frame>>) -> Self {
        FilmScene { frames }
    }
}

#[cfg(feature = "gymnasium")]
impl Scene for FilmScene {
    fn draw(
        &mut self,
        state: &[f64],
        _action: Option<&[f64]>,
        out: &mut Frame,
    ) -> Result<(), RenderError> {
        let frame = &self.frames[state[0] as usize];
        if (frame.width, frame.height) != (out.width, out.height) {
            return Err(RenderError::Backend(format!(
                "the env drew a {}x{} frame after a {}x{} one: cinder render takes one size",
                frame.width, frame.height, out.width, out.height
            )));
        }
        out.rgb.copy_from_slice(&frame.rgb);
        Ok(())
    }
}
