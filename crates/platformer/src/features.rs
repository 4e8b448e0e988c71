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
//! from the player's centre, rounded to whole cells.
//!
//! This module is the layout alone, the same for every game: a game fills in the grids of its
//! states (the framework's in [`crate::framework::observe`]), keeps them in a [`History`], and
//! writes the indices with [`write_history`] and [`write_state`].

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

/// The last grids and actions an agent has seen, newest first.
#[derive(Clone, Debug, PartialEq)]
pub struct History {
    /// The grids of the remembered frames, newest first.
    pub grids: [Grid; FRAMES],
    /// Button bits (bit 0 left, 1 right, 2 jump, 3 speed).
    pub actions: [u8; PAST_ACTIONS],
}

impl History {
    /// A history whose every frame is `grid`, no actions yet.
    pub fn starting_with(grid: Grid) -> History {
        History {
            grids: [grid; FRAMES],
            actions: [0; PAST_ACTIONS],
        }
    }

    /// Records the action just taken and the grid of the state it led to.
    pub fn push_grid(&mut self, grid: Grid, action_bits: u32) {
        self.grids.rotate_right(1);
        self.grids[0] = grid;
        self.actions.rotate_right(1);
        self.actions[0] = (action_bits & 0xf) as u8;
    }
}

/// Which of 8 equal bins of `[-limit, limit]` holds `value` (below the range the first,
/// above it the last): the speed features' bin, `6 + bin(vx, ..)` and `14 + bin(vy, ..)`.
pub fn bin(value: f32, limit: f32) -> usize {
    (((value / limit + 1.0) / 2.0 * 8.0).floor() as i64).clamp(0, 7) as usize
}

/// Appends the player-state features that are set to `out`, after [`write_history`]'s: each
/// flag is an index into [`STATE_NAMES`] and whether it is set; the indices must ascend, so
/// that `out` stays sorted.
pub fn write_state(flags: [(usize, bool); 10], out: &mut Vec<u32>) {
    for (index, set) in flags {
        if set {
            out.push((STATE_OFFSET + index) as u32);
        }
    }
}

/// Clears `out` and writes the grids' and past actions' features, ascending.
pub fn write_history(history: &History, out: &mut Vec<u32>) {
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
