//! One 256-colour palette for a whole GIF: NeuQuant (`color_quant`) learns it from the first
//! frame, and a lookup table over colours cut to 6 bits a channel maps every pixel of every
//! frame to it, so that only the first frame pays for quantisation.

use color_quant::NeuQuant;

use cinder::envs::render::Frame;

/// A lookup-table entry not computed yet.
const UNSET: u16 = u16::MAX;

/// A GIF palette and the memo of which entry each 6-bit-a-channel colour maps to.
pub struct Palette {
    quant: NeuQuant,
    rgb: Vec<u8>,
    lookup: Vec<u16>,
}

impl Palette {
    /// Learns the palette of `frame` (NeuQuant's sampling factor 10: a balance of quality and
    /// time).
    pub fn learn(frame: &Frame) -> Self {
        let rgba: Vec<u8> =
            frame.rgb.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect();
        let quant = NeuQuant::new(10, 256, &rgba);
        Palette { rgb: quant.color_map_rgb(), quant, lookup: vec![UNSET; 1 << 18] }
    }

    /// The palette as `[r, g, b]` triples.
    pub fn rgb(&self) -> &[u8] {
        &self.rgb
    }

    /// Each pixel of `frame` as the index of its palette colour.
    pub fn indices(&mut self, frame: &Frame) -> Vec<u8> {
        frame
            .rgb
            .chunks_exact(3)
            .map(|p| {
                let key =
                    (p[0] as usize >> 2) << 12 | (p[1] as usize >> 2) << 6 | p[2] as usize >> 2;
                if self.lookup[key] == UNSET {
                    // The middle of the 4-value bucket stands for all of it.
                    let mid = |v: u8| (v & !3) | 2;
                    let index = self.quant.index_of(&[mid(p[0]), mid(p[1]), mid(p[2]), 255]);
                    self.lookup[key] = index as u16;
                }
                self.lookup[key] as u8
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_two_colour_frame_maps_back_to_its_colours() {
        let mut rgb = vec![255; 30 * 3];
        rgb[..15 * 3].chunks_exact_mut(3).for_each(|p| p.copy_from_slice(&[204, 77, 77]));
        let frame = Frame { width: 30, height: 1, rgb };
        let mut palette = Palette::learn(&frame);
        let indices = palette.indices(&frame);
        for (i, &index) in indices.iter().enumerate() {
            let colour = &palette.rgb()[3 * index as usize..][..3];
            let want: &[u8] = if i < 15 { &[204, 77, 77] } else { &[255, 255, 255] };
            let near = colour.iter().zip(want).all(|(&a, &b)| a.abs_diff(b) <= 4);
            assert!(near, "pixel {i}: {colour:?} for {want:?}");
        }
    }
}
