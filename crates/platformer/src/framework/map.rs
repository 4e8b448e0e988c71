//! The framework's level as its `MarioLevel` holds it: the tile ids its parser gives each
//! character (pipes and cannons shaped by their neighbours, the flag pole added at the exit), the
//! enemies' templates, the start and exit tiles. Read-only while a game runs: what a game
//! changes (blocks used, bricks broken, coins taken) lives in the [`World`](super::World).

use crate::level::{Level, LevelError, MAX_HEIGHT, MAX_WIDTH};
use crate::tile::{EnemyKind, Item, Tile};

/// Pixels per tile.
pub const TILE_PX: i32 = 16;

/// The sprite kinds a level's template spawns (the framework's `SpriteType` for enemies).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EnemyType {
    /// `g`, `E`.
    Goomba,
    /// `G`.
    GoombaWinged,
    /// `r`: turns at ledges.
    RedKoopa,
    /// `R`.
    RedKoopaWinged,
    /// `k`.
    GreenKoopa,
    /// `K`.
    GreenKoopaWinged,
    /// `y`: cannot be stomped or burnt.
    Spiky,
    /// `Y`.
    SpikyWinged,
    /// A flower pipe's piranha plant (`T`).
    Flower,
}

impl EnemyType {
    /// The framework's `SpriteType` value (winged kinds are odd).
    pub fn value(self) -> i32 {
        match self {
            EnemyType::Goomba => 2,
            EnemyType::GoombaWinged => 3,
            EnemyType::RedKoopa => 4,
            EnemyType::RedKoopaWinged => 5,
            EnemyType::GreenKoopa => 6,
            EnemyType::GreenKoopaWinged => 7,
            EnemyType::Spiky => 8,
            EnemyType::SpikyWinged => 9,
            EnemyType::Flower => 11,
        }
    }
}

/// A tile's behaviour (the framework's `TileFeature`), as bits.
pub(crate) mod feature {
    pub const BLOCK_UPPER: u16 = 1;
    pub const BLOCK_ALL: u16 = 2;
    pub const BLOCK_LOWER: u16 = 4;
    pub const SPECIAL: u16 = 8;
    pub const LIFE: u16 = 16;
    pub const BUMPABLE: u16 = 32;
    pub const BREAKABLE: u16 = 64;
    pub const PICKABLE: u16 = 128;
    pub const SPAWNER: u16 = 256;
}

/// The features of tile id `tile` (`TileFeature.getTileType`).
#[inline]
pub(crate) fn features(tile: u8) -> u16 {
    FEATURES[tile as usize]
}

/// [`tile_features`] of every tile id, looked up.
static FEATURES: [u16; 256] = {
    let mut table = [0; 256];
    let mut t = 0;
    while t < 256 {
        table[t] = tile_features(t as u8);
        t += 1;
    }
    table
};

/// The features of tile id `tile`, as the framework's switch lists them.
const fn tile_features(tile: u8) -> u16 {
    use feature::*;
    match tile {
        1 | 2 | 14 | 18 | 19 | 20 | 21 | 4 | 5 | 52 | 53 => BLOCK_ALL,
        43..=46 => BLOCK_LOWER,
        48 => BLOCK_UPPER | LIFE | BUMPABLE,
        49 => BUMPABLE | BLOCK_UPPER,
        3 => BLOCK_ALL | SPAWNER,
        8 => BLOCK_ALL | SPECIAL | BUMPABLE,
        11 => BLOCK_ALL | BUMPABLE,
        6 => BLOCK_ALL | BREAKABLE,
        7 => BLOCK_ALL | BUMPABLE,
        15 => PICKABLE,
        50 => BLOCK_ALL | SPECIAL | BUMPABLE,
        51 => BLOCK_ALL | LIFE | BUMPABLE,
        _ => 0,
    }
}

/// The used block a bumped block becomes.
pub(crate) const USED: u8 = 14;

/// A tile a game can change, and what it becomes: a bumpable block becomes used; a brick
/// (broken by a big player or a shell) and a coin (taken) become empty.
const fn changed_tile(tile: u8) -> Option<u8> {
    let f = tile_features(tile);
    if f & feature::BUMPABLE != 0 {
        Some(USED)
    } else if f & (feature::BREAKABLE | feature::PICKABLE) != 0 {
        Some(0)
    } else {
        None
    }
}

/// How many changeable tiles (blocks, bricks, coins) a level may have: one bit each in the
/// game's `Copy` state.
pub const MAX_CHANGEABLE: usize = 1024;

