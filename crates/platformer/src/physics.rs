//! The player's movement over the stage's tiles: running with momentum, a jump whose height
//! depends on how long the button is held, gravity, and collisions with solid tiles, at 60 steps
//! a second. Everything that moves is in [`Body`], a small `Copy` value, so a planner can
//! snapshot and branch it; the level is read-only.
//!
//! Units: a tile is 16 units, y grows downwards (row 0 is the top), speeds are per step.

use crate::level::{Level, TILE};

/// Steps per game second.
pub const STEPS_PER_SECOND: u32 = 60;

/// Movement constants, per step (Super Mario Bros.-like, in 16-unit tiles).
pub mod tuning {
    pub const WALK_SPEED: f32 = 1.5;
    pub const RUN_SPEED: f32 = 2.5;
    pub const ACCELERATION: f32 = 0.09;
    pub const FRICTION: f32 = 0.12;
    pub const JUMP_SPEED: f32 = 4.2;
    /// Gravity while jump is held on the way up (for at most `JUMP_HOLD_STEPS`), and otherwise.
    pub const GRAVITY_HELD: f32 = 0.12;
    pub const GRAVITY: f32 = 0.45;
    pub const JUMP_HOLD_STEPS: u16 = 16;
    pub const MAX_FALL_SPEED: f32 = 4.5;
}

/// The buttons of one step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Buttons {
    pub left: bool,
    pub right: bool,
    pub jump: bool,
    pub speed: bool,
}

impl Buttons {
    /// From the 4-bit action of the learners: bit 0 left, 1 right, 2 jump, 3 speed.
    pub fn from_bits(bits: u32) -> Buttons {
        Buttons {
            left: bits & 1 != 0,
            right: bits & 2 != 0,
            jump: bits & 4 != 0,
            speed: bits & 8 != 0,
        }
    }

    pub fn bits(&self) -> u32 {
        u32::from(self.left)
            | u32::from(self.right) << 1
            | u32::from(self.jump) << 2
            | u32::from(self.speed) << 3
    }
}

/// A moving box: position of its top-left corner, size, velocity, and the jump's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    pub x: f32,
    pub y: f32,
    pub width: f32,
    pub height: f32,
    pub vx: f32,
    pub vy: f32,
    pub on_ground: bool,
    /// Steps left in which holding jump keeps gravity low; 0 when not rising from a jump.
    pub jump_hold: u16,
    /// Whether jump was held last step (a new jump needs a fresh press).
    pub jump_was_held: bool,
    /// Fell below the bottom of the stage.
    pub in_pit: bool,
}

impl Body {
    /// A small player standing in cell `(column, row)` (its feet on the cell's bottom).
    pub fn small_at(column: usize, row: usize) -> Body {
        let (width, height) = (12.0, 14.0);
        Body {
            x: column as f32 * TILE + (TILE - width) / 2.0,
            y: (row + 1) as f32 * TILE - height,
            width,
            height,
            vx: 0.0,
            vy: 0.0,
            on_ground: false,
            jump_hold: 0,
            jump_was_held: false,
            in_pit: false,
        }
    }

    /// Whether the box overlaps any solid tile.
    fn overlaps_solid(level: &Level, x: f32, y: f32, w: f32, h: f32) -> bool {
        let (c0, c1) = (
            (x / TILE).floor() as i64,
            ((x + w) / TILE - 1e-4).floor() as i64,
        );
        let (r0, r1) = (
            (y / TILE).floor() as i64,
            ((y + h) / TILE - 1e-4).floor() as i64,
        );
        (r0..=r1).any(|r| (c0..=c1).any(|c| level.tile(c, r).is_solid() || c < 0))
    }

    /// One step with `buttons` held.
    pub fn step(&mut self, level: &Level, buttons: Buttons) {
        use tuning::*;
        if self.in_pit {
            return;
        }
        // Horizontal: accelerate towards the held direction up to walk or run speed.
        let top = if buttons.speed { RUN_SPEED } else { WALK_SPEED };
        let wish = f32::from(u8::from(buttons.right)) - f32::from(u8::from(buttons.left));
        if wish != 0.0 {
            self.vx = (self.vx + wish * ACCELERATION).clamp(-top, top);
            // Releasing speed slows down gradually.
            if self.vx.abs() > top {
                self.vx -= self.vx.signum() * FRICTION;
            }
        } else {
            let slowed = self.vx.abs() - FRICTION;
            self.vx = if slowed > 0.0 {
                self.vx.signum() * slowed
            } else {
                0.0
            };
        }
        // Jumping: a fresh press on the ground; holding keeps gravity low for a while.
        if buttons.jump && !self.jump_was_held && self.on_ground {
            self.vy = -JUMP_SPEED;
            self.jump_hold = JUMP_HOLD_STEPS;
            self.on_ground = false;
        }
        if !buttons.jump || self.vy >= 0.0 {
            self.jump_hold = 0;
        }
        let gravity = if self.jump_hold > 0 {
            GRAVITY_HELD
        } else {
            GRAVITY
        };
        self.jump_hold = self.jump_hold.saturating_sub(1);
        self.jump_was_held = buttons.jump;
        self.vy = (self.vy + gravity).min(MAX_FALL_SPEED);
        self.move_x(level);
        self.move_y(level);
        if self.y > level.height() as f32 * TILE {
            self.in_pit = true;
        }
    }

    fn move_x(&mut self, level: &Level) {
        let nx = self.x + self.vx;
        if !Body::overlaps_solid(level, nx, self.y, self.width, self.height) {
            self.x = nx;
            return;
        }
        // Stop flush against the tile edge.
        self.x = if self.vx > 0.0 {
            ((nx + self.width) / TILE).floor() * TILE - self.width - 1e-3
        } else {
            (nx / TILE).floor() * TILE + TILE + 1e-3
        };
        if Body::overlaps_solid(level, self.x, self.y, self.width, self.height) {
            self.x = nx - self.vx;
        }
        self.vx = 0.0;
    }

    fn move_y(&mut self, level: &Level) {
        let ny = self.y + self.vy;
        if !Body::overlaps_solid(level, self.x, ny, self.width, self.height) {
            self.y = ny;
            self.on_ground = false;
            return;
        }
        if self.vy > 0.0 {
            self.y = ((ny + self.height) / TILE).floor() * TILE - self.height;
            self.on_ground = true;
        } else {
            self.y = (ny / TILE).floor() * TILE + TILE;
            self.jump_hold = 0;
        }
        if Body::overlaps_solid(level, self.x, self.y, self.width, self.height) {
            self.y = ny - self.vy;
        }
        self.vy = 0.0;
    }

    /// Distance travelled, as the paper scores it: the x of the player's centre.
    pub fn distance(&self) -> f32 {
        self.x + self.width / 2.0
    }
}
