//! The learners' observation of the Rapier game, in the paper's 27,152-feature layout of
//! [`crate::features`]: the 22x22 grid of cells around the player over the last 4 decisions,
//! the last 6 actions, the player's state. The game has no cannons, winged enemies, plants,
//! bullets or power-up items, so those six cell kinds carry its physical objects instead:
//!
//! | cell feature | in the Rapier game |
//! |---|---|
//! | terrain, pipe, brick, question, coin | the stage's tiles as now (a hit question block is terrain, a taken coin empty); a ramp's cells whose centre it covers are terrain |
//! | walker, shelled, shell | the enemies (a resting or sliding shell is a shell) |
//! | cannon | a crate |
//! | winged | a plank of a seesaw or a bridge, every half tile along it |
//! | plant | a boulder |
//! | bullet | a spring pad |
//! | mushroom | any of these moving faster than 1 tile a second (a sliding shell, a rolling boulder, a pushed crate, a falling plank) |
//! | flower | a bridge plank stood on, about to fall |
//!
//! A body marks the cell of its centre's offset from the player's centre, rounded to whole
//! cells, as the framework's sprites do. The state's last feature (the framework's
//! "fireball ready") is "on a spring pad" here.

use rapier2d::prelude::*;

use super::stage::{Object, Rising, Stage};
use super::world::{EnemyState, PlankKind, Power, World};
use crate::features::{bin, write_history, write_state, CellFeature, Grid, History, GRID};
use crate::tile::Tile;

/// The fastest the player falls, for the vertical speed's bins, tiles a second.
pub const MAX_FALL_SPEED: f32 = 25.0;

fn tile_feature(tile: Tile) -> Option<CellFeature> {
    match tile {
        Tile::Ground | Tile::Hard | Tile::Used => Some(CellFeature::Terrain),
        Tile::PipeTopLeft | Tile::PipeTopRight | Tile::PipeLeft | Tile::PipeRight => {
            Some(CellFeature::Pipe)
        }
        Tile::Brick => Some(CellFeature::Brick),
        Tile::Question(_) => Some(CellFeature::Question),
        Tile::Coin => Some(CellFeature::Coin),
        _ => None,
    }
}

/// Whether a ramp covers the centre of cell (`c`, `r`).
fn ramp_covers(object: &Object, c: usize, r: usize) -> bool {
    let Object::Ramp {
        column,
        row,
        width,
        height,
        rising,
    } = *object
    else {
        return false;
    };
    if !(column..column + width).contains(&c) || !(row..row + height).contains(&r) {
        return false;
    }
    // Height of the slope above the ramp's bottom at the cell's centre, against the centre's.
    let across = (c - column) as f32 + 0.5;
    let up_from_bottom = (row + height - r) as f32 - 0.5;
    let along = match rising {
        Rising::Right => across / width as f32,
        Rising::Left => 1.0 - across / width as f32,
    };
    up_from_bottom <= along * height as f32
}