/// A level in the framework's terms. Cells are column-major (`x * height + y`), as the
/// framework's `levelTiles[x][y]`.
#[derive(Clone, Debug)]
pub struct Map {
    /// Its name (the file's stem).
    pub name: String,
    width: i32,
    height: i32,
    tiles: Vec<u8>,
    templates: Vec<(i32, i32, EnemyType)>,
    /// Per cell: its bit in the game's change set, or `u16::MAX` for a tile no game changes.
    changeable_at: Vec<u16>,
    /// Per cell, packed for the game's hot path: the tile id (bits 0-7), its change bit (bits
    /// 8-23, `0xffff` for none) and what it becomes once changed (bits 24-31).
    packed: Vec<u32>,
    /// What the camera's scan finds, column by column and by row within a column: templates
    /// and cannons (the only cells where the scan does anything); column `x`'s are
    /// `scan_events[scan_start[x]..scan_start[x + 1]]`.
    scan_events: Vec<ScanEvent>,
    scan_start: Vec<u32>,
    /// The start tile (the framework's `marioTileX`, `marioTileY`).
    pub start_tile: (i32, i32),
    /// The exit tile (`exitTileX`, `exitTileY`): reaching past its left edge wins.
    pub exit_tile: (i32, i32),
}

pub use crate::level::{read_text, MAX_LEVEL_BYTES};

/// A cell where the camera's scan does something: a template spawns, or a cannon fires.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ScanEvent {
    /// The column.
    pub x: i32,
    /// The row.
    pub y: i32,
    /// The template there: its index and kind.
    pub template: Option<(u16, EnemyType)>,
    /// A cannon's muzzle (a tile that spawns bullet bills; no game changes it).
    pub cannon: bool,
}

/// The framework's `findFirstFloor`: from the bottom of column `x`, past its floor, the first
/// row that is not floor; -1 for none.
fn first_floor(rows: &[&[u8]], x: usize) -> i32 {
    let mut skip = true;
    for y in (0..rows.len()).rev() {
        if crate::marioai::is_floor(char::from(rows[y][x])) {
            skip = false;
        } else if !skip {
            return y as i32;
        }
    }
    -1
}

