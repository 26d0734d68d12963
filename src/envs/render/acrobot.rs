//! Acrobot-v1 drawn as Gymnasium 1.1.1 draws its `rgb_array` frames
//! (`gymnasium/envs/classic_control/acrobot.py`, `render`): on white, 500 × 500, a world
//! `2 * bound` across with `bound = LINK_LENGTH_1 + LINK_LENGTH_2 + 0.2 = 2.2` centred on the
//! pivot; a black line one link length above the pivot (the height the tip must pass); two
//! links of 1 m, 0.2 m wide, in (0, 204, 204), hanging straight down at `theta1 = theta2 = 0`,
//! `theta1` turning the first counter-clockwise on screen; and a (204, 204, 0) disc of radius
//! `int(0.1 * scale)` = 11 pixels at the start of each link (the pivot and the elbow).

use std::f64::consts::FRAC_PI_2;

use super::pygame::{Canvas, Rgb, rotate_rad};
use super::{Frame, RenderError, Scene, SceneOptions, boxed};
use crate::envs::EnvKwargs;

/// Gymnasium's `SCREEN_DIM`.
const SCREEN_DIM: u32 = 500;
/// `LINK_LENGTH_1`, `LINK_LENGTH_2` (metres).
const LINKS: [f64; 2] = [1.0, 1.0];
/// `bound = LINK_LENGTH_1 + LINK_LENGTH_2 + 0.2`.
const BOUND: f64 = LINKS[0] + LINKS[1] + 0.2;
/// Pixels per metre: `SCREEN_DIM / (bound * 2)`.
const SCALE: f64 = SCREEN_DIM as f64 / (BOUND * 2.0);
/// The pivot's surface coordinates: `offset = SCREEN_DIM / 2` both ways.
const OFFSET: f64 = SCREEN_DIM as f64 / 2.0;
const LINE_COLOR: Rgb = (0, 0, 0);
const LINK_COLOR: Rgb = (0, 204, 204);
const JOINT_COLOR: Rgb = (204, 204, 0);

/// Draws Acrobot-v1 states (`[theta1, theta2, dtheta1, dtheta2]`).
pub struct AcrobotScene {
    canvas: Canvas,
}

impl AcrobotScene {
    /// A scene drawing `width × height` frames (Gymnasium's are 500 × 500).
    pub fn new(width: u32, height: u32) -> Result<Self, RenderError> {
        Ok(AcrobotScene { canvas: Canvas::new(width, height, (SCREEN_DIM, SCREEN_DIM))? })
    }

    /// The scene of a registry entry.
    pub fn make(
        options: &SceneOptions,
        _kwargs: &EnvKwargs,
    ) -> Result<Box<dyn Scene>, RenderError> {
        boxed(Self::new(options.width, options.height))
    }

    /// The goal line: `pygame.draw.line` from `(-2.2 * scale + offset, 1 * scale + offset)` to
    /// `(2.2 * scale + offset, ...)`, whose float ends pygame truncates.
    fn draw_line(&mut self) {
        let y = (1.0 * SCALE + OFFSET) as i32;
        let (x1, x2) = ((-2.2 * SCALE + OFFSET) as i32, (2.2 * SCALE + OFFSET) as i32);
        self.canvas.hline(x1, x2, y, LINE_COLOR);
    }

    /// One link from its start `(x, y)` (surface pixels) at angle `th` from the surface's x
    /// axis, and the disc on its start.
    fn draw_link(&mut self, (x, y): (f64, f64), th: f64, length: f64) {
        let half_width = 0.1 * SCALE;
        let corners = [(0.0, -half_width), (0.0, half_width), (length, half_width)]
            .into_iter()
            .chain([(length, -half_width)])
            .map(|corner| {
                let (cx, cy) = rotate_rad(corner, th);
                (cx + x, cy + y)
            });
        self.canvas.polygon(&corners.collect::<Vec<_>>(), LINK_COLOR);
        self.canvas.disc((x as i32, y as i32), half_width as i32, JOINT_COLOR);
    }
}