/// The grid around the player.
pub fn grid(stage: &Stage, world: &World) -> Grid {
    let mut out = [0u16; GRID * GRID];
    let level = &stage.level;
    let height = world.height;
    let (x, y) = world.player_xy();
    let (px, py) = (x, height - y);
    let half = (GRID / 2) as i64;
    let (pc, pr) = (px.floor() as i64, py.floor() as i64);
    let ramps: Vec<&Object> = stage
        .objects
        .iter()
        .filter(|o| matches!(o, Object::Ramp { .. }))
        .collect();
    let (w, h) = (level.width() as i64, level.height() as i64);
    for gr in 0..GRID {
        for gc in 0..GRID {
            let (c, r) = (pc - half + gc as i64, pr - half + gr as i64);
            if c < 0 || c >= w || r < 0 || r >= h {
                continue;
            }
            let cell = &mut out[gr * GRID + gc];
            if let Some(f) = tile_feature(level.tile(c, r)) {
                *cell |= 1 << f as u8;
            }
            let (cu, ru) = (c as usize, r as usize);
            if ramps.iter().any(|o| ramp_covers(o, cu, ru)) {
                *cell |= 1 << CellFeature::Terrain as u8;
            }
        }
    }
    let bit = |f: CellFeature| 1u16 << f as u8;
    // The grid cell of a point, if inside the grid.
    let cell_of = |bx: f32, by: f32| {
        let c = ((bx - px) + 0.5).floor() as i64 + half;
        let r = (((height - by) - py) + 0.5).floor() as i64 + half;
        ((0..GRID as i64).contains(&c) && (0..GRID as i64).contains(&r))
            .then(|| r as usize * GRID + c as usize)
    };
    // The grid cell of a stage cell, as the tiles were laid above.
    let tile_cell = |c: i64, r: i64| {
        let (gc, gr) = (c - pc + half, r - pr + half);
        ((0..GRID as i64).contains(&gc) && (0..GRID as i64).contains(&gr))
            .then(|| gr as usize * GRID + gc as usize)
    };
    // What changed on the stage's own cells: hit blocks are terrain, taken coins empty.
    for &((c, r), _, _, used) in &world.questions {
        if let Some(i) = used.then(|| tile_cell(c as i64, r as i64)).flatten() {
            out[i] = (out[i] & !bit(CellFeature::Question)) | bit(CellFeature::Terrain);
        }
    }
    for (handle, taken) in &world.coins {
        let t = world.colliders[*handle].translation();
        let (c, r) = (t.x.floor() as i64, (height - t.y).floor() as i64);
        if let Some(i) = taken.then(|| tile_cell(c, r)).flatten() {
            out[i] &= !bit(CellFeature::Coin);
        }
    }
    let mut mark = |bx: f32, by: f32, features: u16| {
        if let Some(i) = cell_of(bx, by) {
            out[i] |= features;
        }
    };
    let moving = |body: &RigidBody| {
        if body.linvel().length() > 1.0 {
            bit(CellFeature::Mushroom)
        } else {
            0
        }
    };
    for enemy in &world.enemies {
        let body = &world.bodies[enemy.body];
        let f = match enemy.state {
            EnemyState::Walker(_) => bit(CellFeature::Walker),
            EnemyState::Shelled(_) => bit(CellFeature::Shelled),
            EnemyState::Shell => bit(CellFeature::Shell),
            EnemyState::Sliding(_) => bit(CellFeature::Shell) | bit(CellFeature::Mushroom),
            EnemyState::Gone => continue,
        };
        let t = body.translation();
        mark(t.x, t.y, f);
    }
    for thing in &world.crates {
        let body = &world.bodies[thing.body];
        if body.is_enabled() || !thing.awake {
            let t = body.translation();
            mark(t.x, t.y, bit(CellFeature::Cannon) | moving(body));
        }
    }
    for thing in &world.boulders {
        let body = &world.bodies[thing.body];
        if body.is_enabled() || !thing.awake {
            let t = body.translation();
            mark(t.x, t.y, bit(CellFeature::Plant) | moving(body));
        }
    }
    for thing in &world.springs {
        let t = world.bodies[thing.body].translation();
        mark(t.x, t.y, bit(CellFeature::Bullet));
    }
    for plank in &world.planks {
        let body = &world.bodies[plank.body];
        if !body.is_enabled() {
            continue;
        }
        let mut f = bit(CellFeature::Winged) | moving(body);
        if let PlankKind::Bridge {
            falling_in: Some(_),
        } = plank.kind
        {
            f |= bit(CellFeature::Flower);
        }
        let t = body.translation();
        let (cos, sin) = (body.rotation().cos(), body.rotation().sin());
        let samples = (plank.half_length * 2.0).ceil() as i32;
        for k in 0..=samples {
            let along = -plank.half_length + 2.0 * plank.half_length * k as f32 / samples as f32;
            mark(t.x + along * cos, t.y + along * sin, f);
        }
    }
    out
}

/// A history starting with the grid of `world`.
pub fn start(stage: &Stage, world: &World) -> History {
    History::starting_with(grid(stage, world))
}

/// Writes the indices of the set features, ascending, into `out` (cleared first).
pub fn write(history: &History, world: &World, out: &mut Vec<u32>) {
    write_history(history, out);
    let (vx, vy) = world.player_velocity();
    write_state(
        [
            (0, world.power == Power::Small),
            (1, world.power == Power::Big),
            (2, false),
            (3, world.on_ground),
            (4, world.on_ground && !world.jump_was_held),
            (5, world.jump_hold > 0),
            (6 + bin(vx, super::world::tuning::RUN_SPEED), true),
            (14 + bin(vy, MAX_FALL_SPEED), true),
            (22, world.invulnerable > 0),
            (23, world.on_spring),
        ],
        out,
    );
}
