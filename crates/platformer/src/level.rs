//! A stage: a grid of tiles, the enemies placed in it, the start and the time limit; and its
//! plain-text format (documented in `levels/README.md`).

use std::fmt::Write as _;
use std::path::Path;

use crate::tile::{EnemyKind, Tile};

/// Units per tile: distances are measured in these, as in the paper (a stage is ~4,250 long).
pub const TILE: f32 = 16.0;
/// The first line of every level file.
pub const HEADER: &str = "dagger-lab level 1";
/// How the first line of every file the lab writes for a game starts (levels, stages).
pub const LAB_PREFIX: &str = "dagger-lab";
/// Rows a stage may have.
pub const MIN_HEIGHT: usize = 8;
/// The tallest level, in tiles.
pub const MAX_HEIGHT: usize = 32;
/// The widest level, in tiles.
pub const MAX_WIDTH: usize = 4096;
/// The line of the grid's first row in files written by [`Level::to_text`].
pub const GRID_FIRST_LINE: usize = 5;

/// An enemy's place at the start of the stage, in tiles (row 0 is the top).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Spawn {
    /// The enemy.
    pub kind: EnemyKind,
    /// Where it starts: column, from the left.
    pub column: usize,
    /// Where it starts: row, from the top.
    pub row: usize,
}

/// A stage, read-only while it is played.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Level {
    /// Its name.
    pub name: String,
    /// Game seconds before the stage times out.
    pub time_limit: u32,
    width: usize,
    height: usize,
    /// Row-major, row 0 at the top.
    tiles: Vec<Tile>,
    /// The enemies, by column.
    pub enemies: Vec<Spawn>,
    /// The player's start cell (column, row).
    pub start: (usize, usize),
}

/// A level file that does not follow the format; `line` and `column` count from 1.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{source_name}{}: {problem}", at(*.line, *.column))]
pub struct LevelError {
    /// The file it came from.
    pub source_name: String,
    /// The line, from 1.
    pub line: usize,
    /// The column, from 1 (0: the line as a whole).
    pub column: usize,
    /// What is wrong.
    pub problem: String,
}

impl LevelError {
    /// The error at `line`, `column` of the text `source_name` names.
    pub fn at(source_name: &str, line: usize, column: usize, problem: String) -> LevelError {
        LevelError {
            source_name: source_name.to_string(),
            line,
            column,
            problem,
        }
    }
}

/// `:line:column` for errors in the text, nothing for a file that could not be read (line 0).
fn at(line: usize, column: usize) -> String {
    if line > 0 {
        format!(":{line}:{column}")
    } else {
        String::new()
    }
}

impl Level {
    /// An empty stage of `width` x `height` tiles.
    pub fn new(name: &str, width: usize, height: usize, time_limit: u32) -> Level {
        Level {
            name: name.to_string(),
            time_limit,
            width,
            height,
            tiles: vec![Tile::Empty; width * height],
            enemies: Vec::new(),
            start: (0, 0),
        }
    }

    /// Columns.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Rows.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The tile at (column, row); outside the grid: empty above and at the sides, nothing below
    /// (falling out of the bottom is a pit).
    pub fn tile(&self, column: i64, row: i64) -> Tile {
        if column < 0 || row < 0 || column >= self.width as i64 || row >= self.height as i64 {
            return Tile::Empty;
        }
        self.tiles[row as usize * self.width + column as usize]
    }

    /// Sets the tile at `column`, `row`.
    pub fn set(&mut self, column: usize, row: usize, tile: Tile) {
        if column < self.width && row < self.height {
            self.tiles[row * self.width + column] = tile;
        }
    }

    /// The leftmost column holding the flag pole: reaching it finishes the stage.
    pub fn goal_column(&self) -> Option<usize> {
        (0..self.width)
            .find(|&c| (0..self.height).any(|r| self.tile(c as i64, r as i64) == Tile::Pole))
    }

    /// The stage's length in distance units (start of the grid to the pole).
    pub fn length(&self) -> f32 {
        self.goal_column().unwrap_or(self.width) as f32 * TILE
    }

