//! The imitation-learning core of dagger-lab: the traits that environments, experts, learned
//! policies and learners implement; the aggregated dataset; deterministic parallel roll-outs;
//! the paper's algorithms (supervised, DAgger, SMILe, SEARN, forward training); evaluation with
//! confidence intervals; and the theory check on Kääriäinen's chain.
//!
//! It knows no game and no learning algorithm: games implement [`Env`] and [`Expert`], learners
//! implement [`Learner`], and [`train()`] ties them together.

pub mod algo;
pub mod check;
pub mod dataset;
pub mod env;
pub mod files;
pub mod gate;
pub mod policy;
pub mod rollout;
pub mod seed;
pub mod space;
pub mod stats;
pub mod theory;
pub mod train;

pub use algo::{
    mixture_weights, parse_list, Algorithm, AlgorithmError, BetaSchedule, MixtureRule, Update,
};
pub use check::{check_env, CheckSize, EnvCheckError};
pub use dataset::{Actor, Dataset, Provenance};
pub use env::{
    Ask, Env, EpisodeMetric, EpisodeSpec, Expert, LearnError, Learner, Policy, Progress, Query,
    Split,
};
pub use gate::Gate;
pub use policy::LearnedPolicy;
pub use rollout::{Budget, Clock, Controller, Episode, Labels, MixtureDraw};
pub use space::{Action, ActionSpace, FeatureRow, FeatureSpace, Features, Reals, MAX_REALS};
pub use stats::Summary;
pub use train::{
    action_components, best_index, disagreement, evaluate, play, summarise, tally_outcomes, train,
    train_with, ConfigError, Disagreement, IterationRecord, TimeSpent, TrainConfig, TrainError,
    Trained,
};
