//! The Rapier game as an imitation-learning environment: an episode plays one stage (generated
//! from the episode's seed, one fixed stage, or one of a split of stage files) from its start;
//! the observation is the 27,152 features of [`super::observe`]; an action is the 4 buttons held
//! for a decision of [`STEPS_PER_DECISION`] steps (5 a second); the metric is the distance
//! travelled in sixteenths of a tile (the framework's pixels, so the two games' distances
//! read alike). The planner, searching clones of the world, is its expert.

use std::sync::Arc;

use imitation::{
    Action, ActionSpace, Env, EpisodeMetric, EpisodeSpec, Expert, FeatureSpace, Features, Progress,
    Split,
};

use super::stage::Stage;
use super::world::{
    tuning, Outcome, Physics, Power, World, DT, STEPS_PER_DECISION, STEPS_PER_SECOND,
};
use super::{generate, observe};
use crate::episode::{split_pick, STUCK_SECONDS};
use crate::features::{self, History};
use crate::planner::{Plannable, Planner};
use crate::Buttons;

/// Distance units a tile: the framework's pixels.
pub const UNITS_PER_TILE: f32 = 16.0;

/// How each episode can end, in the order the outcomes tables list them: a time-out after
/// [`STUCK_SECONDS`] without getting farther is `stuck`; a death is a pit or what hurt;
/// `unstable` is a world whose bodies went non-finite or exploded.
pub const ENDINGS: [&str; 9] = [
    "win", "timeout", "stuck", "pit", "walker", "shelled", "shell", "boulder", "unstable",
];

/// Where an env's stages come from.
#[derive(Clone, Debug)]
pub enum RapierStages {
    /// A new generated stage for every episode seed, at this difficulty.
    Generated {
        /// 0 to 10.
        difficulty: u32,
    },
    /// The same stage every episode.
    Fixed(Arc<Stage>),
    /// Stage files: training episodes draw one by seed, validation and test play theirs in turn.
    Files {
        /// Drawn by training episodes' seeds.
        train: Vec<Arc<Stage>>,
        /// Played in turn by validation episodes.
        validation: Vec<Arc<Stage>>,
        /// Played in turn by test episodes.
        test: Vec<Arc<Stage>>,
    },
}

/// The Rapier game as an imitation-learning env.
#[derive(Clone, Debug)]
pub struct RapierEnv {
    /// Which stages episodes play.
    pub stages: RapierStages,
    /// The physics every episode runs under.
    pub physics: Physics,
    /// The player's power at the start.
    pub start_power: Power,
    /// Game seconds an episode lasts, when not the stage's own time limit.
    pub time_limit: Option<u32>,
}

/// An episode: the stage, the world and what the agent has seen.
#[derive(Clone, Debug)]
pub struct RapierState {
    /// The stage.
    pub stage: Arc<Stage>,
    /// The world.
    pub world: World,
    /// The grids and actions the features remember.
    pub history: History,
}

impl RapierState {
    /// An episode on `stage` from its start.
    pub fn start(stage: Arc<Stage>, physics: Physics, power: Power) -> RapierState {
        let world = World::new(&stage, physics, power);
        let history = observe::start(&stage, &world);
        RapierState {
            stage,
            world,
            history,
        }
    }

    /// Holds `buttons` for a decision and remembers it.
    pub fn decide(&mut self, buttons: Buttons) -> Progress {
        self.world.decide(buttons);
        self.history
            .push_grid(observe::grid(&self.stage, &self.world), buttons.bits());
        if self.world.is_over() {
            Progress::Done
        } else {
            Progress::Running
        }
    }

    /// How the episode ended, one of [`ENDINGS`], or `None` while it runs.
    pub fn ending(&self) -> Option<&'static str> {
        let w = &self.world;
        Some(match w.outcome {
            Outcome::Running => return None,
            Outcome::Win => "win",
            Outcome::Timeout if w.steps - w.progress_step >= STUCK_SECONDS * STEPS_PER_SECOND => {
                "stuck"
            }
            Outcome::Timeout => "timeout",
            Outcome::Pit => "pit",
            Outcome::Walker => "walker",
            Outcome::Shelled => "shelled",
            Outcome::Shell => "shell",
            Outcome::Boulder => "boulder",
            Outcome::Unstable => "unstable",
        })
    }

    /// The distance of a win (from the start to the goal), in [`UNITS_PER_TILE`].
    pub fn stage_length(&self) -> f32 {
        (self.world.goal_x - self.world.start_x).max(0.0) * UNITS_PER_TILE
    }

    /// Distance travelled, in [`UNITS_PER_TILE`].
    pub fn distance(&self) -> f32 {
        self.world.distance() * UNITS_PER_TILE
    }
}

