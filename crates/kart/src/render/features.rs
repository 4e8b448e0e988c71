//! The paper's features from a rendered frame: cell averages on the 25 x 19 grid, in CIELAB.

use image::{imageops, ImageBuffer, Rgba};

use super::{FEATURES, GRID};
use crate::cielab::srgb8_to_lab;

/// Averages an RGBA frame (`w` x `h`, at least the grid's size) into the 25 x 19 grid and
/// converts each cell to CIELAB.
///
/// Cells are whole blocks of pixels (`w / 25` by `h / 19`); the rows and columns past the last
/// whole block (the bottom 11 rows of an 800 x 600 frame; none of the 100 x 76 feature frame,
/// [`super::FEATURE_FRAME`]) are left out, so every cell averages the same number of pixels.
/// The average is `image`'s thumbnail, which on whole blocks is the rounded integer mean of
/// each channel.
///
/// # Panics
/// If `pixels` holds fewer than `w * h` RGBA pixels, or the frame is smaller than the grid.
pub fn average_to_lab(pixels: &[u8], w: u32, h: u32) -> Vec<f32> {
    let (gw, gh) = GRID;
    assert!(
        w >= gw && h >= gh,
        "a {w} x {h} frame is smaller than the grid"
    );
    let frame = ImageBuffer::<Rgba<u8>, &[u8]>::from_raw(w, h, pixels)
        .expect("an RGBA frame of w x h pixels");
    let whole_blocks = imageops::crop_imm(&frame, 0, 0, w / gw * gw, h / gh * gh);
    let cells = imageops::thumbnail(&*whole_blocks, gw, gh);
    let mut out = Vec::with_capacity(FEATURES);
    for cell in cells.pixels() {
        let [r, g, b, _] = cell.0;
        out.extend_from_slice(&srgb8_to_lab([r, g, b]));
    }
    out
}
