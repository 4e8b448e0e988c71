//! The paper's features from a rendered frame: cell averages on the 25 x 19 grid, in CIELAB.

use super::{FEATURES, GRID};
use crate::cielab::srgb8_to_lab;

/// Averages an RGBA frame (`w` x `h`, at least the grid's size) into the 25 x 19 grid and
/// converts each cell to CIELAB.
///
/// Cells are whole blocks of pixels (`w / 25` by `h / 19`); the rows and columns past the last
/// whole block (the bottom 11 rows of an 800 x 600 frame; none of the 100 x 76 feature frame,
/// [`super::FEATURE_FRAME`]) are left out, so every cell averages the same number of pixels.
/// A cell's colour is the integer mean of each channel, rounded half up (what `image`'s
/// thumbnail gave on whole blocks, which this replaced: the same features, tested).
///
/// # Panics
/// If `pixels` holds fewer than `w * h` RGBA pixels, or the frame is smaller than the grid.
pub fn average_to_lab(pixels: &[u8], w: u32, h: u32) -> Vec<f32> {
    let (gw, gh) = GRID;
    assert!(
        w >= gw && h >= gh,
        "a {w} x {h} frame is smaller than the grid"
    );
    let (w, h, gw, gh) = (w as usize, h as usize, gw as usize, gh as usize);
    assert!(
        pixels.len() >= w * h * 4,
        "an RGBA frame of {w} x {h} pixels needs {} bytes, not {}",
        w * h * 4,
        pixels.len()
    );
    let (block_w, block_h) = (w / gw, h / gh);
    let mut sums = vec![[0u32; 3]; gw * gh];
    for y in 0..gh * block_h {
        let row = &pixels[y * w * 4..][..gw * block_w * 4];
        let cells = &mut sums[y / block_h * gw..][..gw];
        for (sum, block) in cells.iter_mut().zip(row.chunks_exact(block_w * 4)) {
            for pixel in block.chunks_exact(4) {
                for c in 0..3 {
                    sum[c] += u32::from(pixel[c]);
                }
            }
        }
    }
    let n = (block_w * block_h) as u32;
    let mut out = Vec::with_capacity(FEATURES);
    // Neighbouring cells are often one colour (space, the road): convert each run once.
    let mut last: Option<([u8; 3], [f32; 3])> = None;
    for sum in sums {
        let mean = sum.map(|s| ((s + n / 2) / n) as u8);
        let lab = match last {
            Some((colour, lab)) if colour == mean => lab,
            _ => srgb8_to_lab(mean),
        };
        last = Some((mean, lab));
        out.extend_from_slice(&lab);
    }
    out
}
