//! The learners' observation, the paper's 27,152 sparse binary features:
//!
//! | indices | what |
//! |---|---|
//! | `0 .. 27,104` | a 22x22 grid of cells around the player, 14 binary features a cell ([`CellFeature`]), over the last 4 decision frames: index `((frame * 22 + row) * 22 + column) * 14 + feature`, frame 0 the newest |
//! | `27,104 .. 27,128` | the last 6 actions, newest first: `27,104 + 4 * k + button` (0 left, 1 right, 2 jump, 3 speed) |
//! | `27,128 .. 27,152` | the player's state ([`STATE_NAMES`]): small, big, fire, on ground, can jump, rising on a held jump, horizontal speed (8 bins), vertical speed (8 bins), invulnerable, fireball ready |
//!
//! The grid's cell (row 11, column 11) holds the player's centre; rows go down, columns right.
//! Terrain cells are the level's tiles; an enemy or item marks the cell of its centre's offset
//! from the player's centre, rounded to whole cells; a plant hidden in its pipe marks the pipe's rim.
//! Cells outside the stage read as empty, except below it (the pit), which is empty too.

use crate::game::{EntityKind, GameState, Power, Stage};
use crate::level::TILE;
use crate::physics::tuning::{MAX_FALL_SPEED, RUN_SPEED};
use crate::tile::Tile;

/// Cells a side of the grid.
pub const GRID: usize = 22;
/// Binary features a cell.
pub const CELL_FEATURES: usize = 14;
/// Decision frames of grid history.
pub const FRAMES: usize = 4;
/// Past actions in the observation.
pub const PAST_ACTIONS: usize = 6;
/// Buttons: left, right, jump, speed.
pub const BUTTONS: usize = 4;
/// Player-state features.
pub const STATE_FEATURES: usize = 24;
/// Features of the grids of every remembered frame.
pub const GRID_FEATURES: usize = GRID * GRID * CELL_FEATURES * FRAMES;
/// Where the past actions' features start.
pub const ACTIONS_OFFSET: usize = GRID_FEATURES;
/// Where the player state's features start.
pub const STATE_OFFSET: usize = ACTIONS_OFFSET + PAST_ACTIONS * BUTTONS;
/// All features: 27,152.
pub const DIM: usize = STATE_OFFSET + STATE_FEATURES;

/// What a cell can hold, one binary feature each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum CellFeature {
    /// Ground, hard and used blocks: solid terrain.
    Terrain = 0,
    /// A pipe.
    Pipe,
    /// A cannon.
    Cannon,
    /// A brick.
    Brick,
    /// A question block.
    Question,
    /// A coin.
    Coin,
    /// A walking enemy.
    Walker,
    /// A shelled enemy.
    Shelled,
    /// A winged enemy.
    Winged,
    /// A kicked or resting shell.
    Shell,
    /// A piranha plant.
    Plant,
    /// A cannon's bullet.
    Bullet,
    /// A mushroom.
    Mushroom,
    /// A fire flower.
    Flower,
}

/// Names of the 24 player-state features, in order.
pub const STATE_NAMES: [&str; STATE_FEATURES] = [
    "small",
    "big",
    "fire",
    "on_ground",
    "can_jump",
    "jump_rising",
    "vx0",
    "vx1",
    "vx2",
    "vx3",
    "vx4",
    "vx5",
    "vx6",
    "vx7",
    "vy0",
    "vy1",
    "vy2",
    "vy3",
    "vy4",
    "vy5",
    "vy6",
    "vy7",
    "invulnerable",
    "fireball_ready",
];

/// One frame of the grid: a bit mask of [`CellFeature`]s per cell, row-major.
pub type Grid = [u16; GRID * GRID];

/// The cell of the player's centre: the grid's (11, 11).
fn centre_cell(state: &GameState) -> (i64, i64) {
    let p = &state.player;
    (
        ((p.x + p.width / 2.0) / TILE).floor() as i64,
        ((p.y + p.height / 2.0) / TILE).floor() as i64,
    )
}

