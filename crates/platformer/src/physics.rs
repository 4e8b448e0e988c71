//! Movement over the stage's tiles: running with momentum, a jump whose height depends on how
//! long the button is held, gravity, and collisions with solid cells, at 60 steps a second.
//! Everything that moves is in [`Body`] (and, for the whole game, [`crate::game::GameState`]),
//! small `Copy` values, so a planner can snapshot and branch them; the level is read-only.
//!
//! Collisions are own kinematics over the tile grid: a box moves along x, then along y, and
//! stops flush at the first solid cell it would enter. Which cells are solid is asked of a
//! [`Solidity`], so broken bricks (game state, not level) are honoured by the same code.
//!
//! Units: a tile is 16 units, y grows downwards (row 0 is the top), speeds are per step.

use crate::level::{Level, TILE};

/// Steps per game second.
pub const STEPS_PER_SECOND: u32 = 60;

/// Movement constants, per step (Super Mario Bros.-like, in 16-unit tiles).
pub mod tuning {
    /// Top walking speed, pixels a step.
    pub const WALK_SPEED: f32 = 1.5;
    /// Top running speed (speed held), pixels a step.
    pub const RUN_SPEED: f32 = 2.5;
    /// Speed gained a step while a direction is held.
    pub const ACCELERATION: f32 = 0.09;
    /// Speed lost a step on the ground with no direction held.
    pub const FRICTION: f32 = 0.12;
    /// Upward speed at take-off, pixels a step.
    pub const JUMP_SPEED: f32 = 4.2;
    /// Gravity while jump is held on the way up (for at most `JUMP_HOLD_STEPS`), and otherwise.
    pub const GRAVITY_HELD: f32 = 0.12;
    /// Gravity, pixels a step squared.
    pub const GRAVITY: f32 = 0.45;
    /// Steps that holding jump keeps the lighter gravity for.
    pub const JUMP_HOLD_STEPS: u16 = 16;
    /// The fastest fall, pixels a step.
    pub const MAX_FALL_SPEED: f32 = 4.5;
}

/// Which cells stop a moving box.
pub trait Solidity {
    /// Whether the tile at `column`, `row` is solid (outside the level: below is not).
    fn solid(&self, column: i64, row: i64) -> bool;

    /// Whether the box `(x, y, w, h)` overlaps a solid cell (touching is not overlapping).
    fn overlaps(&self, x: f32, y: f32, w: f32, h: f32) -> bool {
        let (c0, c1) = cell_span(x, w);
        let (r0, r1) = cell_span(y, h);
        (r0..=r1).any(|r| (c0..=c1).any(|c| self.solid(c, r)))
    }

    /// Whether the cell is a jump-through platform: solid only to what falls onto its top.
    fn platform(&self, _column: i64, _row: i64) -> bool {
        false
    }

    /// Whether the cell is a hidden block not yet hit: solid only to a head rising into it.
    fn hidden(&self, _column: i64, _row: i64) -> bool {
        false
    }
}

/// The level as loaded: every solid tile is solid, and so is the wall left of column 0.
impl Solidity for Level {
    fn platform(&self, column: i64, row: i64) -> bool {
        self.tile(column, row) == crate::tile::Tile::Platform
    }

    fn hidden(&self, column: i64, row: i64) -> bool {
        matches!(self.tile(column, row), crate::tile::Tile::Hidden(_))
    }

    fn solid(&self, column: i64, row: i64) -> bool {
        column < 0 || self.tile(column, row).is_solid()
    }
}

/// The buttons of one step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Buttons {
    /// Left is held.
    pub left: bool,
    /// Right is held.
    pub right: bool,
    /// Jump is held.
    pub jump: bool,
    /// Speed (run, fire) is held.
    pub speed: bool,
}

impl Buttons {
    /// The jump button's bit in [`Buttons::bits`].
    pub const JUMP_BIT: usize = 2;

    /// From the 4-bit action of the learners: bit 0 left, 1 right, 2 jump, 3 speed.
    pub fn from_bits(bits: u32) -> Buttons {
        Buttons {
            left: bits & 1 != 0,
            right: bits & 2 != 0,
            jump: bits & 4 != 0,
            speed: bits & 8 != 0,
        }
    }

    /// The buttons as bits: left 1, right 2, jump 4, speed 8.
    pub fn bits(&self) -> u32 {
        u32::from(self.left)
            | u32::from(self.right) << 1
            | u32::from(self.jump) << 2
            | u32::from(self.speed) << 3
    }
}

/// What a move ran into.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Contacts {
    /// Stopped by a wall on the left or right.
    pub wall: bool,
    /// Landed on (or stands on) a solid cell.
    pub ground: bool,
    /// The cell the head bumped moving up: the one under the box's centre if solid, else the other.
    pub head: Option<(i64, i64)>,
}

/// How far short of a cell's edge a box's far side must stay not to overlap it.
pub const CONTACT_SLOP: f32 = TILE * 1e-4;

/// The first and last cell a span `[start, start + length)` covers.
fn cell_span(start: f32, length: f32) -> (i64, i64) {
    (
        (start / TILE).floor() as i64,
        ((start + length - CONTACT_SLOP) / TILE).floor() as i64,
    )
}

