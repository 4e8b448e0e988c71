//! The lab's Mario games and what they share. The games sit side by side, neither importing
//! the other: `framework/`, the Mario AI Framework's game ported tick for tick (its world,
//! sprites, level format, replays, observation, drawing and `Env`; the paper's game), and
//! `rapier/`, the lab's physics platformer on rapier2d (its world, generator, stage files,
//! observation, drawing and `Env`; it replaces the lab's old platformer, which is removed).
//!
//! Beside them, the shared modules every game uses: the buttons ([`action`]), what an episode's
//! env shares ([`episode`]: its endings, the stuck rule, the pick of a split's level files),
//! the stages' grid and its formats ([`level`], [`tile`], [`level_file`]; the Mario AI
//! Framework's files in [`marioai`]), the 2009 competition's generator ([`comp2009`], chosen
//! through [`generator`]), the learners' 27,152-feature layout ([`features`]), the image and
//! palette frames are drawn with ([`draw`]), the planner expert over any game that is
//! [`planner::Plannable`] ([`planner`]), and [`games`], which puts the games behind one env.
//! The crate knows the `imitation` roles (an `Env` with an `Expert`) and nothing of learners.

pub mod action;
pub mod comp2009;
pub mod draw;
pub mod episode;
pub mod features;
pub mod framework;
pub mod games;
pub mod generator;
pub mod level;
pub mod level_file;
pub mod marioai;
pub mod planner;
pub mod rapier;
pub mod tile;

pub use action::Buttons;
pub use level::{Level, LevelError, Spawn, TILE};
pub use tile::{EnemyKind, Item, Tile};