/// The two links' starts (pivot, elbow) as surface offsets from the pivot and their angles:
/// Gymnasium computes `p1 = [-l1 cos θ1, l1 sin θ1]` (times `scale`) and swaps each point's
/// coordinates (`xys[:, ::-1]`), so the elbow sits at `(l1 sin θ1, -l1 cos θ1)`; the links point
/// at `θ1 - π/2` and `θ1 + θ2 - π/2`.
fn links(theta1: f64, theta2: f64) -> [((f64, f64), f64); 2] {
    let p1 = [-LINKS[0] * theta1.cos() * SCALE, LINKS[0] * theta1.sin() * SCALE];
    [((0.0, 0.0), theta1 - FRAC_PI_2), ((p1[1], p1[0]), theta1 + theta2 - FRAC_PI_2)]
}

impl Scene for AcrobotScene {
    fn draw(
        &mut self,
        state: &[f64],
        _action: Option<&[f64]>,
        out: &mut Frame,
    ) -> Result<(), RenderError> {
        let &[theta1, theta2, _, _] = state else {
            return Err(RenderError::State { env: "Acrobot-v1", expected: 4, got: state.len() });
        };
        self.canvas.clear();
        self.draw_line();
        for (((x, y), th), length) in links(theta1, theta2).into_iter().zip(LINKS) {
            self.draw_link((x + OFFSET, y + OFFSET), th, length * SCALE);
        }
        self.canvas.write(out)
    }
}

#[cfg(test)]
mod tests {
    use super::super::pygame::pixel;
    use super::*;

    const LINK_RGB: [u8; 3] = [0, 204, 204];
    const WHITE: [u8; 3] = [255; 3];

    fn drawn(theta1: f64, theta2: f64) -> Frame {
        let mut scene = AcrobotScene::new(500, 500).unwrap();
        let mut frame = Frame::new(500, 500);
        scene.draw(&[theta1, theta2, 0.0, 0.0], None, &mut frame).unwrap();
        frame
    }

    #[test]
    fn at_rest_both_links_hang_below_the_pivot_under_the_goal_line() {
        let frame = drawn(0.0, 0.0);
        assert_eq!(pixel(&frame, 250, 250), [204, 204, 0], "the pivot's disc");
        assert_eq!(pixel(&frame, 250, 310), LINK_RGB, "first link below the pivot");
        assert_eq!(pixel(&frame, 250, 420), LINK_RGB, "second link below the elbow");
        assert_eq!(pixel(&frame, 250, 190), WHITE, "nothing above");
        // The line: surface row int(113.6 + 250) = 363 is frame row 136, across the width.
        assert_eq!(pixel(&frame, 10, 136), [0, 0, 0]);
        assert_eq!(pixel(&frame, 490, 136), [0, 0, 0]);
        assert_eq!(pixel(&frame, 10, 140), WHITE);
    }

    #[test]
    fn theta1_swings_the_arm_counter_clockwise_and_theta2_bends_the_elbow() {
        // θ1 = π/2: the first link points right of the pivot (counter-clockwise from down).
        let frame = drawn(FRAC_PI_2, 0.0);
        assert_eq!(pixel(&frame, 310, 250), LINK_RGB, "first link to the right");
        assert_eq!(pixel(&frame, 420, 250), LINK_RGB, "second link goes on to the right");
        assert_eq!(pixel(&frame, 190, 250), WHITE);
        // θ2 = π/2 then turns the second link up from the elbow at (363, 250).
        let bent = drawn(FRAC_PI_2, FRAC_PI_2);
        assert_eq!(pixel(&bent, 364, 190), LINK_RGB, "second link up from the elbow");
        assert_eq!(pixel(&bent, 420, 250), WHITE);
    }

    #[test]
    fn a_state_of_another_length_is_refused() {
        let mut scene = AcrobotScene::new(500, 500).unwrap();
        let err = scene.draw(&[0.0; 6], None, &mut Frame::new(500, 500)).unwrap_err();
        assert_eq!(err, RenderError::State { env: "Acrobot-v1", expected: 4, got: 6 });
    }
}
