//! The four roles of imitation learning: environment, expert, learned policy, learner.
//!
//! The line between an expert and a learned policy is in the types: an [`Expert`] is handed the
//! environment and its whole state, a [`Policy`] only a [`FeatureRow`].

use crate::dataset::Dataset;
use crate::seed::Rng;
use crate::space::{Action, ActionSpace, FeatureRow, FeatureSpace, Features};

/// Which set of episodes an episode belongs to. Each has its own seeds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Split {
    /// Episodes that collect training data; new ones every iteration.
    Train,
    /// Episodes that pick the best policy of a run (the same ones every iteration).
    Validation,
    /// Episodes that measure a policy (the same ones for every algorithm and iteration).
    Test,
}

impl Split {
    pub(crate) fn code(self) -> u64 {
        match self {
            Split::Train => 1,
            Split::Validation => 2,
            Split::Test => 3,
        }
    }
}

/// Which episode to start: an environment maps it to a stage, a track, a word.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EpisodeSpec {
    /// The split the episode belongs to.
    pub split: Split,
    /// Training iteration, counted from 1 (0 for validation and test episodes).
    pub iteration: u32,
    /// Index of the episode within its split (and iteration).
    pub index: u64,
    /// Seed for everything random in the episode, derived from the run seed, split, iteration and index.
    pub seed: u64,
}

impl EpisodeSpec {
    /// The episode a run with `run_seed` plays as episode `index` of `split` (and `iteration`,
    /// for training episodes): its seed is derived from all four, so any tool can replay the very
    /// stages, tracks or words a run trained, validated or tested on.
    pub fn new(run_seed: u64, split: Split, iteration: u32, index: u64) -> EpisodeSpec {
        let iteration = if split == Split::Train { iteration } else { 0 };
        EpisodeSpec {
            split,
            iteration,
            index,
            seed: crate::seed::derive(run_seed, &[split.code(), u64::from(iteration), index]),
        }
    }
}

/// Whether an episode goes on after a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Progress {
    /// The episode goes on.
    Running,
    /// The episode has ended.
    Done,
}

impl Progress {
    /// `Done` when `ended`, else `Running`: a step's answer from the one condition that ends it.
    pub fn done_if(ended: bool) -> Progress {
        if ended {
            Progress::Done
        } else {
            Progress::Running
        }
    }
}

/// An episode's score: `value` with a `weight` (1 for most games; a word's length for OCR, so
/// that the weighted mean over words is the character accuracy).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeMetric {
    /// The score.
    pub value: f64,
    /// Its weight in means over episodes.
    pub weight: f64,
}

impl EpisodeMetric {
    /// A score of weight 1, as most games' are.
    pub fn of(value: f64) -> EpisodeMetric {
        EpisodeMetric { value, weight: 1.0 }
    }
}

/// A task to imitate on: it makes episodes, shows features, applies actions and scores episodes.
///
/// Implementations hold only read-only data (levels, tracks, words); everything that changes in an
/// episode lives in [`Env::State`], so many episodes run in parallel on one `Env`.
pub trait Env: Sync {
    /// Everything that changes in an episode; cloned to label a state after the roll-out.
    type State: Clone + Send + Sync;

    /// The kind of features [`Env::observe`] writes.
    fn feature_space(&self) -> FeatureSpace;
    /// The kind of actions [`Env::step`] takes.
    fn action_space(&self) -> ActionSpace;
    /// Name of the episode metric, as written in results files (`distance`, `falls_per_lap`);
    /// `score` unless the env names it.
    fn metric_name(&self) -> &'static str {
        "score"
    }
    /// Whether a higher metric is better (distance) or worse (falls); higher, unless the env
    /// says otherwise (a metric of mistakes or falls must).
    fn higher_is_better(&self) -> bool {
        true
    }
    /// Decisions a second of game time, where the env has a game clock (Gymnasium's
    /// `render_fps`): the rate a recorded episode plays back at. The one place a game's decision
    /// rate is declared; `None` (the default) for an env without a clock (a chain, OCR's words).
    fn decisions_per_second(&self) -> Option<f64> {
        None
    }
    /// The number of episodes a split holds, for tasks with a fixed set (OCR words); `None` when
    /// episodes are generated from seeds without end.
    fn split_size(&self, _split: Split) -> Option<usize> {
        None
    }

    /// The start of the episode `episode` names: a function of it alone.
    fn reset(&self, episode: &EpisodeSpec) -> Self::State;
    /// Writes the features of `state` into `features` (a buffer from [`FeatureSpace::buffer`]).
    fn observe(&self, state: &Self::State, features: &mut Features);
    /// Applies `action` (one that fits [`Env::action_space`]: the roll-outs check every
    /// action before they call this, and [`crate::check_env`] checks an expert's; an action of
    /// the wrong kind is a bug in the caller, and implementations panic rather than guess).
    fn step(&self, state: &mut Self::State, action: Action) -> Progress;
    /// The score of an episode so far (read when it ends).
    fn metric(&self, state: &Self::State) -> EpisodeMetric;
    /// How a finished episode ended, in a word or two that results files can tally (`win`,
    /// `pit`, `walker`); `None` for tasks that have nothing to say beyond the metric.
    fn outcome(&self, _state: &Self::State) -> Option<&'static str> {
        None
    }
}

/// The teacher: it may read the environment and the whole state (a planner may clone and search it).
///
/// A machine expert implements [`Expert::act`] alone. An expert that is slow to answer and
/// wants context (a person in a browser, a remote service) may also take [`Expert::act_at`],
/// which says where in a run it is asked, and answer the learner's visited states in one
/// batch ([`Expert::labels_in_batches`], [`Expert::label_all`]).
pub trait Expert<E: Env + ?Sized>: Sync {
    /// The expert's action in `state` (it may draw from `rng`, seeded per episode and step).
    fn act(&self, env: &E, state: &E::State, rng: &mut Rng) -> Action;

