//! The 2009 Mario AI competition's stage generator (`rictic/Mario-AI-Competition-2009`,
//! `ch.idsia.mario.engine.level.LevelGenerator`, overground stages), the one the paper's
//! stages came from, written again: the same zones (straight, hills, tubes, jumps, cannons) with
//! the same odds by difficulty, the same enemy draws, blocks, coins and exit, and the same
//! `java.util.Random` sequence, so that seed S at difficulty D is the competition's stage S,
//! tile for tile and enemy for enemy ([`Stage2009::to_text`] is what
//! `tools/comp2009/PrintStages.java` prints of the Java generator's stage; the test
//! `comp2009_stages` compares them).
//!
//! [`stage`] gives the competition's own grid (its tile numbers, its sprite templates);
//! [`generate`] turns it into a [`Level`], which the games play.

use java_rand::Random;

use crate::level::{Level, Spawn};
use crate::tile::{EnemyKind, Item, Tile};

/// Columns of a stage (the competition's default `-ll 320`).
pub const WIDTH: usize = 320;
/// Rows of a stage.
pub const HEIGHT: usize = 15;
/// The column the player starts in (the 2009 game's Mario starts at x = 32).
pub const START_COLUMN: usize = 2;
/// Game seconds of a generated stage before the task's own limit applies.
const TIME_LIMIT: u32 = 60;

/// The competition's tile numbers this generator writes (index into its `tiles.dat`).
mod id {
    /// Ground, and the ground's edges and corners once `fixWalls` has shaped them: columns 0-3
    /// of rows 8-11 of the tile sheet.
    pub const GROUND: u8 = 1 + 9 * 16;
    pub const ROCK: u8 = 9;
    pub const TUBE_TOP_LEFT: u8 = 10;
    pub const CANNON_TOP: u8 = 14;
    pub const CANNON_MIDDLE: u8 = 14 + 16;
    pub const CANNON_BODY: u8 = 14 + 2 * 16;
    pub const BRICK: u8 = 16;
    pub const BRICK_COIN: u8 = 1 + 16;
    pub const BRICK_POWER_UP: u8 = 2 + 16;
    pub const QUESTION_COIN: u8 = 4 + 1 + 16;
    pub const QUESTION_POWER_UP: u8 = 4 + 2 + 16;
    pub const COIN: u8 = 2 + 2 * 16;
    /// A hill's top row (left end, middle, right end): stood on from above only.
    pub const HILL_TOP_LEFT: u8 = 4 + 8 * 16;
    pub const HILL_TOP_RIGHT: u8 = 6 + 8 * 16;
    /// A hill's top end overlapped by a later hill's body (still stood on from above).
    pub const HILL_TOP_LEFT_OVERLAPPED: u8 = 4 + 11 * 16;
    pub const HILL_TOP_RIGHT_OVERLAPPED: u8 = 6 + 11 * 16;
}

/// The competition's enemy kinds (`Enemy.ENEMY_*`).
const RED_KOOPA: u8 = 0;
const GOOMBA: u8 = 2;
const FLOWER: u8 = 4;

/// An enemy of a 2009 stage (`SpriteTemplate`): its cell, kind and wings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Template {
    /// Its cell's column.
    pub column: usize,
    /// Its cell's row, from the top.
    pub row: usize,
    /// 0 red koopa, 1 green koopa, 2 goomba, 3 spiky, 4 piranha flower.
    pub kind: u8,
    /// Whether it has wings (it hops).
    pub winged: bool,
}

/// A stage as the 2009 generator leaves it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Stage2009 {
    /// The seed of the generator's `java.util.Random`.
    pub seed: i64,
    /// The difficulty it was drawn at.
    pub difficulty: u32,
    /// Tile numbers, column-major (`map[x][y]`, row 0 at the top).
    pub blocks: Vec<u8>,
    /// At most one per cell (a later draw replaces an earlier one), by column then row.
    pub enemies: Vec<Template>,
    /// The exit's cell (`xExit`, `yExit`: the run-out floor's top row).
    pub exit: (usize, usize),
}

impl Stage2009 {
    /// The tile number at (column, row).
    pub fn block(&self, column: usize, row: usize) -> u8 {
        self.blocks[column * HEIGHT + row]
    }