impl Map {
    /// Parses a level in the framework's text format as its `MarioLevel` constructor does.
    /// Lines must all be as wide as the first (the framework would fail or misread ragged
    /// ones); an unknown character is refused with its line and column (the framework reads it
    /// as empty).
    pub fn parse(text: &str, source_name: &str) -> Result<Map, LevelError> {
        let err = |line, column, problem| LevelError::at(source_name, line, column, problem);
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        // Java's `split("\\r?\\n")`: trailing empty lines are dropped.
        let mut rows: Vec<&[u8]> = text
            .split('\n')
            .map(|l| l.strip_suffix('\r').unwrap_or(l).as_bytes())
            .collect();
        while rows.last().is_some_and(|r| r.is_empty()) {
            rows.pop();
        }
        let height = rows.len();
        if !(2..=MAX_HEIGHT).contains(&height) {
            return Err(err(
                1,
                1,
                format!("a level of {height} rows, expected 2 to {MAX_HEIGHT} (the framework's have 16)"),
            ));
        }
        let width = rows[0].len();
        if !(1..=MAX_WIDTH).contains(&width) {
            return Err(err(
                1,
                1,
                format!("the first row is {width} columns wide, expected 1 to {MAX_WIDTH}"),
            ));
        }
        for (y, row) in rows.iter().enumerate() {
            if let Some(x) = row.iter().position(|c| !c.is_ascii()) {
                return Err(err(y + 1, x + 1, "a character that is not ASCII".into()));
            }
            if row.len() != width {
                return Err(err(
                    y + 1,
                    row.len().min(width) + 1,
                    format!(
                        "row {} is {} columns wide, the first row {width}",
                        y + 1,
                        row.len()
                    ),
                ));
            }
        }
        let (w, h) = (width as i32, height as i32);
        let cell = |x: usize, y: usize| x * height + y;
        let mut tiles = vec![0u8; width * height];
        let mut template_of: Vec<Option<EnemyType>> = vec![None; width * height];
        let (mut start, mut exit) = (None, None);
        let lower = |c: u8| c.to_ascii_lowercase();
        // Column-major reading order is the framework's: row by row, left to right, so a cell's
        // left neighbour and the row above are already known.
        for y in 0..height {
            for x in 0..width {
                let c = rows[y][x];
                let mut template = None;
                let tile: u8 = match c {
                    b'-' => 0,
                    b'M' => {
                        start = Some((x as i32, y as i32));
                        0
                    }
                    b'F' => {
                        exit = Some((x as i32, y as i32));
                        0
                    }
                    b'y' => {
                        template = Some(EnemyType::Spiky);
                        0
                    }
                    b'Y' => {
                        template = Some(EnemyType::SpikyWinged);
                        0
                    }
                    b'E' | b'g' => {
                        template = Some(EnemyType::Goomba);
                        0
                    }
                    b'G' => {
                        template = Some(EnemyType::GoombaWinged);
                        0
                    }
                    b'k' => {
                        template = Some(EnemyType::GreenKoopa);
                        0
                    }
                    b'K' => {
                        template = Some(EnemyType::GreenKoopaWinged);
                        0
                    }
                    b'r' => {
                        template = Some(EnemyType::RedKoopa);
                        0
                    }
                    b'R' => {
                        template = Some(EnemyType::RedKoopaWinged);
                        0
                    }
                    b'X' => 1,
                    b'#' => 2,
                    b'%' => {
                        let mut i = 0;
                        if x > 0 && rows[y][x - 1] == b'%' {
                            i += 2;
                        }
                        if x < width - 1 && rows[y][x + 1] == b'%' {
                            i += 1;
                        }
                        43 + i
                    }
                    b'|' => 47,
                    b'*' => {
                        let mut i = 0;
                        if y > 0 && rows[y - 1][x] == b'*' {
                            i += 1;
                        }
                        if y > 1 && rows[y - 2][x] == b'*' {
                            i += 1;
                        }
                        3 + i
                    }
                    b'B' => 3,
                    b'b' => {
                        if y > 1 && rows[y - 2][x] == b'B' {
                            5
                        } else {
                            4
                        }
                    }
                    b'?' | b'@' => 8,
                    b'Q' | b'!' => 11,
                    b'1' => 48,
                    b'2' => 49,
                    b'D' => 14,
                    b'S' => 6,
                    b'C' => 7,
                    b'U' => 50,
                    b'L' => 51,
                    b'o' => 15,
                    b't' | b'T' => {
                        let single = x < width - 1
                            && lower(rows[y][x + 1]) != b't'
                            && x > 0
                            && lower(rows[y][x - 1]) != b't';
                        let mut i = 0;
                        if x > 0 && matches!(tiles[cell(x - 1, y)], 18 | 20) {
                            i += 1;
                        }
                        if y > 0 && lower(rows[y - 1][x]) == b't' {
                            i += if single { 1 } else { 2 };
                        }
                        if single {
                            52 + i
                        } else {
                            if c == b'T' && i == 0 {
                                template = Some(EnemyType::Flower);
                            }
                            18 + i
                        }
                    }
                    b'<' => 18,
                    b'>' => 19,
                    b'[' => 20,
                    b']' => 21,
                    other => {
                        return Err(err(
                            y + 1,
                            x + 1,
                            format!(
                                "unknown cell `{}` in a Mario AI level (see the format's \
                                 characters in docs/marioai-levels.md)",
                                other as char
                            ),
                        ))
                    }
                };
                tiles[cell(x, y)] = tile;
                template_of[cell(x, y)] = template;
            }
        }
        let start_tile = start.unwrap_or_else(|| (0, first_floor(&rows, 0)));
        let exit_tile = exit.unwrap_or_else(|| (w - 1, first_floor(&rows, width - 1)));
        if exit_tile.0 <= start_tile.0 {
            // The game would count it won at once, at distance 0 or less.
            return Err(err(
                exit_tile.1.max(0) as usize + 1,
                exit_tile.0 as usize + 1,
                format!(
                    "the exit `F` (column {}) is not right of the start `M` (column {}): a level \
                     is won by going right to its exit",
                    exit_tile.0 + 1,
                    start_tile.0 + 1
                ),
            ));
        }
        // The flag pole: from the exit's row up, then its top.
        let (ex, ey) = exit_tile;
        let top = 1.max(ey - 11);
        let mut y = ey;
        while y > top {
            if (0..h).contains(&y) {
                tiles[cell(ex as usize, y as usize)] = 40;
            }
            y -= 1;
        }
        if (0..h).contains(&top) {
            tiles[cell(ex as usize, top as usize)] = 39;
        }
        let mut templates = Vec::new();
        let mut template_at = vec![u16::MAX; width * height];
        for x in 0..width {
            for y in 0..height {
                if let Some(kind) = template_of[cell(x, y)] {
                    template_at[cell(x, y)] = templates.len() as u16;
                    templates.push((x as i32, y as i32, kind));
                }
            }
        }
        let mut changeable_at = vec![u16::MAX; width * height];
        let mut changeable = 0usize;
        for (i, &t) in tiles.iter().enumerate() {
            if changed_tile(t).is_some() {
                if changeable == MAX_CHANGEABLE {
                    return Err(err(
                        1,
                        1,
                        format!(
                            "more than {MAX_CHANGEABLE} blocks, bricks and coins, more than the \
                             game's state holds"
                        ),
                    ));
                }
                changeable_at[i] = changeable as u16;
                changeable += 1;
            }
        }
        let packed = tiles
            .iter()
            .zip(&changeable_at)
            .map(|(&t, &bit)| {
                u32::from(t) | u32::from(bit) << 8 | u32::from(changed_tile(t).unwrap_or(0)) << 24
            })
            .collect();
        let (mut scan_events, mut scan_start) = (Vec::new(), vec![0u32]);
        for x in 0..width {
            for y in 0..height {
                let template = match template_at[cell(x, y)] {
                    u16::MAX => None,
                    i => Some((i, templates[i as usize].2)),
                };
                let cannon = tile_features(tiles[cell(x, y)]) & feature::SPAWNER != 0;
                if template.is_some() || cannon {
                    scan_events.push(ScanEvent {
                        x: x as i32,
                        y: y as i32,
                        template,
                        cannon,
                    });
                }
            }
            scan_start.push(scan_events.len() as u32);
        }
        let name = std::path::Path::new(source_name).file_stem().map_or_else(
            || source_name.to_string(),
            |s| s.to_string_lossy().into_owned(),
        );
        Ok(Map {
            name,
            width: w,
            height: h,
            tiles,
            templates,
            packed,
            changeable_at,
            scan_events,
            scan_start,
            start_tile,
            exit_tile,
        })
    }

