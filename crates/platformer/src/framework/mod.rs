//! The Mario AI Framework's game (`amidos2006/Mario-AI-Framework`, `src/engine/`), tick for
//! tick: one [`World::tick`] is one `MarioWorld.update`, with the framework's `float`
//! arithmetic in `f32`, its order of operations and of sprites, its sizes, speeds and timers.
//! Checked against the Java game by the traces in `tests/traces/` (see its README).
//!
//! The state is one `Copy` value ([`World`]: the player, up to [`MAX_SPRITES`] sprites, the
//! changed tiles as bits) over a read-only [`Map`], so a planner can branch it cheaply.
//! What the framework draws and does not play (effects, animation frames, events) is left out.

pub mod draw;
mod env;
mod map;
mod moves;
pub mod observe;
mod play;
mod replay;
mod sprites;
mod world;

pub use env::{FrameworkEnv, FrameworkState, Maps, DEFAULT_SECONDS};
pub use map::{
    framework_text, read_text, EnemyType, Map, MAX_CHANGEABLE, MAX_LEVEL_BYTES, TILE_PX,
};
pub use play::{keys, Play, RUN_SPEED, TICKS_PER_DECISION, TICKS_PER_SECOND};
pub use replay::{
    parse_inputs, parse_trace, replay, trace_csv, TraceRow, MAX_INPUT_TICKS, TRACE_HEADER,
};
pub use sprites::{Keys, Mario, Sprite, SpriteKind};
pub use world::{Status, World, MAX_SPRITES, SCREEN_PX, TICK_MS};
