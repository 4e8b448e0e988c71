//! A stage of the Rapier game: the shared tile grid ([`Level`]: terrain, question blocks,
//! coins, the pole, the start and the enemies) and the physical objects placed on it, with its
//! plain-text format (`dagger-lab rapier stage 1`): the lab's level file with its own header,
//! then an `objects` section, one object a line. Errors name the file, line and column and say
//! what was expected; [`Stage::to_text`] writes what [`Stage::parse`] reads back equal.

use std::path::Path;

use crate::level::{read_text, Level, LevelError, MAX_LEVEL_BYTES};
use crate::tile::{EnemyKind, Item, Tile};

/// The first line of a Rapier stage file.
pub const HEADER: &str = "dagger-lab rapier stage 1";
/// The line that starts the objects section.
pub const OBJECTS: &str = "objects";
/// The most objects a stage may hold (each is one or more bodies of the world).
pub const MAX_OBJECTS: usize = 1024;
/// The longest seesaw plank and bridge, in tiles.
pub const MAX_SPAN: usize = 12;

/// Which way a ramp rises.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Rising {
    /// Its high end is on the left.
    Left,
    /// Its high end is on the right.
    Right,
}

/// A physical object of a stage; cells are (column, row), row 0 at the top, as the grid's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Object {
    /// A wooden crate filling its cell: pushed, stacked, stood on.
    Crate {
        /// Its cell's column.
        column: usize,
        /// Its cell's row.
        row: usize,
    },
    /// A plank `length` tiles long balanced on a post: its pivot is the bottom of cell
    /// (`column`, `row`) at its middle, on a revolute joint; it tips under weight.
    Seesaw {
        /// The pivot's column.
        column: usize,
        /// The pivot's row (the plank lies along this row's bottom).
        row: usize,
        /// Tiles, odd, 3 to [`MAX_SPAN`].
        length: usize,
    },
    /// `planks` one-tile planks in a row from cell (`column`, `row`) rightwards, held in the
    /// air until stood on; each falls a moment after the player first stands on it.
    Bridge {
        /// The first plank's column.
        column: usize,
        /// The planks' row.
        row: usize,
        /// Planks, 1 to [`MAX_SPAN`].
        planks: usize,
    },

    /// A spring pad at the top of cell (`column`, `row`), on a sprung prismatic joint: it
    /// gives a little under the player, and a jump from it goes about twice as high. The
    /// generator sets it in a notch of the ground, level with it.
    Spring {
        /// Its cell's column.
        column: usize,
        /// Its cell's row.
        row: usize,
    },
    /// A fixed wedge filling the cells from (`column`, `row`) (its top-left) `width` wide and
    /// `height` high, a slope for what rolls.
    Ramp {
        /// Its leftmost column.
        column: usize,
        /// Its top row.
        row: usize,
        /// Tiles wide, 1 to [`MAX_SPAN`].
        width: usize,
        /// Tiles high, 1 to [`MAX_SPAN`].
        height: usize,
        /// Which side is high.
        rising: Rising,
    },
    /// A heavy ball in cell (`column`, `row`) that rolls once the player is near: it hurts
    /// when it hits the player fast.
    Boulder {
        /// Its cell's column.
        column: usize,
        /// Its cell's row.
        row: usize,
    },
}

