//! Ridge regression for a continuous action (kart steering), or several real numbers at once
//! (a Gymnasium `Box` action), solved exactly with faer.
//!
//! Minimises `(1/n) sum_i (w.x_i + b - y_i)^2 + (lambda/2) |w|^2` for each output, the
//! intercept unpenalised. It keeps the sufficient statistics (`n`, `sum x`, `sum y`, `X^T X`,
//! `X^T y`), so a refit on a grown aggregate reads only the new rows and solves one `d x d`
//! system (with a right-hand side per output).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt;
use faer::linalg::matmul::triangular::{self, BlockStructure};
use faer::{Accum, Mat, MatRef, Par};
use imitation::{
    Action, ActionSpace, Dataset, FeatureRow, FeatureSpace, LearnError, Learner, Policy, Reals,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{check_parameter, check_rows, LearnerError};

const NAME: &str = "ridge";
/// Rows converted to f64 at a time while accumulating `X^T X` (bounds memory at 8 x d x this).
/// With 256-column blocks, chunks of 512 rows were measured about 13% faster than 2,048 rows and
/// 96 columns on the `bench learners` ridge shape, side by side (a chunk of the kart's 1,427
/// augmented columns is then 5.8 MB).
const ROW_CHUNK: usize = 512;
/// Columns of `X^T X` per parallel task. Fixed, so that sums are the same whatever the thread
/// count (the sums do not depend on the blocking either: the weights are bit-identical with 96,
/// 128, 192, 256 or 384, and with chunks of 256 to 4,096 rows, in `bench learners`).
const COLUMN_BLOCK: usize = 256;

/// Ridge regression settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ridge {
    /// The regularisation.
    pub lambda: f64,
}

impl Ridge {
    /// The regularisation unless a task says otherwise (the kart's `ridge_lambda`, Python's
    /// `train(learner="ridge")`): declared once, here.
    pub const DEFAULT_LAMBDA: f64 = 1e-3;
}

impl Default for Ridge {
    fn default() -> Self {
        Ridge {
            lambda: Ridge::DEFAULT_LAMBDA,
        }
    }
}

/// A fitted linear model `y = w.x + b`; for an action of several numbers, one such model a
/// number (the first in `weights` and `bias`, the others in `further`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RidgeModel {
    /// A weight per feature.
    pub weights: Vec<f64>,
    /// The intercept.
    pub bias: f64,
    /// The outputs after the first, for an action of several numbers (empty for one; a
    /// one-number model's file does not name it).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub further: Vec<LinearOutput>,
}

/// One output of a [`RidgeModel`] of several: `y = w.x + b`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinearOutput {
    /// A weight per feature.
    pub weights: Vec<f64>,
    /// The intercept.
    pub bias: f64,
}

impl RidgeModel {
    /// The (first) output's prediction for `x`.
    pub fn predict(&self, x: FeatureRow<'_>) -> f64 {
        x.dot(&self.weights) + self.bias
    }

    /// The numbers the model predicts: one, or several.
    pub fn outputs(&self) -> usize {
        1 + self.further.len()
    }

    /// The action space the model acts in.
    pub fn action_space(&self) -> ActionSpace {
        match self.outputs() {
            1 => ActionSpace::Continuous,
            n => ActionSpace::Reals(n as u8),
        }
    }
}

impl Policy for RidgeModel {
    fn act(&self, features: FeatureRow<'_>) -> Action {
        let first = self.predict(features) as f32;
        if self.further.is_empty() {
            return Action::Continuous(first);
        }
        let mut values = vec![first];
        values.extend(
            self.further
                .iter()
                .map(|o| (features.dot(&o.weights) + o.bias) as f32),
        );
        Action::Reals(Reals::new(&values).expect("a model of at most MAX_REALS outputs"))
    }
}

/// Sufficient statistics of the rows seen so far: the lower triangle of `A^T A` for the
/// augmented rows `a = [x, 1, y]` (`y` a label's numbers), which holds `X^T X`, `sum x`,
/// `X^T y`, `n` and `sum y` at once.
#[derive(Clone, Debug, Default)]
pub struct RidgeStats {
    rows: usize,
    dim: usize,
    /// The numbers each label holds (1 for a continuous action).
    outputs: usize,
    /// Column blocks of the lower triangle: block `k` holds rows `k*B..d+2` of columns
    /// `k*B..(k+1)*B`.
    gram: Vec<Mat<f64>>,
}

impl RidgeStats {
    fn new(dim: usize, outputs: usize) -> RidgeStats {
        let width = dim + 1 + outputs;
        let gram = (0..width.div_ceil(COLUMN_BLOCK))
            .map(|k| {
                let start = k * COLUMN_BLOCK;
                Mat::zeros(width - start, COLUMN_BLOCK.min(width - start))
            })
            .collect();
        RidgeStats {
            rows: 0,
            dim,
            outputs,
            gram,
        }
    }

