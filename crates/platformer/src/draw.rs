//! What every game's drawing shares: an RGBA [`Image`] with filled rectangles and a 3x5 pixel
//! font for the HUD, the palette the Mario games are drawn in, and the screen's size (a game
//! draws its own states: the framework's in [`crate::framework::draw`]). One pixel per
//! distance unit (a tile is 16x16 pixels).

/// The screen, in tiles (as the NES shows it, a little wider).
pub const SCREEN_COLUMNS: usize = 20;
/// Rows of the HUD above the play field.
pub const HUD_HEIGHT: usize = 16;

/// An RGBA image, row-major, 4 bytes a pixel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Pixels across.
    pub width: usize,
    /// Pixels down.
    pub height: usize,
    /// RGBA bytes (alpha always 255), row by row.
    pub pixels: Vec<u8>,
}

/// A colour: red, green, blue.
pub type Rgb = [u8; 3];
/// The sky behind everything.
pub const SKY: Rgb = [107, 140, 255];
/// Ground tiles.
pub const GROUND: Rgb = [200, 76, 12];
/// The dark edges of ground and the marks on blocks.
pub const GROUND_DARK: Rgb = [120, 40, 0];
/// Bricks.
pub const BRICK: Rgb = [180, 60, 20];
/// Question blocks.
pub const QUESTION: Rgb = [252, 188, 60];
/// Used (emptied) blocks.
pub const USED: Rgb = [150, 100, 60];
/// Hard blocks.
pub const HARD: Rgb = [160, 110, 80];
/// Pipes.
pub const PIPE: Rgb = [0, 168, 0];
/// The light stripe of a pipe.
pub const PIPE_LIGHT: Rgb = [128, 208, 16];
/// Cannons.
pub const CANNON: Rgb = [40, 40, 40];
/// Coins.
pub const COIN: Rgb = [252, 216, 0];
/// The flag pole.
pub const POLE: Rgb = [220, 220, 220];
/// The flag, and fire flowers.
pub const FLAG: Rgb = [0, 200, 0];
/// Black: the HUD's band, outlines, bullets.
pub const BLACK: Rgb = [0, 0, 0];
/// White: the HUD's text, eyes, wings.
pub const WHITE: Rgb = [255, 255, 255];

impl Image {
    /// An image of `width` x `height` filled with `fill`.
    pub fn new(width: usize, height: usize, fill: Rgb) -> Image {
        let mut pixels = Vec::with_capacity(width * height * 4);
        for _ in 0..width * height {
            pixels.extend_from_slice(&[fill[0], fill[1], fill[2], 255]);
        }
        Image {
            width,
            height,
            pixels,
        }
    }

    /// Fills a rectangle, clipped to the image.
    pub fn rect(&mut self, x: i64, y: i64, w: i64, h: i64, colour: Rgb) {
        let (x0, y0) = (x.max(0), y.max(0));
        let (x1, y1) = (
            (x + w).min(self.width as i64),
            (y + h).min(self.height as i64),
        );
        for py in y0..y1 {
            for px in x0..x1 {
                let i = (py as usize * self.width + px as usize) * 4;
                self.pixels[i..i + 3].copy_from_slice(&colour);
            }
        }
    }

    /// Writes text in a 3x5 pixel font at `scale`; characters it lacks are left blank.
    pub fn text(&mut self, x: i64, y: i64, scale: i64, text: &str, colour: Rgb) {
        for (k, ch) in text.chars().enumerate() {
            let glyph = glyph(ch.to_ascii_uppercase());
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..3 {
                    if bits & (4 >> col) != 0 {
                        self.rect(
                            x + (k as i64 * 4 + col) * scale,
                            y + row as i64 * scale,
                            scale,
                            scale,
                            colour,
                        );
                    }
                }
            }
        }
    }
}

/// Rows of a 3x5 glyph, bit 2 the left pixel.
fn glyph(ch: char) -> [u8; 5] {
    match ch {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 3, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 2, 2, 2],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        'A' => [2, 5, 7, 5, 5],
        'C' => [7, 4, 4, 4, 7],
        'D' => [6, 5, 5, 5, 6],
        'E' => [7, 4, 6, 4, 7],
        'H' => [5, 5, 7, 5, 5],
        'I' => [7, 2, 2, 2, 7],
        'M' => [5, 7, 7, 5, 5],
        'N' => [6, 5, 5, 5, 5],
        'O' => [7, 5, 5, 5, 7],
        'S' => [7, 4, 7, 1, 7],
        'T' => [7, 2, 2, 2, 2],
        'U' => [5, 5, 5, 5, 7],
        'W' => [5, 5, 7, 7, 5],
        ':' => [0, 2, 0, 2, 0],
        '/' => [1, 1, 2, 4, 4],
        _ => [0; 5],
    }
}
