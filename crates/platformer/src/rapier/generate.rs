//! The Rapier game's stage generator: seed for seed deterministic (ChaCha8 from the seed and
//! the difficulty), difficulty 0 to [`TOP_DIFFICULTY`]. A stage is a run of sections laid left
//! to right on a ground line that steps up and down: flat ground with enemies, coins and
//! question blocks; gaps; pipes; stacks of crates; bridges of falling planks over a pit;
//! seesaws over a pit; a wall too high to jump with a spring pad before it; a hill with a
//! boulder that rolls down its ramp. Difficulty widens gaps and bridges, adds enemies and
//! objects, and brings in the object kinds one by one ([`unlocked`]); every section is kept
//! within the player's jump (4.4 tiles up, about 7 across at a run), a spring's (8 up).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::stage::{Object, Rising, Stage};
use crate::level::{Level, Spawn};
use crate::tile::{EnemyKind, Item, Tile};

/// Rows of a generated stage.
pub const HEIGHT: usize = 15;
/// Columns before the run-out to the pole.
pub const STAGE_COLUMNS: usize = 200;
/// The hardest difficulty.
pub const TOP_DIFFICULTY: u32 = 10;
/// Flat columns at the start, and after the pole.
const FLAT_START: usize = 8;
const FLAT_END: usize = 10;
/// The ground's top row may go from here (highest) to [`LOWEST_GROUND`].
const HIGHEST_GROUND: usize = 8;
const LOWEST_GROUND: usize = 12;
/// Seconds to finish a generated stage.
pub const TIME_LIMIT: u32 = 60;

/// A kind of section.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Section {
    Flat,
    Gap,
    Step,
    Pipe,
    Crates,
    Spring,
    Bridge,
    Seesaw,
    Boulder,
}

/// The difficulty from which each object section appears.
pub fn unlocked(difficulty: u32) -> Vec<&'static str> {
    let mut kinds = vec!["crate"];
    for (from, name) in [(1, "spring"), (2, "bridge"), (3, "seesaw"), (4, "boulder")] {
        if difficulty >= from {
            kinds.push(name);
        }
    }
    kinds
}

/// Each section's share at a difficulty (0 for a kind not yet unlocked).
fn shares(difficulty: u32) -> [(Section, f64); 9] {
    let d = f64::from(difficulty.min(TOP_DIFFICULTY)) / f64::from(TOP_DIFFICULTY);
    let from = |level: u32, share: f64| if difficulty >= level { share } else { 0.0 };
    [
        (Section::Flat, 3.0 - 1.5 * d),
        (Section::Gap, 0.6 + 1.0 * d),
        (Section::Step, 1.0),
        (Section::Pipe, 0.5 + 0.5 * d),
        (Section::Crates, 0.6 + 0.8 * d),
        (Section::Spring, from(1, 0.3 + 0.5 * d)),
        (Section::Bridge, from(2, 0.3 + 0.7 * d)),
        (Section::Seesaw, from(3, 0.3 + 0.7 * d)),
        (Section::Boulder, from(4, 0.2 + 0.6 * d)),
    ]
}

struct Builder {
    level: Level,
    objects: Vec<Object>,
    ground: usize,
    column: usize,
}

impl Builder {
    fn fill(&mut self, column: usize, top: usize) {
        for r in top..HEIGHT {
            self.level.set(column, r, Tile::Ground);
        }
    }

    /// `n` columns of ground at the current height.
    fn flat(&mut self, n: usize) {
        for _ in 0..n {
            self.fill(self.column, self.ground);
            self.column += 1;
        }
    }

    fn enemy(&mut self, kind: EnemyKind, column: usize) {
        self.level.enemies.push(Spawn {
            kind,
            column,
            row: self.ground - 1,
        });
    }
}