impl Object {
    /// The object's name in the file.
    pub fn name(&self) -> &'static str {
        match self {
            Object::Crate { .. } => "crate",
            Object::Seesaw { .. } => "seesaw",
            Object::Bridge { .. } => "bridge",
            Object::Spring { .. } => "spring",
            Object::Ramp { .. } => "ramp",
            Object::Boulder { .. } => "boulder",
        }
    }

    /// The object's line in the file.
    pub fn to_line(&self) -> String {
        match *self {
            Object::Crate { column, row } => format!("crate {column} {row}"),
            Object::Seesaw {
                column,
                row,
                length,
            } => format!("seesaw {column} {row} {length}"),
            Object::Bridge {
                column,
                row,
                planks,
            } => format!("bridge {column} {row} {planks}"),
            Object::Spring { column, row } => format!("spring {column} {row}"),
            Object::Ramp {
                column,
                row,
                width,
                height,
                rising,
            } => {
                let side = match rising {
                    Rising::Left => "left",
                    Rising::Right => "right",
                };
                format!("ramp {column} {row} {width} {height} {side}")
            }
            Object::Boulder { column, row } => format!("boulder {column} {row}"),
        }
    }

    /// The cells it fills at the start (seesaws: their plank's row; ramps: their box).
    pub fn cells(&self) -> Vec<(usize, usize)> {
        match *self {
            Object::Crate { column, row }
            | Object::Spring { column, row }
            | Object::Boulder { column, row } => vec![(column, row)],
            Object::Seesaw {
                column,
                row,
                length,
            } => {
                let half = length / 2;
                (column.saturating_sub(half)..=column + half)
                    .map(|c| (c, row))
                    .collect()
            }
            Object::Bridge {
                column,
                row,
                planks,
            } => (column..column + planks).map(|c| (c, row)).collect(),
            Object::Ramp {
                column,
                row,
                width,
                height,
                ..
            } => (row..row + height)
                .flat_map(|r| (column..column + width).map(move |c| (c, r)))
                .collect(),
        }
    }
}

/// A stage of the Rapier game, read-only while it is played.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Stage {
    /// The tiles, the start, the enemies, the name and the time limit.
    pub level: Level,
    /// The physical objects, in the file's order.
    pub objects: Vec<Object>,
}

/// Whether the Rapier game plays this tile, and if not, why.
fn unsupported_tile(tile: Tile) -> Option<&'static str> {
    match tile {
        Tile::Empty
        | Tile::Ground
        | Tile::Brick
        | Tile::Hard
        | Tile::Used
        | Tile::PipeTopLeft
        | Tile::PipeTopRight
        | Tile::PipeLeft
        | Tile::PipeRight
        | Tile::Coin
        | Tile::Pole
        | Tile::Question(Item::Coin)
        | Tile::Question(Item::Mushroom) => None,
        Tile::Question(_) => Some("a question block with a coin `?` or a mushroom `M`"),
        Tile::Cannon => Some("no cannons (a `C`)"),
        Tile::Hidden(_) | Tile::BrickWith(_) => Some("no hidden blocks or bricks with items"),
        Tile::Platform => Some("no jump-through platforms"),
    }
}

impl Stage {
    /// Reads a stage file.
    pub fn load(path: &Path) -> Result<Stage, LevelError> {
        let name = path.display().to_string();
        let text = read_text(path, &name, MAX_LEVEL_BYTES)?;
        Stage::parse(&text, &name)
    }

    /// Whether `text` starts as a Rapier stage file.
    pub fn is_stage_text(text: &str) -> bool {
        text.lines().next().map(str::trim_end) == Some(HEADER)
    }

