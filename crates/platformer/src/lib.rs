//! The platformer of the Mario experiment: stages (tiles, enemies, start, time limit), their
//! plain-text format with line-and-column errors, and the procedural generator.
//!
//! Mechanics, physics, the planner expert, features and frames come with the platformer issues
//! still open; this crate knows nothing of learners.

pub mod generator;
pub mod level;
pub mod tile;

pub use generator::generate;
pub use level::{Level, LevelError, Spawn, TILE};
pub use tile::{EnemyKind, Item, Tile};