    /// Entry `(row, col)`, `row >= col`, of the augmented Gram matrix.
    fn at(&self, row: usize, col: usize) -> f64 {
        let k = col / COLUMN_BLOCK;
        self.gram[k][(row - k * COLUMN_BLOCK, col - k * COLUMN_BLOCK)]
    }

    /// Adds rows `from..` of a dense dataset.
    fn add_rows(&mut self, values: &[f32], labels: &[Action], from: usize) {
        let (d, outputs) = (self.dim, self.outputs);
        let width = d + 1 + outputs;
        let n = labels.len();
        let mut buffer = vec![0.0; width * ROW_CHUNK.min(n - from)];
        for start in (from..n).step_by(ROW_CHUNK) {
            let end = (start + ROW_CHUNK).min(n);
            // Column i of `rows_t` is augmented row start + i, converted in parallel (a tenth
            // of the time on one core otherwise).
            let columns = &mut buffer[..width * (end - start)];
            columns
                .par_chunks_mut(width)
                .zip(values[start * d..end * d].par_chunks(d))
                .zip(&labels[start..end])
                .for_each(|((column, row), label)| {
                    for (to, &from) in column.iter_mut().zip(row) {
                        *to = f64::from(from);
                    }
                    column[d] = 1.0;
                    for m in 0..outputs {
                        column[d + 1 + m] = label_value(label, m);
                    }
                });
            let rows_t = MatRef::from_column_major_slice(columns, width, end - start);
            self.gram.par_iter_mut().enumerate().for_each(|(k, block)| {
                let c0 = k * COLUMN_BLOCK;
                let c1 = c0 + block.ncols();
                let lhs = rows_t.subrows(c0, width - c0);
                let rhs = rows_t.subrows(c0, c1 - c0).transpose();
                // Only the top square of each block is on the diagonal: fill its lower
                // triangle, and the rectangle below it in full.
                let (mut top, mut below) = block.as_mut().split_at_row_mut(c1 - c0);
                triangular::matmul(
                    top.as_mut(),
                    BlockStructure::TriangularLower,
                    Accum::Add,
                    lhs.subrows(0, c1 - c0),
                    BlockStructure::Rectangular,
                    rhs,
                    BlockStructure::Rectangular,
                    1.0,
                    Par::Seq,
                );
                let lower = lhs.subrows(c1 - c0, width - c1);
                faer::linalg::matmul::matmul(below.as_mut(), Accum::Add, lower, rhs, 1.0, Par::Seq);
            });
        }
        self.rows += n - from;
    }

    /// Solves `(S/n + (lambda/2) I) w = c/n` with `S`, `c` the centred statistics (a `c` an
    /// output).
    fn solve(&self, lambda: f64) -> Result<RidgeModel, LearnerError> {
        let (d, outputs) = (self.dim, self.outputs);
        let n = self.at(d, d);
        let mean: Vec<f64> = (0..d).map(|j| self.at(d, j) / n).collect();
        let mean_y: Vec<f64> = (0..outputs).map(|m| self.at(d + 1 + m, d) / n).collect();
        let system = Mat::<f64>::from_fn(d, d, |i, j| {
            let (row, col) = (i.max(j), i.min(j));
            let centred = self.at(row, col) / n - mean[row] * mean[col];
            centred + if i == j { lambda / 2.0 } else { 0.0 }
        });
        let mut rhs = Mat::<f64>::from_fn(d, outputs, |j, m| {
            self.at(d + 1 + m, j) / n - mean[j] * mean_y[m]
        });
        // Sequential on purpose: faer's default parallelism splits the factorisation by the
        // thread count, and the weights then depend on it in the last bits (which the kart's
        // laps amplify into different results).
        let mut lower = system;
        let mut scratch = MemBuffer::new(llt::factor::cholesky_in_place_scratch::<f64>(
            d,
            Par::Seq,
            Default::default(),
        ));
        llt::factor::cholesky_in_place(
            lower.as_mut(),
            Default::default(),
            Par::Seq,
            MemStack::new(&mut scratch),
            Default::default(),
        )
        .map_err(|_| LearnerError::NotPositiveDefinite { learner: NAME })?;
        llt::solve::solve_in_place_with_conj(
            lower.as_ref(),
            faer::Conj::No,
            rhs.as_mut(),
            Par::Seq,
            MemStack::new(&mut MemBuffer::new(faer::dyn_stack::StackReq::EMPTY)),
        );
        let mut fitted = (0..outputs).map(|m| {
            let weights: Vec<f64> = (0..d).map(|j| rhs[(j, m)]).collect();
            let bias = mean_y[m] - weights.iter().zip(&mean).map(|(w, x)| w * x).sum::<f64>();
            LinearOutput { weights, bias }
        });
        let first = fitted.next().expect("one output at least");
        Ok(RidgeModel {
            weights: first.weights,
            bias: first.bias,
            further: fitted.collect(),
        })
    }
}

