//! The base learners of dagger-lab: ridge regression (exact, incremental), linear SVMs trained
//! by SGD on sparse or dense features (one per output), and multiclass reductions (all-pairs,
//! one-vs-rest); models that save and load. They implement [`imitation::Learner`] and know
//! nothing of any game.

pub mod error;
pub mod ridge;

pub use error::LearnerError;
pub use ridge::{LinearOutput, Ridge, RidgeModel, RidgeStats};
pub mod multiclass;
pub mod svm;

pub use multiclass::{Multiclass, MulticlassModel, MulticlassWarm, Reduction, Solver};
pub use svm::{BinarySvm, LinearSvm, LinearSvmModel, LinearSvmWarm, SvmParams};
pub mod model_file;
pub mod synthetic;

pub use model_file::{ModelFileError, PolicyParts, SavedModel, SavedPolicy};
