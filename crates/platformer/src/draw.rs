//! Drawing a game state to an RGBA image: the screen around the player (tiles, player, enemies,
//! items, fireballs, bullets) and a HUD with distance, time left and coins; PNG files. One pixel per distance unit (a tile is 16x16 pixels).

use crate::game::{EntityKind, GameState, Outcome, Power, Stage};
use crate::level::TILE;
use crate::tile::Tile;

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

pub(crate) type Rgb = [u8; 3];
pub(crate) const SKY: Rgb = [107, 140, 255];
pub(crate) const GROUND: Rgb = [200, 76, 12];
pub(crate) const GROUND_DARK: Rgb = [120, 40, 0];
pub(crate) const BRICK: Rgb = [180, 60, 20];
pub(crate) const QUESTION: Rgb = [252, 188, 60];
pub(crate) const USED: Rgb = [150, 100, 60];
pub(crate) const HARD: Rgb = [160, 110, 80];
pub(crate) const PIPE: Rgb = [0, 168, 0];
pub(crate) const PIPE_LIGHT: Rgb = [128, 208, 16];
pub(crate) const CANNON: Rgb = [40, 40, 40];
pub(crate) const COIN: Rgb = [252, 216, 0];
pub(crate) const POLE: Rgb = [220, 220, 220];
pub(crate) const FLAG: Rgb = [0, 200, 0];
pub(crate) const BLACK: Rgb = [0, 0, 0];
pub(crate) const WHITE: Rgb = [255, 255, 255];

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

/// The screen's left edge for `state`: the player a third of the way across, within the stage.
fn camera(stage: &Stage, state: &GameState) -> f32 {
    let screen = SCREEN_COLUMNS as f32 * TILE;
    let max = (stage.level.width() as f32 * TILE - screen).max(0.0);
    (state.player.x - screen / 3.0).clamp(0.0, max)
}

