//! MountainCar-v0 and MountainCarContinuous-v0 drawn as Gymnasium 1.1.1 draws their
//! `rgb_array` frames (`gymnasium/envs/classic_control/mountain_car.py` and
//! `continuous_mountain_car.py`, whose `render`s are the same code): on white, 600 × 400, the
//! positions -1.2 to 0.6 across the width; the hill `height(x) = 0.45 sin(3x) + 0.55` as a
//! black anti-aliased line through 100 points; a black car 40 × 20 pixels, 10 pixels above the
//! hill at its position, tilted by `cos(3 * position)` radians, with two grey (128, 128, 128)
//! wheels of radius 8; and a flag at the goal: a black pole 50 pixels high and a (204, 204, 0)
//! pennant. The two envs differ only in the goal, so the flag stands at 0.5 in MountainCar-v0
//! and at 0.45 in MountainCarContinuous-v0.

use super::pygame::{Canvas, Rgb, rotate_rad};
use super::{Frame, RenderError, Scene, SceneOptions, boxed};
use crate::envs::EnvKwargs;

/// Gymnasium's `screen_width`, `screen_height`.
const SCREEN: (u32, u32) = (600, 400);
/// `min_position`, `max_position`.
const POSITIONS: (f64, f64) = (-1.2, 0.6);
/// Pixels per position unit: `screen_width / (max_position - min_position)`.
const SCALE: f64 = 600.0 / (POSITIONS.1 - POSITIONS.0);
/// `carwidth`, `carheight`.
const CAR: (f64, f64) = (40.0, 20.0);
/// `clearance`: the car's bottom above the hill, in pixels.
const CLEARANCE: f64 = 10.0;
/// Points of the hill's line: `np.linspace(min_position, max_position, 100)`.
const HILL_POINTS: usize = 100;
/// The flag pole's height and the pennant's length, in pixels.
const FLAG: (i32, i32) = (50, 25);
const BLACK: Rgb = (0, 0, 0);
const WHEEL_COLOR: Rgb = (128, 128, 128);
const FLAG_COLOR: Rgb = (204, 204, 0);
/// MountainCar-v0's `goal_position`.
const GOAL_DISCRETE: f64 = 0.5;
/// MountainCarContinuous-v0's `goal_position`.
const GOAL_CONTINUOUS: f64 = 0.45;

/// `_height(xs)`: the hill's height at position `x`.
fn height(x: f64) -> f64 {
    (3.0 * x).sin() * 0.45 + 0.55
}

/// Draws MountainCar states (`[position, velocity]`) of the env with flag at `goal`.
pub struct MountainCarScene {
    canvas: Canvas,
    env: &'static str,
    goal: f64,
}

impl MountainCarScene {
    /// A scene drawing `width × height` frames (Gymnasium's are 600 × 400) of `env`, whose goal
    /// (flag) is at position `goal`.
    pub fn new(width: u32, height: u32, env: &'static str, goal: f64) -> Result<Self, RenderError> {
        Ok(MountainCarScene { canvas: Canvas::new(width, height, SCREEN)?, env, goal })
    }

    /// MountainCar-v0's scene for a registry entry.
    pub fn make_discrete(
        options: &SceneOptions,
        _kwargs: &EnvKwargs,
    ) -> Result<Box<dyn Scene>, RenderError> {
        boxed(Self::new(options.width, options.height, "MountainCar-v0", GOAL_DISCRETE))
    }

    /// MountainCarContinuous-v0's scene for a registry entry.
    pub fn make_continuous(
        options: &SceneOptions,
        _kwargs: &EnvKwargs,
    ) -> Result<Box<dyn Scene>, RenderError> {
        let env = "MountainCarContinuous-v0";
        boxed(Self::new(options.width, options.height, env, GOAL_CONTINUOUS))
    }

    /// The hill through `linspace`'s points (`i * step + start`, the last one exactly `stop`).
    fn draw_hill(&mut self) {
        let step = (POSITIONS.1 - POSITIONS.0) / (HILL_POINTS - 1) as f64;
        let points: Vec<_> = (0..HILL_POINTS)
            .map(|i| if i + 1 == HILL_POINTS { POSITIONS.1 } else { i as f64 * step + POSITIONS.0 })
            .map(|x| ((x - POSITIONS.0) * SCALE, height(x) * SCALE))
            .collect();
        self.canvas.aalines(&points, BLACK);
    }

