//! SMILe and SEARN: stochastic mixtures of the expert and the policies learned so far. Each
//! iteration rolls in with the current mixture (the expert's share included), fits one new
//! policy on that iteration's data, and mixes it in by the algorithm's rule; the policy
//! returned is the mixture without the expert.

use std::sync::Arc;

use super::{Algorithm, Procedure, StepError};
use crate::dataset::Dataset;
use crate::env::Learner;
use crate::policy::LearnedPolicy;
use crate::rollout::{Labels, MixtureDraw};

/// How SMILe's and SEARN's mixtures are drawn and their members fitted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MixtureRule {
    /// When the mixture draws who acts: at every decision (the definitions) or per episode.
    pub draw: MixtureDraw,
    /// Whether each new member is fitted on every iteration's data so far rather than on its
    /// own iteration's (the definitions: its own).
    pub fit_on_aggregate: bool,
}

/// Which mixture's update.
#[derive(Clone, Copy)]
pub(super) enum Rule {
    /// `pi_i = pi_{i-1} + alpha (1-alpha)^(i-1) (pihat_i - pi_0)`.
    Smile,
    /// `pi_i = (1 - alpha) pi_{i-1} + alpha pihat_i`.
    Searn,
}

/// Weights of the learned policies and of the expert in a SMILe or SEARN mixture after `n`
/// iterations: `(expert_weight, [weight of pihat_1..pihat_n])`; `None` for an algorithm that
/// is not a mixture.
pub fn mixture_weights(algorithm: &Algorithm, n: u32) -> Option<(f64, Vec<f64>)> {
    match *algorithm {
        Algorithm::Smile { alpha } => Some(weights(Rule::Smile, alpha, n)),
        Algorithm::Searn { alpha } => Some(weights(Rule::Searn, alpha, n)),
        _ => None,
    }
}

fn weights(rule: Rule, alpha: f64, n: u32) -> (f64, Vec<f64>) {
    let mut expert = 1.0;
    let mut learned: Vec<f64> = Vec::new();
    for i in 1..=n {
        match rule {
            Rule::Smile => {
                let w = alpha * (1.0 - alpha).powi(i as i32 - 1);
                learned.push(w);
                expert -= w;
            }
            Rule::Searn => {
                learned.iter_mut().for_each(|w| *w *= 1.0 - alpha);
                learned.push(alpha);
                expert *= 1.0 - alpha;
            }
        }
    }
    (expert.max(0.0), learned)
}

/// A mixture's state: its members so far.
pub(super) struct Mixture<L: Learner> {
    rule: Rule,
    alpha: f64,
    settings: MixtureRule,
    members: Vec<Arc<L::Model>>,
    hint: L::Warm,
}

impl<L: Learner> Mixture<L> {
    pub(super) fn new(rule: Rule, alpha: f64, settings: MixtureRule) -> Self {
        Mixture {
            rule,
            alpha,
            settings,
            members: Vec::new(),
            hint: L::Warm::default(),
        }
    }
}

impl<L: Learner> Procedure<L> for Mixture<L> {
    fn roll_in(&self, iteration: u32, _learned: bool) -> Result<(f64, Labels), StepError> {
        Ok((
            weights(self.rule, self.alpha, iteration - 1).0,
            Labels::Every,
        ))
    }

    fn fit(
        &mut self,
        learner: &L,
        batch: &Dataset,
        aggregate: &Dataset,
        seed: u64,
    ) -> Result<LearnedPolicy<L::Model>, StepError> {
        if batch.is_empty() {
            return Err(StepError::NoData);
        }
        let data = if self.settings.fit_on_aggregate {
            aggregate
        } else {
            batch
        };
        let model = learner.fit_fresh(data, &mut self.hint, seed)?;
        self.members.push(Arc::new(model));
        let (_, weights) = weights(self.rule, self.alpha, self.members.len() as u32);
        let parts: Vec<(f64, Arc<L::Model>)> = weights
            .into_iter()
            .zip(self.members.iter().cloned())
            .collect();
        LearnedPolicy::mixture(&parts).ok_or(StepError::NoData)
    }

    fn draw(&self) -> MixtureDraw {
        self.settings.draw
    }
}
