//! Multiclass linear SVMs by reduction to binary ones: all pairs (one-vs-one, with voting) or
//! one-vs-rest. Weights are stored feature-major, so scoring a row adds one short contiguous
//! vector per set feature (325 pair models for 26 classes).

use imitation::{seed, Action, ActionSpace, Dataset, FeatureRow, LearnError, Learner, Policy};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{check_rows, LearnerError};
pub use crate::svm::Solver;
use crate::svm::{train_binary, train_binary_dual, BinarySvm, OnlineBinary, SvmParams};
use std::collections::HashMap;

const NAME: &str = "multiclass SVM";
/// Bias given to a pair model with one empty class, so that it always votes for the other.
const ABSENT_CLASS_BIAS: f64 = 1e6;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
/// How classes reduce to binary SVMs.
pub enum Reduction {
    /// One binary SVM per pair of classes; the class with most votes wins.
    OneVsOne,
    /// One binary SVM per class against the rest; the highest score wins.
    OneVsRest,
}

/// A fitted multiclass model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MulticlassModel {
    /// The reduction.
    pub reduction: Reduction,
    /// The number of classes.
    pub classes: u32,
    /// The number of features.
    pub dim: usize,
    /// `weights[j * models + m]`: weight of feature `j` in binary model `m`.
    pub weights: Vec<f64>,
    /// Each binary model's bias.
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
    /// The reduction.
    pub reduction: Reduction,
    /// `lambda` and the SGD settings.
    pub params: SvmParams,
    /// How each binary SVM is trained.
    pub solver: Solver,
}

impl Default for Multiclass {
    fn default() -> Self {
        Multiclass {
            reduction: Reduction::OneVsOne,
            params: SvmParams::default(),
            solver: Solver::Sgd,
        }
    }
}

/// What a dual-solver fit keeps for the next fit on a grown aggregate: the distinct rows with
/// their counts, and each binary problem's dual variables; or, updated online, each binary
/// problem's model.
#[derive(Clone, Debug, Default)]
pub struct MulticlassWarm {
    rows_seen: usize,
    distinct: Option<Dataset>,
    counts: Vec<f64>,
    index: HashMap<Vec<u32>, usize>,
    alphas: Vec<Vec<f64>>,
    online: Vec<OnlineProblem>,
    /// Every row the online updates have seen (the dual solver revisits some of them).
    seen: Option<Dataset>,
}

/// Bit-exact key of a row and its label.
fn row_key(data: &Dataset, i: usize) -> Vec<u32> {
    let mut key = vec![data.label(i).as_class().unwrap_or(u32::MAX)];
    match data.row(i) {
        FeatureRow::Sparse(set) => key.extend_from_slice(set),
        FeatureRow::Dense(values) => key.extend(values.iter().map(|v| v.to_bits())),
    }
    key
}

impl MulticlassWarm {
    /// Merges rows `rows_seen..` of `data` into the distinct rows.
    fn absorb(&mut self, data: &Dataset) {
        let distinct = self
            .distinct
            .get_or_insert_with(|| Dataset::new(data.feature_space(), data.action_space()));
        for i in self.rows_seen..data.len() {
            let key = row_key(data, i);
            match self.index.get(&key) {
                Some(&k) => self.counts[k] += 1.0,
                None => {
                    self.index.insert(key, distinct.len());
                    distinct.push(data.row(i), data.label(i), *data.provenance(i));
                    self.counts.push(1.0);
                }
            }
        }
        self.rows_seen = data.len();
    }
}

/// The binary problems of a reduction: for each, its rows of `labels` and their targets (+1/-1).
fn problems(reduction: Reduction, classes: u32, labels: &[u32]) -> Vec<(Vec<usize>, Vec<f64>)> {
    let mut by_class: Vec<Vec<usize>> = vec![Vec::new(); classes as usize];
    for (row, &c) in labels.iter().enumerate() {
        if let Some(rows) = by_class.get_mut(c as usize) {
            rows.push(row);
        }
    }
    match reduction {
        Reduction::OneVsOne => pairs(classes)
            .into_iter()
            .map(|(a, b)| {
                let mut rows: Vec<usize> = by_class[a as usize]
                    .iter()
                    .chain(&by_class[b as usize])
                    .copied()
                    .collect();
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
                    (0..labels.len()).collect(),
                    labels
                        .iter()
                        .map(|&l| if l == c { 1.0 } else { -1.0 })
                        .collect(),
                )
            })
            .collect(),
    }
}