    /// Parses a stage file's text; `source_name` names it in errors.
    pub fn parse(text: &str, source_name: &str) -> Result<Stage, LevelError> {
        let err = |line: usize, column: usize, problem: String| {
            LevelError::at(source_name, line, column, problem)
        };
        let lines: Vec<&str> = text.lines().collect();
        match lines.first().map(|l| l.trim_end()) {
            Some(HEADER) => {}
            Some(other) if other.starts_with("dagger-lab") => {
                return Err(err(
                    1,
                    1,
                    format!("header `{other}` is not a Rapier stage's: expected `{HEADER}`"),
                ))
            }
            _ => {
                return Err(err(
                    1,
                    1,
                    format!("expected the header `{HEADER}` on the first line"),
                ))
            }
        }
        let objects_at = lines.iter().position(|l| l.trim_end() == OBJECTS);
        let grid_lines = &lines[1..objects_at.unwrap_or(lines.len())];
        // The grid is the lab's level format under another header: the same line numbers.
        let mut level_text = String::from(crate::level::HEADER);
        level_text.push('\n');
        for line in grid_lines {
            level_text.push_str(line);
            level_text.push('\n');
        }
        let level = Level::parse(&level_text, source_name)?;
        let grid_start = lines
            .iter()
            .position(|l| l.trim_end() == "---")
            .map_or(2, |i| i + 2);
        for row in 0..level.height() {
            for column in 0..level.width() {
                let tile = level.tile(column as i64, row as i64);
                if let Some(why) = unsupported_tile(tile) {
                    return Err(err(
                        grid_start + row,
                        column + 1,
                        format!("cell `{}`: the Rapier game has {why}", tile.to_char()),
                    ));
                }
            }
        }
        for spawn in &level.enemies {
            if !matches!(spawn.kind, EnemyKind::Walker | EnemyKind::Shelled) {
                return Err(err(
                    grid_start + spawn.row,
                    spawn.column + 1,
                    format!(
                        "enemy `{}`: the Rapier game has walkers `g` and shelled walkers `k` only",
                        spawn.kind.to_char()
                    ),
                ));
            }
        }
        let mut objects = Vec::new();
        if let Some(at) = objects_at {
            for (offset, line) in lines[at + 1..].iter().enumerate() {
                let number = at + 2 + offset;
                let content = line.split('#').next().unwrap_or("");
                if content.trim().is_empty() {
                    continue;
                }
                if objects.len() == MAX_OBJECTS {
                    return Err(err(number, 1, format!("more than {MAX_OBJECTS} objects")));
                }
                let object = parse_object(content, number, source_name)?;
                check_object(&level, &objects, &object)
                    .map_err(|problem| err(number, 1, problem))?;
                objects.push(object);
            }
        }
        Ok(Stage { level, objects })
    }

    /// The stage as a file's text (read back equal by [`Stage::parse`]).
    pub fn to_text(&self) -> String {
        let level_text = self.level.to_text();
        let mut out = String::from(HEADER);
        out.push('\n');
        for line in level_text.lines().skip(1) {
            out.push_str(line);
            out.push('\n');
        }
        out.push('\n');
        out.push_str(OBJECTS);
        out.push('\n');
        for object in &self.objects {
            out.push_str(&object.to_line());
            out.push('\n');
        }
        out
    }

    /// Where the stage is won: the pole's leftmost column, in tiles.
    pub fn goal_x(&self) -> f32 {
        self.level.goal_column().unwrap_or(self.level.width()) as f32
    }
}