/// The stage for `(seed, difficulty)`; the same arguments give the same stage.
pub fn generate(seed: u64, difficulty: u32) -> Stage {
    let difficulty = difficulty.min(TOP_DIFFICULTY);
    let mut rng = ChaCha8Rng::seed_from_u64(
        seed ^ (u64::from(difficulty) << 56) ^ imitation::seed::salt::LEVEL ^ 0x5241_5049_4552,
    );
    let d = f64::from(difficulty) / f64::from(TOP_DIFFICULTY);
    let width = STAGE_COLUMNS + FLAT_END;
    let level = Level::new(
        &format!("rapier-{seed}-d{difficulty}"),
        width,
        HEIGHT,
        TIME_LIMIT,
    );
    let mut b = Builder {
        level,
        objects: Vec::new(),
        ground: LOWEST_GROUND,
        column: 0,
    };
    b.flat(FLAT_START);
    b.level.start = (2, b.ground - 1);
    let table = shares(difficulty);
    let total: f64 = table.iter().map(|(_, s)| s).sum();
    let enemy_rate = 0.1 + 0.5 * d;
    let max_gap = 2 + (difficulty as usize) / 4; // 2 to 4
    let mut previous = Section::Flat;
    let mut loose_boulder = false;
    while b.column < STAGE_COLUMNS - 16 {
        let mut roll = rng.random::<f64>() * total;
        let mut section = Section::Flat;
        for &(s, share) in &table {
            if roll < share {
                section = s;
                break;
            }
            roll -= share;
        }
        // Combinations the planner (and a player) cannot see through in time: a boulder that
        // may roll into a later spring's notch (until a pit takes it), and a wide gap just
        // after an object, whose jump or tipped plank leaves no run-up.
        if section == Section::Spring && loose_boulder {
            b.flat(3);
            continue;
        }
        let after_object = matches!(
            previous,
            Section::Crates | Section::Seesaw | Section::Bridge | Section::Boulder
        );
        previous = section;
        match section {
            Section::Flat => {
                let n = rng.random_range(4..=9usize);
                let first = b.column;
                b.flat(n);
                if rng.random_bool(enemy_rate) {
                    let kind = if difficulty >= 2 && rng.random_bool(0.3 + 0.3 * d) {
                        EnemyKind::Shelled
                    } else {
                        EnemyKind::Walker
                    };
                    let c = first + rng.random_range(1..n);
                    b.enemy(kind, c);
                }
                if rng.random_bool(0.3) && b.ground >= 5 {
                    // A row of coins, or a question block, 4 above the ground.
                    let row = b.ground - 4;
                    let c = first + rng.random_range(0..n.saturating_sub(2).max(1));
                    if rng.random_bool(0.5) {
                        let item = if rng.random_bool(0.3) {
                            Item::Mushroom
                        } else {
                            Item::Coin
                        };
                        b.level.set(c, row, Tile::Question(item));
                    } else {
                        for k in 0..3.min(first + n - c) {
                            b.level.set(c + k, row, Tile::Coin);
                        }
                    }
                }
            }
            Section::Gap => {
                let widest = if after_object {
                    max_gap.min(3)
                } else {
                    max_gap
                };
                let gap = rng.random_range(1..=widest);
                loose_boulder = false;
                b.column += gap;
                b.flat(rng.random_range(3..=5));
            }
            Section::Step => {
                let up = rng.random_bool(0.5);
                let by = rng.random_range(1..=2usize);
                b.ground = if up {
                    b.ground.saturating_sub(by).max(HIGHEST_GROUND)
                } else {
                    (b.ground + by).min(LOWEST_GROUND)
                };
                b.flat(rng.random_range(3..=6));
            }
            Section::Pipe => {
                b.flat(2);
                let h = rng.random_range(2..=3usize);
                let top = b.ground - h;
                for (k, (rim, body)) in [
                    (Tile::PipeTopLeft, Tile::PipeLeft),
                    (Tile::PipeTopRight, Tile::PipeRight),
                ]
                .into_iter()
                .enumerate()
                {
                    let c = b.column + k;
                    b.fill(c, b.ground);
                    b.level.set(c, top, rim);
                    for r in top + 1..b.ground {
                        b.level.set(c, r, body);
                    }
                }
                b.column += 2;
                b.flat(3);
            }
            Section::Crates => {
                b.flat(2);
                // A stack (at most 3 high: a jump clears it) or a row of crates to push.
                let high = rng.random_range(1..=(1 + difficulty as usize / 4).min(3));
                let wide = rng.random_range(1..=2usize);
                for k in 0..wide {
                    for h in 0..high {
                        b.objects.push(Object::Crate {
                            column: b.column + k,
                            row: b.ground - 1 - h,
                        });
                    }
                }
                b.flat(wide);
                b.flat(rng.random_range(3..=5));
            }
            Section::Spring => {
                // A wall 5 or 6 high, too high to jump, with a spring pad at its foot, set in
                // a notch of the ground so that its top is about level with it (a player
                // walks onto it, and one stopped by the wall stands on it); a short plateau
                // on top, then down.
                b.flat(2);
                let pad = b.column;
                b.fill(pad, b.ground + 1);
                b.objects.push(Object::Spring {
                    column: pad,
                    row: b.ground,
                });
                b.column += 1;
                let high = rng.random_range(5..=6usize);
                let top = b.ground.saturating_sub(high).max(2);
                let plateau = rng.random_range(3..=4usize);
                for _ in 0..plateau {
                    b.fill(b.column, top);
                    b.column += 1;
                }
                b.flat(4);
            }
            Section::Bridge => {
                loose_boulder = false;
                b.flat(2);
                let planks = rng.random_range(3..=(3 + difficulty as usize / 2).min(8));
                b.objects.push(Object::Bridge {
                    column: b.column,
                    row: b.ground,
                    planks,
                });
                b.column += planks;
                b.flat(rng.random_range(3..=5));
            }
            Section::Seesaw => {
                loose_boulder = false;
                b.flat(2);
                let length = if rng.random_bool(0.5) { 5 } else { 7 };
                let centre = b.column + length / 2;
                b.objects.push(Object::Seesaw {
                    column: centre,
                    row: b.ground - 1,
                    length,
                });
                b.column += length;
                b.flat(rng.random_range(3..=5));
            }
            Section::Boulder => {
                // Up onto a hill by a ramp that rises to the right; the boulder waits on the
                // hill and rolls down at the player.
                if b.ground < HIGHEST_GROUND + 2 {
                    b.flat(3);
                    continue;
                }
                b.flat(2);
                let rise = 2;
                let ramp_width = rng.random_range(3..=4usize);
                let top = b.ground - rise;
                b.objects.push(Object::Ramp {
                    column: b.column,
                    row: top,
                    width: ramp_width,
                    height: rise,
                    rising: Rising::Right,
                });
                for _ in 0..ramp_width {
                    b.fill(b.column, b.ground);
                    b.column += 1;
                }
                b.ground = top;
                let hill = rng.random_range(4..=6usize);
                let first = b.column;
                b.flat(hill);
                b.objects.push(Object::Boulder {
                    column: first + 1,
                    row: b.ground - 1,
                });
                loose_boulder = true;
                b.flat(2);
            }
        }
    }
    // The run-out and the pole.
    while b.column < width {
        b.fill(b.column, b.ground);
        b.column += 1;
    }
    let pole = STAGE_COLUMNS;
    for r in b.ground.saturating_sub(9).max(1)..b.ground {
        b.level.set(pole, r, Tile::Pole);
    }
    b.level.enemies.sort_by_key(|s| (s.row, s.column));
    b.level.enemies.dedup_by_key(|s| (s.row, s.column));
    let Builder { level, objects, .. } = b;
    Stage { level, objects }
}