    /// The stage as text: a header, the rows top to bottom as two hex digits a cell, then the
    /// enemies (`column row kind winged`). `tools/comp2009/PrintStages.java` prints the Java
    /// generator's stages the same way.
    pub fn to_text(&self) -> String {
        let mut text = format!(
            "comp2009 seed {} difficulty {} width {WIDTH} height {HEIGHT} exit {} {}\n",
            self.seed, self.difficulty, self.exit.0, self.exit.1
        );
        for row in 0..HEIGHT {
            for column in 0..WIDTH {
                text.push_str(&format!("{:02x}", self.block(column, row)));
            }
            text.push('\n');
        }
        text.push_str(&format!("enemies {}\n", self.enemies.len()));
        for e in &self.enemies {
            text.push_str(&format!(
                "{} {} {} {}\n",
                e.column, e.row, e.kind, e.winged as u8
            ));
        }
        text
    }
}

/// Zone kinds, in the order of the odds table.
const ZONES: usize = 5;
const STRAIGHT: usize = 0;
const HILL_STRAIGHT: usize = 1;
const TUBES: usize = 2;
const JUMP: usize = 3;
const CANNONS: usize = 4;

struct Generator {
    random: Random,
    difficulty: i32,
    /// Each zone's cumulative odds start (`odds[i]` after the generator's running sum).
    odds: [i32; ZONES],
    total_odds: i32,
    blocks: Vec<u8>,
    templates: Vec<Option<(u8, bool)>>,
}

/// The 2009 generator's overground stage for `seed` at `difficulty`.
pub fn stage(seed: i64, difficulty: u32) -> Stage2009 {
    let d = difficulty.min(i32::MAX as u32) as i32;
    let mut odds = [
        20,
        10,
        2 + d,
        2_i32.saturating_mul(d),
        5_i32.saturating_mul(d).saturating_sub(10),
    ];
    let mut total_odds = 0i32;
    for odd in &mut odds {
        let own = (*odd).max(0);
        total_odds = total_odds.saturating_add(own);
        *odd = total_odds - own;
    }
    let mut g = Generator {
        random: Random::new(seed as u64),
        difficulty: d,
        odds,
        total_odds,
        blocks: vec![0; WIDTH * HEIGHT],
        templates: vec![None; WIDTH * HEIGHT],
    };
    let width = WIDTH as i32;
    let mut length = g.straight(0, width, true);
    while length < width - 64 {
        length += g.zone(length, width - length);
    }
    let floor = HEIGHT as i32 - 1 - g.random.next_i32_bound(4);
    for x in length..width {
        g.fill_ground(x, floor);
    }
    g.fix_walls();
    let mut enemies = Vec::new();
    for column in 0..WIDTH {
        for row in 0..HEIGHT {
            if let Some((kind, winged)) = g.templates[column * HEIGHT + row] {
                enemies.push(Template {
                    column,
                    row,
                    kind,
                    winged,
                });
            }
        }
    }
    Stage2009 {
        seed,
        difficulty,
        blocks: g.blocks,
        enemies,
        exit: ((length + 8) as usize, floor as usize),
    }
}

impl Generator {
    fn next(&mut self, bound: i32) -> i32 {
        self.random.next_i32_bound(bound)
    }

    fn set(&mut self, x: i32, y: i32, block: u8) {
        if (0..WIDTH as i32).contains(&x) && (0..HEIGHT as i32).contains(&y) {
            self.blocks[x as usize * HEIGHT + y as usize] = block;
        }
    }

    /// `Level.getBlock`: columns clamped, nothing above the top, the bottom row below it.
    fn get(&self, x: i32, y: i32) -> u8 {
        if y < 0 {
            return 0;
        }
        let x = x.clamp(0, WIDTH as i32 - 1) as usize;
        let y = (y as usize).min(HEIGHT - 1);
        self.blocks[x * HEIGHT + y]
    }

    /// `Level.getBlockCapped`: both coordinates clamped.
    fn get_capped(&self, x: i32, y: i32) -> u8 {
        let x = x.clamp(0, WIDTH as i32 - 1) as usize;
        let y = y.clamp(0, HEIGHT as i32 - 1) as usize;
        self.blocks[x * HEIGHT + y]
    }

    fn set_template(&mut self, x: i32, y: i32, kind: u8, winged: bool) {
        if (0..WIDTH as i32).contains(&x) && (0..HEIGHT as i32).contains(&y) {
            self.templates[x as usize * HEIGHT + y as usize] = Some((kind, winged));
        }
    }

    /// Ground from row `floor` down in column `x`.
    fn fill_ground(&mut self, x: i32, floor: i32) {
        for y in floor.max(0)..HEIGHT as i32 {
            self.set(x, y, id::GROUND);
        }
    }

    fn floor(&mut self) -> i32 {
        HEIGHT as i32 - 1 - self.next(4)
    }

