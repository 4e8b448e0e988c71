//! The lab's Mario games behind one env: for now the Mario AI Framework's game
//! ([`crate::framework`]), with the paper's 27,152 features, 4 buttons held for a decision (7
//! ticks of 30 ms, 4.76 a second), the planner as expert and the distance as metric; what the
//! lab's `mario` task and the Python environments play. A game added beside it (the rapier
//! platformer) is one more variant of [`MarioEnv`] and [`MarioEpisode`] and one more arm of
//! each match here.

use imitation::{
    Action, ActionSpace, Env, EpisodeMetric, EpisodeSpec, Expert, FeatureSpace, Features, Progress,
    Split,
};

use crate::draw::Image;
use crate::framework::{FrameworkEnv, FrameworkState};
use crate::planner::Planner;

/// One of the Mario games.
pub enum MarioEnv {
    /// The framework's game.
    Framework(FrameworkEnv),
}

/// An episode of one of the Mario games.
#[derive(Clone, Debug)]
pub enum MarioEpisode {
    /// On the framework's game.
    Framework(FrameworkState),
}

/// Calls `$body` with the env (and the episode) of whichever game, as `$e` (and `$s`).
macro_rules! either {
    ($env:expr, $e:ident => $body:expr) => {
        match $env {
            MarioEnv::Framework($e) => $body,
        }
    };
    ($env:expr, $state:expr, $e:ident, $s:ident => $body:expr) => {
        match ($env, $state) {
            (MarioEnv::Framework($e), MarioEpisode::Framework($s)) => $body,
            // With a second game: `_ => unreachable!("an episode of the other game"),`.
        }
    };
}

impl MarioEpisode {
    /// The screen with its HUD.
    pub fn draw(&self) -> Image {
        match self {
            MarioEpisode::Framework(s) => crate::framework::draw::draw(&s.map, &s.play.world),
        }
    }

    /// The distance of a win.
    pub fn stage_length(&self) -> f32 {
        match self {
            MarioEpisode::Framework(s) => s.map.length(),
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
