//! Procedural stages from `(seed, difficulty)`: difficulty 0 is flat with few enemies; higher
//! difficulties mix in wider gaps, more and harder enemies, cannons, pipes with plants and
//! staircases, the mix changing smoothly. Every stage keeps to the limits a good player can
//! clear ([`MAX_GAP`], [`MAX_RISE`]) whether small or tall ([`HEADROOM_REACH`]), and no seed or
//! difficulty makes it fail.

use rand::{Rng as _, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::level::{Level, Spawn};
use crate::tile::{EnemyKind, Item, Tile};

/// Rows of a generated stage (as in Super Mario Bros.).
pub const HEIGHT: usize = 15;
/// Columns before the flag pole: 266 tiles of 16 units, a stage of 4,256.
pub const STAGE_COLUMNS: usize = 266;
/// Widest gap in the ground, in tiles, at any difficulty.
pub const MAX_GAP: usize = 4;
/// Highest step up from one standing surface to the next, in tiles.
pub const MAX_RISE: usize = 3;
/// Floating blocks leave a tall (two-tile) player three tiles of headroom, too little to jump up a
/// step or across a pit beneath them (and a used question block cannot be broken): no floating
/// block stands within this many columns of higher ground or a pit.
pub const HEADROOM_REACH: usize = 2;
/// Highest difficulty with its own settings; above it the settings stay as at this one.
pub const TOP_DIFFICULTY: u32 = 10;

/// Ground surface rows: the floor's top never goes above `HIGHEST_GROUND` or below `LOWEST_GROUND`.
const LOWEST_GROUND: usize = 13;
const HIGHEST_GROUND: usize = 8;
const FLAT_START: usize = 8;
const FLAT_END: usize = 10;

/// How a difficulty shapes a stage, each figure linear in the difficulty.
struct Mix {
    /// Chance that a chunk is a gap, a pipe, a staircase, a cannon, a height change.
    gap: f64,
    pipe: f64,
    stairs: f64,
    cannon: f64,
    step: f64,
    /// Widest gap at this difficulty.
    max_gap: usize,
    /// Enemies per chunk (mean) and the shares of the harder kinds.
    enemies: f64,
    shelled: f64,
    winged: f64,
    plant: f64,
}

fn mix(difficulty: u32) -> Mix {
    let d = f64::from(difficulty.min(TOP_DIFFICULTY)) / f64::from(TOP_DIFFICULTY);
    Mix {
        gap: 0.06 + 0.20 * d,
        pipe: 0.04 + 0.12 * d,
        stairs: 0.02 + 0.10 * d,
        cannon: 0.12 * d,
        step: 0.10 + 0.10 * d,
        max_gap: 1 + (d * (MAX_GAP - 1) as f64).round() as usize,
        enemies: 0.15 + 1.1 * d,
        shelled: 0.35 * d,
        winged: 0.25 * d,
        plant: 0.2 + 0.7 * d,
    }
}

/// Which generator draws a task's stages.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum StageGenerator {
    /// The 2009 Mario AI competition's (the paper's stages): [`crate::comp2009`].
    #[default]
    Comp2009,
    /// The lab's own, this module's [`generate`] (kept within our game's jump).
    Ours,
}

impl StageGenerator {
    /// The stage for `(seed, difficulty)`.
    pub fn generate(self, seed: u64, difficulty: u32) -> Level {
        match self {
            StageGenerator::Comp2009 => crate::comp2009::generate(seed, difficulty),
            StageGenerator::Ours => generate(seed, difficulty),
        }
    }
}

