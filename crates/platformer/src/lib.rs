//! The platformer of the Mario experiment: stages (tiles, enemies, start, time limit), their
//! plain-text format with line-and-column errors (and the Mario AI Framework's, `marioai`), the
//! procedural generator, the game itself
//! (movement, power states, enemies, blocks, items, time limit; level geometry as a parry2d
//! `Voxels` shape), the learners' observation,
//! frame drawing, and the planner expert; and the Mario AI Framework's game ported tick for tick
//! (`framework`: its world, sprites, level format, replays, observation, drawing and `Env`),
//! with `games` putting either game behind one env. It knows the `imitation` roles (it is an
//! `Env` with an `Expert`) and nothing of learners.

pub mod comp2009;
pub mod draw;
pub mod env;
pub mod features;
pub mod framework;
pub mod game;
pub mod games;
pub mod generator;
pub mod level;
pub mod level_file;
pub mod marioai;
pub mod physics;
pub mod planner;
pub mod tile;

pub use game::{Entity, EntityKind, GameState, Outcome, Power, Stage};
pub use generator::generate;
pub use level::{Level, LevelError, Spawn, TILE};
pub use physics::{Body, Buttons};
pub use tile::{EnemyKind, Item, Tile};