impl RapierEnv {
    /// Episodes on generated stages at `difficulty`, started big, default physics.
    pub fn generated(difficulty: u32) -> RapierEnv {
        RapierEnv {
            stages: RapierStages::Generated { difficulty },
            physics: Physics::default(),
            start_power: Power::Big,
            time_limit: None,
        }
    }

    /// The stage an episode plays.
    pub fn episode_stage(&self, episode: &EpisodeSpec) -> Arc<Stage> {
        match &self.stages {
            RapierStages::Generated { difficulty } => {
                Arc::new(generate::generate(episode.seed, *difficulty))
            }
            RapierStages::Fixed(stage) => Arc::clone(stage),
            RapierStages::Files {
                train,
                validation,
                test,
            } => Arc::clone(split_pick([train, validation, test], episode)),
        }
    }
}

impl Env for RapierEnv {
    type State = RapierState;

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
        Some(f64::from(STEPS_PER_SECOND) / f64::from(STEPS_PER_DECISION))
    }

    fn split_size(&self, split: Split) -> Option<usize> {
        match (&self.stages, split) {
            (RapierStages::Files { validation, .. }, Split::Validation) => Some(validation.len()),
            (RapierStages::Files { test, .. }, Split::Test) => Some(test.len()),
            _ => None,
        }
    }

    fn reset(&self, episode: &EpisodeSpec) -> RapierState {
        let mut state =
            RapierState::start(self.episode_stage(episode), self.physics, self.start_power);
        if let Some(seconds) = self.time_limit {
            state.world.step_limit = seconds.saturating_mul(STEPS_PER_SECOND);
        }
        state
    }

    fn observe(&self, state: &RapierState, out: &mut Features) {
        let Features::Sparse(indices) = out else {
            unreachable!("platformer features are sparse")
        };
        observe::write(&state.history, &state.world, indices);
    }

    fn step(&self, state: &mut RapierState, action: Action) -> Progress {
        let Action::Buttons(bits) = action else {
            panic!("the platformer takes button actions, not {action:?}");
        };
        state.decide(Buttons::from_bits(bits))
    }

    fn metric(&self, state: &RapierState) -> EpisodeMetric {
        EpisodeMetric {
            value: f64::from(state.distance()),
            weight: 1.0,
        }
    }

    fn outcome(&self, state: &RapierState) -> Option<&'static str> {
        state.ending()
    }
}

/// The planner sees the world in the framework's units (sixteenths of a tile, y down, speeds
/// a step), so one [`Planner`] and its fingerprint serve both games.
impl Plannable for World {
    type Stage = Stage;
    const STEPS_PER_SECOND: u32 = STEPS_PER_SECOND;
    const STEPS_PER_DECISION: u32 = STEPS_PER_DECISION;
    const RUN_SPEED: f32 = tuning::RUN_SPEED * DT * UNITS_PER_TILE;

    fn decide(&mut self, _: &Stage, buttons: Buttons) {
        World::decide(self, buttons);
    }

    fn goal_x(stage: &Stage) -> f32 {
        stage.goal_x() * UNITS_PER_TILE
    }

    fn body(&self) -> (f32, f32, f32, f32, bool) {
        let (x, y) = self.player_xy();
        let (vx, vy) = self.player_velocity();
        let u = UNITS_PER_TILE;
        (
            x * u,
            (self.height - y) * u,
            vx * DT * u,
            -vy * DT * u,
            self.on_ground,
        )
    }

    fn power_rank(&self) -> u8 {
        match self.power {
            Power::Small => 0,
            Power::Big => 1,
        }
    }

    fn steps(&self) -> u32 {
        self.steps
    }

    fn steps_since_progress(&self) -> u32 {
        self.steps - self.progress_step
    }

    fn won(&self) -> bool {
        self.outcome == Outcome::Win
    }

    fn failed(&self) -> bool {
        !matches!(self.outcome, Outcome::Running | Outcome::Win)
    }
}

/// The planner's children a decision on the Rapier game ([`planner`]): its clone and step cost
/// about a hundred times the framework's.
pub const RAPIER_BUDGET: usize = 800;

/// The planner's settings for the Rapier game: a world's clone and decision cost about a
/// hundred times a framework state's, so the search is smaller (800 children, 6 decisions
/// ahead; 300 and 5 lost half the stages of difficulty 5, 600 and 6 three of difficulty 10:
/// docs/platformer.md).
pub fn planner() -> Planner {
    Planner {
        budget: RAPIER_BUDGET,
        horizon: 6,
        climb: 1.0,
        ..Planner::default()
    }
}

impl Expert<RapierEnv> for Planner {
    fn act(&self, _: &RapierEnv, state: &RapierState, _: &mut imitation::seed::Rng) -> Action {
        Action::Buttons(
            self.decide(state.stage.as_ref(), &state.world)
                .buttons
                .bits(),
        )
    }
}
