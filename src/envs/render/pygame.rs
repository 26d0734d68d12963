//! The pygame calls Gymnasium 1.1.1's classic-control `render()` draws with
//! (`gymnasium/envs/classic_control/cartpole.py`, `acrobot.py`, `mountain_car.py`,
//! `continuous_mountain_car.py`), re-drawn with tiny-skia on a [`Canvas`] that takes the same
//! coordinates: pixels of a pygame surface, y down, which Gymnasium then flips upside down
//! (`pygame.transform.flip(surf, False, True)`), so that y points up on screen.
//!
//! What each call does in pygame 2.6.1, as this canvas reproduces it:
//! - `gfxdraw.aapolygon` and `filled_polygon` (always called together): the points become
//!   integers first, truncated toward zero (pygame's `Sint16FromObj` goes through Python's
//!   `int`); the fill covers the pixels whose centres lie inside that integer polygon, edges
//!   included, and the anti-aliased outline adds about half a pixel all round. Here: the integer
//!   polygon through pixel centres, filled and stroked one pixel wide.
//! - `gfxdraw.aacircle` and `filled_circle` (together too, on integer centre and radius): a disc
//!   of radius `r + 1/2`, anti-aliased.
//! - `gfxdraw.hline` / `vline` and `draw.line` of a horizontal line: one-pixel-wide rows or
//!   columns, both ends included (`draw.line` truncates its float end points).
//! - `draw.aalines`: float points, pixel centres at integers, each point's weight shared
//!   linearly between the two nearest pixel rows (columns): a one-pixel-wide anti-aliased
//!   line (tiny-skia's hairline at Gymnasium's size), its ends squared off.
//! - `pygame.math.Vector2.rotate_rad`: [`rotate_rad`], with pygame's exact quarter turns.
//!
//! Gymnasium's frames are one fixed size; a canvas of another size scales the drawing
//! uniformly to fit and centres it, after the truncations, which stay in Gymnasium's pixels.

use std::f64::consts::{FRAC_PI_2, TAU};

use tiny_skia::{
    Color, FillRule, LineCap, LineJoin, Paint, Path, PathBuilder, Pixmap, Rect, Stroke, Transform,
};

use super::{Frame, RenderError};

/// An RGB colour as Gymnasium writes it.
pub(super) type Rgb = (u8, u8, u8);

/// pygame's `VECTOR_EPSILON`, `Vector2.epsilon`'s default: how near a quarter turn an angle must
/// be for `rotate_rad` to turn exactly.
const VECTOR_EPSILON: f64 = 1e-6;

/// `pygame.math.Vector2((x, y)).rotate_rad(angle)` in pygame 2.6.1 (`src_c/math.c`): the angle
/// is brought into `[0, 2π)` with `fmod` first (so `sin`/`cos` see the reduced angle, as
/// pygame's do), and within `VECTOR_EPSILON` of a multiple of π/2 the turn is exact, with no
/// rounding error, which matters where a coordinate is truncated to a pixel afterwards.
pub(super) fn rotate_rad((x, y): (f64, f64), angle: f64) -> (f64, f64) {
    let mut angle = angle % TAU;
    if angle < 0.0 {
        angle += TAU;
    }
    if (angle + VECTOR_EPSILON) % FRAC_PI_2 < 2.0 * VECTOR_EPSILON {
        return match ((angle + VECTOR_EPSILON) / FRAC_PI_2) as i32 {
            1 => (-y, x),
            2 => (-x, -y),
            3 => (y, -x),
            _ => (x, y),
        };
    }
    let (sin, cos) = angle.sin_cos();
    (cos * x - sin * y, sin * x + cos * y)
}

/// A pygame surface of Gymnasium's size, flipped upside down, drawn into a pixmap of any size.
pub(super) struct Canvas {
    pixmap: Pixmap,
    /// Gymnasium's surface height, for the flip.
    surface_height: f32,
    /// Pixmap pixels per surface pixel.
    scale: f32,
    /// Where the surface's left and top edges land in the pixmap.
    offset: (f32, f32),
}

