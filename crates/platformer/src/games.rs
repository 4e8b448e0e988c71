//! The lab's Mario games behind one env: the Mario AI Framework's game ([`crate::framework`]; a
//! decision is 7 ticks of 40 ms) and the lab's physics platformer on rapier2d
//! ([`crate::rapier`]; a decision is 6 steps of 1/30 s), both with the paper's 27,152
//! features, 4 buttons held for a decision, the planner as expert and the distance as metric;
//! what the lab's `mario` task and the Python environments play. A game added beside them is
//! one more variant of [`MarioEnv`] and [`MarioEpisode`] and one more arm of each match here.

use imitation::{
    Action, ActionSpace, Env, EpisodeMetric, EpisodeSpec, Expert, FeatureSpace, Features, Progress,
    Split,
};

use crate::draw::Image;
use crate::framework::{FrameworkEnv, FrameworkState};
use crate::planner::Planner;
use crate::rapier::{RapierEnv, RapierState};

/// One of the Mario games.
pub enum MarioEnv {
    /// The framework's game.
    Framework(FrameworkEnv),
    /// The Rapier game.
    Rapier(RapierEnv),
}

/// An episode of one of the Mario games.
// The framework's state stays inline, as it was when it was the one game: its episodes are
// the paper's experiment, and nothing here moves an episode often enough to box it.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum MarioEpisode {
    /// On the framework's game.
    Framework(FrameworkState),
    /// On the Rapier game (boxed: its world is a whole Rapier pipeline).
    Rapier(Box<RapierState>),
}

/// Calls `$body` with the env (and the episode) of whichever game, as `$e` (and `$s`).
macro_rules! either {
    ($env:expr, $e:ident => $body:expr) => {
        match $env {
            MarioEnv::Framework($e) => $body,
            MarioEnv::Rapier($e) => $body,
        }
    };
    ($env:expr, $state:expr, $e:ident, $s:ident => $body:expr) => {
        match ($env, $state) {
            (MarioEnv::Framework($e), MarioEpisode::Framework($s)) => $body,
            (MarioEnv::Rapier($e), MarioEpisode::Rapier($s)) => $body,
            _ => unreachable!("an episode of the other game"),
        }
    };
}

impl MarioEpisode {
    /// The screen with its HUD.
    pub fn draw(&self) -> Image {
        match self {
            MarioEpisode::Framework(s) => crate::framework::draw::draw(&s.map, &s.play.world),
            MarioEpisode::Rapier(s) => crate::rapier::draw::draw(&s.stage, &s.world),
        }
    }

    /// The distance of a win.
    pub fn stage_length(&self) -> f32 {
        match self {
            MarioEpisode::Framework(s) => s.map.length(),
            MarioEpisode::Rapier(s) => s.stage_length(),
        }
    }
}

impl Env for MarioEnv {
    type State = MarioEpisode;

    fn feature_space(&self) -> FeatureSpace {
        either!(self, e => e.feature_space())
    }

    fn action_space(&self) -> ActionSpace {
        either!(self, e => e.action_space())
    }

    fn metric_name(&self) -> &'static str {
        either!(self, e => e.metric_name())
    }

    fn higher_is_better(&self) -> bool {
        either!(self, e => e.higher_is_better())
    }

    fn decisions_per_second(&self) -> Option<f64> {
        either!(self, e => e.decisions_per_second())
    }

    fn split_size(&self, split: Split) -> Option<usize> {
        either!(self, e => e.split_size(split))
    }

    fn reset(&self, episode: &EpisodeSpec) -> MarioEpisode {
        match self {
            MarioEnv::Framework(e) => MarioEpisode::Framework(e.reset(episode)),
            MarioEnv::Rapier(e) => MarioEpisode::Rapier(Box::new(e.reset(episode))),
        }
    }

    fn observe(&self, state: &MarioEpisode, features: &mut Features) {
        either!(self, state, e, s => e.observe(s, features))
    }

    fn step(&self, state: &mut MarioEpisode, action: Action) -> Progress {
        either!(self, state, e, s => e.step(s, action))
    }

    fn metric(&self, state: &MarioEpisode) -> EpisodeMetric {
        either!(self, state, e, s => e.metric(s))
    }

    fn outcome(&self, state: &MarioEpisode) -> Option<&'static str> {
        either!(self, state, e, s => e.outcome(s))
    }
}

impl Expert<MarioEnv> for Planner {
    fn act(&self, env: &MarioEnv, state: &MarioEpisode, rng: &mut imitation::seed::Rng) -> Action {
        either!(env, state, e, s => self.act(e, s, rng))
    }
}
