//! Drawing an env's state: one [`Scene`] per env, with Gymnasium's frame size and rate.

use super::canvas::Image;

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
