//! DAgger: iteration i rolls in with `beta_i expert + (1 - beta_i) learner` (drawn at every
//! decision), the expert labels every visited state, the policy is fitted on the aggregate of
//! every iteration's data, and the policy returned is the best on validation.

use super::supervised::OnAggregate;
use super::{BetaSchedule, Procedure, StepError, Update};
use crate::dataset::Dataset;
use crate::env::Learner;
use crate::policy::LearnedPolicy;
use crate::rollout::Labels;

/// DAgger's state: its schedule and the learner's warm start.
pub(super) struct Dagger<L: Learner> {
    schedule: BetaSchedule,
    fit: OnAggregate<L>,
}

impl<L: Learner> Dagger<L> {
    pub(super) fn new(schedule: BetaSchedule, update: Update) -> Self {
        Dagger {
            schedule,
            fit: OnAggregate::new(update),
        }
    }
}

impl<L: Learner> Procedure<L> for Dagger<L> {
    fn roll_in(&self, iteration: u32, learned: bool) -> Result<(f64, Labels), StepError> {
        let beta = self.schedule.beta(iteration);
        if !(0.0..=1.0).contains(&beta) {
            return Err(StepError::BetaOutOfRange(beta));
        }
        // With no learned policy yet the expert acts whatever beta says.
        Ok((if learned { beta } else { 1.0 }, Labels::Every))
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

    fn picks_on_validation(&self) -> bool {
        true
    }
}
