//! The Mario AI Framework's level format (its `levels/` corpus of about 10,000 files), read
//! into a [`Level`] as the framework's own parser (`engine/core/MarioLevel.java`) reads it: a
//! plain-text grid, one line per row, one character per 16-unit tile, no header. Its start
//! (`M`) and exit (`F`) default as the framework's do: column 0 and the last column, standing
//! on the column's first floor; the exit is a flag pole from that row up to row 1.

use crate::level::{Level, LevelError, Spawn, MAX_BLOCKS, MAX_HEIGHT, MAX_WIDTH, MIN_HEIGHT};
use crate::tile::{EnemyKind, Item, Tile};

/// Cells the framework's parser counts as floor when it looks for a start or exit row.
pub(crate) fn is_floor(c: char) -> bool {
    "X#@!BCQ<>[]?SUD%tT".contains(c)
}

/// The framework's `findFirstFloor`: from the bottom of `column`, past its floor, the first
/// cell that is not floor.
fn first_floor(rows: &[Vec<char>], column: usize) -> Option<usize> {
    let mut seen_floor = false;
    for r in (0..rows.len()).rev() {
        if is_floor(rows[r][column]) {
            seen_floor = true;
        } else if seen_floor {
            return Some(r);
        }
    }
    None
}

/// Parses a level in the Mario AI Framework's format.
pub fn parse(text: &str, source_name: &str) -> Result<Level, LevelError> {
    let err = |line, column, problem| LevelError::at(source_name, line, column, problem);
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let rows: Vec<Vec<char>> = text
        .lines()
        .map(|l| l.trim_end_matches('\r').chars().collect())
        .collect();
    // Trailing blank lines are not rows.
    let height = rows
        .iter()
        .rposition(|r| !r.is_empty())
        .map_or(0, |last| last + 1);
    let rows = &rows[..height];
    if !(MIN_HEIGHT..=MAX_HEIGHT).contains(&height) {
        return Err(err(
            1,
            1,
            format!(
                "a Mario AI level of {height} rows, expected {MIN_HEIGHT} to {MAX_HEIGHT} \
                 (the framework's are 16)"
            ),
        ));
    }
    let width = rows[0].len();
    if !(1..=MAX_WIDTH).contains(&width) {
        return Err(err(
            1,
            1,
            format!("the grid is {width} columns wide, expected 1 to {MAX_WIDTH}"),
        ));
    }
    let name = std::path::Path::new(source_name).file_stem().map_or_else(
        || source_name.to_string(),
        |s| s.to_string_lossy().into_owned(),
    );
    let mut level = Level::new(&name, width, height, 60);
    let (mut start, mut exit) = (None, None);
    let pipe = |c: usize, r: usize| {
        let left = c > 0 && rows[r][c - 1].eq_ignore_ascii_case(&'t');
        let above = r > 0 && rows[r - 1][c].eq_ignore_ascii_case(&'t');
        match (above, left) {
            (false, false) => Tile::PipeTopLeft,
            (false, true) => Tile::PipeTopRight,
            (true, false) => Tile::PipeLeft,
            (true, true) => Tile::PipeRight,
        }
    };
    for (r, row) in rows.iter().enumerate() {
        if row.len() != width {
            return Err(err(
                r + 1,
                row.len().min(width) + 1,
                format!(
                    "row {} is {} columns wide, the first row {width}",
                    r + 1,
                    row.len()
                ),
            ));
        }
        for (c, &ch) in row.iter().enumerate() {
            let enemy = |kind| Spawn {
                kind,
                column: c,
                row: r,
            };
            let tile = match ch {
                '-' | '|' => Tile::Empty,
                'X' => Tile::Ground,
                '#' => Tile::Hard,
                'S' | 'B' => Tile::Brick,
                'C' => Tile::BrickWith(Item::Coin),
                'U' => Tile::BrickWith(Item::Mushroom),
                'L' => Tile::BrickWith(Item::OneUp),
                '?' | '@' => Tile::Question(Item::Mushroom),
                'Q' | '!' => Tile::Question(Item::Coin),
                '1' => Tile::Hidden(Item::OneUp),
                '2' => Tile::Hidden(Item::Coin),
                'D' => Tile::Used,
                'o' => Tile::Coin,
                '%' => Tile::Platform,
                '*' | 'b' => Tile::Cannon,
                't' => pipe(c, r),
                'T' => {
                    let tile = pipe(c, r);
                    // The flower lives in the pipe's top-left cell; the lab's sits above the rim.
                    if tile == Tile::PipeTopLeft && r > 0 {
                        level.enemies.push(Spawn {
                            kind: EnemyKind::Plant,
                            column: c,
                            row: r - 1,
                        });
                    }
                    tile
                }
                '<' => Tile::PipeTopLeft,
                '>' => Tile::PipeTopRight,
                '[' => Tile::PipeLeft,
                ']' => Tile::PipeRight,
                'M' => {
                    start = Some((c, r));
                    Tile::Empty
                }
                'F' => {
                    exit = Some((c, r));
                    Tile::Empty
                }
                'g' | 'E' => {
                    level.enemies.push(enemy(EnemyKind::Walker));
                    Tile::Empty
                }
                'G' => {
                    level.enemies.push(enemy(EnemyKind::WingedWalker));
                    Tile::Empty
                }
                'k' => {
                    level.enemies.push(enemy(EnemyKind::Shelled));
                    Tile::Empty
                }
                'K' => {
                    level.enemies.push(enemy(EnemyKind::Winged));
                    Tile::Empty
                }
                'r' => {
                    level.enemies.push(enemy(EnemyKind::RedShelled));
                    Tile::Empty
                }
                'R' => {
                    level.enemies.push(enemy(EnemyKind::WingedRed));
                    Tile::Empty
                }
                'y' => {
                    level.enemies.push(enemy(EnemyKind::Spiky));
                    Tile::Empty
                }
                'Y' => {
                    level.enemies.push(enemy(EnemyKind::WingedSpiky));
                    Tile::Empty
                }
                other => {
                    return Err(err(
                        r + 1,
                        c + 1,
                        format!(
                            "unknown cell `{other}` in a Mario AI level (see the format's \
                             characters in docs/marioai-levels.md)"
                        ),
                    ))
                }
            };
            level.set(c, r, tile);
        }
    }
    let floor = |column: usize, what: &str, letter: char| {
        first_floor(rows, column).ok_or_else(|| {
            err(
                1,
                column + 1,
                format!(
                    "no {what} `{letter}`, and column {} has no floor to put it on",
                    column + 1
                ),
            )
        })
    };
    // Without an `M`, the framework drops the player in column 0 from its first floor (or,
    // with none, from the top, onto whatever is below its 16-unit-wide box): here, the first
    // column that has a floor.
    level.start = match start {
        Some(cell) => cell,
        None => match (0..width).find_map(|c| first_floor(rows, c).map(|r| (c, r))) {
            Some(cell) => cell,
            None => return Err(floor(0, "start", 'M').unwrap_err()),
        },
    };
    let (exit_column, exit_row) = match exit {
        Some(cell) => cell,
        None => (width - 1, floor(width - 1, "exit", 'F')?),
    };
    if exit_column <= level.start.0 {
        return Err(err(
            exit_row + 1,
            exit_column + 1,
            format!(
                "the exit `F` (column {}) is not right of the start `M` (column {}): a level is \
                 won by going right to its exit",
                exit_column + 1,
                level.start.0 + 1
            ),
        ));
    }
    // The framework's flag: a pole from the exit's row up to row 1.
    for r in 1..=exit_row.max(1) {
        level.set(exit_column, r, Tile::Pole);
    }
    let blocks = (0..height)
        .flat_map(|r| (0..width).map(move |c| (c, r)))
        .filter(|&(c, r)| level.tile(c as i64, r as i64).has_state())
        .count();
    if blocks > MAX_BLOCKS {
        return Err(err(
            1,
            1,
            format!(
                "{blocks} bricks, question blocks, hidden blocks and coins, more than the \
                 game's {}",
                MAX_BLOCKS
            ),
        ));
    }
    Ok(level)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small level in the framework's format: 8 rows.
    const SMALL: &str = "\
--------------
--------------
--------------
------?Q-2----
--------------
---%%%----Tt--
-g-|||-ry-tt-F
XXXXXXXXX-XXXX
";

    #[test]
    fn the_framework_s_cells_become_ours() {
        let level = parse(SMALL, "small.txt").unwrap();
        assert_eq!(level.name, "small");
        assert_eq!(level.tile(6, 3), Tile::Question(Item::Mushroom));
        assert_eq!(level.tile(7, 3), Tile::Question(Item::Coin));
        assert_eq!(level.tile(9, 3), Tile::Hidden(Item::Coin));
        assert_eq!(level.tile(3, 5), Tile::Platform);
        assert_eq!(
            level.tile(3, 6),
            Tile::Empty,
            "a platform's background is passable"
        );
        assert_eq!(level.tile(10, 5), Tile::PipeTopLeft);
        assert_eq!(level.tile(11, 5), Tile::PipeTopRight);
        assert_eq!(level.tile(10, 6), Tile::PipeLeft);
        assert_eq!(level.tile(11, 6), Tile::PipeRight);
        let kinds: Vec<(EnemyKind, usize, usize)> = level
            .enemies
            .iter()
            .map(|s| (s.kind, s.column, s.row))
            .collect();
        assert!(kinds.contains(&(EnemyKind::Walker, 1, 6)));
        assert!(kinds.contains(&(EnemyKind::RedShelled, 7, 6)));
        assert!(kinds.contains(&(EnemyKind::Spiky, 8, 6)));
        assert!(kinds.contains(&(EnemyKind::Plant, 10, 4)), "{kinds:?}");
        // No `M`: column 0, on its floor; the flag `F` is a pole from its row up to row 1.
        assert_eq!(level.start, (0, 6));
        assert_eq!(level.goal_column(), Some(13));
        assert!((1..=6).all(|r| level.tile(13, r) == Tile::Pole));
        // Our format writes it and reads it back unchanged.
        assert_eq!(Level::parse(&level.to_text(), "again").unwrap(), level);
    }

    #[test]
    fn a_malformed_level_names_its_line_and_column() {
        let bad = SMALL.replace("-g-|||", "-g-|z|");
        let e = parse(&bad, "bad.txt").unwrap_err();
        assert_eq!((e.line, e.column), (7, 5), "{e}");
        assert!(
            e.to_string().starts_with("bad.txt:7:5: unknown cell `z`"),
            "{e}"
        );
        let short = SMALL.replacen("--------------\n", "----\n", 1);
        let e = parse(&short, "short.txt").unwrap_err();
        assert_eq!(e.line, 2, "{e}");
        let e = parse("XXXX\nXXXX\n", "tiny.txt").unwrap_err();
        assert!(e.to_string().contains("2 rows"), "{e}");
        let floating = SMALL
            .replace("XXXXXXXXX-XXXX", "--------------")
            .replace("%%%", "---")
            .replace("?Q", "--")
            .replace("Tt", "--")
            .replace("tt", "--");
        let e = parse(&floating, "floating.txt").unwrap_err();
        assert!(e.to_string().contains("no start `M`"), "{e}");
    }
}