    /// [`Expert::act`], told where it is asked: the roll-outs call this one.
    fn act_at(&self, env: &E, state: &E::State, rng: &mut Rng, _query: &Query) -> Action {
        self.act(env, state, rng)
    }

    /// [`Expert::act_at`] where the expert watches the learner drive and may take over
    /// (HG-DAgger's gate), the learner proposing `proposed`: a person at the page sees the
    /// learner's action and answers it back unless they take over. A machine expert answers
    /// as ever (the default).
    fn watch(
        &self,
        env: &E,
        state: &E::State,
        rng: &mut Rng,
        query: &Query,
        proposed: Action,
    ) -> Action {
        let _ = proposed;
        self.act_at(env, state, rng, query)
    }

    /// What the expert means to do at `query`, where that differs from what its hand does
    /// (`None`: the same as [`Expert::act_at`]): a noisy demonstrator's aim without its noise.
    /// HG-DAgger's gate compares the learner's action with this, for a person judges what
    /// they see, not their own tremor.
    fn intends(&self, env: &E, state: &E::State, query: &Query) -> Option<Action> {
        let _ = (env, state, query);
        None
    }

    /// Whether the roll-outs should hand the learner's visited states of a batch of episodes
    /// to [`Expert::label_all`] at once (in the order visited) rather than ask
    /// [`Expert::act_at`] for each, in parallel.
    fn labels_in_batches(&self) -> bool {
        false
    }

    /// The labels of `asks`, in their order, each as [`Expert::act_at`] would give it with
    /// the rng [`crate::seed::expert_rng`] makes for its episode and step.
    fn label_all(&self, env: &E, asks: &[Ask<'_, E::State>]) -> Vec<Action>
    where
        E: Sized,
    {
        asks.iter()
            .map(|ask| {
                let mut rng = crate::seed::expert_rng(ask.query.episode.seed, ask.query.step);
                self.act_at(env, ask.state, &mut rng, &ask.query)
            })
            .collect()
    }
}

/// Where in a run an expert is asked for an action.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Query {
    /// The episode.
    pub episode: EpisodeSpec,
    /// The decision within it, from 0.
    pub step: u32,
    /// Whether the expert's action is played (it drives) or only recorded as the label of a
    /// state the learned policy visited.
    pub drives: bool,
}

/// A state the learned policy visited, waiting for the expert's label.
#[derive(Debug)]
pub struct Ask<'a, S> {
    /// The state.
    pub state: &'a S,
    /// Where it was visited (`drives` false).
    pub query: Query,
    /// What the learned policy did there.
    pub learner: Action,
    /// How much an ensemble of the learner's fits disagreed there, where a gate asked for the
    /// label because of it (EnsembleDAgger's), for a person to see.
    pub uncertainty: Option<f64>,
}

// By hand: a derive would ask the state itself to be `Copy`, not just its reference.
impl<S> Clone for Ask<'_, S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S> Copy for Ask<'_, S> {}

/// A learned policy: it sees only features.
pub trait Policy: Send + Sync {
    /// The policy's action on these features.
    fn act(&self, features: FeatureRow<'_>) -> Action;
}

/// Any error a learner reports.
pub type LearnError = Box<dyn std::error::Error + Send + Sync>;

/// Fits a [`Policy`] to a dataset of (features, expert action) pairs.
pub trait Learner: Sync {
    /// The fitted policy.
    type Model: Policy + Clone + 'static;
    /// What a learner keeps between fits on a growing aggregate (sufficient statistics, last
    /// weights); `()` for learners that start afresh each time.
    type Warm: Default + Send;

    /// Checks the learner's own settings (a regulariser's range), so that a plan can refuse
    /// them before any roll-out; `fit` checks them again.
    fn check(&self) -> Result<(), LearnError> {
        Ok(())
    }

    /// Fits a model to all of `data`. Trainers pass the same `warm` only to successive fits on one
    /// dataset that has grown by appending rows, so a learner may keep what it learnt of the first
    /// rows and read only the new ones; a fresh `Warm::default()` means "first fit".
    fn fit(
        &self,
        data: &Dataset,
        warm: &mut Self::Warm,
        seed: u64,
    ) -> Result<Self::Model, LearnError>;

    /// Updates the last model with `batch` alone: the rows appended to the aggregate since the
    /// last fit or update (DAgger over an online learner, as the paper's reduction assumes:
    /// [`crate::Update::Online`]). The trainer passes each row once; a learner may keep what it
    /// needs of them in `state`, but its cost should follow the batch, not the aggregate. A
    /// fresh `Warm::default()` means "nothing seen yet". A learner without an online form
    /// answers an error (the default).
    fn update(
        &self,
        batch: &Dataset,
        state: &mut Self::Warm,
        seed: u64,
    ) -> Result<Self::Model, LearnError> {
        let _ = (batch, state, seed);
        Err("this learner has no online update: fit it on the aggregate (Update::Refit)".into())
    }

    /// Fits a model to `data` alone, not grown from the last fit's data (SMILe, SEARN and
    /// forward training fit each new policy on one iteration's data). `hint` is carried from one
    /// such fit of a run to the next; a learner may use it to start its solver near the last
    /// solution, but what it fits is `data` alone.
    fn fit_fresh(
        &self,
        data: &Dataset,
        hint: &mut Self::Warm,
        seed: u64,
    ) -> Result<Self::Model, LearnError> {
        *hint = Self::Warm::default();
        self.fit(data, hint, seed)
    }
}
