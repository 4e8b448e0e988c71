//! The kart racer of the paper's Super Tux Kart experiment, rebuilt: tracks floating in space
//! (their text format and the sampled centre line), the kart's fixed-speed dynamics with falls
//! and respawns, lap counting, the pure-pursuit expert, and CIELAB colour for features.
//!
//! The offscreen wgpu renderer and the image features come with the kart issue still open; this
//! crate knows nothing of learners.

pub mod lab;
pub mod sim;
pub mod track;

pub use lab::{srgb8_to_lab, srgb_to_lab};
pub use sim::{drive, Dynamics, Kart, PurePursuit};
pub use track::{ControlPoint, Track, TrackError};
