//! Pendulum-v1 drawn as Gymnasium 1.1.1 draws its `rgb_array` frames
//! (`gymnasium/envs/classic_control/pendulum.py`, `render`): on white, a 4.4 × 4.4 world
//! (bound 2.2) centred on the pivot; a red (204, 77, 77) rod one unit long and 0.2 wide, with
//! round ends of radius 0.1; a black axle of radius 0.05; and, once an action was applied, a
//! circular arrow around the pivot whose size is proportional to |torque| (clockwise for
//! negative torque). Pixel radii are truncated to integers as Gymnasium's `int()` does.

use std::f32::consts::PI;

use tiny_skia::{Color, FillRule, Paint, Path, PathBuilder, Pixmap, Stroke, Transform};

use super::{Frame, RenderError, Scene, SceneOptions, boxed};
use crate::envs::EnvKwargs;

/// The world's half width (Gymnasium's `bound`).
const BOUND: f32 = 2.2;
const ROD_COLOR: (u8, u8, u8) = (204, 77, 77);

/// Draws Pendulum-v1 states (`[th, thdot]`, `th = 0` upright) with tiny-skia.
pub struct PendulumScene {
    pixmap: Pixmap,
}

impl PendulumScene {
    /// A scene drawing `width × height` frames (Gymnasium's are 500 × 500).
    pub fn new(width: u32, height: u32) -> Result<Self, RenderError> {
        let pixmap = Pixmap::new(width, height).ok_or(RenderError::FrameSize { width, height })?;
        Ok(PendulumScene { pixmap })
    }

    /// The scene of a registry entry.
    pub fn make(
        options: &SceneOptions,
        _kwargs: &EnvKwargs,
    ) -> Result<Box<dyn Scene>, RenderError> {
        boxed(Self::new(options.width, options.height))
    }

    /// Pixels per world unit, and the pivot's position.
    fn frame(&self) -> (f32, f32, f32) {
        let (w, h) = (self.pixmap.width(), self.pixmap.height());
        (w.min(h) as f32 / (2.0 * BOUND), (w / 2) as f32, (h / 2) as f32)
    }

    fn fill(&mut self, path: Option<Path>, (r, g, b): (u8, u8, u8)) {
        let mut paint = Paint::default();
        paint.set_color_rgba8(r, g, b, 255);
        if let Some(path) = path {
            self.pixmap.fill_path(&path, &paint, FillRule::Winding, Transform::identity(), None);
        }
    }

    /// The rod from the pivot at angle `th`, with its two round ends.
    fn draw_rod(&mut self, th: f32) {
        let (scale, cx, cy) = self.frame();
        let (half_width, length) = (0.1 * scale, scale);
        // Gymnasium rotates by th + π/2 in y-up coordinates: th = 0 points straight up.
        let (sin, cos) = (th + PI / 2.0).sin_cos();
        let at = |x: f32, y: f32| (cx + x * cos - y * sin, cy - (x * sin + y * cos));
        let mut rod = PathBuilder::new();
        for (i, (x, y)) in [(0.0, -half_width), (0.0, half_width), (length, half_width)]
            .into_iter()
            .chain([(length, -half_width)])
            .enumerate()
        {
            let (px, py) = at(x, y);
            if i == 0 { rod.move_to(px, py) } else { rod.line_to(px, py) }
        }
        rod.close();
        self.fill(rod.finish(), ROD_COLOR);
        let radius = half_width.trunc();
        let (ex, ey) = at(length, 0.0);
        self.fill(PathBuilder::from_circle(cx, cy, radius), ROD_COLOR);
        self.fill(PathBuilder::from_circle(ex, ey, radius), ROD_COLOR);
    }