/// Draws `state` as the player would see it, with the HUD on top.
pub fn draw(stage: &Stage, state: &GameState) -> Image {
    let t = TILE as i64;
    let width = SCREEN_COLUMNS * TILE as usize;
    let rows = stage.level.height();
    let mut img = Image::new(width, HUD_HEIGHT + rows * TILE as usize, SKY);
    let left = camera(stage, state);
    let first = (left / TILE).floor() as i64;
    let offset = (left - first as f32 * TILE).round() as i64;
    let top = HUD_HEIGHT as i64;
    for r in 0..rows as i64 {
        for k in 0..=SCREEN_COLUMNS as i64 {
            let c = first + k;
            let (x, y) = (k * t - offset, top + r * t);
            match stage.tile(state, c, r) {
                // A hidden block is not drawn until it has been hit (then it is used).
                Tile::Empty | Tile::Hidden(_) => {}
                Tile::Platform => {
                    img.rect(x, y, t, 5, [230, 150, 60]);
                    img.rect(x, y + 5, t, 1, GROUND_DARK);
                }
                Tile::Ground => {
                    img.rect(x, y, t, t, GROUND);
                    img.rect(x, y + t - 2, t, 2, GROUND_DARK);
                    img.rect(x + t - 2, y, 2, t, GROUND_DARK);
                }
                // A brick with an item looks like any brick, as in the game.
                Tile::Brick | Tile::BrickWith(_) => {
                    img.rect(x, y, t, t, BRICK);
                    img.rect(x, y + 7, t, 1, BLACK);
                    img.rect(x + 7, y, 1, 7, BLACK);
                    img.rect(x + 3, y + 8, 1, 8, BLACK);
                    img.rect(x, y + t - 1, t, 1, BLACK);
                }
                Tile::Question(_) => {
                    img.rect(x, y, t, t, QUESTION);
                    img.rect(x + 6, y + 4, 4, 2, GROUND_DARK);
                    img.rect(x + 8, y + 6, 2, 3, GROUND_DARK);
                    img.rect(x + 7, y + 11, 2, 2, GROUND_DARK);
                }
                Tile::Used => img.rect(x, y, t, t, USED),
                Tile::Hard => {
                    img.rect(x, y, t, t, HARD);
                    img.rect(x + 2, y + 2, t - 4, t - 4, GROUND_DARK);
                    img.rect(x + 4, y + 4, t - 8, t - 8, HARD);
                }
                Tile::PipeTopLeft => {
                    img.rect(x - 2, y, t + 2, t, PIPE);
                    img.rect(x + 2, y + 2, 3, t - 4, PIPE_LIGHT);
                }
                Tile::PipeTopRight => img.rect(x, y, t + 2, t, PIPE),
                Tile::PipeLeft => {
                    img.rect(x, y, t, t, PIPE);
                    img.rect(x + 3, y, 3, t, PIPE_LIGHT);
                }
                Tile::PipeRight => img.rect(x, y, t, t, PIPE),
                Tile::Cannon => {
                    img.rect(x + 1, y, t - 2, t, CANNON);
                    img.rect(x + 5, y + 4, 6, 6, BLACK);
                }
                Tile::Coin => img.rect(x + 4, y + 2, 8, 12, COIN),
                Tile::Pole => {
                    img.rect(x + 7, y, 2, t, POLE);
                    if stage.level.tile(c, r - 1) != Tile::Pole {
                        img.rect(x - 8, y + 2, 15, 10, FLAG);
                    }
                }
            }
        }
    }
    let to_screen = |x: f32, y: f32| ((x - left).round() as i64, top + y.round() as i64);
    for e in &state.entities {
        let (x, y) = to_screen(e.x, e.y);
        let (w, h) = (e.width as i64, e.height as i64);
        match e.kind {
            EntityKind::None => {}
            EntityKind::Walker => {
                img.rect(x, y, w, h, [160, 80, 20]);
                img.rect(x + 2, y + 3, 3, 3, WHITE);
                img.rect(x + w - 5, y + 3, 3, 3, WHITE);
                img.rect(x, y + h - 3, w, 3, BLACK);
            }
            EntityKind::WingedWalker => {
                img.rect(x, y, w, h, [160, 80, 20]);
                img.rect(x + 2, y + 3, 3, 3, WHITE);
                img.rect(x + w - 5, y + 3, 3, 3, WHITE);
                img.rect(x + w - 2, y, 6, 6, WHITE);
            }
            EntityKind::Shelled
            | EntityKind::Winged
            | EntityKind::RedShelled
            | EntityKind::WingedRed => {
                let red = matches!(e.kind, EntityKind::RedShelled | EntityKind::WingedRed);
                let shell = if red { [200, 30, 30] } else { [0, 160, 60] };
                img.rect(x, y + 8, w, h - 8, shell);
                img.rect(x + 2, y, 6, 10, [250, 200, 140]);
                if matches!(e.kind, EntityKind::Winged | EntityKind::WingedRed) {
                    img.rect(x + w - 2, y + 4, 6, 8, WHITE);
                }
            }
            EntityKind::Spiky | EntityKind::WingedSpiky => {
                img.rect(x, y + 4, w, h - 4, [200, 30, 30]);
                for k in 0..3 {
                    img.rect(x + 1 + 5 * k, y, 3, 4, WHITE);
                }
                if e.kind == EntityKind::WingedSpiky {
                    img.rect(x + w - 2, y + 2, 6, 6, WHITE);
                }
            }
            EntityKind::OneUp => {
                img.rect(x, y, w, h / 2, [0, 170, 60]);
                img.rect(x + 3, y + h / 2, w - 6, h / 2, [250, 220, 180]);
            }
            EntityKind::Shell => {
                img.rect(x, y, w, h, [0, 160, 60]);
                img.rect(x + 2, y + h - 4, w - 4, 2, WHITE);
            }
            EntityKind::Plant if h > 0 => {
                // The visible part rises above the pipe's top at `y`.
                img.rect(x + 6, y - h + 8, 4, h - 8, [0, 140, 0]);
                img.rect(x + 1, y - h, 14, 10.min(h), [220, 30, 30]);
                img.rect(x + 4, y - h + 2, 2, 2, WHITE);
            }
            EntityKind::Plant => {}
            EntityKind::Bullet => {
                img.rect(x, y, w, h, BLACK);
                let eye = if e.vx < 0.0 { x + 3 } else { x + w - 6 };
                img.rect(eye, y + 3, 3, 3, WHITE);
            }
            EntityKind::Mushroom => {
                img.rect(x, y, w, h / 2, [220, 30, 30]);
                img.rect(x + 3, y + h / 2, w - 6, h / 2, [250, 220, 180]);
            }
            EntityKind::Flower => {
                img.rect(x + 2, y, w - 4, 6, [250, 120, 0]);
                img.rect(x + 6, y + 6, 2, h - 6, [0, 160, 0]);
            }
            EntityKind::Fireball => img.rect(x, y, w, h, [255, 120, 0]),
        }
    }
    let p = &state.player;
    let blink = state.invulnerable > 0 && (state.invulnerable / 4).is_multiple_of(2);
    if !blink {
        let (x, y) = to_screen(p.x, p.y);
        let (w, h) = (p.width as i64, p.height as i64);
        let (shirt, overalls) = match state.power {
            Power::Fire => (WHITE, [220, 30, 30]),
            _ => ([220, 30, 30], [30, 60, 200]),
        };
        img.rect(x, y, w, 4, shirt);
        img.rect(x + 2, y + 4, w - 4, (h / 3).max(3), [250, 200, 140]);
        img.rect(
            x,
            y + 4 + (h / 3).max(3),
            w,
            h - 4 - (h / 3).max(3),
            overalls,
        );
        let eye = if p.vx < 0.0 { x + 3 } else { x + w - 5 };
        img.rect(eye, y + 5, 2, 2, BLACK);
    }
    img.rect(0, 0, width as i64, HUD_HEIGHT as i64, BLACK);
    let hud = format!(
        "DIST {:4.0}/{:.0}  TIME {:2.0}  COIN {}",
        state.distance(stage),
        stage.length(),
        state.seconds_left(stage).ceil(),
        state.coins
    );
    img.text(4, 3, 2, &hud, WHITE);
    let banner = match state.outcome {
        Outcome::Playing => None,
        Outcome::Win => Some("WIN"),
        Outcome::Death => Some("DEATH"),
        Outcome::Timeout => Some("TIME UP"),
    };
    if let Some(banner) = banner {
        img.text(width as i64 / 2 - 40, top + 40, 4, banner, WHITE);
    }
    img
}