    fn zone(&mut self, x: i32, max_length: i32) -> i32 {
        let t = self.next(self.total_odds);
        let mut kind = 0;
        for (i, &start) in self.odds.iter().enumerate() {
            if start <= t {
                kind = i;
            }
        }
        match kind {
            STRAIGHT => self.straight(x, max_length, false),
            HILL_STRAIGHT => self.hill_straight(x, max_length),
            TUBES => self.tubes(x, max_length),
            JUMP => self.jump(x),
            CANNONS => self.cannons(x, max_length),
            _ => unreachable!("five zone kinds"),
        }
    }

    /// A gap of 2-3 columns between two stretches of 2-5, with stairs one time in three.
    fn jump(&mut self, xo: i32) -> i32 {
        let js = self.next(4) + 2;
        let jl = self.next(2) + 2;
        let length = js * 2 + jl;
        let has_stairs = self.next(3) == 0;
        let floor = self.floor();
        for x in xo..xo + length {
            if x < xo + js || x > xo + length - js - 1 {
                for y in 0..HEIGHT as i32 {
                    if y >= floor {
                        self.set(x, y, id::GROUND);
                    } else if has_stairs {
                        let top = if x < xo + js {
                            floor - (x - xo) + 1
                        } else {
                            floor - ((xo + length) - x) + 2
                        };
                        if y >= top {
                            self.set(x, y, id::ROCK);
                        }
                    }
                }
            }
        }
        length
    }

    fn cannons(&mut self, xo: i32, max_length: i32) -> i32 {
        let length = (self.next(10) + 2).min(max_length);
        let floor = self.floor();
        let mut x_cannon = xo + 1 + self.next(4);
        for x in xo..xo + length {
            if x > x_cannon {
                x_cannon += 2 + self.next(4);
            }
            if x_cannon == xo + length - 1 {
                x_cannon += 10;
            }
            let cannon_height = floor - self.next(4) - 1;
            for y in 0..HEIGHT as i32 {
                if y >= floor {
                    self.set(x, y, id::GROUND);
                } else if x == x_cannon && y >= cannon_height {
                    let block = if y == cannon_height {
                        id::CANNON_TOP
                    } else if y == cannon_height + 1 {
                        id::CANNON_MIDDLE
                    } else {
                        id::CANNON_BODY
                    };
                    self.set(x, y, block);
                }
            }
        }
        length
    }

    fn hill_straight(&mut self, xo: i32, max_length: i32) -> i32 {
        let length = (self.next(10) + 10).min(max_length);
        let floor = self.floor();
        for x in xo..xo + length {
            self.fill_ground(x, floor);
        }
        self.enemy_line(xo + 1, xo + length - 1, floor - 1);
        let mut h = floor;
        let mut occupied = vec![false; length as usize];
        loop {
            h = h - 2 - self.next(3);
            if h <= 0 {
                break;
            }
            let l = self.next(5) + 3;
            let xxo = self.next(length - l - 2) + xo + 1;
            let at = (xxo - xo) as usize;
            let l_cells = l as usize;
            if occupied[at]
                || occupied[at + l_cells]
                || occupied[at - 1]
                || occupied[at + l_cells + 1]
            {
                break;
            }
            occupied[at] = true;
            occupied[at + l_cells] = true;
            self.enemy_line(xxo, xxo + l, h - 1);
            let last = self.next(4) == 0;
            if last {
                self.decorate(xxo - 1, xxo + l + 1, h);
            }
            for x in xxo..xxo + l {
                for y in h..floor {
                    let column = if x == xxo {
                        4
                    } else if x == xxo + l - 1 {
                        6
                    } else {
                        5
                    };
                    let row = if y == h { 8 } else { 9 };
                    match self.get(x, y) {
                        0 => self.set(x, y, column + row * 16),
                        id::HILL_TOP_LEFT => self.set(x, y, id::HILL_TOP_LEFT_OVERLAPPED),
                        id::HILL_TOP_RIGHT => self.set(x, y, id::HILL_TOP_RIGHT_OVERLAPPED),
                        _ => {}
                    }
                }
            }
            if last {
                break;
            }
        }
        length
    }

    /// Enemies along row `y` from `x0` to before `x1`: each column one in 35 per difficulty
    /// level (plus one), goombas at difficulty 0, red and green koopas and goombas below 3, any
    /// of four kinds (spikies too) from 3; winged one in 35 per difficulty level.
    fn enemy_line(&mut self, x0: i32, x1: i32, y: i32) {
        for x in x0..x1 {
            if self.next(35) < self.difficulty.saturating_add(1) {
                let mut kind = self.next(4) as u8;
                if self.difficulty < 1 {
                    kind = GOOMBA;
                } else if self.difficulty < 3 {
                    kind = self.next(3) as u8;
                }
                let winged = self.next(35) < self.difficulty;
                self.set_template(x, y, kind, winged);
            }
        }
    }

