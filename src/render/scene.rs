//! Drawing an env's state: one [`Scene`] per env, with Gymnasium's frame size and rate.

use super::canvas::Image;
use super::pendulum::PendulumScene;

/// Draws states of one env into frames of one size.
pub trait Scene {
    /// Draws the env in `state` ([`cinder::envs::Env::state`]) right after a step with `action`
    /// (`None` for the state a reset started) into `out`, an image of the scene's size.
    fn draw(
        &mut self,
        state: &[f64],
        action: Option<&[f64]>,
        out: &mut Image,
    ) -> Result<(), String>;
}

/// How Gymnasium 1.1.1 shows an env: its `rgb_array` frame size and `render_fps`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Look {
    /// Frame width in pixels.
    pub width: u32,
    /// Frame height in pixels.
    pub height: u32,
    /// Frames per second of simulated time (one frame a step).
    pub fps: f64,
}

/// Gymnasium's look of `env_id`, for the envs `cinder render` draws.
pub fn gymnasium_look(env_id: &str) -> Result<Look, String> {
    match env_id {
        "Pendulum-v1" => Ok(Look { width: 500, height: 500, fps: 30.0 }),
        // dt = 0.002 s × frame_skip 4: 125 steps a second.
        "Walker2d-v4" => Ok(Look { width: 480, height: 480, fps: 125.0 }),
        other => Err(cannot_draw(other)),
    }
}

/// A scene drawing `env_id` into `width × height` frames; `fast` trades MuJoCo's shadow and
/// anti-aliasing quality for speed (Pendulum-v1 is fast as it is).
pub fn scene_for(
    env_id: &str,
    width: u32,
    height: u32,
    fast: bool,
) -> Result<Box<dyn Scene>, String> {
    match env_id {
        "Pendulum-v1" => Ok(Box::new(PendulumScene::new(width, height)?)),
        #[cfg(feature = "render")]
        "Walker2d-v4" => Ok(Box::new(super::walker2d::Walker2dScene::new(width, height, fast)?)),
        #[cfg(not(feature = "render"))]
        "Walker2d-v4" => {
            let _ = fast;
            Err("Walker2d-v4 frames need MuJoCo's renderer: build cinder with the `render` cargo \
                 feature (on by default)"
                .into())
        }
        other => Err(cannot_draw(other)),
    }
}

fn cannot_draw(env_id: &str) -> String {
    format!("cinder render cannot draw {env_id} (it draws Pendulum-v1 and Walker2d-v4)")
}
