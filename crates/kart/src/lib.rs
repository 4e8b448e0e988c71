//! The kart racer of the paper's Super Tux Kart experiment, rebuilt: tracks floating in space
//! (their text format and the sampled centre line), the kart's fixed-speed dynamics with falls
//! and respawns, lap counting, the pure-pursuit expert, and CIELAB colour for features.
//!
//! It renders the chase view offscreen with wgpu and turns it into the paper's features. It knows
//! nothing of learners.

pub mod cielab;
pub mod env;
pub mod render;
pub mod sim;
pub mod track;

pub use cielab::{srgb8_to_lab, srgb_to_lab};
pub use env::{Demonstrator, KartEnv, KartState};
pub use render::{Camera, RenderError, Renderer};
pub use sim::{drive, Dynamics, HumanLike, Kart, PurePursuit};
pub use track::{ControlPoint, Track, TrackError};