    /// The car body and its wheels at position `pos`.
    fn draw_car(&mut self, pos: f64) {
        let angle = (3.0 * pos).cos();
        let place = |corner: (f64, f64)| {
            let (x, y) = rotate_rad(corner, angle);
            (x + (pos - POSITIONS.0) * SCALE, y + CLEARANCE + height(pos) * SCALE)
        };
        let (half, top) = (CAR.0 / 2.0, CAR.1);
        let body = [(-half, 0.0), (-half, top), (half, top), (half, 0.0)].map(place);
        self.canvas.polygon(&body, BLACK);
        for wheel in [(CAR.0 / 4.0, 0.0), (-CAR.0 / 4.0, 0.0)] {
            let (x, y) = place(wheel);
            self.canvas.disc((x as i32, y as i32), (CAR.1 / 2.5) as i32, WHEEL_COLOR);
        }
    }

    /// The flag pole from the hill at the goal, and the pennant at its top pointing right.
    fn draw_flag(&mut self) {
        let x = ((self.goal - POSITIONS.0) * SCALE) as i32;
        let y1 = (height(self.goal) * SCALE) as i32;
        let y2 = y1 + FLAG.0;
        self.canvas.vline(x, y1, y2, BLACK);
        let pennant = [(x, y2), (x, y2 - 10), (x + FLAG.1, y2 - 5)];
        self.canvas.polygon(&pennant.map(|(x, y)| (f64::from(x), f64::from(y))), FLAG_COLOR);
    }
}

impl Scene for MountainCarScene {
    fn draw(
        &mut self,
        state: &[f64],
        _action: Option<&[f64]>,
        out: &mut Frame,
    ) -> Result<(), RenderError> {
        let &[position, _] = state else {
            return Err(RenderError::State { env: self.env, expected: 2, got: state.len() });
        };
        self.canvas.clear();
        self.draw_hill();
        self.draw_car(position);
        self.draw_flag();
        self.canvas.write(out)
    }
}

#[cfg(test)]
mod tests {
    use super::super::pygame::pixel;
    use super::*;

    const BLACK_RGB: [u8; 3] = [0, 0, 0];
    const WHITE: [u8; 3] = [255; 3];

    fn drawn(goal: f64, position: f64) -> Frame {
        let mut scene = MountainCarScene::new(600, 400, "MountainCar-v0", goal).unwrap();
        let mut frame = Frame::new(600, 400);
        scene.draw(&[position, 0.0], None, &mut frame).unwrap();
        frame
    }

    /// The frame row of the point `above` pixels over the hill at position `x`.
    fn row_over_hill(x: f64, above: f64) -> u32 {
        (399.0 - (height(x) * SCALE + above)).round() as u32
    }

    /// The frame column of position `x`.
    fn column(x: f64) -> u32 {
        ((x - POSITIONS.0) * SCALE) as u32
    }

    #[test]
    fn the_car_sits_on_the_hill_at_its_position() {
        let frame = drawn(GOAL_DISCRETE, -0.5);
        assert_eq!(pixel(&frame, column(-0.5), row_over_hill(-0.5, 20.0)), BLACK_RGB, "car");
        assert_eq!(pixel(&frame, column(-0.5), row_over_hill(-0.5, 40.0)), WHITE, "above it");
        assert_eq!(pixel(&frame, column(0.0), row_over_hill(0.0, 20.0)), WHITE, "not at 0");
        // The wheels, a quarter of the car's width either side of its middle.
        let wheel = pixel(&frame, column(-0.5) + 10, row_over_hill(-0.5, 11.0));
        assert_eq!(wheel, [128, 128, 128]);
        // The hill's line under the car's right, at position 0.2.
        assert_ne!(pixel(&frame, column(0.2), row_over_hill(0.2, 0.0)), WHITE, "hill");
    }

    #[test]
    fn the_car_moves_right_with_position_and_the_flag_follows_the_goal() {
        let right = drawn(GOAL_DISCRETE, 0.3);
        assert_eq!(pixel(&right, column(0.3), row_over_hill(0.3, 20.0)), BLACK_RGB);
        assert_eq!(pixel(&right, column(-0.5), row_over_hill(-0.5, 20.0)), WHITE);
        // The pennant points right from the top of the pole, 45 pixels above the hill.
        let pennant = |frame: &Frame, goal: f64| {
            let y = 399 - ((height(goal) * SCALE) as u32 + 45);
            pixel(frame, column(goal) + 8, y)
        };
        assert_eq!(pennant(&right, GOAL_DISCRETE), [204, 204, 0]);
        let continuous = drawn(GOAL_CONTINUOUS, 0.3);
        assert_eq!(pennant(&continuous, GOAL_CONTINUOUS), [204, 204, 0]);
        assert_eq!(pennant(&continuous, GOAL_DISCRETE), WHITE, "no flag at 0.5");
    }

    #[test]
    fn a_state_of_another_length_is_refused() {
        let mut scene = MountainCarScene::new(600, 400, "MountainCar-v0", 0.5).unwrap();
        let err = scene.draw(&[0.0; 4], None, &mut Frame::new(600, 400)).unwrap_err();
        assert_eq!(err, RenderError::State { env: "MountainCar-v0", expected: 2, got: 4 });
    }
}