/// The grid around the player in `state`.
pub fn grid(stage: &Stage, state: &GameState) -> Grid {
    let mut out = [0u16; GRID * GRID];
    let (pc, pr) = centre_cell(state);
    let half = (GRID / 2) as i64;
    let (px, py) = (
        state.player.x + state.player.width / 2.0,
        state.player.y + state.player.height / 2.0,
    );
    for gr in 0..GRID {
        for gc in 0..GRID {
            let (c, r) = (pc - half + gc as i64, pr - half + gr as i64);
            let feature = match stage.tile(state, c, r) {
                // A hidden block looks like nothing until it has been hit.
                Tile::Empty | Tile::Pole | Tile::Hidden(_) => None,
                // A platform is ground to stand on (that it can be jumped through from below
                // is not in the paper's 14 kinds).
                Tile::Ground | Tile::Hard | Tile::Used | Tile::Platform => {
                    Some(CellFeature::Terrain)
                }
                Tile::PipeTopLeft | Tile::PipeTopRight | Tile::PipeLeft | Tile::PipeRight => {
                    Some(CellFeature::Pipe)
                }
                Tile::Cannon => Some(CellFeature::Cannon),
                Tile::Brick | Tile::BrickWith(_) => Some(CellFeature::Brick),
                Tile::Question(_) => Some(CellFeature::Question),
                Tile::Coin => Some(CellFeature::Coin),
            };
            if let Some(f) = feature {
                out[gr * GRID + gc] |= 1 << f as u8;
            }
        }
    }
    for e in &state.entities {
        use CellFeature as F;
        let bit = |f: CellFeature| 1u16 << f as u8;
        // The Mario AI levels' kinds as combinations of the 14: a spiky walks and, like a
        // plant, cannot be stomped; a winged goomba is a winged walker; a red koopa is shelled.
        let features = match e.kind {
            EntityKind::None | EntityKind::Fireball => continue,
            EntityKind::Walker => bit(F::Walker),
            EntityKind::Shelled | EntityKind::RedShelled => bit(F::Shelled),
            EntityKind::Winged | EntityKind::WingedRed => bit(F::Winged),
            EntityKind::WingedWalker => bit(F::Walker) | bit(F::Winged),
            EntityKind::Spiky => bit(F::Walker) | bit(F::Plant),
            EntityKind::WingedSpiky => bit(F::Winged) | bit(F::Plant),
            EntityKind::Shell => bit(F::Shell),
            EntityKind::Plant => bit(F::Plant),
            EntityKind::Bullet => bit(F::Bullet),
            EntityKind::Mushroom | EntityKind::OneUp => bit(F::Mushroom),
            EntityKind::Flower => bit(F::Flower),
        };
        // A plant shows in its pipe's rim while hidden (as the sprite sits there in Super
        // Mario Bros.), and above it once out: rising is visible over the frames.
        let cy = if e.kind == EntityKind::Plant {
            if e.height == 0.0 {
                e.y + TILE / 2.0
            } else {
                e.y - e.height / 2.0
            }
        } else {
            e.y + e.height / 2.0
        };
        // An entity's cell is its offset from the player's own centre, rounded to whole cells,
        // so the same offset always reads the same (counted from the player's cell, an offset
        // of 50 units read as 3 or 4 cells by where in its cell the player stood).
        let c = ((e.centre_x() - px) / TILE + 0.5).floor() as i64 + half;
        let r = ((cy - py) / TILE + 0.5).floor() as i64 + half;
        if (0..GRID as i64).contains(&c) && (0..GRID as i64).contains(&r) {
            out[r as usize * GRID + c as usize] |= features;
        }
    }
    out
}

/// The last grids and actions an agent has seen, newest first.
#[derive(Clone, Debug, PartialEq)]
pub struct History {
    /// The grids of the remembered frames, newest first.
    pub grids: [Grid; FRAMES],
    /// Button bits (bit 0 left, 1 right, 2 jump, 3 speed).
    pub actions: [u8; PAST_ACTIONS],
}

impl History {
    /// A history that begins at `state`: every frame is its grid, no actions yet.
    pub fn start(stage: &Stage, state: &GameState) -> History {
        History::starting_with(grid(stage, state))
    }

    /// A history whose every frame is `grid`, no actions yet.
    pub fn starting_with(grid: Grid) -> History {
        History {
            grids: [grid; FRAMES],
            actions: [0; PAST_ACTIONS],
        }
    }

    /// Records the action just taken and the state it led to.
    pub fn push(&mut self, stage: &Stage, state: &GameState, action_bits: u32) {
        self.push_grid(grid(stage, state), action_bits);
    }

    /// Records the action just taken and the grid of the state it led to.
    pub fn push_grid(&mut self, grid: Grid, action_bits: u32) {
        self.grids.rotate_right(1);
        self.grids[0] = grid;
        self.actions.rotate_right(1);
        self.actions[0] = (action_bits & 0xf) as u8;
    }
}

/// Which of 8 equal bins of `[-limit, limit]` holds `value`.
pub(crate) fn bin(value: f32, limit: f32) -> usize {
    (((value / limit + 1.0) / 2.0 * 8.0).floor() as i64).clamp(0, 7) as usize
}

/// Writes the indices of the set features, ascending, into `out` (cleared first).
pub fn write(history: &History, state: &GameState, out: &mut Vec<u32>) {
    write_history(history, out);
    let p = &state.player;
    let live_fireballs = state
        .entities
        .iter()
        .filter(|e| e.kind == EntityKind::Fireball)
        .count();
    write_state(
        [
            (0, state.power == Power::Small),
            (1, state.power == Power::Big),
            (2, state.power == Power::Fire),
            (3, p.on_ground),
            (4, p.on_ground && !p.jump_was_held),
            (5, p.jump_hold > 0),
            (6 + bin(p.vx, RUN_SPEED), true),
            (14 + bin(p.vy, MAX_FALL_SPEED), true),
            (22, state.invulnerable > 0),
            (
                23,
                state.power == Power::Fire && state.fire_cooldown == 0 && live_fireballs < 2,
            ),
        ],
        out,
    );
}

/// Writes the player-state features that are set, after the history's.
pub(crate) fn write_state(flags: [(usize, bool); 10], out: &mut Vec<u32>) {
    for (index, set) in flags {
        if set {
            out.push((STATE_OFFSET + index) as u32);
        }
    }
}

/// Clears `out` and writes the grids' and past actions' features.
pub(crate) fn write_history(history: &History, out: &mut Vec<u32>) {
    out.clear();
    for (frame, grid) in history.grids.iter().enumerate() {
        for (cell, &mask) in grid.iter().enumerate() {
            let mut bits = mask;
            while bits != 0 {
                let f = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                out.push(((frame * GRID * GRID + cell) * CELL_FEATURES + f) as u32);
            }
        }
    }
    for (k, &a) in history.actions.iter().enumerate() {
        for b in 0..BUTTONS {
            if a & (1 << b) != 0 {
                out.push((ACTIONS_OFFSET + k * BUTTONS + b) as u32);
            }
        }
    }
}