impl Canvas {
    /// A `width × height` canvas showing a `surface = (w, h)` pygame surface (Gymnasium's size).
    pub(super) fn new(width: u32, height: u32, surface: (u32, u32)) -> Result<Self, RenderError> {
        let pixmap = Pixmap::new(width, height).ok_or(RenderError::FrameSize { width, height })?;
        let (sw, sh) = (surface.0 as f32, surface.1 as f32);
        let scale = (width as f32 / sw).min(height as f32 / sh);
        let offset = ((width as f32 - sw * scale) / 2.0, (height as f32 - sh * scale) / 2.0);
        Ok(Canvas { pixmap, surface_height: sh, scale, offset })
    }

    /// Where the centre of surface pixel `(x, y)` lands, after the flip.
    fn at(&self, x: f64, y: f64) -> (f32, f32) {
        let (ox, oy) = self.offset;
        (
            ox + self.scale * (x as f32 + 0.5),
            oy + self.scale * (self.surface_height - 0.5 - y as f32),
        )
    }

    /// One surface pixel, as a stroke width just over it: tiny-skia draws strokes of one pixel
    /// or less as hairlines, whose corners are not full, and pygame's polygons' are.
    fn line_width(&self) -> f32 {
        self.scale * 1.001
    }

    /// `surf.fill((255, 255, 255))`.
    pub(super) fn clear(&mut self) {
        self.pixmap.fill(Color::WHITE);
    }

    fn paint((r, g, b): Rgb) -> Paint<'static> {
        let mut paint = Paint::default();
        paint.set_color_rgba8(r, g, b, 255);
        paint
    }

    fn fill(&mut self, path: Option<Path>, color: Rgb) {
        if let Some(path) = path {
            let paint = Self::paint(color);
            self.pixmap.fill_path(&path, &paint, FillRule::Winding, Transform::identity(), None);
        }
    }

    fn stroke(&mut self, path: Option<Path>, color: Rgb, stroke: &Stroke) {
        if let Some(path) = path {
            let paint = Self::paint(color);
            self.pixmap.stroke_path(&path, &paint, stroke, Transform::identity(), None);
        }
    }

    /// The path through the surface points `points`, closed or not.
    fn path(&self, points: impl IntoIterator<Item = (f64, f64)>, close: bool) -> Option<Path> {
        let mut path = PathBuilder::new();
        for (i, (x, y)) in points.into_iter().enumerate() {
            let (px, py) = self.at(x, y);
            if i == 0 { path.move_to(px, py) } else { path.line_to(px, py) }
        }
        if close {
            path.close();
        }
        path.finish()
    }

    /// `gfxdraw.aapolygon(surf, points, color)` then `gfxdraw.filled_polygon(...)`.
    pub(super) fn polygon(&mut self, points: &[(f64, f64)], color: Rgb) {
        let integer: Vec<_> = points.iter().map(|&(x, y)| (x.trunc(), y.trunc())).collect();
        let (Some(&first), Some(&last)) = (integer.first(), integer.last()) else { return };
        // The outline starts halfway along the closing edge: tiny-skia's stroker leaves the
        // corner where a closed contour starts less than square, and every corner of pygame's
        // outline is full.
        let start = ((first.0 + last.0) / 2.0, (first.1 + last.1) / 2.0);
        let contour = || std::iter::once(start).chain(integer.iter().copied());
        self.fill(self.path(contour(), true), color);
        let outline =
            Stroke { width: self.line_width(), line_join: LineJoin::Miter, ..Stroke::default() };
        self.stroke(self.path(contour(), true), color, &outline);
    }

    /// `gfxdraw.aacircle(surf, x, y, r, color)` then `gfxdraw.filled_circle(...)`.
    pub(super) fn disc(&mut self, (x, y): (i32, i32), r: i32, color: Rgb) {
        let (cx, cy) = self.at(f64::from(x), f64::from(y));
        self.fill(PathBuilder::from_circle(cx, cy, (r as f32 + 0.5) * self.scale), color);
    }

    /// The surface pixels from `(x1, y1)` to `(x2, y2)`, both included, as one rectangle.
    fn pixels(&mut self, (x1, y1): (i32, i32), (x2, y2): (i32, i32), color: Rgb) {
        let (left, right) = (x1.min(x2) as f64, x1.max(x2) as f64);
        let (low, high) = (y1.min(y2) as f64, y1.max(y2) as f64);
        let (l, t) = self.at(left, high);
        let (r, b) = self.at(right, low);
        let half = self.scale / 2.0;
        if let Some(rect) = Rect::from_ltrb(l - half, t - half, r + half, b + half) {
            self.pixmap.fill_rect(rect, &Self::paint(color), Transform::identity(), None);
        }
    }

    /// `gfxdraw.hline(surf, x1, x2, y, color)`; also `pygame.draw.line` of a horizontal line
    /// once its ends are truncated.
    pub(super) fn hline(&mut self, x1: i32, x2: i32, y: i32, color: Rgb) {
        self.pixels((x1, y), (x2, y), color);
    }

    /// `gfxdraw.vline(surf, x, y1, y2, color)`.
    pub(super) fn vline(&mut self, x: i32, y1: i32, y2: i32, color: Rgb) {
        self.pixels((x, y1), (x, y2), color);
    }

    /// `pygame.draw.aalines(surf, points=points, closed=False, color=color)`.
    pub(super) fn aalines(&mut self, points: &[(f64, f64)], color: Rgb) {
        // One pixel wide: at Gymnasium's size tiny-skia draws it as an anti-aliased hairline,
        // which is nearer pygame's line (0.08 / 255 mean difference on MountainCar's frames)
        // than a stroke just over one pixel, as polygons' outlines take (0.18 / 255).
        let line = Stroke {
            width: self.scale,
            line_cap: LineCap::Square,
            line_join: LineJoin::Round,
            ..Stroke::default()
        };
        self.stroke(self.path(points.iter().copied(), false), color, &line);
    }

    /// The drawing as an RGB frame of the canvas's size.
    pub(super) fn write(&self, out: &mut Frame) -> Result<(), RenderError> {
        let (width, height) = (self.pixmap.width(), self.pixmap.height());
        if (out.width, out.height) != (width, height) {
            return Err(RenderError::FrameSize { width: out.width, height: out.height });
        }
        // Every pixel is opaque, so the premultiplied RGBA holds plain RGB.
        for (rgb, rgba) in out.rgb.chunks_exact_mut(3).zip(self.pixmap.data().chunks_exact(4)) {
            rgb.copy_from_slice(&rgba[..3]);
        }
        Ok(())
    }
}

