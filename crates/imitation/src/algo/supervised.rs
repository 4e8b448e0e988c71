//! Supervised learning (behaviour cloning): the expert drives every roll-in, every state it
//! visits is labelled, and each iteration's policy is fitted on all the data so far.

use super::{Procedure, StepError, Update};
use crate::dataset::Dataset;
use crate::env::Learner;
use crate::policy::LearnedPolicy;
use crate::rollout::Labels;

/// Behaviour cloning's state: the learner's warm start, carried from fit to fit.
pub(super) struct Supervised<L: Learner> {
    fit: OnAggregate<L>,
}

impl<L: Learner> Supervised<L> {
    pub(super) fn new(update: Update) -> Self {
        Supervised {
            fit: OnAggregate::new(update),
        }
    }
}

impl<L: Learner> Procedure<L> for Supervised<L> {
    fn roll_in(&self, _iteration: u32, _learned: bool) -> Result<(f64, Labels), StepError> {
        Ok((1.0, Labels::Every))
    }

    fn fit(
        &mut self,
        learner: &L,
        batch: &Dataset,
        aggregate: &Dataset,
        seed: u64,
    ) -> Result<LearnedPolicy<L::Model>, StepError> {
        self.fit.fit(learner, batch, aggregate, seed)
    }
}

/// One policy fitted on the aggregate, warm-started from the previous fit, or updated with
/// the new batch alone (supervised learning's and DAgger's fit).
pub(super) struct OnAggregate<L: Learner> {
    update: Update,
    warm: L::Warm,
}

impl<L: Learner> OnAggregate<L> {
    pub(super) fn new(update: Update) -> Self {
        OnAggregate {
            update,
            warm: L::Warm::default(),
        }
    }

    /// Fits one model on `aggregate`, or updates it with `batch` (the aggregate's newest rows).
    pub(super) fn fit(
        &mut self,
        learner: &L,
        batch: &Dataset,
        aggregate: &Dataset,
        seed: u64,
    ) -> Result<LearnedPolicy<L::Model>, StepError> {
        if aggregate.is_empty() {
            return Err(StepError::NoData);
        }
        let model = match self.update {
            Update::Refit => learner.fit(aggregate, &mut self.warm, seed)?,
            // An empty batch (an iteration that labelled nothing) is the learner's to refuse,
            // as the lab's learners refuse an empty dataset.
            Update::Online => learner.update(batch, &mut self.warm, seed)?,
        };
        Ok(LearnedPolicy::Single(std::sync::Arc::new(model)))
    }
}
