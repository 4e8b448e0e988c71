//! The platformer of the Mario experiment: stages (tiles, enemies, start, time limit), their
//! plain-text format with line-and-column errors, the procedural generator, and the player's
//! movement over the tiles.
//!
//! Enemies, power states, the planner expert, features and frames come with the platformer
//! issues still open; this crate knows nothing of learners.

pub mod generator;
pub mod level;
pub mod physics;
pub mod tile;

pub use generator::generate;
pub use level::{Level, LevelError, Spawn, TILE};
pub use physics::{Body, Buttons};
pub use tile::{EnemyKind, Item, Tile};
