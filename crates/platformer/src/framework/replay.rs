//! Recorded buttons played through the game, and the trace of where the player went: the format
//! that the Java harness (`tools/marioai/MarioTrace.java`) writes for the framework's game, so
//! that the two can be compared tick by tick.

use super::{Keys, Map, Status, World};
use crate::level::LevelError;

/// The most ticks an inputs file may hold (about 15 game hours at 30 ms a tick).
pub const MAX_INPUT_TICKS: usize = 2_000_000;

/// The player after one tick: a row of a trace.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceRow {
    /// The tick, from 1 (the first inputs line).
    pub tick: u32,
    /// `Mario.x`, pixels.
    pub x: f32,
    /// `Mario.y`, pixels.
    pub y: f32,
    /// 0 small, 1 big, 2 fire.
    pub mode: u8,
    /// `Mario.onGround`.
    pub on_ground: bool,
}

/// The header of a trace file.
pub const TRACE_HEADER: &str = "tick,x,y,mode,on_ground";

/// Reads an inputs file: one line a tick, four characters `0`/`1` for left, right, jump, speed
/// (the framework's down stays up). Blank trailing lines are allowed; errors name the line and
/// column.
pub fn parse_inputs(text: &str, source_name: &str) -> Result<Vec<Keys>, LevelError> {
    let mut keys = Vec::new();
    let lines: Vec<&str> = text.lines().collect();
    let last = lines
        .iter()
        .rposition(|l| !l.trim().is_empty())
        .map_or(0, |i| i + 1);
    for (n, line) in lines[..last].iter().enumerate() {
        let err = |column, problem: String| LevelError::at(source_name, n + 1, column, problem);
        let line = line.strip_suffix('\r').unwrap_or(line);
        if keys.len() == MAX_INPUT_TICKS {
            return Err(err(0, format!("more than {MAX_INPUT_TICKS} ticks")));
        }
        let b = line.as_bytes();
        if b.len() != 4 {
            return Err(err(
                b.len().min(4) + 1,
                format!(
                    "a tick is four characters 0/1 (left, right, jump, speed), this line has {}",
                    line.chars().count()
                ),
            ));
        }
        let mut bits = [false; 4];
        for (i, (&c, bit)) in b.iter().zip(&mut bits).enumerate() {
            *bit = match c {
                b'0' => false,
                b'1' => true,
                _ => {
                    let name = ["left", "right", "jump", "speed"][i];
                    return Err(err(
                        i + 1,
                        format!("`{}` for {name}: expected 0 or 1", c as char),
                    ));
                }
            };
        }
        let [left, right, jump, speed] = bits;
        keys.push(Keys {
            left,
            right,
            down: false,
            speed,
            jump,
        });
    }
    Ok(keys)
}

/// Plays `inputs` from the start of `map` (`power` 0 small, 1 big, 2 fire; `seconds` on the
/// timer, 0 for none), a row after each tick; it stops after the tick in which the game ends
/// (a win, a death, the time running out) or when the inputs do.
pub fn replay(map: &Map, power: u8, seconds: i32, inputs: &[Keys]) -> Vec<TraceRow> {
    let mut world = World::new(map, power, seconds);
    let mut rows = Vec::with_capacity(inputs.len());
    for (i, &keys) in inputs.iter().enumerate() {
        if world.status != Status::Running {
            break;
        }
        world.tick(map, keys);
        rows.push(TraceRow {
            tick: i as u32 + 1,
            x: world.mario.x,
            y: world.mario.y,
            mode: world.mode(),
            on_ground: world.mario.on_ground,
        });
    }
    rows
}

/// A trace as CSV (positions in the shortest form that reads back to the same `f32`).
pub fn trace_csv(rows: &[TraceRow]) -> String {
    let mut text = String::with_capacity(32 * (rows.len() + 1));
    text.push_str(TRACE_HEADER);
    text.push('\n');
    for r in rows {
        use std::fmt::Write as _;
        let _ = writeln!(
            text,
            "{},{:?},{:?},{},{}",
            r.tick,
            r.x,
            r.y,
            r.mode,
            u8::from(r.on_ground)
        );
    }
    text
}

/// Reads a trace CSV (as [`trace_csv`] or the Java harness writes it); errors name the line
/// and field.
pub fn parse_trace(text: &str, source_name: &str) -> Result<Vec<TraceRow>, LevelError> {
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, header)) if header.trim() == TRACE_HEADER => {}
        _ => {
            return Err(LevelError::at(
                source_name,
                1,
                1,
                format!("the header must be `{TRACE_HEADER}`"),
            ))
        }
    }
    let mut rows = Vec::new();
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let err = |field: &str, problem: String| {
            LevelError::at(source_name, n + 1, 0, format!("field `{field}`: {problem}"))
        };
        let fields: Vec<&str> = line.trim().split(',').collect();
        if fields.len() != 5 {
            return Err(err("tick", format!("{} fields, expected 5", fields.len())));
        }
        let number = |i: usize, name: &str| {
            fields[i]
                .parse::<f32>()
                .map_err(|e| err(name, format!("`{}`: {e}", fields[i])))
        };
        let tick = fields[0]
            .parse::<u32>()
            .map_err(|e| err("tick", format!("`{}`: {e}", fields[0])))?;
        let mode = fields[3]
            .parse::<u8>()
            .ok()
            .filter(|m| *m <= 2)
            .ok_or_else(|| err("mode", format!("`{}`: expected 0, 1 or 2", fields[3])))?;
        let on_ground = match fields[4] {
            "0" => false,
            "1" => true,
            other => return Err(err("on_ground", format!("`{other}`: expected 0 or 1"))),
        };
        rows.push(TraceRow {
            tick,
            x: number(1, "x")?,
            y: number(2, "y")?,
            mode,
            on_ground,
        });
    }
    Ok(rows)
}
