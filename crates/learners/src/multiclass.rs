//! Multiclass linear SVMs by reduction to binary ones: all pairs (one-vs-one, with voting) or
//! one-vs-rest. Weights are stored feature-major, so scoring a row adds one short contiguous
//! vector per set feature (325 pair models for 26 classes).

use imitation::{seed, Action, ActionSpace, Dataset, FeatureRow, LearnError, Learner, Policy};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{check_rows, LearnerError};
use crate::svm::{train_binary, BinarySvm, SvmParams};

const NAME: &str = "multiclass SVM";
/// Bias given to a pair model with one empty class, so that it always votes for the other.
const ABSENT_CLASS_BIAS: f64 = 1e6;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Reduction {
    /// One binary SVM per pair of classes; the class with most votes wins.
    OneVsOne,
    /// One binary SVM per class against the rest; the highest score wins.
    OneVsRest,
}

/// A fitted multiclass model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MulticlassModel {
    pub reduction: Reduction,
    pub classes: u32,
    pub dim: usize,
    /// `weights[j * models + m]`: weight of feature `j` in binary model `m`.
    pub weights: Vec<f64>,
    pub bias: Vec<f64>,
}

/// The pairs `(a, b)`, `a < b`, in the order of the one-vs-one models.
pub fn pairs(classes: u32) -> Vec<(u32, u32)> {
    (0..classes)
        .flat_map(|a| (a + 1..classes).map(move |b| (a, b)))
        .collect()
}

impl MulticlassModel {
    fn models(&self) -> usize {
        self.bias.len()
    }

    /// Decision values of every binary model.
    pub fn scores(&self, x: FeatureRow<'_>) -> Vec<f64> {
        let m = self.models();
        let mut scores = self.bias.clone();
        x.for_each(|j, value| {
            let column = &self.weights[j * m..(j + 1) * m];
            scores
                .iter_mut()
                .zip(column)
                .for_each(|(s, w)| *s += value * w);
        });
        scores
    }

    /// The predicted class. One-vs-one ties in votes go to the larger summed margin, then to the
    /// smaller class; one-vs-rest ties to the smaller class.
    pub fn predict(&self, x: FeatureRow<'_>) -> u32 {
        let scores = self.scores(x);
        let k = self.classes as usize;
        match self.reduction {
            Reduction::OneVsRest => argmax(&scores.iter().map(|&s| (s, 0.0)).collect::<Vec<_>>()),
            Reduction::OneVsOne => {
                let mut tally = vec![(0.0f64, 0.0f64); k];
                for ((a, b), s) in pairs(self.classes).into_iter().zip(&scores) {
                    let winner = if *s > 0.0 { a } else { b };
                    tally[winner as usize].0 += 1.0;
                    tally[a as usize].1 += s;
                    tally[b as usize].1 -= s;
                }
                argmax(&tally)
            }
        }
    }
}

/// Index of the largest `(primary, secondary)` pair, the first of equals.
fn argmax(keys: &[(f64, f64)]) -> u32 {
    let mut best = 0;
    for (i, key) in keys.iter().enumerate().skip(1) {
        if key.0 > keys[best].0 || (key.0 == keys[best].0 && key.1 > keys[best].1) {
            best = i;
        }
    }
    best as u32
}

impl Policy for MulticlassModel {
    fn act(&self, features: FeatureRow<'_>) -> Action {
        Action::Class(self.predict(features))
    }
}

/// Learner of a multiclass linear SVM.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Multiclass {
    pub reduction: Reduction,
    pub params: SvmParams,
}

impl Default for Multiclass {
    fn default() -> Self {
        Multiclass {
            reduction: Reduction::OneVsOne,
            params: SvmParams::default(),
        }
    }
}

impl Multiclass {
    pub fn fit(&self, data: &Dataset, seed: u64) -> Result<MulticlassModel, LearnerError> {
        self.params.check()?;
        let ActionSpace::Classes(classes) = data.action_space() else {
            return Err(LearnerError::WrongActions {
                learner: NAME,
                expected: "class",
                found: data.action_space(),
            });
        };
        check_rows(NAME, data, 0)?;
        let dim = data.feature_space().dim();
        let labels: Vec<u32> = data
            .labels()
            .iter()
            .map(|a| a.as_class().unwrap_or(u32::MAX))
            .collect();
        let mut by_class: Vec<Vec<usize>> = vec![Vec::new(); classes as usize];
        for (row, &c) in labels.iter().enumerate() {
            if let Some(rows) = by_class.get_mut(c as usize) {
                rows.push(row);
            }
        }
        let problems: Vec<(Vec<usize>, Vec<f64>)> = match self.reduction {
            Reduction::OneVsOne => pairs(classes)
                .into_iter()
                .map(|(a, b)| {
                    let (pos, neg) = (&by_class[a as usize], &by_class[b as usize]);
                    let mut rows: Vec<usize> = pos.iter().chain(neg).copied().collect();
                    rows.sort_unstable();
                    let targets = rows
                        .iter()
                        .map(|&r| if labels[r] == a { 1.0 } else { -1.0 })
                        .collect();
                    (rows, targets)
                })
                .collect(),
            Reduction::OneVsRest => (0..classes)
                .map(|c| {
                    (
                        (0..data.len()).collect(),
                        labels
                            .iter()
                            .map(|&l| if l == c { 1.0 } else { -1.0 })
                            .collect(),
                    )
                })
                .collect(),
        };
        let models: Vec<BinarySvm> = problems
            .par_iter()
            .enumerate()
            .map(|(m, (rows, targets))| {
                let positives = targets.iter().filter(|&&t| t > 0.0).count();
                if positives == 0 || positives == rows.len() {
                    // One side has no rows: answer the side that has them.
                    let bias = match (rows.is_empty(), positives) {
                        (true, _) => 0.0,
                        (false, 0) => -ABSENT_CLASS_BIAS,
                        _ => ABSENT_CLASS_BIAS,
                    };
                    return BinarySvm {
                        weights: vec![0.0; dim],
                        bias,
                        steps: 0,
                    };
                }
                train_binary(
                    data,
                    rows,
                    targets,
                    &self.params,
                    BinarySvm::zeros(dim),
                    seed::derive(seed, &[m as u64]),
                )
            })
            .collect();
        let m = models.len();
        let mut weights = vec![0.0; dim * m];
        for (k, model) in models.iter().enumerate() {
            for (j, &w) in model.weights.iter().enumerate() {
                weights[j * m + k] = w;
            }
        }
        Ok(MulticlassModel {
            reduction: self.reduction,
            classes,
            dim,
            weights,
            bias: models.iter().map(|s| s.bias).collect(),
        })
    }
}

impl Learner for Multiclass {
    type Model = MulticlassModel;
    type Warm = ();

    fn fit(
        &self,
        data: &Dataset,
        _warm: &mut (),
        seed: u64,
    ) -> Result<MulticlassModel, LearnError> {
        Ok(Multiclass::fit(self, data, seed)?)
    }
}
