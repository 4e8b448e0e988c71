//! Which generator draws a task's generated stages, and the difficulties they take. The one
//! generator now is the 2009 Mario AI competition's ([`crate::comp2009`], the paper's stages);
//! the lab's own generator went with the lab's old platformer (both removed).

use crate::level::Level;

/// Highest difficulty with its own settings; above it the settings stay as at this one.
pub const TOP_DIFFICULTY: u32 = 10;

/// Which generator draws a task's stages (named `comp2009` on a command line and in a
/// configuration file).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "settings",
    derive(clap::ValueEnum, serde::Serialize, serde::Deserialize),
    serde(rename_all = "lowercase")
)]
pub enum StageGenerator {
    /// The 2009 Mario AI competition's (the paper's stages; `platformer::comp2009`).
    #[default]
    Comp2009,
}

impl StageGenerator {
    /// The stage for `(seed, difficulty)`; the same arguments give the same stage.
    pub fn generate(self, seed: u64, difficulty: u32) -> Level {
        match self {
            StageGenerator::Comp2009 => crate::comp2009::generate(seed, difficulty),
        }
    }
}