/// A stage of the lab's own generator for `(seed, difficulty)`; the same arguments give the
/// same stage.
pub fn generate(seed: u64, difficulty: u32) -> Level {
    let mut rng = ChaCha8Rng::seed_from_u64(
        seed ^ (u64::from(difficulty) << 56) ^ imitation::seed::salt::LEVEL,
    );
    let mix = mix(difficulty);
    let width = STAGE_COLUMNS + FLAT_END;
    let mut level = Level::new(
        &format!("generated-{seed}-d{difficulty}"),
        width,
        HEIGHT,
        60,
    );
    let mut ground = 12usize;
    let fill_ground = |level: &mut Level, column: usize, top: usize| {
        for r in top..HEIGHT {
            level.set(column, r, Tile::Ground);
        }
    };
    let mut column = 0;
    while column < FLAT_START {
        fill_ground(&mut level, column, ground);
        column += 1;
    }
    level.start = (2, ground - 1);
    let mut spawns: Vec<Spawn> = Vec::new();
    let end = STAGE_COLUMNS - 4;
    while column < end {
        let room = end - column;
        let mut chunk = 0usize;
        // Pick a feature by its share at this difficulty; one that does not fit in the room
        // left becomes flat ground. Each branch lays one feature; `chunk` columns of flat
        // ground follow it.
        let shares = [mix.gap, mix.pipe, mix.stairs, mix.cannon, mix.step];
        let roll: f64 = rng.random();
        let mut feature = shares.len();
        let mut acc = 0.0;
        for (k, share) in shares.iter().enumerate() {
            acc += share;
            if roll < acc {
                feature = k;
                break;
            }
        }
        if feature == 0 && room > MAX_GAP + 2 {
            // A gap, with solid ground on both sides.
            let gap = rng.random_range(1..=mix.max_gap);
            column += gap;
            // Land on flat ground at the same height.
            chunk = rng.random_range(2..=4usize);
        } else if feature == 1 && room > 4 {
            let height = rng.random_range(2..=MAX_RISE.min(ground - HIGHEST_GROUND + 2).max(2));
            let top = ground - height;
            for c in column..column + 4 {
                fill_ground(&mut level, c, ground);
            }
            let (left, right) = (column + 1, column + 2);
            level.set(left, top, Tile::PipeTopLeft);
            level.set(right, top, Tile::PipeTopRight);
            for r in top + 1..ground {
                level.set(left, r, Tile::PipeLeft);
                level.set(right, r, Tile::PipeRight);
            }
            if rng.random::<f64>() < mix.plant {
                spawns.push(Spawn {
                    kind: EnemyKind::Plant,
                    column: left,
                    row: top - 1,
                });
            }
            column += 4;
        } else if feature == 2 && room > 2 * MAX_RISE + 4 {
            // Up a staircase of hard blocks and down again (a gap between at high difficulty).
            let steps = rng.random_range(2..=(MAX_RISE + 1).min(ground - HIGHEST_GROUND + 2));
            for k in 0..steps {
                fill_ground(&mut level, column + k, ground);
                for r in ground - 1 - k..ground {
                    level.set(column + k, r, Tile::Hard);
                }
            }
            column += steps;
            if rng.random::<f64>() < mix.gap && mix.max_gap >= 2 {
                column += rng.random_range(1..=mix.max_gap.min(2));
            }
            for k in (0..steps).rev() {
                fill_ground(&mut level, column, ground);
                for r in ground - 1 - k..ground {
                    level.set(column, r, Tile::Hard);
                }
                column += 1;
            }
        } else if feature == 3 && room > 3 {
            let height = rng.random_range(1..=2usize);
            for c in column..column + 3 {
                fill_ground(&mut level, c, ground);
            }
            for r in ground - height..ground {
                level.set(column + 1, r, Tile::Cannon);
            }
            column += 3;
        } else if feature == 4 {
            // The ground steps up or down.
            let up = rng.random::<bool>();
            let delta = rng.random_range(1..=2usize);
            ground = if up {
                ground.saturating_sub(delta).max(HIGHEST_GROUND)
            } else {
                (ground + delta).min(LOWEST_GROUND)
            };
            chunk = rng.random_range(3..=6usize).min(room);
        } else {
            chunk = rng.random_range(4..=9usize).min(room);
        }
        // Flat ground, maybe with blocks above it and enemies on it.
        let first = column;
        for _ in 0..chunk {
            fill_ground(&mut level, column, ground);
            column += 1;
        }
        if chunk >= 4 && rng.random::<f64>() < 0.35 {
            let row = ground - 4;
            let from = first + rng.random_range(0..chunk - 2);
            let length = rng.random_range(1..=3usize).min(first + chunk - from);
            for c in from..from + length {
                let tile = match rng.random_range(0..10u32) {
                    0 => Tile::Question(if difficulty > 3 {
                        Item::Flower
                    } else {
                        Item::Mushroom
                    }),
                    1 => Tile::Question(Item::Mushroom),
                    2..=4 => Tile::Question(Item::Coin),
                    _ => Tile::Brick,
                };
                level.set(c, row, tile);
            }
            if rng.random::<f64>() < 0.5 {
                level.set(from, row - 2, Tile::Coin);
            }
        }
        if chunk >= 3 && first > FLAT_START + 4 {
            let count = (mix.enemies * chunk as f64 / 6.0 + rng.random::<f64>()).floor() as usize;
            for k in 0..count.min(chunk) {
                let u: f64 = rng.random();
                let kind = if u < mix.winged * 0.5 {
                    EnemyKind::Winged
                } else if u < mix.winged * 0.5 + mix.shelled * 0.5 {
                    EnemyKind::Shelled
                } else {
                    EnemyKind::Walker
                };
                let c = first + (k * chunk) / count.max(1);
                let row = ground - 1;
                if !level.tile(c as i64, row as i64).is_solid() {
                    spawns.push(Spawn {
                        kind,
                        column: c,
                        row,
                    });
                }
            }
        }
    }
    // The run-out and the flag pole.
    while column < width {
        fill_ground(&mut level, column, ground);
        column += 1;
    }
    let pole = STAGE_COLUMNS;
    for r in ground.saturating_sub(9).max(1)..ground {
        level.set(pole, r, Tile::Pole);
    }
    for c in STAGE_COLUMNS - 4..width {
        for r in 0..ground {
            if c != pole {
                level.set(c, r, Tile::Empty);
            }
        }
        fill_ground(&mut level, c, ground);
    }
    clear_low_ceilings(&mut level);
    spawns.retain(|s| s.column < STAGE_COLUMNS - 4);
    spawns.sort_by_key(|s| (s.row, s.column));
    spawns.dedup_by_key(|s| (s.row, s.column));
    level.enemies = spawns;
    level
}

/// The top row of the solid run standing on the bottom of `column` (its floor); `None` over a pit.
fn floor(level: &Level, column: usize) -> Option<usize> {
    let bottom = level.height() as i64 - 1;
    if !level.tile(column as i64, bottom).is_solid() {
        return None;
    }
    let mut top = bottom;
    while top > 0 && level.tile(column as i64, top - 1).is_solid() {
        top -= 1;
    }
    Some(top as usize)
}

/// Removes every floating block within [`HEADROOM_REACH`] columns of a pit or of ground higher
/// than its own column's, where it would be a ceiling too low for a tall player.
fn clear_low_ceilings(level: &mut Level) {
    let floors: Vec<Option<usize>> = (0..level.width()).map(|c| floor(level, c)).collect();
    for (column, own) in floors.iter().enumerate() {
        let Some(own) = *own else { continue };
        let near =
            column.saturating_sub(HEADROOM_REACH)..=(column + HEADROOM_REACH).min(floors.len() - 1);
        let cramped = floors[near]
            .iter()
            .any(|other| other.is_none_or(|top| top < own));
        if cramped {
            for row in 0..own {
                if level.tile(column as i64, row as i64).is_solid() {
                    level.set(column, row, Tile::Empty);
                }
            }
        }
    }
}