    /// The top row of the highest cell one can stand on (a solid one or a platform) in
    /// `column` at or below `from_row`, if any.
    pub fn surface(&self, column: usize, from_row: usize) -> Option<usize> {
        (from_row..self.height).find(|&r| {
            let tile = self.tile(column as i64, r as i64);
            tile.is_solid() || tile == Tile::Platform
        })
    }

    /// Reads a level file in the lab's format.
    pub fn load(path: &Path) -> Result<Level, LevelError> {
        let name = path.display().to_string();
        Level::parse(&read_text(path, &name, MAX_LEVEL_BYTES)?, &name)
    }

    /// Parses the level format; `source_name` names the text in errors.
    pub fn parse(text: &str, source_name: &str) -> Result<Level, LevelError> {
        let err = |line, column, problem| LevelError::at(source_name, line, column, problem);
        // A byte-order mark (editors on Windows write one) is not part of the header.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let lines: Vec<&str> = text.lines().map(|l| l.trim_end_matches('\r')).collect();
        match lines.first().map(|l| l.trim()) {
            Some(HEADER) => {}
            // Named by its game where it is one of the lab's other files.
            Some(other) if other.starts_with(LAB_PREFIX) => {
                let what = if other.contains("rapier stage") {
                    "a stage of the Rapier game (play it with that game)"
                } else {
                    "not this lab's level format (another version's?)"
                };
                return Err(err(
                    1,
                    1,
                    format!("header `{other}` is {what}: expected `{HEADER}`"),
                ));
            }
            _ => return Err(err(1, 1, format!("the first line must be `{HEADER}`"))),
        }
        let (mut name, mut time_limit) = (None, None);
        let mut k = 1;
        while k < lines.len() && lines[k].trim() != "---" {
            let line = lines[k].trim();
            k += 1;
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let Some((key, value)) = line.split_once('=') else {
                return Err(err(
                    k,
                    1,
                    format!("expected `key = value` or `---`, found `{line}`"),
                ));
            };
            let (key, value) = (key.trim(), value.trim());
            let value_column = lines[k - 1].find(value).map_or(1, |i| i + 1);
            let given_before = match key {
                "name" => name.is_some(),
                "time" => time_limit.is_some(),
                _ => false,
            };
            if given_before {
                return Err(err(
                    k,
                    1,
                    format!("field `{key}` is given twice (each header field once)"),
                ));
            }
            match key {
                "name" => name = Some(value.to_string()),
                "time" => match value.parse::<u32>() {
                    Ok(t) if (1..=999).contains(&t) => time_limit = Some(t),
                    _ => {
                        return Err(err(
                            k,
                            value_column,
                            format!(
                                "field `time` must be whole seconds in 1..=999, found `{value}`"
                            ),
                        ))
                    }
                },
                other => {
                    return Err(err(
                        k,
                        1,
                        format!("unknown field `{other}` (expected `name` or `time`)"),
                    ))
                }
            }
        }
        if k >= lines.len() {
            return Err(err(k, 1, "missing the `---` line before the grid".into()));
        }
        let grid_start = k + 1;
        let rows: Vec<&str> = lines[grid_start..]
            .iter()
            .copied()
            .take_while(|l| !l.trim().is_empty())
            .collect();
        if let Some(extra) = lines[grid_start + rows.len()..]
            .iter()
            .position(|l| !l.trim().is_empty())
        {
            let line = grid_start + rows.len() + extra + 1;
            return Err(err(line, 1, "text after the grid's blank line".into()));
        }
        let height = rows.len();
        if !(MIN_HEIGHT..=MAX_HEIGHT).contains(&height) {
            return Err(err(
                grid_start + 1,
                1,
                format!("the grid has {height} rows, expected {MIN_HEIGHT} to {MAX_HEIGHT}"),
            ));
        }
        let width = rows[0].chars().count();
        if !(1..=MAX_WIDTH).contains(&width) {
            return Err(err(
                grid_start + 1,
                1,
                format!("the grid is {width} columns wide, expected 1 to {MAX_WIDTH}"),
            ));
        }
        let mut level = Level::new(
            &name.unwrap_or_else(|| "unnamed".into()),
            width,
            height,
            time_limit.unwrap_or(60),
        );
        let mut start = None;
        let mut blocks = 0usize;
        for (r, row) in rows.iter().enumerate() {
            let line = grid_start + r + 1;
            let found = row.chars().count();
            if found != width {
                return Err(err(
                    line,
                    found.min(width) + 1,
                    format!(
                        "row {} is {found} columns wide, the first row {width}",
                        r + 1
                    ),
                ));
            }
            for (c, ch) in row.chars().enumerate() {
                if let Some(tile) = Tile::from_char(ch) {
                    if tile.has_state() {
                        blocks += 1;
                        if blocks > MAX_BLOCKS {
                            return Err(err(
                                line,
                                c + 1,
                                format!(
                                    "more than {} bricks, question blocks, hidden blocks and coins",
                                    MAX_BLOCKS
                                ),
                            ));
                        }
                    }
                    level.set(c, r, tile);
                } else if let Some(kind) = EnemyKind::from_char(ch) {
                    level.enemies.push(Spawn {
                        kind,
                        column: c,
                        row: r,
                    });
                } else if ch == 'S' {
                    if start.is_some() {
                        return Err(err(
                            line,
                            c + 1,
                            "a second start `S` (there must be exactly one)".into(),
                        ));
                    }
                    start = Some((c, r));
                } else {
                    return Err(err(
                        line,
                        c + 1,
                        format!("unknown cell `{ch}` (see levels/README.md for the characters)"),
                    ));
                }
            }
        }
        level.start =
            start.ok_or_else(|| err(grid_start + 1, 1, "no start `S` in the grid".into()))?;
        let Some(goal) = level.goal_column() else {
            return Err(err(
                grid_start + 1,
                1,
                "no flag pole `|` in the grid".into(),
            ));
        };
        if goal <= level.start.0 {
            let row = (0..level.height)
                .find(|&r| level.tile(goal as i64, r as i64) == Tile::Pole)
                .unwrap_or(0);
            return Err(err(
                grid_start + row + 1,
                goal + 1,
                format!(
                    "the flag pole `|` (column {}) is not right of the start `S` (column {}): \
                     a stage is won by going right to its pole",
                    goal + 1,
                    level.start.0 + 1
                ),
            ));
        }
        for s in &level.enemies {
            if s.kind == EnemyKind::Plant
                && level.tile(s.column as i64, s.row as i64 + 1) != Tile::PipeTopLeft
            {
                return Err(err(
                    grid_start + s.row + 1,
                    s.column + 1,
                    "a plant `p` must sit on the left rim `[` of a pipe".into(),
                ));
            }
        }
        Ok(level)
    }

