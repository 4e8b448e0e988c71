//! The learners' observation of the framework's game, in the paper's 27,152-feature layout of
//! [`crate::features`]: the 22x22 grid of cells around the player (14 kinds a cell) over the
//! last 4 decisions, the last 6 actions, the player's state. Terrain cells are the level's
//! tiles now (a used block is terrain, a broken brick empty, a hidden block nothing until hit);
//! a sprite marks the cell of its centre's offset from the player's centre, rounded to whole
//! cells.

use super::map::TILE_PX;
use super::{EnemyType, Map, SpriteKind, World, RUN_SPEED};
use crate::features::{bin, write_history, write_state, CellFeature, Grid, History, GRID};

/// The fastest fall, pixels a tick: `ya = ya * 0.85 + 3` settles at 3 / 0.15.
pub const MAX_FALL_SPEED: f32 = 3.0 / 0.15;

/// The cell kind of a framework tile id, if any.
fn tile_feature(tile: u8) -> Option<CellFeature> {
    match tile {
        1 | 2 | 14 | 43..=46 => Some(CellFeature::Terrain),
        18..=21 | 52..=55 => Some(CellFeature::Pipe),
        3..=5 => Some(CellFeature::Cannon),
        6 | 7 | 50 | 51 => Some(CellFeature::Brick),
        8 | 11 => Some(CellFeature::Question),
        15 => Some(CellFeature::Coin),
        _ => None,
    }
}

/// The cell kinds of a sprite: the framework's kinds as combinations of the paper's 14 (a spiky
/// walks and, like a plant, cannot be stomped; a winged goomba is a winged walker).
fn sprite_features(kind: SpriteKind) -> u16 {
    use CellFeature as F;
    let bit = |f: CellFeature| 1u16 << f as u8;
    match kind {
        SpriteKind::Enemy(enemy) => match enemy {
            EnemyType::Goomba => bit(F::Walker),
            EnemyType::GoombaWinged => bit(F::Walker) | bit(F::Winged),
            EnemyType::RedKoopa | EnemyType::GreenKoopa => bit(F::Shelled),
            EnemyType::RedKoopaWinged | EnemyType::GreenKoopaWinged => bit(F::Winged),
            EnemyType::Spiky => bit(F::Walker) | bit(F::Plant),
            EnemyType::SpikyWinged => bit(F::Winged) | bit(F::Plant),
            EnemyType::Flower => bit(F::Plant),
        },
        SpriteKind::Shell { .. } => bit(F::Shell),
        SpriteKind::BulletBill => bit(F::Bullet),
        SpriteKind::Mushroom | SpriteKind::LifeMushroom => bit(F::Mushroom),
        SpriteKind::FireFlower => bit(F::Flower),
        SpriteKind::Fireball => 0,
    }
}

/// The grid around the player in `world`.
pub fn grid(map: &Map, world: &World) -> Grid {
    let mut out = [0u16; GRID * GRID];
    let m = &world.mario;
    let tile = TILE_PX as f32;
    let (px, py) = (m.x, m.y - (m.height / 2) as f32);
    let half = (GRID / 2) as i32;
    let (pc, pr) = ((px / tile).floor() as i32, (py / tile).floor() as i32);
    for gr in 0..GRID {
        for gc in 0..GRID {
            let (c, r) = (pc - half + gc as i32, pr - half + gr as i32);
            if c < 0 || c >= map.width() {
                continue;
            }
            if let Some(f) = tile_feature(world.block(map, c, r)) {
                out[gr * GRID + gc] |= 1 << f as u8;
            }
        }
    }
    for s in world.sprites() {
        let features = sprite_features(s.kind);
        if features == 0 {
            continue;
        }
        let (sx, sy) = (s.x, s.y - (s.height / 2) as f32);
        let c = ((sx - px) / tile + 0.5).floor() as i32 + half;
        let r = ((sy - py) / tile + 0.5).floor() as i32 + half;
        if (0..GRID as i32).contains(&c) && (0..GRID as i32).contains(&r) {
            out[r as usize * GRID + c as usize] |= features;
        }
    }
    out
}

/// Writes the indices of the set features, ascending, into `out` (cleared first).
pub fn write(history: &History, world: &World, out: &mut Vec<u32>) {
    write_history(history, out);
    let m = &world.mario;
    let fireballs = world
        .sprites()
        .iter()
        .filter(|s| s.kind == SpriteKind::Fireball)
        .count();
    let mode = world.mode();
    write_state(
        [
            (0, mode == 0),
            (1, mode == 1),
            (2, mode == 2),
            (3, m.on_ground),
            // Jump works next tick from the ground with jump let go.
            (4, m.on_ground && !m.keys.jump),
            (5, m.jump_time > 0),
            (6 + bin(m.xa, RUN_SPEED), true),
            (14 + bin(m.ya, MAX_FALL_SPEED), true),
            (22, m.invulnerable > 0),
            (23, m.is_fire && !m.keys.speed && fireballs < 2),
        ],
        out,
    );
}