    /// Our level as the framework would read it: written in its text format
    /// ([`framework_text`]), then parsed.
    pub fn from_level(level: &Level) -> Result<Map, LevelError> {
        Map::parse(&framework_text(level), &level.name)
    }

    /// Reads a level file in `format` (`None`: told apart by the lab's header line): the
    /// framework's read as its parser reads it, the lab's converted to it.
    pub fn load(
        path: &std::path::Path,
        format: Option<crate::level_file::LevelFormat>,
    ) -> Result<Map, LevelError> {
        let name = path.display().to_string();
        Map::parse_as(&read_text(path, &name, MAX_LEVEL_BYTES)?, &name, format)
    }

    /// A level's text in `format` (`None`: told apart by the lab's header line).
    pub fn parse_as(
        text: &str,
        source_name: &str,
        format: Option<crate::level_file::LevelFormat>,
    ) -> Result<Map, LevelError> {
        use crate::level_file::LevelFormat;
        match format.unwrap_or_else(|| LevelFormat::detect(text)) {
            LevelFormat::Lab => Map::from_level(&Level::parse(text, source_name)?),
            LevelFormat::MarioAi => Map::parse(text, source_name),
        }
    }

    /// The distance from the player's start to the exit, in pixels (a win's distance).
    pub fn length(&self) -> f32 {
        (self.exit_tile.0 * TILE_PX - self.start_tile.0 * TILE_PX - 8) as f32
    }

    /// Columns.
    pub fn width(&self) -> i32 {
        self.width
    }

    /// Rows.
    pub fn height(&self) -> i32 {
        self.height
    }

    /// Width in pixels (`MarioLevel.width`).
    pub fn width_px(&self) -> i32 {
        self.width * TILE_PX
    }

    /// Height in pixels (`MarioLevel.height`).
    pub fn height_px(&self) -> i32 {
        self.height * TILE_PX
    }

    /// The tile id at a cell now, given the game's change bits (`MarioLevel.getBlock`).
    #[inline]
    pub(crate) fn block(&self, changed: &[u64], x: i32, y: i32) -> u8 {
        if y < 0 || y >= self.height {
            return 0;
        }
        let cell = self.packed[(x.clamp(0, self.width - 1) * self.height + y) as usize];
        let bit = (cell >> 8 & 0xffff) as usize;
        if bit != 0xffff && changed[bit / 64] >> (bit % 64) & 1 == 1 {
            (cell >> 24) as u8
        } else {
            cell as u8
        }
    }