impl Multiclass {
    /// Checks the SVM and solver settings.
    pub fn check(&self) -> Result<(), LearnerError> {
        self.params.check()?;
        self.solver.check(NAME)
    }

    /// Fits afresh on all of `data`.
    pub fn fit(&self, data: &Dataset, seed: u64) -> Result<MulticlassModel, LearnerError> {
        self.fit_warm(data, &mut MulticlassWarm::default(), seed)
    }

    /// Fits on all of `data`; with the dual solver, reuses what `warm` kept of its first rows.
    pub fn fit_warm(
        &self,
        data: &Dataset,
        warm: &mut MulticlassWarm,
        seed: u64,
    ) -> Result<MulticlassModel, LearnerError> {
        let classes = self.classes_of(data)?;
        let dim = data.feature_space().dim();
        if warm.rows_seen > data.len()
            || warm
                .distinct
                .as_ref()
                .is_some_and(|d| d.feature_space() != data.feature_space())
        {
            *warm = MulticlassWarm::default();
        }
        // The rows the binary problems read, and how many times each counts.
        let (rows_of, counts): (&Dataset, Vec<f64>) = match self.solver {
            Solver::Sgd => (data, vec![1.0; data.len()]),
            Solver::Dual { .. } => {
                warm.absorb(data);
                (
                    warm.distinct.as_ref().expect("absorbed"),
                    warm.counts.clone(),
                )
            }
        };
        let labels: Vec<u32> = rows_of
            .labels()
            .iter()
            .map(|a| a.as_class().expect("checked"))
            .collect();
        let problems = problems(self.reduction, classes, &labels);
        warm.alphas.resize(problems.len(), Vec::new());
        let models: Vec<(BinarySvm, Vec<f64>)> = problems
            .par_iter()
            .zip(std::mem::take(&mut warm.alphas))
            .enumerate()
            .map(|(m, ((rows, targets), alpha))| {
                let positives = targets.iter().filter(|&&t| t > 0.0).count();
                if positives == 0 || positives == rows.len() {
                    // One side has no rows: answer the side that has them.
                    let bias = match (rows.is_empty(), positives) {
                        (true, _) => 0.0,
                        (false, 0) => -ABSENT_CLASS_BIAS,
                        _ => ABSENT_CLASS_BIAS,
                    };
                    return (
                        BinarySvm {
                            weights: vec![0.0; dim],
                            bias,
                            steps: 0,
                        },
                        Vec::new(),
                    );
                }
                let s = seed::derive(seed, &[m as u64]);
                // The problem's rows, copied together: the solver visits them many times in
                // random order, and scattered rows would miss the cache on every visit.
                let block = rows_of.select(rows.iter().copied());
                let local: Vec<usize> = (0..rows.len()).collect();
                match self.solver {
                    Solver::Sgd => (
                        train_binary(
                            &block,
                            &local,
                            targets,
                            &self.params,
                            BinarySvm::zeros(dim),
                            s,
                        ),
                        Vec::new(),
                    ),
                    Solver::Dual { max_passes, eps } => {
                        let weights: Vec<f64> = rows.iter().map(|&r| counts[r]).collect();
                        let mut alpha = alpha;
                        let svm = train_binary_dual(
                            &block,
                            &local,
                            targets,
                            &weights,
                            self.params.lambda,
                            max_passes,
                            eps,
                            s,
                            &mut alpha,
                        );
                        (svm, alpha)
                    }
                }
            })
            .collect();
        let (models, alphas): (Vec<BinarySvm>, Vec<Vec<f64>>) = models.into_iter().unzip();
        if matches!(self.solver, Solver::Dual { .. }) {
            warm.alphas = alphas;
        }
        Ok(self.assemble(classes, dim, &models))
    }

