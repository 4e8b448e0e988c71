//! The framework's game as an imitation-learning environment: an episode plays one level
//! (generated from the episode's seed, one fixed level, or one of a split of level files) from
//! its start in the power asked; the observation is the 27,152 features of
//! [`super::observe`]; an action is the 4 buttons held for a decision of
//! [`TICKS_PER_DECISION`](super::TICKS_PER_DECISION) ticks; the metric is the distance
//! travelled in pixels. The planner is its expert.

use std::sync::Arc;

use imitation::{
    Action, ActionSpace, Env, EpisodeMetric, EpisodeSpec, Expert, FeatureSpace, Features, Progress,
    Split,
};

use super::{observe, EnemyType, Map, Play, SpriteKind, Status, TICKS_PER_SECOND};
use crate::action::Buttons;
use crate::episode::{split_pick, STUCK_SECONDS};
use crate::features::{self, History};
use crate::generator::StageGenerator;
use crate::planner::Planner;

/// Game seconds on the timer when the env is not told otherwise: the paper's 60.
pub const DEFAULT_SECONDS: i32 = 60;

/// Where an env's levels come from.
#[derive(Clone, Debug)]
pub enum Maps {
    /// A new generated level for every episode seed, at this difficulty.
    Generated {
        /// 0 to 10.
        difficulty: u32,
        /// The generator drawing them.
        generator: StageGenerator,
    },
    /// The same level every episode.
    Fixed(Arc<Map>),
    /// Level files, split: training episodes play a file drawn by their seed from `train`;
    /// validation and test episodes play their split's files in turn (episode k the k-th,
    /// cycling), as [`split_pick`] picks them.
    Files {
        /// Drawn by training episodes' seeds.
        train: Vec<Arc<Map>>,
        /// Played in turn by validation episodes.
        validation: Vec<Arc<Map>>,
        /// Played in turn by test episodes.
        test: Vec<Arc<Map>>,
    },
}

/// The framework's Mario as an imitation-learning env.
#[derive(Clone, Debug)]
pub struct FrameworkEnv {
    /// Which levels episodes play.
    pub maps: Maps,
    /// Seconds on the framework's timer.
    pub seconds: i32,
    /// 0 small, 1 big, 2 fire.
    pub start_power: u8,
}

/// An episode: the level, the game and what the agent has seen.
#[derive(Clone, Debug)]
pub struct FrameworkState {
    /// The level.
    pub map: Arc<Map>,
    /// The game.
    pub play: Play,
    /// The grids and actions the features remember.
    pub history: History,
}

impl FrameworkState {
    /// An episode on `map` from its start.
    pub fn start(map: Arc<Map>, power: u8, seconds: i32) -> FrameworkState {
        let play = Play::start(&map, power, seconds);
        let history = History::starting_with(observe::grid(&map, &play.world));
        FrameworkState { map, play, history }
    }

    /// Holds `buttons` for a decision and remembers it.
    pub fn decide(&mut self, buttons: Buttons) -> Progress {
        self.play.decide(&self.map, buttons);
        self.history
            .push_grid(observe::grid(&self.map, &self.play.world), buttons.bits());
        if self.play.is_over() {
            Progress::Done
        } else {
            Progress::Running
        }
    }

    /// How the episode ended, in the words of [`crate::episode::ENDINGS`]: a time-out after
    /// [`STUCK_SECONDS`] without getting farther is `stuck`; a death is a pit or what hurt.
    pub fn ending(&self) -> Option<&'static str> {
        let world = &self.play.world;
        Some(match world.status {
            Status::Running => return None,
            Status::Win => "win",
            Status::TimeOut
                if self.play.ticks - self.play.progress_tick
                    >= STUCK_SECONDS * TICKS_PER_SECOND =>
            {
                "stuck"
            }
            Status::TimeOut => "timeout",
            Status::Lose => match world.killer {
                None => "pit",
                Some(SpriteKind::Enemy(enemy)) => match enemy {
                    EnemyType::Goomba => "walker",
                    EnemyType::RedKoopa | EnemyType::GreenKoopa => "shelled",
                    EnemyType::GoombaWinged
                    | EnemyType::RedKoopaWinged
                    | EnemyType::GreenKoopaWinged => "winged",
                    EnemyType::Spiky | EnemyType::SpikyWinged => "spiky",
                    EnemyType::Flower => "plant",
                },
                Some(SpriteKind::Shell { .. }) => "shell",
                Some(_) => "bullet",
            },
        })
    }
}

impl FrameworkEnv {
    /// Episodes on the 2009 competition's stages at `difficulty`, started in fire, 60 seconds.
    pub fn generated(difficulty: u32) -> FrameworkEnv {
        FrameworkEnv {
            maps: Maps::Generated {
                difficulty,
                generator: StageGenerator::Comp2009,
            },
            seconds: DEFAULT_SECONDS,
            start_power: 2,
        }
    }

    /// The level an episode plays.
    pub fn episode_map(&self, episode: &EpisodeSpec) -> Arc<Map> {
        match &self.maps {
            Maps::Generated {
                difficulty,
                generator,
            } => Arc::new(
                Map::from_level(&generator.generate(episode.seed, *difficulty))
                    .expect("generated levels stay within the framework's limits"),
            ),
            Maps::Fixed(map) => Arc::clone(map),
            Maps::Files {
                train,
                validation,
                test,
            } => Arc::clone(split_pick([train, validation, test], episode)),
        }
    }
}

impl Env for FrameworkEnv {
    type State = FrameworkState;

    fn feature_space(&self) -> FeatureSpace {
        FeatureSpace::SparseBinary { dim: features::DIM }
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Buttons(features::BUTTONS as u8)
    }

    fn metric_name(&self) -> &'static str {
        "distance"
    }

    fn higher_is_better(&self) -> bool {
        true
    }

    fn decisions_per_second(&self) -> Option<f64> {
        // Ticks of 30 ms, 7 a decision: 210 ms, 4.76 Hz (the nearest to the paper's 5 Hz).
        Some(1000.0 / f64::from(super::TICK_MS * super::TICKS_PER_DECISION as i32))
    }

    fn split_size(&self, split: Split) -> Option<usize> {
        match (&self.maps, split) {
            (Maps::Files { validation, .. }, Split::Validation) => Some(validation.len()),
            (Maps::Files { test, .. }, Split::Test) => Some(test.len()),
            _ => None,
        }
    }

    fn reset(&self, episode: &EpisodeSpec) -> FrameworkState {
        FrameworkState::start(self.episode_map(episode), self.start_power, self.seconds)
    }

    fn observe(&self, state: &FrameworkState, out: &mut Features) {
        let Features::Sparse(indices) = out else {
            unreachable!("platformer features are sparse")
        };
        observe::write(&state.history, &state.play.world, indices);
    }

    fn step(&self, state: &mut FrameworkState, action: Action) -> Progress {
        let Action::Buttons(bits) = action else {
            panic!("the platformer takes button actions, not {action:?}");
        };
        state.decide(Buttons::from_bits(bits))
    }

    fn metric(&self, state: &FrameworkState) -> EpisodeMetric {
        EpisodeMetric {
            value: f64::from(state.play.distance(&state.map)),
            weight: 1.0,
        }
    }

    fn outcome(&self, state: &FrameworkState) -> Option<&'static str> {
        state.ending()
    }
}

impl Expert<FrameworkEnv> for Planner {
    fn act(
        &self,
        _: &FrameworkEnv,
        state: &FrameworkState,
        _: &mut imitation::seed::Rng,
    ) -> Action {
        Action::Buttons(self.decide(state.map.as_ref(), &state.play).buttons.bits())
    }
}