    /// The bit of a changeable cell inside the level, with what it becomes once changed.
    #[inline]
    pub(crate) fn changeable(&self, x: i32, y: i32) -> Option<(usize, u8)> {
        if y < 0 || y >= self.height || x < 0 || x >= self.width {
            return None;
        }
        let i = (x * self.height + y) as usize;
        match self.changeable_at[i] {
            u16::MAX => None,
            bit => Some((bit as usize, changed_tile(self.tiles[i]).unwrap_or(0))),
        }
    }

    /// What the scan finds in columns `from..=to` of the level, column by column.
    #[inline]
    pub(crate) fn scan_events(&self, from: i32, to: i32) -> &[ScanEvent] {
        let (a, b) = (
            self.scan_start[from as usize],
            self.scan_start[to as usize + 1],
        );
        &self.scan_events[a as usize..b as usize]
    }

    /// The enemies' templates: tile x, tile y, kind, in column order.
    pub fn templates(&self) -> &[(i32, i32, EnemyType)] {
        &self.templates
    }
}

/// A lab level written in the framework's text format: tiles as its characters (pipes as `t`, a
/// pipe with a plant as `T`), enemies at their cells, `M` at the start and `F` on the goal
/// column's floor. Where the framework has no such thing it gets the nearest: a question block
/// or a brick with a flower gives what the framework's power-up blocks give (a mushroom to a
/// small player, a flower to a big one); a hidden block with a power-up is a hidden 1-up; a
/// question block with a 1-up is the framework's 1-up brick (`L`); the lab's flag pole is left out,
/// the framework draws its own at `F`.
pub fn framework_text(level: &Level) -> String {
    let (w, h) = (level.width(), level.height());
    let mut grid = vec![vec![b'-'; w]; h];
    for (y, row) in grid.iter_mut().enumerate() {
        for (x, cell) in row.iter_mut().enumerate() {
            *cell = match level.tile(x as i64, y as i64) {
                Tile::Empty | Tile::Pole => b'-',
                Tile::Ground => b'X',
                Tile::Hard => b'#',
                Tile::Brick => b'S',
                Tile::BrickWith(Item::Coin) => b'C',
                Tile::BrickWith(Item::Mushroom | Item::Flower) => b'U',
                Tile::BrickWith(Item::OneUp) | Tile::Question(Item::OneUp) => b'L',
                Tile::Hidden(Item::Coin) => b'2',
                Tile::Hidden(_) => b'1',
                Tile::Platform => b'%',
                Tile::Question(Item::Coin) => b'Q',
                Tile::Question(_) => b'@',
                Tile::Used => b'D',
                Tile::PipeTopLeft | Tile::PipeTopRight | Tile::PipeLeft | Tile::PipeRight => b't',
                Tile::Cannon => b'*',
                Tile::Coin => b'o',
            };
        }
    }
    for spawn in &level.enemies {
        let (x, y) = (spawn.column, spawn.row);
        if x >= w || y >= h {
            continue;
        }
        let letter = match spawn.kind {
            EnemyKind::Walker => b'g',
            EnemyKind::WingedWalker => b'G',
            EnemyKind::Shelled => b'k',
            EnemyKind::Winged => b'K',
            EnemyKind::RedShelled => b'r',
            EnemyKind::WingedRed => b'R',
            EnemyKind::Spiky => b'y',
            EnemyKind::WingedSpiky => b'Y',
            EnemyKind::Plant => {
                // Ours stands above the pipe's rim; the framework's lives in the rim's left cell.
                if y + 1 < h && grid[y + 1][x] == b't' {
                    grid[y + 1][x] = b'T';
                }
                continue;
            }
        };
        grid[y][x] = letter;
    }
    let (sx, sy) = level.start;
    if sx < w && sy < h {
        grid[sy][sx] = b'M';
    }
    if let Some(goal) = level.goal_column() {
        if let Some(floor) = level.surface(goal, 0) {
            if floor > 0 {
                grid[floor - 1][goal] = b'F';
            }
        }
    }
    let mut text = String::with_capacity((w + 1) * h);
    for row in grid {
        text.push_str(std::str::from_utf8(&row).expect("ASCII"));
        text.push('\n');
    }
    text
}

/// Java's `(int)` of a float: towards zero, saturating.
#[inline]
pub(crate) fn int(v: f32) -> i32 {
    v as i32
}
