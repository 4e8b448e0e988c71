//! The lab's own platformer, powered by rapier2d: Mario-like (run, jump higher the longer jump
//! is held, stomp walkers, kick shells, question blocks, coins, gaps, pipes, a goal and a time
//! limit) with bodies a tile game cannot have: crates that are pushed and stacked, seesaws on
//! revolute joints, bridges whose planks fall once stood on, spring pads on sprung prismatic
//! joints and boulders that roll down ramps. Every moving thing is a Rapier body in one
//! deterministic pipeline ([`world`]); stages come from [`generate`] or a text file
//! ([`stage`]); the learners see the paper's 27,152 features ([`observe`]); [`mod@env`] makes it
//! an `imitation::Env` with the planner as its expert; [`draw`] draws its frames.

pub mod draw;
pub mod env;
pub mod generate;
pub mod observe;
pub mod stage;
pub mod world;

pub use env::{RapierEnv, RapierStages, RapierState};
pub use stage::{Object, Rising, Stage};
pub use world::{Outcome, Physics, Power, World, DT, STEPS_PER_DECISION, STEPS_PER_SECOND};