    /// Checks the settings and that `data` has class actions within range and usable rows;
    /// returns the number of classes.
    fn classes_of(&self, data: &Dataset) -> Result<u32, LearnerError> {
        self.check()?;
        let ActionSpace::Classes(classes) = data.action_space() else {
            return Err(LearnerError::WrongActions {
                learner: NAME,
                expected: "class",
                found: data.action_space(),
            });
        };
        check_rows(NAME, data, 0)?;
        if let Some((row, _)) = data
            .labels()
            .iter()
            .enumerate()
            .find(|(_, a)| !a.fits(data.action_space()))
        {
            return Err(LearnerError::BadLabel {
                learner: NAME,
                row,
                expected: "a class below the number of classes",
            });
        }
        Ok(classes)
    }

    /// The multiclass model of the binary ones, weights stored feature-major.
    fn assemble(&self, classes: u32, dim: usize, models: &[BinarySvm]) -> MulticlassModel {
        let m = models.len();
        let mut weights = vec![0.0; dim * m];
        for (k, model) in models.iter().enumerate() {
            for (j, &w) in model.weights.iter().enumerate() {
                weights[j * m + k] = w;
            }
        }
        MulticlassModel {
            reduction: self.reduction,
            classes,
            dim,
            weights,
            bias: models.iter().map(|s| s.bias).collect(),
        }
    }

    /// Updates each binary model with `batch` alone, from what `warm` kept of the updates
    /// before: by SGD from its last weights and step count, or by the dual solver with
    /// [`OnlineBinary::update_dual`], over the batch's rows of its problem (each row counted once, not
    /// merged with equal rows seen before). A problem that has seen rows of one side only
    /// answers that side, as a refit does.
    pub fn update_online(
        &self,
        batch: &Dataset,
        warm: &mut MulticlassWarm,
        seed: u64,
    ) -> Result<MulticlassModel, LearnerError> {
        let classes = self.classes_of(batch)?;
        let dim = batch.feature_space().dim();
        let labels: Vec<u32> = batch
            .labels()
            .iter()
            .map(|a| a.as_class().expect("checked"))
            .collect();
        let problems = problems(self.reduction, classes, &labels);
        let same_rows = warm.seen.as_ref().is_none_or(|d| {
            d.feature_space() == batch.feature_space() && d.action_space() == batch.action_space()
        });
        if !same_rows
            || warm.online.len() != problems.len()
            || warm
                .online
                .iter()
                .any(|p| p.binary.model().weights.len() != dim)
        {
            warm.seen = None;
            warm.online = vec![
                OnlineProblem {
                    binary: OnlineBinary::new(dim),
                    positives: 0,
                    negatives: 0,
                };
                problems.len()
            ];
        }
        // The dual solver revisits old rows: it keeps them.
        let offset = warm.seen.as_ref().map_or(0, Dataset::len);
        if matches!(self.solver, Solver::Dual { .. }) {
            warm.seen
                .get_or_insert_with(|| Dataset::new(batch.feature_space(), batch.action_space()))
                .append(batch);
        }
        let seen = warm.seen.as_ref();
        let replay = self.params.online_replay as usize;
        let models: Vec<BinarySvm> = problems
            .par_iter()
            .zip(warm.online.par_iter_mut())
            .enumerate()
            .map(|(m, ((rows, targets), state))| {
                let positives = targets.iter().filter(|&&t| t > 0.0).count();
                if !rows.is_empty() {
                    let s = seed::derive(seed, &[m as u64]);
                    match self.solver {
                        Solver::Sgd => {
                            // The problem's rows together: SGD visits them in random order.
                            let block = batch.select(rows.iter().copied());
                            let local: Vec<usize> = (0..rows.len()).collect();
                            state
                                .binary
                                .update_sgd(&block, &local, targets, 1.0, &self.params, s);
                        }
                        Solver::Dual { max_passes, eps } => {
                            let kept: Vec<usize> = rows.iter().map(|&r| offset + r).collect();
                            state.binary.update_dual(
                                seen.expect("kept for the dual solver"),
                                &kept,
                                targets,
                                &vec![1.0; rows.len()],
                                replay * rows.len(),
                                self.params.lambda,
                                max_passes,
                                eps,
                                s,
                            )?;
                        }
                    }
                }
                state.positives += positives as u64;
                state.negatives += (rows.len() - positives) as u64;
                let one_side = |bias| BinarySvm {
                    weights: vec![0.0; dim],
                    bias,
                    steps: 0,
                };
                Ok(match (state.positives, state.negatives) {
                    (0, 0) => one_side(0.0),
                    (0, _) => one_side(-ABSENT_CLASS_BIAS),
                    (_, 0) => one_side(ABSENT_CLASS_BIAS),
                    _ => state.binary.model().clone(),
                })
            })
            .collect::<Result<_, LearnerError>>()?;
        Ok(self.assemble(classes, dim, &models))
    }
}