    fn tubes(&mut self, xo: i32, max_length: i32) -> i32 {
        let length = (self.next(10) + 5).min(max_length);
        let floor = self.floor();
        let mut x_tube = xo + 1 + self.next(4);
        let mut tube_height = floor - self.next(2) - 2;
        for x in xo..xo + length {
            if x > x_tube + 1 {
                x_tube += 3 + self.next(4);
                tube_height = floor - self.next(2) - 2;
            }
            if x_tube >= xo + length - 2 {
                x_tube += 10;
            }
            if x == x_tube && self.next(11) < self.difficulty.saturating_add(1) {
                self.set_template(x, tube_height, FLOWER, false);
            }
            for y in 0..HEIGHT as i32 {
                if y >= floor {
                    self.set(x, y, id::GROUND);
                } else if (x == x_tube || x == x_tube + 1) && y >= tube_height {
                    let column = id::TUBE_TOP_LEFT + (x - x_tube) as u8;
                    let block = if y == tube_height {
                        column
                    } else {
                        column + 16
                    };
                    self.set(x, y, block);
                }
            }
        }
        length
    }

    fn straight(&mut self, xo: i32, max_length: i32, safe: bool) -> i32 {
        let mut length = self.next(10) + 2;
        if safe {
            length = 10 + self.next(5);
        }
        let length = length.min(max_length);
        let floor = self.floor();
        for x in xo..xo + length {
            self.fill_ground(x, floor);
        }
        if !safe && length > 5 {
            self.decorate(xo, xo + length, floor);
        }
        length
    }

    /// Enemies on `floor - 1`, a row of coins on `floor - 2` and a row of bricks and question
    /// blocks on `floor - 4`, each row inset by 1-4 columns at either end.
    fn decorate(&mut self, x0: i32, x1: i32, floor: i32) {
        if floor < 1 {
            return;
        }
        self.enemy_line(x0 + 1, x1 - 1, floor - 1);
        let (s, e) = (self.next(4), self.next(4));
        if floor - 2 > 0 && (x1 - 1 - e) - (x0 + 1 + s) > 1 {
            for x in x0 + 1 + s..x1 - 1 - e {
                self.set(x, floor - 2, id::COIN);
            }
        }
        let (s, e) = (self.next(4), self.next(4));
        if floor - 4 > 0 && (x1 - 1 - e) - (x0 + 1 + s) > 2 {
            for x in x0 + 1 + s..x1 - 1 - e {
                let block = if x != x0 + 1 && x != x1 - 2 && self.next(3) == 0 {
                    if self.next(4) == 0 {
                        id::QUESTION_POWER_UP
                    } else {
                        id::QUESTION_COIN
                    }
                } else if self.next(4) == 0 {
                    if self.next(4) == 0 {
                        id::BRICK_POWER_UP
                    } else {
                        id::BRICK_COIN
                    }
                } else {
                    id::BRICK
                };
                self.set(x, floor - 4, block);
            }
        }
    }

    /// `fixWalls` and `blockify`: each ground cell gets the edge or corner tile its
    /// neighbourhood asks for (a corner point is "solid" when the four cells around it are
    /// ground).
    fn fix_walls(&mut self) {
        let (w, h) = (WIDTH as i32 + 1, HEIGHT as i32 + 1);
        let mut corner = vec![false; (w * h) as usize];
        for x in 0..w {
            for y in 0..h {
                let mut ground = 0;
                for xx in x - 1..x + 1 {
                    for yy in y - 1..y + 1 {
                        if self.get_capped(xx, yy) == id::GROUND {
                            ground += 1;
                        }
                    }
                }
                corner[(x * h + y) as usize] = ground == 4;
            }
        }
        let at = |x: i32, y: i32| corner[(x.clamp(0, w - 1) * h + y.clamp(0, h - 1)) as usize];
        for x in 0..w {
            for y in 0..h {
                let (b00, b10, b01, b11) = (at(x, y), at(x + 1, y), at(x, y + 1), at(x + 1, y + 1));
                let tile = |column: u8, row: u8| Some(column + row * 16);
                let block = if b00 == b10 && b01 == b11 {
                    if b00 == b01 {
                        b00.then_some(id::GROUND)
                    } else if b00 {
                        tile(1, 10)
                    } else {
                        tile(1, 8)
                    }
                } else if b00 == b01 && b10 == b11 {
                    if b00 {
                        tile(2, 9)
                    } else {
                        tile(0, 9)
                    }
                } else if b00 == b11 && b01 == b10 {
                    Some(id::GROUND)
                } else if b00 == b10 {
                    match (b00, b01) {
                        (true, true) => tile(3, 10),
                        (true, false) => tile(3, 11),
                        (false, true) => tile(2, 8),
                        (false, false) => tile(0, 8),
                    }
                } else if b01 == b11 {
                    match (b01, b00) {
                        (true, true) => tile(3, 9),
                        (true, false) => tile(3, 8),
                        (false, true) => tile(2, 10),
                        (false, false) => tile(0, 10),
                    }
                } else {
                    Some(id::BRICK)
                };
                if let Some(block) = block {
                    self.set(x, y, block);
                }
            }
        }
    }
}

