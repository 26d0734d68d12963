//! CartPole-v1 drawn as Gymnasium 1.1.1 draws its `rgb_array` frames
//! (`gymnasium/envs/classic_control/cartpole.py`, `render`): on white, 600 × 400, a black cart
//! 50 × 30 pixels whose top is 100 pixels above the bottom edge, 125 pixels a metre (the
//! screen is the `x_threshold` range ±2.4 m across), so `x = 0` centres it; a pole 10 pixels wide
//! and 125 long (`2 * length`, `length = 0.5`) in (202, 152, 101) from the axle, 7.5 pixels
//! above the cart's middle, leaning right for positive `theta`; the axle, a (129, 132, 203)
//! disc of radius 5; and last, over all of it, the black track line along the cart's middle.

use super::pygame::{Canvas, Rgb, rotate_rad};
use super::{Frame, RenderError, Scene, SceneOptions, boxed};
use crate::envs::EnvKwargs;

/// Gymnasium's `screen_width`, `screen_height`.
const SCREEN: (u32, u32) = (600, 400);
/// Pixels per metre: `screen_width / (2 * x_threshold)` with `x_threshold = 2.4`.
const SCALE: f64 = 600.0 / (2.0 * 2.4);
/// `polewidth`, and `polelen = scale * (2 * length)` with `length = 0.5`.
const POLE: (f64, f64) = (10.0, SCALE * (2.0 * 0.5));
/// `cartwidth`, `cartheight`.
const CART: (f64, f64) = (50.0, 30.0);
/// `carty`, the track's height (called "top of cart" there, it is the cart's middle).
const CART_Y: f64 = 100.0;
const CART_COLOR: Rgb = (0, 0, 0);
const POLE_COLOR: Rgb = (202, 152, 101);
const AXLE_COLOR: Rgb = (129, 132, 203);

/// Draws CartPole-v1 states (`[x, x_dot, theta, theta_dot]`).
pub struct CartPoleScene {
    canvas: Canvas,
}

impl CartPoleScene {
    /// A scene drawing `width × height` frames (Gymnasium's are 600 × 400).
    pub fn new(width: u32, height: u32) -> Result<Self, RenderError> {
        Ok(CartPoleScene { canvas: Canvas::new(width, height, SCREEN)? })
    }

    /// The scene of a registry entry.
    pub fn make(
        options: &SceneOptions,
        _kwargs: &EnvKwargs,
    ) -> Result<Box<dyn Scene>, RenderError> {
        boxed(Self::new(options.width, options.height))
    }

    /// The cart, pole, axle and track with the cart's middle at surface x `cart_x`.
    fn draw_scene(&mut self, cart_x: f64, theta: f64) {
        let (half_w, half_h) = (CART.0 / 2.0, CART.1 / 2.0);
        let cart = [(-half_w, -half_h), (-half_w, half_h), (half_w, half_h), (half_w, -half_h)];
        let cart = cart.map(|(x, y)| (x + cart_x, y + CART_Y));
        self.canvas.polygon(&cart, CART_COLOR);

        let axle_y = CART_Y + CART.1 / 4.0;
        let (half, top) = (POLE.0 / 2.0, POLE.1 - POLE.0 / 2.0);
        let pole = [(-half, -half), (-half, top), (half, top), (half, -half)].map(|corner| {
            let (x, y) = rotate_rad(corner, -theta);
            (x + cart_x, y + axle_y)
        });
        self.canvas.polygon(&pole, POLE_COLOR);
        // Python's int() truncates toward zero, as `as` does.
        let axle = (cart_x as i32, axle_y as i32);
        self.canvas.disc(axle, (POLE.0 / 2.0) as i32, AXLE_COLOR);
        self.canvas.hline(0, SCREEN.0 as i32, CART_Y as i32, CART_COLOR);
    }
}

impl Scene for CartPoleScene {
    fn draw(
        &mut self,
        state: &[f64],
        _action: Option<&[f64]>,
        out: &mut Frame,
    ) -> Result<(), RenderError> {
        let &[x, _, theta, _] = state else {
            return Err(RenderError::State { env: "CartPole-v1", expected: 4, got: state.len() });
        };
        self.canvas.clear();
        self.draw_scene(x * SCALE + f64::from(SCREEN.0) / 2.0, theta);
        self.canvas.write(out)
    }
}

#[cfg(test)]
mod tests {
    use super::super::pygame::pixel;
    use super::*;

    const BLACK: [u8; 3] = [0, 0, 0];
    const WHITE: [u8; 3] = [255; 3];
    const POLE_RGB: [u8; 3] = [202, 152, 101];

    fn drawn(x: f64, theta: f64) -> Frame {
        let mut scene = CartPoleScene::new(600, 400).unwrap();
        let mut frame = Frame::new(600, 400);
        scene.draw(&[x, 0.0, theta, 0.0], None, &mut frame).unwrap();
        frame
    }

    #[test]
    fn an_upright_pole_stands_on_a_centred_cart_on_the_track() {
        let frame = drawn(0.0, 0.0);
        // The track: surface row 100 is frame row 299, across the whole width.
        assert_eq!(pixel(&frame, 5, 299), BLACK);
        assert_eq!(pixel(&frame, 595, 299), BLACK);
        assert_eq!(pixel(&frame, 5, 290), WHITE);
        // The cart spans x 275..=325 and surface rows 85..=115.
        assert_eq!(pixel(&frame, 280, 290), BLACK, "cart");
        assert_eq!(pixel(&frame, 270, 290), WHITE, "left of the cart");
        // The pole rises from the axle (frame row 292) to surface row 227, frame row 172.
        assert_eq!(pixel(&frame, 300, 200), POLE_RGB, "pole above the axle");
        assert_eq!(pixel(&frame, 300, 160), WHITE, "above the pole's top");
        assert_eq!(pixel(&frame, 300, 292), [129, 132, 203], "axle");
    }

    #[test]
    fn positive_theta_leans_right_and_the_cart_moves_with_x() {
        let leaning = drawn(0.0, 0.5);
        let tip = |theta: f64| (300.0 + 110.0 * theta.sin(), 292.0 - 110.0 * theta.cos());
        let (tx, ty) = tip(0.5);
        assert_eq!(pixel(&leaning, tx as u32, ty as u32), POLE_RGB, "tip leans right");
        let (mx, my) = tip(-0.5);
        assert_eq!(pixel(&leaning, mx as u32, my as u32), WHITE, "nothing on the left");
        let moved = drawn(1.0, 0.0);
        assert_eq!(pixel(&moved, 425, 200), POLE_RGB, "x = 1 m is 125 pixels right");
        assert_eq!(pixel(&moved, 300, 200), WHITE);
    }

    #[test]
    fn a_state_of_another_length_is_refused() {
        let mut scene = CartPoleScene::new(600, 400).unwrap();
        let err = scene.draw(&[0.0; 2], None, &mut Frame::new(600, 400)).unwrap_err();
        assert_eq!(err, RenderError::State { env: "CartPole-v1", expected: 4, got: 2 });
    }
}