/// The RGB of pixel `(x, y)` (column, row from the top) of `frame`, for the scenes' tests.
#[cfg(test)]
pub(super) fn pixel(frame: &Frame, x: u32, y: u32) -> [u8; 3] {
    let at = ((y * frame.width + x) * 3) as usize;
    [frame.rgb[at], frame.rgb[at + 1], frame.rgb[at + 2]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quarter_turns_are_exact_and_others_rotate_counter_clockwise() {
        assert_eq!(rotate_rad((3.0, 4.0), FRAC_PI_2), (-4.0, 3.0));
        assert_eq!(rotate_rad((3.0, 4.0), -FRAC_PI_2), (4.0, -3.0));
        assert_eq!(rotate_rad((3.0, 4.0), 2.0 * TAU), (3.0, 4.0));
        let (x, y) = rotate_rad((1.0, 0.0), 0.5);
        assert!((x - 0.5f64.cos()).abs() < 1e-15 && (y - 0.5f64.sin()).abs() < 1e-15);
    }

    #[test]
    fn the_surface_is_flipped_and_polygons_cover_their_integer_pixels() {
        let mut canvas = Canvas::new(20, 12, (20, 12)).unwrap();
        canvas.clear();
        // Gymnasium's y points up: surface row 2 is frame row 12 - 1 - 2 = 9.
        canvas.polygon(&[(2.7, 2.2), (2.7, 4.9), (12.3, 4.9), (12.3, 2.2)], (0, 0, 0));
        let mut frame = Frame::new(20, 12);
        canvas.write(&mut frame).unwrap();
        for (x, y) in [(2, 9), (12, 9), (2, 7), (12, 7), (7, 8)] {
            assert_eq!(pixel(&frame, x, y), [0, 0, 0], "({x}, {y}) is inside");
        }
        for (x, y) in [(1, 8), (13, 8), (7, 10), (7, 6), (7, 2)] {
            assert_eq!(pixel(&frame, x, y), [255; 3], "({x}, {y}) is outside");
        }
    }

    #[test]
    fn a_frame_of_another_size_is_refused() {
        let canvas = Canvas::new(20, 12, (20, 12)).unwrap();
        let err = canvas.write(&mut Frame::new(10, 12)).unwrap_err();
        assert_eq!(err, RenderError::FrameSize { width: 10, height: 12 });
    }
}