/// Reads one object line: a name and its whole numbers (a ramp ends with `left` or `right`).
fn parse_object(content: &str, line: usize, source_name: &str) -> Result<Object, LevelError> {
    // Each field with the column it starts at (from 1).
    let mut fields: Vec<(usize, &str)> = Vec::new();
    let mut start = None;
    for (i, ch) in content.char_indices() {
        match (ch.is_whitespace(), start) {
            (false, None) => start = Some(i),
            (true, Some(s)) => {
                fields.push((s + 1, &content[s..i]));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        fields.push((s + 1, &content[s..]));
    }
    let (name_column, name) = fields[0];
    let err = |column: usize, problem: String| LevelError::at(source_name, line, column, problem);
    let (wanted, shape): (&[&str], &str) = match name {
        "crate" | "spring" | "boulder" => (&["column", "row"], "NAME COLUMN ROW"),
        "seesaw" => (&["column", "row", "length"], "seesaw COLUMN ROW LENGTH"),
        "bridge" => (&["column", "row", "planks"], "bridge COLUMN ROW PLANKS"),
        "ramp" => (
            &["column", "row", "width", "height", "rising"],
            "ramp COLUMN ROW WIDTH HEIGHT left|right",
        ),
        other => {
            return Err(err(
                name_column,
                format!(
                "unknown object `{other}`: expected crate, seesaw, bridge, spring, ramp or boulder"
            ),
            ))
        }
    };
    if fields.len() != wanted.len() + 1 {
        let column = fields
            .get(wanted.len() + 1)
            .map_or(content.len() + 1, |f| f.0);
        return Err(err(
            column,
            format!(
                "`{name}` takes {} fields ({shape}), found {}",
                wanted.len(),
                fields.len() - 1
            ),
        ));
    }
    let mut numbers = Vec::new();
    for (k, &(column, text)) in fields[1..].iter().enumerate() {
        if wanted[k] == "rising" {
            continue;
        }
        let value: usize = text.parse().map_err(|_| {
            err(
                column,
                format!("{name}'s {} `{text}` is not a whole number", wanted[k]),
            )
        })?;
        numbers.push(value);
    }
    Ok(match name {
        "crate" => Object::Crate {
            column: numbers[0],
            row: numbers[1],
        },
        "spring" => Object::Spring {
            column: numbers[0],
            row: numbers[1],
        },
        "boulder" => Object::Boulder {
            column: numbers[0],
            row: numbers[1],
        },
        "seesaw" => Object::Seesaw {
            column: numbers[0],
            row: numbers[1],
            length: numbers[2],
        },
        "bridge" => Object::Bridge {
            column: numbers[0],
            row: numbers[1],
            planks: numbers[2],
        },
        _ => {
            let (column, text) = fields[5];
            let rising = match text {
                "left" => Rising::Left,
                "right" => Rising::Right,
                other => {
                    return Err(err(
                        column,
                        format!("ramp's rising side `{other}`: expected `left` or `right`"),
                    ))
                }
            };
            Object::Ramp {
                column: numbers[0],
                row: numbers[1],
                width: numbers[2],
                height: numbers[3],
                rising,
            }
        }
    })
}

/// Whether `object` fits the stage: sizes in range, inside the grid, on empty cells, not
/// over another object.
fn check_object(level: &Level, before: &[Object], object: &Object) -> Result<(), String> {
    let name = object.name();
    match *object {
        Object::Seesaw { length, .. } if !(3..=MAX_SPAN).contains(&length) || length % 2 == 0 => {
            return Err(format!(
                "seesaw length {length}: expected an odd number of tiles from 3 to {MAX_SPAN}"
            ))
        }
        Object::Seesaw { column, length, .. } if column < length / 2 => {
            return Err(format!(
                "seesaw at column {column} with length {length} reaches left of the stage"
            ))
        }
        Object::Bridge { planks, .. } if planks == 0 || planks > MAX_SPAN => {
            return Err(format!(
                "bridge of {planks} planks: expected 1 to {MAX_SPAN}"
            ))
        }
        Object::Ramp { width, height, .. }
            if width == 0 || height == 0 || width > MAX_SPAN || height > MAX_SPAN =>
        {
            return Err(format!(
                "ramp {width} by {height}: expected 1 to {MAX_SPAN} tiles each way"
            ))
        }
        _ => {}
    }
    let taken: Vec<(usize, usize)> = before.iter().flat_map(Object::cells).collect();
    for (column, row) in object.cells() {
        if column >= level.width() || row >= level.height() {
            return Err(format!(
                "{name} reaches cell ({column}, {row}), outside the {} by {} grid",
                level.width(),
                level.height()
            ));
        }
        let tile = level.tile(column as i64, row as i64);
        if tile != Tile::Empty {
            return Err(format!(
                "{name} overlaps cell ({column}, {row}), which holds `{}`: objects go on empty cells",
                tile.to_char()
            ));
        }
        if taken.contains(&(column, row)) {
            return Err(format!(
                "{name} overlaps another object at cell ({column}, {row})"
            ));
        }
        if level.start == (column, row) {
            return Err(format!(
                "{name} covers the player's start ({column}, {row})"
            ));
        }
    }
    Ok(())
}
