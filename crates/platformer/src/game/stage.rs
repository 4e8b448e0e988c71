//! The read-only part of a game: the level, its solid cells as one parry2d shape, and the
//! indexes the game looks things up by.

use parry2d::math::{IVector, Vector};
use parry2d::shape::Voxels;

use super::MAX_BLOCKS;
use crate::level::{Level, LevelError, TILE};
use crate::physics::STEPS_PER_SECOND;
use crate::tile::Tile;

/// The read-only part of a game: the level and what the game looks up in it.
#[derive(Clone)]
pub struct Stage {
    /// The level it is made from.
    pub level: Level,
    /// Every solid cell of the level as loaded, as one parry2d shape (cell `(c, r)` is the
    /// voxel `(c, r)`, 16 units a side).
    pub(super) terrain: Voxels,
    /// For each cell, the index of its bit in [`GameState::changed`](super::GameState::changed) (bricks, question blocks,
    /// coins), or `u16::MAX`.
    block_ids: Vec<u16>,
    /// The level's enemies, by column (they wake in this order).
    pub(super) spawns: Vec<crate::level::Spawn>,
    /// Each cannon's column and top row.
    pub(super) cannons: Vec<(usize, usize)>,
    /// The x the player's right edge must reach to finish.
    pub goal_x: f32,
}

impl Stage {
    /// Indexes a level; fails for one with more than [`MAX_BLOCKS`] bricks, question blocks and
    /// coins, naming the first cell over the limit (line and column as in its level file).
    pub fn new(level: Level) -> Result<Stage, LevelError> {
        let (width, height) = (level.width(), level.height());
        let mut block_ids = vec![u16::MAX; width * height];
        let mut count = 0usize;
        let mut cannons = Vec::new();
        let mut solid_cells = Vec::new();
        for r in 0..height {
            for c in 0..width {
                let tile = level.tile(c as i64, r as i64);
                // A hidden block is solid once it has been hit: the query filters by state.
                if tile.is_solid() || matches!(tile, Tile::Hidden(_)) {
                    solid_cells.push(IVector::new(c as i32, r as i32));
                }
                if tile.has_state() {
                    if count == MAX_BLOCKS {
                        return Err(LevelError {
                            source_name: level.name.clone(),
                            line: crate::level::GRID_FIRST_LINE + r,
                            column: c + 1,
                            problem: format!(
                                "more than {MAX_BLOCKS} bricks, question blocks, hidden blocks \
                                 and coins"
                            ),
                        });
                    }
                    block_ids[r * width + c] = count as u16;
                    count += 1;
                }
                if tile == Tile::Cannon && level.tile(c as i64, r as i64 - 1) != Tile::Cannon {
                    cannons.push((c, r));
                }
            }
        }
        let mut spawns = level.enemies.clone();
        spawns.sort_by_key(|s| (s.column, s.row));
        let goal_x = level.goal_column().unwrap_or(width) as f32 * TILE;
        Ok(Stage {
            level,
            terrain: Voxels::new(Vector::new(TILE, TILE), &solid_cells),
            block_ids,
            spawns,
            cannons,
            goal_x,
        })
    }

    /// The length the paper scores against: start of the grid to the flag pole.
    pub fn length(&self) -> f32 {
        self.goal_x
    }

    pub(super) fn block_id(&self, column: i64, row: i64) -> Option<usize> {
        if column < 0
            || row < 0
            || column >= self.level.width() as i64
            || row >= self.level.height() as i64
        {
            return None;
        }
        let id = self.block_ids[row as usize * self.level.width() + column as usize];
        (id != u16::MAX).then_some(usize::from(id))
    }

    /// Steps of game time before the stage times out.
    pub fn step_limit(&self) -> u32 {
        self.level.time_limit * STEPS_PER_SECOND
    }
}

impl std::fmt::Debug for Stage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Stage")
            .field("level", &self.level.name)
            .field("goal_x", &self.goal_x)
            .finish_non_exhaustive()
    }
}