/// The tile a 2009 tile number stands for in the lab's levels; `None` for a number the generator
/// never writes.
pub fn tile_of(block: u8) -> Option<Tile> {
    let (column, row) = (block % 16, block / 16);
    Some(match block {
        0 => Tile::Empty,
        _ if column <= 3 && (8..=11).contains(&row) => Tile::Ground,
        id::ROCK => Tile::Hard,
        id::TUBE_TOP_LEFT => Tile::PipeTopLeft,
        11 => Tile::PipeTopRight,
        26 => Tile::PipeLeft,
        27 => Tile::PipeRight,
        id::CANNON_TOP | id::CANNON_MIDDLE | id::CANNON_BODY => Tile::Cannon,
        id::BRICK => Tile::Brick,
        id::BRICK_COIN => Tile::BrickWith(Item::Coin),
        // The 2009 game's power-up gives a mushroom to a small player, a flower to a big one:
        // our flower item.
        id::BRICK_POWER_UP => Tile::BrickWith(Item::Flower),
        id::QUESTION_COIN => Tile::Question(Item::Coin),
        id::QUESTION_POWER_UP => Tile::Question(Item::Flower),
        id::COIN => Tile::Coin,
        // Hill tops are stood on from above; the hill's body is scenery.
        _ if (4..=6).contains(&column) && (row == 8 || row == 11) => Tile::Platform,
        _ if (4..=6).contains(&column) && row == 9 => Tile::Empty,
        _ => return None,
    })
}

fn enemy_kind(template: &Template) -> EnemyKind {
    match (template.kind, template.winged) {
        (RED_KOOPA, false) => EnemyKind::RedShelled,
        (RED_KOOPA, true) => EnemyKind::WingedRed,
        (1, false) => EnemyKind::Shelled,
        (1, true) => EnemyKind::Winged,
        (GOOMBA, false) => EnemyKind::Walker,
        (GOOMBA, true) => EnemyKind::WingedWalker,
        (3, false) => EnemyKind::Spiky,
        (3, true) => EnemyKind::WingedSpiky,
        _ => EnemyKind::Plant,
    }
}

/// The 2009 competition's stage `seed` at `difficulty` as a [`Level`]: its tiles, its enemies
/// (a flower stands above its tube's rim, as the lab's level format has plants), the player on
/// the ground of column 2, the flag pole in the exit's column.
pub fn generate(seed: u64, difficulty: u32) -> Level {
    let stage = stage(seed as i64, difficulty);
    let mut level = Level::new(
        &format!("comp2009-{seed}-d{difficulty}"),
        WIDTH,
        HEIGHT,
        TIME_LIMIT,
    );
    for column in 0..WIDTH {
        for row in 0..HEIGHT {
            let block = stage.block(column, row);
            let tile = tile_of(block)
                .unwrap_or_else(|| panic!("the 2009 generator wrote tile number {block}"));
            level.set(column, row, tile);
        }
    }
    for template in &stage.enemies {
        let kind = enemy_kind(template);
        let row = if kind == EnemyKind::Plant {
            template.row.saturating_sub(1)
        } else {
            template.row
        };
        level.enemies.push(Spawn {
            kind,
            column: template.column,
            row,
        });
    }
    // In reading order, as a level file lists them.
    level.enemies.sort_by_key(|spawn| (spawn.row, spawn.column));
    let (exit_column, exit_floor) = stage.exit;
    for row in exit_floor.saturating_sub(9).max(1)..exit_floor {
        level.set(exit_column, row, Tile::Pole);
    }
    let start_floor = level.surface(START_COLUMN, 0).unwrap_or(HEIGHT - 1);
    level.start = (START_COLUMN, start_floor.saturating_sub(1));
    level
}