/// Moves the box by `(vx, vy)`, x first, stopping flush at solid cells; the velocity
/// component that was stopped is zeroed.
pub fn move_box(
    solid: &impl Solidity,
    (x, y): (&mut f32, &mut f32),
    (w, h): (f32, f32),
    (vx, vy): (&mut f32, &mut f32),
) -> Contacts {
    let mut contacts = Contacts::default();
    let nx = *x + *vx;
    if !solid.overlaps(nx, *y, w, h) {
        *x = nx;
    } else {
        contacts.wall = true;
        let flush = if *vx > 0.0 {
            ((nx + w) / TILE).floor() * TILE - w - 1e-3
        } else {
            (nx / TILE).floor() * TILE + TILE + 1e-3
        };
        if !solid.overlaps(flush, *y, w, h) {
            *x = flush;
        }
        *vx = 0.0;
    }
    let ny = *y + *vy;
    let (c0, c1) = cell_span(*x, w);
    if *vy > 0.0 {
        // Falling onto a platform's top: the first row whose top is at or below the feet
        // (half a unit of slack, so a box resting on it lands again every step).
        let row = ((*y + h - 0.5) / TILE).ceil() as i64;
        let top = row as f32 * TILE;
        if ny + h > top
            && (c0..=c1).any(|c| solid.platform(c, row))
            && !solid.overlaps(*x, top - h, w, h)
        {
            *y = top - h;
            *vy = 0.0;
            contacts.ground = true;
            return contacts;
        }
    } else if *vy < 0.0 {
        // Rising into a hidden block: it stops the head as a solid block would.
        let row = (ny / TILE).floor() as i64;
        if row < (*y / TILE).floor() as i64 {
            if let Some(c) = (c0..=c1).find(|&c| solid.hidden(c, row)) {
                *y = (row + 1) as f32 * TILE;
                *vy = 0.0;
                contacts.head = Some((c, row));
                return contacts;
            }
        }
    }
    if !solid.overlaps(*x, ny, w, h) {
        *y = ny;
        return contacts;
    }
    let flush = if *vy > 0.0 {
        contacts.ground = true;
        ((ny + h) / TILE).floor() * TILE - h
    } else {
        let row = (ny / TILE).floor() as i64;
        let centre = ((*x + w / 2.0) / TILE).floor() as i64;
        contacts.head = if solid.solid(centre, row) {
            Some((centre, row))
        } else {
            (c0..=c1).find(|&c| solid.solid(c, row)).map(|c| (c, row))
        };
        (ny / TILE).floor() * TILE + TILE
    };
    if !solid.overlaps(*x, flush, w, h) {
        *y = flush;
    }
    *vy = 0.0;
    contacts
}

/// A moving box: position of its top-left corner, size, velocity, and the jump's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    /// Left edge, pixels.
    pub x: f32,
    /// Top edge, pixels.
    pub y: f32,
    /// Width, pixels.
    pub width: f32,
    /// Height, pixels.
    pub height: f32,
    /// Horizontal speed, pixels a step.
    pub vx: f32,
    /// Vertical speed, pixels a step (down is positive).
    pub vy: f32,
    /// Whether it stands on something.
    pub on_ground: bool,
    /// Steps left in which holding jump keeps gravity low; 0 when not rising from a jump.
    pub jump_hold: u16,
    /// Whether jump was held last step (a new jump needs a fresh press).
    pub jump_was_held: bool,
    /// Fell below the bottom of the stage.
    pub in_pit: bool,
}

impl Body {
    /// Width and heights of the player's box (small, and big or fire).
    pub const WIDTH: f32 = 12.0;
    /// The small player's height, pixels.
    pub const SMALL_HEIGHT: f32 = 14.0;
    /// The big player's height, pixels.
    pub const BIG_HEIGHT: f32 = 28.0;

    /// A small player standing in cell `(column, row)` (its feet on the cell's bottom).
    pub fn small_at(column: usize, row: usize) -> Body {
        let (width, height) = (Body::WIDTH, Body::SMALL_HEIGHT);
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

    /// One step with `buttons` held, over the level's own tiles.
    pub fn step(&mut self, level: &Level, buttons: Buttons) -> Contacts {
        self.step_in(level, level.height(), buttons)
    }

    /// One step with `buttons` held, over cells that `solid` says are solid, in a stage of
    /// `rows` rows (below them is the pit).
    pub fn step_in(&mut self, solid: &impl Solidity, rows: usize, buttons: Buttons) -> Contacts {
        if self.in_pit {
            return Contacts::default();
        }
        self.steer(buttons);
        let contacts = move_box(
            solid,
            (&mut self.x, &mut self.y),
            (self.width, self.height),
            (&mut self.vx, &mut self.vy),
        );
        self.moved(contacts, rows);
        contacts
    }

    /// The velocity part of a step: running, jumping and gravity with `buttons` held (the
    /// move itself is [`move_box`]'s, or another collision engine's, then [`Body::moved`]).
    pub fn steer(&mut self, buttons: Buttons) {
        use tuning::*;
        // Horizontal: accelerate towards the held direction up to walk or run speed.
        let top = if buttons.speed { RUN_SPEED } else { WALK_SPEED };
        let wish = f32::from(u8::from(buttons.right)) - f32::from(u8::from(buttons.left));
        if wish != 0.0 {
            let faster = self.vx + wish * ACCELERATION;
            self.vx = if faster.abs() <= top {
                faster
            } else if self.vx.abs() <= top {
                faster.signum() * top
            } else {
                // Releasing speed slows down gradually.
                self.vx - self.vx.signum() * FRICTION
            };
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
    }

    /// The end of a step, after the move: what the contacts mean for the body, in a stage of
    /// `rows` rows.
    pub fn moved(&mut self, contacts: Contacts, rows: usize) {
        self.on_ground = contacts.ground;
        if contacts.head.is_some() {
            self.jump_hold = 0;
        }
        if self.y > rows as f32 * TILE {
            self.in_pit = true;
        }
    }

    /// Distance travelled, as the paper scores it: the x of the player's centre.
    pub fn distance(&self) -> f32 {
        self.x + self.width / 2.0
    }
}
