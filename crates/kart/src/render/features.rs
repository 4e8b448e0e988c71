//! The paper's features from a rendered frame: cell averages on the 25 x 19 grid, in CIELAB.

use super::{FEATURES, GRID};
use crate::cielab::srgb8_to_lab;

/// Averages an RGBA frame (`w` x `h`, a multiple of the grid) into the 25 x 19 grid and
/// converts each cell to CIELAB.
pub fn average_to_lab(pixels: &[u8], w: u32, h: u32) -> Vec<f32> {
    let (gw, gh) = GRID;
    let (bw, bh) = (w / gw, h / gh);
    let mut out = Vec::with_capacity(FEATURES);
    for gy in 0..gh {
        for gx in 0..gw {
            let mut sum = [0u32; 3];
            for y in gy * bh..(gy + 1) * bh {
                for x in gx * bw..(gx + 1) * bw {
                    let p = ((y * w + x) * 4) as usize;
                    for c in 0..3 {
                        sum[c] += u32::from(pixels[p + c]);
                    }
                }
            }
            let count = bw * bh;
            let mean = sum.map(|s| ((s + count / 2) / count) as u8);
            out.extend_from_slice(&srgb8_to_lab(mean));
        }
    }
    out
}