    /// A three-quarter circular arrow around the pivot for torque `u`: `scale·|u|/2` pixels
    /// across as Gymnasium's arrow image, clockwise on screen for `u < 0`.
    fn draw_torque(&mut self, u: f32) {
        let (scale, cx, cy) = self.frame();
        let size = scale * u.abs() / 2.0;
        if size < 1.0 {
            return;
        }
        let (radius, width) = (0.36 * size, 0.1 * size);
        // Screen angles grow clockwise (y points down); mirrored for counter-clockwise.
        let mirror = if u > 0.0 { -1.0 } else { 1.0 };
        let point = |phi: f32, r: f32| (cx + mirror * r * phi.cos(), cy + r * phi.sin());
        let (start, sweep) = (-PI / 4.0, 1.5 * PI);
        let mut arc = PathBuilder::new();
        let (x, y) = point(start, radius);
        arc.move_to(x, y);
        for i in 1..=48 {
            let (x, y) = point(start + sweep * i as f32 / 48.0, radius);
            arc.line_to(x, y);
        }
        let mut paint = Paint::default();
        paint.set_color_rgba8(0, 0, 0, 255);
        let stroke = Stroke { width, ..Stroke::default() };
        if let Some(path) = arc.finish() {
            self.pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
        }
        // The head: a triangle across the arc's end, pointing along it.
        let end = start + sweep;
        let mut head = PathBuilder::new();
        let corners = [point(end, radius - 1.5 * width), point(end, radius + 1.5 * width)];
        let (tip_x, tip_y) = point(end + 2.0 * width / radius, radius);
        head.move_to(corners[0].0, corners[0].1);
        head.line_to(corners[1].0, corners[1].1);
        head.line_to(tip_x, tip_y);
        head.close();
        self.fill(head.finish(), (0, 0, 0));
    }
}

impl Scene for PendulumScene {
    fn draw(
        &mut self,
        state: &[f64],
        action: Option<&[f64]>,
        out: &mut Frame,
    ) -> Result<(), RenderError> {
        if state.len() != 2 {
            return Err(RenderError::State { env: "Pendulum-v1", expected: 2, got: state.len() });
        }
        let th = state[0];
        self.pixmap.fill(Color::WHITE);
        self.draw_rod(th as f32);
        if let Some(&u) = action.and_then(|a| a.first()) {
            self.draw_torque(u as f32);
        }
        let (scale, cx, cy) = self.frame();
        self.fill(PathBuilder::from_circle(cx, cy, (0.05 * scale).trunc()), (0, 0, 0));
        // Every pixel is opaque, so the premultiplied RGBA holds plain RGB.
        for (rgb, rgba) in out.rgb.chunks_exact_mut(3).zip(self.pixmap.data().chunks_exact(4)) {
            rgb.copy_from_slice(&rgba[..3]);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pixel(image: &Frame, x: u32, y: u32) -> [u8; 3] {
        let at = ((y * image.width + x) * 3) as usize;
        [image.rgb[at], image.rgb[at + 1], image.rgb[at + 2]]
    }

    fn drawn(th: f64, u: Option<f64>) -> Frame {
        let mut scene = PendulumScene::new(500, 500).unwrap();
        let mut image = Frame::new(500, 500);
        scene.draw(&[th, 0.0], u.as_ref().map(std::slice::from_ref), &mut image).unwrap();
        image
    }

    #[test]
    fn upright_rod_points_up_from_the_black_axle() {
        let image = drawn(0.0, None);
        assert_eq!(pixel(&image, 250, 250), [0, 0, 0], "axle");
        assert_eq!(pixel(&image, 250, 180), [204, 77, 77], "rod above the pivot");
        assert_eq!(pixel(&image, 250, 320), [255, 255, 255], "nothing below");
        assert_eq!(pixel(&image, 10, 10), [255, 255, 255], "background");
    }

    #[test]
    fn positive_angle_leans_left_and_torque_draws_an_arrow() {
        let image = drawn(PI as f64 / 2.0, None);
        assert_eq!(pixel(&image, 180, 250), [204, 77, 77], "th = π/2 points left");
        let with_torque = drawn(PI as f64 / 2.0, Some(2.0));
        assert_ne!(image, with_torque);
        let mirrored = drawn(PI as f64 / 2.0, Some(-2.0));
        assert_ne!(with_torque, mirrored, "the arrow's direction follows the torque's sign");
    }
}