    /// The level in its text format; [`Level::parse`] reads it back to an equal level.
    pub fn to_text(&self) -> String {
        let mut out = format!(
            "{HEADER}\nname = {}\ntime = {}\n---\n",
            self.name, self.time_limit
        );
        let mut grid: Vec<Vec<char>> = (0..self.height)
            .map(|r| {
                (0..self.width)
                    .map(|c| self.tile(c as i64, r as i64).to_char())
                    .collect()
            })
            .collect();
        for s in &self.enemies {
            grid[s.row][s.column] = s.kind.to_char();
        }
        grid[self.start.1][self.start.0] = 'S';
        for row in grid {
            let _ = writeln!(out, "{}", row.into_iter().collect::<String>());
        }
        out
    }
}

/// Most bricks, question blocks and coins a stage may hold (a game keeps their state a bit
/// each).
pub const MAX_BLOCKS: usize = 512;

/// The largest level file read (a 4,096-column level of 32 rows is about 130 KB).
pub const MAX_LEVEL_BYTES: u64 = 4 << 20;

/// The text of a regular file of at most `limit` bytes; errors name the file.
pub fn read_text(path: &std::path::Path, name: &str, limit: u64) -> Result<String, LevelError> {
    imitation::files::read_text_bounded(path, limit)
        .map_err(|problem| LevelError::at(name, 0, 0, problem))
}
