//! What a trainer returns: one learned model, a stochastic mixture of them, or one per time step.

use std::sync::Arc;

use rand::Rng as _;

use crate::env::Policy;
use crate::seed::Rng;
use crate::space::{Action, FeatureRow};

/// A policy made of learned models only (the expert is never part of what a trainer returns).
#[derive(Debug)]
pub enum LearnedPolicy<M> {
    /// One model for every step (supervised, DAgger).
    Single(Arc<M>),
    /// A stochastic mixture (SMILe, SEARN): at each step, model `k` acts with probability
    /// `weights[k]`; the weights sum to 1.
    Mixture(Vec<(f64, Arc<M>)>),
    /// One model per time step (forward training); steps past the last use the last.
    PerStep(Vec<Arc<M>>),
}

impl<M> Clone for LearnedPolicy<M> {
    fn clone(&self) -> Self {
        match self {
            LearnedPolicy::Single(m) => LearnedPolicy::Single(Arc::clone(m)),
            LearnedPolicy::Mixture(parts) => LearnedPolicy::Mixture(parts.clone()),
            LearnedPolicy::PerStep(models) => LearnedPolicy::PerStep(models.clone()),
        }
    }
}

impl<M: Policy> LearnedPolicy<M> {
    /// A mixture from unnormalised weights, dropping zero weights. `None` if nothing is left.
    pub fn mixture(parts: &[(f64, Arc<M>)]) -> Option<LearnedPolicy<M>> {
        let total: f64 = parts.iter().map(|(w, _)| w).sum();
        let kept: Vec<(f64, Arc<M>)> = parts
            .iter()
            .filter(|(w, _)| *w > 0.0)
            .map(|(w, m)| (w / total, Arc::clone(m)))
            .collect();
        match kept.len() {
            0 => None,
            1 => Some(LearnedPolicy::Single(Arc::clone(&kept[0].1))),
            _ => Some(LearnedPolicy::Mixture(kept)),
        }
    }

    /// The action at time `step`; mixtures draw their component from `rng`.
    pub fn act(&self, features: FeatureRow<'_>, step: usize, rng: &mut Rng) -> Action {
        match self {
            LearnedPolicy::Single(model) => model.act(features),
            LearnedPolicy::Mixture(parts) => {
                let u: f64 = rng.random();
                let mut acc = 0.0;
                for (weight, model) in parts {
                    acc += weight;
                    if u < acc {
                        return model.act(features);
                    }
                }
                parts.last().expect("a mixture has parts").1.act(features)
            }
            LearnedPolicy::PerStep(models) => models[step.min(models.len() - 1)].act(features),
        }
    }

    /// Every model in the policy with its weight (1 for single and per-step models).
    pub fn models(&self) -> Vec<(f64, &M)> {
        match self {
            LearnedPolicy::Single(m) => vec![(1.0, m.as_ref())],
            LearnedPolicy::Mixture(parts) => parts.iter().map(|(w, m)| (*w, m.as_ref())).collect(),
            LearnedPolicy::PerStep(models) => models.iter().map(|m| (1.0, m.as_ref())).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed;

    struct Constant(u32);
    impl Policy for Constant {
        fn act(&self, _: FeatureRow<'_>) -> Action {
            Action::Class(self.0)
        }
    }

    #[test]
    fn mixture_picks_components_in_proportion() {
        let p = LearnedPolicy::mixture(&[
            (3.0, Arc::new(Constant(0))),
            (1.0, Arc::new(Constant(1))),
            (0.0, Arc::new(Constant(2))),
        ])
        .unwrap();
        assert_eq!(p.models().len(), 2, "zero weights are dropped");
        let mut rng = seed::rng(7, &[]);
        let n = 40_000;
        let ones = (0..n)
            .filter(|_| p.act(FeatureRow::Sparse(&[]), 0, &mut rng) == Action::Class(1))
            .count();
        let share = ones as f64 / n as f64;
        assert!((share - 0.25).abs() < 0.01, "share {share}");
    }

    #[test]
    fn per_step_uses_the_step_model_then_the_last() {
        let p = LearnedPolicy::PerStep(vec![Arc::new(Constant(0)), Arc::new(Constant(1))]);
        let mut rng = seed::rng(0, &[]);
        let acts: Vec<Action> = (0..4)
            .map(|t| p.act(FeatureRow::Sparse(&[]), t, &mut rng))
            .collect();
        assert_eq!(acts, [0, 1, 1, 1].map(Action::Class));
    }
}