/// Number `m` of a label (NaN where it has none).
fn label_value(action: &Action, m: usize) -> f64 {
    match action {
        Action::Continuous(v) if m == 0 => f64::from(*v),
        Action::Reals(r) => r.as_slice().get(m).map_or(f64::NAN, |v| f64::from(*v)),
        _ => f64::NAN,
    }
}

impl Ridge {
    /// Checks the regularisation.
    pub fn check(&self) -> Result<(), LearnerError> {
        check_parameter(NAME, "lambda", "> 0", self.lambda, self.lambda > 0.0)
    }

    /// Fits on all of `data`, reading only the rows that `stats` has not seen.
    pub fn fit_incremental(
        &self,
        data: &Dataset,
        stats: &mut RidgeStats,
    ) -> Result<RidgeModel, LearnerError> {
        // A dataset this learner cannot fit is refused before the statistics are touched.
        let (dim, outputs) = self.check_kinds(data)?;
        let other_width = stats.rows > 0 && (stats.dim, stats.outputs) != (dim, outputs);
        if stats.rows > data.len() || other_width {
            // Not the same growing dataset: start over.
            *stats = RidgeStats::default();
        }
        let from = stats.rows;
        self.add_and_solve(data, (dim, outputs), from, stats)
    }

    /// Adds all of `batch` to `stats` and solves: the same model as [`Ridge::fit_incremental`]
    /// on the aggregate `batch` was appended to, bit for bit (the statistics are exact sums,
    /// taken in the same order), so ridge regression's online update is its refit.
    pub fn update_online(
        &self,
        batch: &Dataset,
        stats: &mut RidgeStats,
    ) -> Result<RidgeModel, LearnerError> {
        let shape = self.check_kinds(batch)?;
        self.add_and_solve(batch, shape, 0, stats)
    }

    /// Adds rows `from..` of `data` (checked by [`Ridge::check_kinds`]: `dim` features wide,
    /// labels of `outputs` numbers) to `stats` (afresh if they were of another shape) and
    /// solves.
    fn add_and_solve(
        &self,
        data: &Dataset,
        (dim, outputs): (usize, usize),
        from: usize,
        stats: &mut RidgeStats,
    ) -> Result<RidgeModel, LearnerError> {
        if stats.rows > 0 && (stats.dim, stats.outputs) != (dim, outputs) {
            // Not the same features or labels: start over.
            *stats = RidgeStats::default();
        }
        if stats.rows == 0 {
            *stats = RidgeStats::new(dim, outputs);
        }
        check_rows(NAME, data, from)?;
        if let Some((row, label)) = data.labels()[from..]
            .iter()
            .enumerate()
            .flat_map(|(i, a)| (0..outputs).map(move |m| (from + i, label_value(a, m))))
            .find(|(_, y)| !y.is_finite())
        {
            return Err(LearnerError::NonFiniteLabel {
                learner: NAME,
                row,
                label: label as f32,
            });
        }
        let values = data.dense_values().expect("dense features");
        stats.add_rows(values, data.labels(), from);
        stats.solve(self.lambda)
    }

    /// Checks the settings and that `data` has dense features and continuous actions (or
    /// actions of several real numbers); returns the features' width and the labels' numbers.
    fn check_kinds(&self, data: &Dataset) -> Result<(usize, usize), LearnerError> {
        self.check()?;
        let FeatureSpace::Dense { dim } = data.feature_space() else {
            return Err(LearnerError::WrongFeatures {
                learner: NAME,
                expected: "dense",
                found: data.feature_space(),
            });
        };
        match data.action_space() {
            ActionSpace::Continuous => Ok((dim, 1)),
            ActionSpace::Reals(n) if (1..=imitation::MAX_REALS).contains(&usize::from(n)) => {
                Ok((dim, usize::from(n)))
            }
            found => Err(LearnerError::WrongActions {
                learner: NAME,
                expected: "continuous",
                found,
            }),
        }
    }

    /// Fits on all of `data` from scratch.
    pub fn fit(&self, data: &Dataset) -> Result<RidgeModel, LearnerError> {
        self.fit_incremental(data, &mut RidgeStats::default())
    }
}

impl Learner for Ridge {
    type Model = RidgeModel;
    type Warm = RidgeStats;

    fn check(&self) -> Result<(), LearnError> {
        Ok(Ridge::check(self)?)
    }

    fn fit(
        &self,
        data: &Dataset,
        warm: &mut RidgeStats,
        _seed: u64,
    ) -> Result<RidgeModel, LearnError> {
        Ok(self.fit_incremental(data, warm)?)
    }

    fn update(
        &self,
        batch: &Dataset,
        warm: &mut RidgeStats,
        _seed: u64,
    ) -> Result<RidgeModel, LearnError> {
        Ok(self.update_online(batch, warm)?)
    }
}
