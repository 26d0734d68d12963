//! Tiling env frames side by side, and the text overlay drawn on them in an embedded 8x8
//! bitmap font.

use cinder::envs::render::Frame;
use font8x8::legacy::BASIC_LEGACY;

/// Side of a glyph of [`BASIC_LEGACY`] in font pixels.
const GLYPH: u32 = 8;

/// What the app draws on frames besides the env.
pub trait Canvas {
    /// Copies `tile` (of this frame's height) in with its left edge at column `x0`.
    fn blit(&mut self, tile: &Frame, x0: u32);
    /// Writes `lines` in black on a translucent white box at the top left corner, with font
    /// pixels `scale` image pixels wide; characters outside ASCII show as `?`, and lines too
    /// long for the image lose their beginning (`..` marks the cut).
    fn overlay(&mut self, lines: &[String], scale: u32);
}

impl Canvas for Frame {
    fn blit(&mut self, tile: &Frame, x0: u32) {
        let (row, tile_row) = ((self.width * 3) as usize, (tile.width * 3) as usize);
        for y in 0..tile.height.min(self.height) as usize {
            let at = y * row + (x0 * 3) as usize;
            self.rgb[at..at + tile_row].copy_from_slice(&tile.rgb[y * tile_row..][..tile_row]);
        }
    }

    fn overlay(&mut self, lines: &[String], scale: u32) {
        let (pad, cell) = (2 * scale, GLYPH * scale);
        let max_chars = (self.width.saturating_sub(2 * pad) / cell) as usize;
        let lines: Vec<String> = lines.iter().map(|l| fit(l, max_chars)).collect();
        let longest = lines.iter().map(|l| l.chars().count()).max().unwrap_or(0) as u32;
        let box_w = (longest * cell + 2 * pad).min(self.width);
        let box_h = (lines.len() as u32 * (cell + scale) + 2 * pad).min(self.height);
        for y in 0..box_h {
            for x in 0..box_w {
                blend_white(self, x, y);
            }
        }
        for (i, line) in lines.iter().enumerate() {
            let top = pad + i as u32 * (cell + scale);
            for (j, c) in line.chars().enumerate() {
                glyph(self, c, pad + j as u32 * cell, top, scale);
            }
        }
    }
}

/// Mixes pixel (x, y) 3:1 with white.
fn blend_white(frame: &mut Frame, x: u32, y: u32) {
    let at = ((y * frame.width + x) * 3) as usize;
    for v in &mut frame.rgb[at..at + 3] {
        *v = ((*v as u16 + 3 * 255) / 4) as u8;
    }
}

/// Draws character `c` in black with its top left corner at (x0, y0).
fn glyph(frame: &mut Frame, c: char, x0: u32, y0: u32, scale: u32) {
    let bitmap = BASIC_LEGACY[if c.is_ascii() { c as usize } else { '?' as usize }];
    for (row, bits) in bitmap.iter().enumerate() {
        for col in 0..GLYPH {
            // Bit 0 is the glyph's leftmost pixel.
            if bits >> col & 1 == 0 {
                continue;
            }
            for dy in 0..scale {
                for dx in 0..scale {
                    let (x, y) = (x0 + col * scale + dx, y0 + row as u32 * scale + dy);
                    if x < frame.width && y < frame.height {
                        let at = ((y * frame.width + x) * 3) as usize;
                        frame.rgb[at..at + 3].fill(0);
                    }
                }
            }
        }
    }
}

/// `line` cut to `max_chars` characters, keeping its end (a path's most telling part).
fn fit(line: &str, max_chars: usize) -> String {
    let n = line.chars().count();
    if n <= max_chars {
        return line.to_string();
    }
    let keep = max_chars.saturating_sub(2);
    let tail: String = line.chars().skip(n - keep).collect();
    format!("..{tail}")
}

/// Font pixel size for a tile `width` pixels wide: 2 from 300 pixels on, else 1.
pub fn text_scale(width: u32) -> u32 {
    if width >= 300 { 2 } else { 1 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_lines_keep_their_end() {
        assert_eq!(fit("runs/abc/best", 20), "runs/abc/best");
        assert_eq!(fit("runs/abc/best", 8), "..c/best");
    }

    #[test]
    fn overlay_draws_dark_text_on_a_light_box() {
        let mut image = Frame::new(100, 40);
        image.overlay(&["Hi".to_string()], 1);
        // The box lightens the black image; the glyphs stay black.
        assert_eq!(image.rgb[0], 191);
        let black = |x: usize, y: usize| image.rgb[(y * 100 + x) * 3] == 0;
        assert!((2..10).any(|y| (2..18).any(|x| black(x, y))), "no glyph pixel");
        assert_eq!(image.rgb[(39 * 100 + 99) * 3], 0, "outside the box");
    }

    #[test]
    fn blit_places_a_tile_at_its_column() {
        let mut canvas = Frame::new(4, 2);
        let tile = Frame { width: 2, height: 2, rgb: vec![9; 12] };
        canvas.blit(&tile, 2);
        assert_eq!(&canvas.rgb[..6], &[0; 6]);
        assert_eq!(&canvas.rgb[6..12], &[9; 6]);
    }
}
