//! Forward training: one policy per time step. Iteration t rolls in with the policies of the
//! steps before it, the expert labels only the state of step t - 1 (from 0) and acts from
//! there, and that step's policy is fitted on those labels alone.

use std::sync::Arc;

use super::{Procedure, StepError};
use crate::dataset::Dataset;
use crate::env::Learner;
use crate::policy::LearnedPolicy;
use crate::rollout::Labels;

/// Forward training's state: the policies of the steps trained so far.
pub(super) struct Forward<L: Learner> {
    per_step: Vec<Arc<L::Model>>,
    hint: L::Warm,
}

impl<L: Learner> Default for Forward<L> {
    fn default() -> Self {
        Forward {
            per_step: Vec::new(),
            hint: L::Warm::default(),
        }
    }
}

impl<L: Learner> Procedure<L> for Forward<L> {
    fn roll_in(&self, _iteration: u32, _learned: bool) -> Result<(f64, Labels), StepError> {
        Ok((0.0, Labels::AtStep(self.per_step.len() as u32)))
    }

    fn fit(
        &mut self,
        learner: &L,
        batch: &Dataset,
        _aggregate: &Dataset,
        seed: u64,
    ) -> Result<LearnedPolicy<L::Model>, StepError> {
        // Once no episode is long enough to reach the next step, the list is complete.
        if !batch.is_empty() {
            let model = learner.fit_fresh(batch, &mut self.hint, seed)?;
            self.per_step.push(Arc::new(model));
        }
        if self.per_step.is_empty() {
            return Err(StepError::NoData);
        }
        Ok(LearnedPolicy::PerStep(self.per_step.clone()))
    }
}
