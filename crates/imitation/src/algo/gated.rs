//! The gated DAgger variants, which ask the expert for fewer labels than DAgger: the learner
//! drives every roll-in after the first (which the expert drives and labels whole), and a
//! [`Gate`] picks the states the expert labels. Both fit one policy on the aggregate, as DAgger
//! does, and return the best on validation.
//!
//! - HG-DAgger (Kelly et al., 2019): the expert watches and takes over where the learner's
//!   action is off by more than a margin; the takeover states are the labels.
//! - EnsembleDAgger's query rule (Menda et al., 2019): K fits on bootstrap resamples of the
//!   aggregate vote at each decision, and the expert labels, after the roll-out, the states
//!   where they disagree most, at most a share of each roll-out.

use rand::Rng as _;
use rayon::prelude::*;

use super::supervised::OnAggregate;
use super::{Procedure, StepError, Update};
use crate::dataset::Dataset;
use crate::env::Learner;
use crate::gate::Gate;
use crate::policy::LearnedPolicy;
use crate::rollout::Labels;
use crate::seed;

/// HG-DAgger's state: its margin and the learner's warm start.
pub(super) struct HgDagger<L: Learner> {
    margin: Option<f64>,
    fit: OnAggregate<L>,
}

impl<L: Learner> HgDagger<L> {
    pub(super) fn new(margin: Option<f64>, update: Update) -> Self {
        HgDagger {
            margin,
            fit: OnAggregate::new(update),
        }
    }
}

/// Both gated variants' roll-in: the expert drives the first (no learned policy yet), the
/// learner every later one, its gate deciding where the expert takes over or is asked.
fn learner_drives_once_learned(learned: bool) -> Result<(f64, Labels), StepError> {
    Ok((if learned { 0.0 } else { 1.0 }, Labels::Every))
}

impl<L: Learner> Procedure<L> for HgDagger<L> {
    fn roll_in(&self, _iteration: u32, learned: bool) -> Result<(f64, Labels), StepError> {
        learner_drives_once_learned(learned)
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

    fn gate(&self) -> Option<Gate<'_, L::Model>> {
        Some(Gate::Takeover {
            margin: self.margin,
        })
    }
}

/// One member of the ensemble: its resample of the aggregate, grown by appending as the
/// aggregate grows (so the learner's warm start stays valid), and its warm start.
struct Member<L: Learner> {
    data: Option<Dataset>,
    warm: L::Warm,
}

/// EnsembleDAgger's state: the policy's fit on the aggregate and the ensemble's members.
pub(super) struct EnsembleDagger<L: Learner> {
    share: f64,
    fit: OnAggregate<L>,
    update: Update,
    members: Vec<Member<L>>,
    /// The members' latest fits, in member order (empty before the first fit), for the gate.
    fitted: Vec<LearnedPolicy<L::Model>>,
}

impl<L: Learner> EnsembleDagger<L> {
    pub(super) fn new(share: f64, members: usize, update: Update) -> Self {
        EnsembleDagger {
            share,
            fit: OnAggregate::new(update),
            update,
            members: (0..members)
                .map(|_| Member {
                    data: None,
                    warm: L::Warm::default(),
                })
                .collect(),
            fitted: Vec::new(),
        }
    }
}

/// How often row `row` of `batch` enters member `member`'s resample: a Poisson(1) count (the
/// online bootstrap), drawn from the row's own episode, step and iteration so that it does not
/// depend on how the batch was collected.
fn resample_count(batch: &Dataset, row: usize, member: usize, seed: u64) -> usize {
    let p = batch.provenance(row);
    let mut rng = seed::rng(
        seed,
        &[
            seed::salt::RESAMPLE,
            member as u64,
            u64::from(p.iteration),
            p.episode,
            u64::from(p.step),
        ],
    );
    // Knuth's product of uniforms: the count of draws before it falls below e^-1.
    let limit = (-1.0f64).exp();
    let mut product: f64 = rng.random();
    let mut count = 0;
    while product > limit {
        count += 1;
        product *= rng.random::<f64>();
    }
    count
}

impl<L: Learner> Procedure<L> for EnsembleDagger<L> {
    fn roll_in(&self, _iteration: u32, learned: bool) -> Result<(f64, Labels), StepError> {
        learner_drives_once_learned(learned)
    }

    fn fit(
        &mut self,
        learner: &L,
        batch: &Dataset,
        aggregate: &Dataset,
        seed: u64,
    ) -> Result<LearnedPolicy<L::Model>, StepError> {
        let policy = self.fit.fit(learner, batch, aggregate, seed)?;
        let (update, last_fits) = (self.update, &self.fitted);
        let fitted: Vec<Result<LearnedPolicy<L::Model>, StepError>> = self
            .members
            .par_iter_mut()
            .enumerate()
            .map(|(k, member)| {
                let rows: Vec<usize> = (0..batch.len())
                    .flat_map(|r| std::iter::repeat_n(r, resample_count(batch, r, k, seed)))
                    .collect();
                let drawn = batch.select(rows);
                let data = member.data.get_or_insert_with(|| {
                    Dataset::new(batch.feature_space(), batch.action_space())
                });
                data.append(&drawn);
                let member_seed = seed::derive(seed, &[seed::salt::RESAMPLE, k as u64]);
                // A resample that drew nothing new keeps the member's last fit (an online
                // learner refuses an empty batch; a refit would fit the same rows again).
                if let (true, Some(last)) = (drawn.is_empty(), last_fits.get(k)) {
                    return Ok(last.clone());
                }
                if data.is_empty() {
                    return Err(StepError::NoData);
                }
                let model = match update {
                    Update::Refit => learner.fit(data, &mut member.warm, member_seed)?,
                    Update::Online => learner.update(&drawn, &mut member.warm, member_seed)?,
                };
                Ok(LearnedPolicy::Single(std::sync::Arc::new(model)))
            })
            .collect();
        self.fitted = fitted.into_iter().collect::<Result<_, _>>()?;
        Ok(policy)
    }

    fn picks_on_validation(&self) -> bool {
        true
    }

    fn gate(&self) -> Option<Gate<'_, L::Model>> {
        (!self.fitted.is_empty()).then_some(Gate::Uncertain {
            members: &self.fitted,
            share: self.share,
        })
    }
}