/// One binary problem's online state: its model and how many rows of each side it has seen.
#[derive(Clone, Debug)]
struct OnlineProblem {
    binary: OnlineBinary,
    positives: u64,
    negatives: u64,
}

impl Multiclass {
    /// Fits afresh on `data`; with the dual solver, starts each binary problem from `hint`'s
    /// dual values for the rows it shares with the problem `hint` last solved. `hint` then holds
    /// this fit's solution.
    pub fn fit_hinted(
        &self,
        data: &Dataset,
        hint: &mut MulticlassWarm,
        seed: u64,
    ) -> Result<MulticlassModel, LearnerError> {
        let mut fresh = MulticlassWarm::default();
        if let (Solver::Dual { .. }, Some(old), ActionSpace::Classes(classes)) =
            (self.solver, hint.distinct.as_ref(), data.action_space())
        {
            if old.feature_space() == data.feature_space()
                && old.action_space() == data.action_space()
                && !data.is_empty()
            {
                fresh.absorb(data);
                let label_of = |d: &Dataset| -> Vec<u32> {
                    d.labels()
                        .iter()
                        .map(|a| a.as_class().unwrap_or(u32::MAX))
                        .collect()
                };
                let new_rows = fresh.distinct.as_ref().expect("absorbed");
                let was: Vec<Option<usize>> = (0..new_rows.len())
                    .map(|r| hint.index.get(&row_key(new_rows, r)).copied())
                    .collect();
                let old_problems = problems(self.reduction, classes, &label_of(old));
                let new_problems = problems(self.reduction, classes, &label_of(new_rows));
                fresh.alphas = old_problems
                    .iter()
                    .zip(&new_problems)
                    .zip(&hint.alphas)
                    .map(|(((old_rows, _), (rows, _)), old_alpha)| {
                        if old_alpha.len() != old_rows.len() {
                            return Vec::new();
                        }
                        // The old problem's rows are sorted: find each shared row by bisection.
                        rows.iter()
                            .map(|&r| {
                                was[r]
                                    .and_then(|o| old_rows.binary_search(&o).ok())
                                    .map_or(0.0, |p| old_alpha[p])
                            })
                            .collect()
                    })
                    .collect();
            }
        }
        let model = self.fit_warm(data, &mut fresh, seed)?;
        *hint = fresh;
        Ok(model)
    }
}

impl Learner for Multiclass {
    type Model = MulticlassModel;
    type Warm = MulticlassWarm;

    fn check(&self) -> Result<(), LearnError> {
        Ok(Multiclass::check(self)?)
    }

    fn fit(
        &self,
        data: &Dataset,
        warm: &mut MulticlassWarm,
        seed: u64,
    ) -> Result<MulticlassModel, LearnError> {
        Ok(self.fit_warm(data, warm, seed)?)
    }

    fn fit_fresh(
        &self,
        data: &Dataset,
        hint: &mut MulticlassWarm,
        seed: u64,
    ) -> Result<MulticlassModel, LearnError> {
        Ok(self.fit_hinted(data, hint, seed)?)
    }

    fn update(
        &self,
        batch: &Dataset,
        warm: &mut MulticlassWarm,
        seed: u64,
    ) -> Result<MulticlassModel, LearnError> {
        Ok(self.update_online(batch, warm, seed)?)
    }
}
