//! What the game's tests share: a flat test stage, button sets, stepping helpers.
#![allow(dead_code)]

use platformer::game::{Entity, EntityKind, Stage};
use platformer::{Buttons, GameState, Level, Tile, TILE};

pub const IDLE: Buttons = Buttons {
    left: false,
    right: false,
    jump: false,
    speed: false,
};
pub const RIGHT: Buttons = Buttons {
    left: false,
    right: true,
    jump: false,
    speed: false,
};

/// A flat stage 40 columns wide (ground from row 12), the start at column 2 and the pole at 38;
/// `edit` changes it before it is indexed.
pub fn stage(edit: impl FnOnce(&mut Level)) -> Stage {
    let mut level = Level::new("test", 40, 15, 60);
    for c in 0..40 {
        for r in 12..15 {
            level.set(c, r, Tile::Ground);
        }
    }
    for r in 3..12 {
        level.set(38, r, Tile::Pole);
    }
    level.start = (2, 11);
    edit(&mut level);
    Stage::new(level).expect("test stage")
}

/// Steps until the player stands on the ground.
pub fn settled(stage: &Stage) -> GameState {
    let mut state = stage.start();
    for _ in 0..20 {
        state.step(stage, IDLE);
    }
    assert!(state.player.on_ground);
    state
}

pub fn entity(kind: EntityKind, x: f32, y: f32, w: f32, h: f32, vx: f32) -> Entity {
    Entity {
        kind,
        x,
        y,
        width: w,
        height: h,
        vx,
        vy: 0.0,
        timer: 0,
        on_ground: false,
    }
}

/// A walker on the test stage's ground, its left side at `x`, moving at `vx`.
pub fn walker(x: f32, vx: f32) -> Entity {
    entity(EntityKind::Walker, x, 12.0 * TILE - 14.0, 14.0, 14.0, vx)
}

pub fn count(state: &GameState, kind: EntityKind) -> usize {
    state.entities.iter().filter(|e| e.kind == kind).count()
}

pub fn run(stage: &Stage, state: &mut GameState, buttons: Buttons, steps: u32) {
    for _ in 0..steps {
        state.step(stage, buttons);
    }
}
