//! The platformer as an imitation-learning environment: an episode plays one stage (generated
//! from the episode's seed at the task's difficulty, one fixed level, or one of a split of level
//! files); the features are the
//! 27,152 of [`crate::features`]; the action is 4 buttons held for a decision (5 Hz); the metric
//! is the distance travelled. The planner is its expert.

use std::sync::Arc;

use imitation::{
    Action, ActionSpace, Env, EpisodeMetric, EpisodeSpec, Expert, FeatureSpace, Features, Progress,
    Split,
};

use crate::features::{self, History};
use crate::game::{GameState, Power, Stage};
use crate::generator::StageGenerator;
use crate::level::{Level, LevelError};
use crate::physics::Buttons;
use crate::planner::Planner;

/// Where a task's stages come from.
#[derive(Clone, Debug)]
pub enum Stages {
    /// A new stage for every episode seed, at this difficulty.
    Generated {
        /// The difficulty, 0 to 10.
        difficulty: u32,
        /// The generator drawing them.
        generator: StageGenerator,
    },
    /// The same stage every episode.
    Fixed(Arc<Stage>),
    /// Level files, split: training episodes play a file drawn by their seed from `train`;
    /// validation and test episodes play their split's files in turn (episode k the k-th,
    /// cycling).
    Files {
        /// The training files' stages.
        train: Vec<Arc<Stage>>,
        /// The validation files' stages.
        validation: Vec<Arc<Stage>>,
        /// The test files' stages.
        test: Vec<Arc<Stage>>,
    },
}

/// The lab's platformer (`--game ours`) as an imitation-learning env: stages, features, buttons,
/// distance.
pub struct PlatformerEnv {
    /// Which stages episodes are played on.
    pub stages: Stages,
    /// Game seconds every stage lasts (generated stages are made with 60).
    time_limit: Option<u32>,
    /// The player's power state at the start of every episode.
    start_power: Power,
}

/// An episode: the stage, the game and what the agent has seen of it.
#[derive(Clone, Debug)]
pub struct MarioState {
    /// The stage.
    pub stage: Arc<Stage>,
    /// The game.
    pub game: GameState,
    /// The frames and actions the features remember.
    pub history: History,
}

impl MarioState {
    /// An episode on `stage` from its start, the player small.
    pub fn start(stage: Arc<Stage>) -> MarioState {
        MarioState::start_as(stage, Power::Small)
    }

    /// An episode on `stage` from its start, the player in `power`.
    pub fn start_as(stage: Arc<Stage>, power: Power) -> MarioState {
        let game = stage.start_as(power);
        let history = History::start(&stage, &game);
        MarioState {
            stage,
            game,
            history,
        }
    }

    /// Holds `buttons` for one decision and remembers it.
    pub fn decide(&mut self, buttons: Buttons) -> Progress {
        self.game.decide(&self.stage, buttons);
        self.history.push(&self.stage, &self.game, buttons.bits());
        if self.game.is_over() {
            Progress::Done
        } else {
            Progress::Running
        }
    }
}

impl PlatformerEnv {
    /// Episodes on stages of the lab's own generator at `difficulty`, one per episode seed.
    pub fn generated(difficulty: u32) -> PlatformerEnv {
        PlatformerEnv::generated_by(StageGenerator::Ours, difficulty)
    }

    /// Episodes on stages of `generator` at `difficulty`, one per episode seed.
    pub fn generated_by(generator: StageGenerator, difficulty: u32) -> PlatformerEnv {
        PlatformerEnv {
            stages: Stages::Generated {
                difficulty,
                generator,
            },
            time_limit: None,
            start_power: Power::Fire,
        }
    }

    /// Every episode on `level`, checked.
    pub fn fixed(level: Level) -> Result<PlatformerEnv, LevelError> {
        Ok(PlatformerEnv {
            stages: Stages::Fixed(Arc::new(Stage::new(level)?)),
            time_limit: None,
            start_power: Power::Fire,
        })
    }

    /// Episodes on level files: each split's levels (none may be empty), checked.
    pub fn files(
        train: Vec<Level>,
        validation: Vec<Level>,
        test: Vec<Level>,
    ) -> Result<PlatformerEnv, LevelError> {
        let stages = |levels: Vec<Level>| -> Result<Vec<Arc<Stage>>, LevelError> {
            levels
                .into_iter()
                .map(|l| Stage::new(l).map(Arc::new))
                .collect()
        };
        Ok(PlatformerEnv {
            stages: Stages::Files {
                train: stages(train)?,
                validation: stages(validation)?,
                test: stages(test)?,
            },
            time_limit: None,
            start_power: Power::Fire,
        })
    }

