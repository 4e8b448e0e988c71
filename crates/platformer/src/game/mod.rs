//! The whole game: the player with its power state, enemies, items, fireballs, cannon bullets,
//! bricks and question blocks, the time limit and the stage end.
//!
//! A [`Stage`] is the read-only part (the level and indexes into it), shared by every episode
//! and every branch of a planner's search. A [`GameState`] is everything that changes, a `Copy`
//! value of about a kilobyte: snapshotting it is a memcpy, and stepping a copy gives exactly what
//! the game would have done. Enemies enter the state when they come within a screen of the
//! player and leave it when they fall behind, so the state stays small on any stage.
//!
//! Collisions with the level's geometry are parry2d queries on one `Voxels` shape holding every
//! solid cell (no box per tile, so nothing snags on seams); the few cells that change in play
//! (broken bricks) are bits in the state that the query's answers are filtered by.
//!
//! By concern: the things that move (`entity.rs`), the stage and its terrain (`stage.rs`),
//! the state and its stepping (`state.rs`).

mod entity;
mod stage;
mod state;

pub use entity::{Entity, EntityKind};
pub use stage::Stage;
pub use state::GameState;

use crate::level::TILE;

/// Game steps one decision holds its buttons: the game is played at 5 decisions a second
/// (60 steps/s), as the paper's agents were.
pub const STEPS_PER_DECISION: u32 = 12;

/// Most moving things (enemies, items, fireballs, bullets) alive at once.
pub const MAX_ENTITIES: usize = 24;
pub use crate::level::MAX_BLOCKS;
/// How far ahead of the player enemies wake up, and behind it they are dropped (a screen).
const WAKE_DISTANCE: f32 = 17.0 * TILE;
const DROP_DISTANCE: f32 = 12.0 * TILE;
/// Steps of invulnerability after being hit.
const INVULNERABLE_STEPS: u16 = 120;
const WALKER_SPEED: f32 = 0.5;
const SHELL_SPEED: f32 = 3.5;
const ITEM_SPEED: f32 = 1.0;
const FIREBALL_SPEED: f32 = 4.0;
const BULLET_SPEED: f32 = 1.5;
const STOMP_BOUNCE: f32 = 3.5;
/// A cannon fires every this many steps while the player is near but not next to it.
const CANNON_PERIOD: u32 = 150;
/// A plant's cycle: hidden, rising, out, sinking (steps).
const PLANT_CYCLE: [u16; 4] = [70, 24, 60, 24];
const PLANT_HEIGHT: f32 = 24.0;

/// The player's power state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Power {
    /// Small: one hit kills.
    Small,
    /// Big: a hit makes it small.
    Big,
    /// Fire: throws fireballs; a hit makes it big.
    Fire,
}

impl Power {
    /// Every power state, weakest first.
    pub const ALL: [Power; 3] = [Power::Small, Power::Big, Power::Fire];

    /// Its name: small, big or fire.
    pub fn name(self) -> &'static str {
        match self {
            Power::Small => "small",
            Power::Big => "big",
            Power::Fire => "fire",
        }
    }
}

/// How an episode ended, if it has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Outcome {
    /// The game goes on.
    Playing,
    /// The player reached the goal.
    Win,
    /// The player died.
    Death,
    /// Time ran out.
    Timeout,
}

impl Outcome {
    /// The outcome in a word (`win`).
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Playing => "playing",
            Outcome::Win => "win",
            Outcome::Death => "death",
            Outcome::Timeout => "timeout",
        }
    }
}

/// How a game can end, as the outcome tables name it: won; timed out while still getting
/// farther, or stuck (no progress for [`STUCK_SECONDS`] before time ran out); fell in a pit;
/// killed by a kind of enemy or projectile.
pub const ENDINGS: [&str; 11] = [
    "win", "timeout", "stuck", "pit", "walker", "shelled", "winged", "shell", "plant", "bullet",
    "spiky",
];
/// Game seconds without progress after which a time-out counts as stuck.
pub const STUCK_SECONDS: u32 = 3;