    /// Starts every episode with the player in `power` (fire unless set, as the Mario AI
    /// Benchmark the paper ran on starts its Mario).
    pub fn set_start_power(&mut self, power: Power) {
        self.start_power = power;
    }

    /// Makes every stage last `seconds` of game time.
    pub fn set_time_limit(&mut self, seconds: u32) -> Result<(), LevelError> {
        self.time_limit = Some(seconds);
        let again = |stage: &Arc<Stage>| -> Result<Arc<Stage>, LevelError> {
            let mut level = stage.level.clone();
            level.time_limit = seconds;
            Ok(Arc::new(Stage::new(level)?))
        };
        match &self.stages {
            Stages::Generated { .. } => {}
            Stages::Fixed(stage) => self.stages = Stages::Fixed(again(stage)?),
            Stages::Files {
                train,
                validation,
                test,
            } => {
                let all =
                    |stages: &[Arc<Stage>]| stages.iter().map(again).collect::<Result<Vec<_>, _>>();
                self.stages = Stages::Files {
                    train: all(train)?,
                    validation: all(validation)?,
                    test: all(test)?,
                };
            }
        }
        Ok(())
    }

    /// The stage an episode with `seed` plays.
    pub fn stage(&self, seed: u64) -> Arc<Stage> {
        match &self.stages {
            Stages::Generated {
                difficulty,
                generator,
            } => {
                let mut level = generator.generate(seed, *difficulty);
                if let Some(seconds) = self.time_limit {
                    level.time_limit = seconds;
                }
                Arc::new(Stage::new(level).expect("generated stages stay within the block limit"))
            }
            Stages::Fixed(stage) => Arc::clone(stage),
            // A split's first file for anything else than an episode (as `stage` is asked).
            Stages::Files { train, .. } => Arc::clone(&train[seed as usize % train.len()]),
        }
    }

    /// The stage `episode` plays.
    pub fn episode_stage(&self, episode: &EpisodeSpec) -> Arc<Stage> {
        match &self.stages {
            Stages::Files {
                train,
                validation,
                test,
            } => Arc::clone(split_pick([train, validation, test], episode)),
            _ => self.stage(episode.seed),
        }
    }
}

/// What `episode` plays from the lists of a split's files (train, validation, test): a
/// training episode draws by its seed, validation and test episodes take their index,
/// cycling. No list may be empty.
pub fn split_pick<'a, T>(lists: [&'a [T]; 3], episode: &EpisodeSpec) -> &'a T {
    let (list, pick) = match episode.split {
        Split::Train => (lists[0], episode.seed),
        Split::Validation => (lists[1], episode.index),
        Split::Test => (lists[2], episode.index),
    };
    &list[(pick % list.len() as u64) as usize]
}

impl Env for PlatformerEnv {
    type State = MarioState;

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
        // 60 steps a second, 12 a decision: 5 Hz, the paper's rate.
        Some(
            f64::from(crate::physics::STEPS_PER_SECOND)
                / f64::from(crate::game::STEPS_PER_DECISION),
        )
    }

    fn split_size(&self, split: Split) -> Option<usize> {
        // Level files: validation and test play each of their files once; training draws.
        match (&self.stages, split) {
            (Stages::Files { validation, .. }, Split::Validation) => Some(validation.len()),
            (Stages::Files { test, .. }, Split::Test) => Some(test.len()),
            _ => None,
        }
    }

    fn reset(&self, episode: &EpisodeSpec) -> MarioState {
        MarioState::start_as(self.episode_stage(episode), self.start_power)
    }

    fn observe(&self, state: &MarioState, out: &mut Features) {
        let Features::Sparse(indices) = out else {
            unreachable!("platformer features are sparse")
        };
        features::write(&state.history, &state.game, indices);
    }

    fn step(&self, state: &mut MarioState, action: Action) -> Progress {
        let Action::Buttons(bits) = action else {
            panic!("the platformer takes button actions, not {action:?}");
        };
        state.decide(Buttons::from_bits(bits))
    }

    fn metric(&self, state: &MarioState) -> EpisodeMetric {
        EpisodeMetric {
            value: f64::from(state.game.distance(&state.stage)),
            weight: 1.0,
        }
    }

    fn outcome(&self, state: &MarioState) -> Option<&'static str> {
        state.game.ending()
    }
}

impl Expert<PlatformerEnv> for Planner {
    fn act(&self, _: &PlatformerEnv, state: &MarioState, _: &mut imitation::seed::Rng) -> Action {
        Action::Buttons(
            self.decide(state.stage.as_ref(), &state.game)
                .buttons
                .bits(),
        )
    }
}
