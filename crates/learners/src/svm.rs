//! Linear SVMs trained by stochastic gradient descent (Bottou's SGD on the hinge loss, with the
//! `1 / (lambda (t0 + t))` step of Pegasos), on sparse binary or dense rows. Several outputs
//! (the platformer's buttons) are independent binary SVMs, trained in parallel.
//!
//! Minimises `(lambda/2) |w|^2 + (1/n) sum_i max(0, 1 - y_i (w.x_i + b))`. The weight vector is
//! kept as `scale * v` so the shrinking step costs nothing on sparse rows.

use imitation::{
    seed, Action, ActionSpace, Dataset, FeatureRow, FeatureSpace, LearnError, Learner, Policy,
};
use rand::seq::SliceRandom;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{check_parameter, check_rows, LearnerError};

const NAME: &str = "linear SVM";

/// SGD settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SvmParams {
    /// The regularisation.
    pub lambda: f64,
    /// Passes over the data at most.
    pub max_epochs: u32,
    /// Stop once an epoch's objective (mean hinge loss seen in the epoch plus the regulariser)
    /// improves by less than this fraction of its best value, `patience` epochs running.
    pub tol: f64,
    /// Epochs without enough improvement before stopping.
    pub patience: u32,
    /// Start each fit on a growing aggregate from the previous fit's weights.
    pub warm_start: bool,
}

impl Default for SvmParams {
    fn default() -> Self {
        SvmParams {
            lambda: 1e-4,
            max_epochs: 100,
            tol: 1e-2,
            patience: 5,
            warm_start: false,
        }
    }
}

impl SvmParams {
    /// Checks every setting's range.
    pub fn check(&self) -> Result<(), LearnerError> {
        check_parameter(NAME, "lambda", "> 0", self.lambda, self.lambda > 0.0)?;
        check_parameter(
            NAME,
            "max_epochs",
            ">= 1",
            f64::from(self.max_epochs),
            self.max_epochs >= 1,
        )?;
        check_parameter(NAME, "tol", ">= 0", self.tol, self.tol >= 0.0)
    }
}

/// One binary linear classifier: `sign(w.x + b)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BinarySvm {
    /// A weight per feature.
    pub weights: Vec<f64>,
    /// The bias.
    pub bias: f64,
    /// SGD steps taken so far (for warm starts).
    pub steps: u64,
}

impl BinarySvm {
    /// The all-zero SVM of `dim` features.
    pub fn zeros(dim: usize) -> BinarySvm {
        BinarySvm {
            weights: vec![0.0; dim],
            bias: 0.0,
            steps: 0,
        }
    }

    /// The decision value `w . x + b` (positive: the button is held).
    pub fn decision(&self, x: FeatureRow<'_>) -> f64 {
        x.dot(&self.weights) + self.bias
    }
}

/// Trains one binary SVM on `rows` of `data` with targets `+1` / `-1`, starting from `start`.
pub fn train_binary(
    data: &Dataset,
    rows: &[usize],
    targets: &[f64],
    params: &SvmParams,
    start: BinarySvm,
    seed: u64,
) -> BinarySvm {
    train_binary_weighted(data, rows, targets, 1.0, params, start, seed)
}

/// [`train_binary`] with each row of target `+1` counted `positive_weight` times in the hinge
/// loss (its steps scaled by it; 1 is [`train_binary`] exactly).
pub fn train_binary_weighted(
    data: &Dataset,
    rows: &[usize],
    targets: &[f64],
    positive_weight: f64,
    params: &SvmParams,
    start: BinarySvm,
    seed: u64,
) -> BinarySvm {
    let lambda = params.lambda;
    let BinarySvm {
        weights: mut v,
        mut bias,
        mut steps,
    } = start;
    let mut scale = 1.0f64;
    // Bottou's and scikit-learn's choice of t0: the first step is about the size a weight
    // vector of norm 1/sqrt(lambda) would need.
    let typical = (1.0 / lambda.sqrt()).sqrt();
    let t0 = 1.0 / (lambda * typical);
    // Sparse rows update the bias more gently (as scikit-learn does), since it sees every row.
    let bias_rate = match data.feature_space() {
        FeatureSpace::SparseBinary { .. } => 0.01,
        FeatureSpace::Dense { .. } => 1.0,
    };
    let mut order: Vec<usize> = (0..rows.len()).collect();
    let mut rng = seed::rng(seed, &[]);
    let (mut best_loss, mut stale) = (f64::INFINITY, 0);
    for _epoch in 0..params.max_epochs {
        order.shuffle(&mut rng);
        let mut loss = 0.0;
        for &k in &order {
            let x = data.row(rows[k]);
            let y = targets[k];
            let eta = 1.0 / (lambda * (t0 + steps as f64));
            let margin = y * (scale * x.dot(&v) + bias);
            scale *= 1.0 - eta * lambda;
            if margin < 1.0 {
                let w = if y > 0.0 { positive_weight } else { 1.0 };
                loss += w * (1.0 - margin);
                let step = w * eta * y / scale;
                x.for_each(|j, value| v[j] += step * value);
                bias += w * bias_rate * eta * y;
            }
            steps += 1;
            if scale < 1e-9 {
                v.iter_mut().for_each(|w| *w *= scale);
                scale = 1.0;
            }
        }
        // Stop on the objective itself, regulariser included: on separable data the hinge part
        // alone reaches ~0 long before the weights have shrunk to the regularised optimum.
        let norm2: f64 = v.iter().map(|w| w * w).sum::<f64>() * scale * scale;
        let loss = loss / rows.len() as f64 + 0.5 * lambda * norm2;
        if loss > best_loss * (1.0 - params.tol) {
            stale += 1;
            if stale >= params.patience {
                break;
            }
        } else {
            stale = 0;
        }
        best_loss = best_loss.min(loss);
    }
    v.iter_mut().for_each(|w| *w *= scale);
    BinarySvm {
        weights: v,
        bias,
        steps,
    }
}

/// `+1` where button `k` is held in a row's label, `-1` elsewhere.
fn button_targets(data: &Dataset, k: usize) -> Vec<f64> {
    data.labels()
        .iter()
        .map(|a| match a {
            Action::Buttons(bits) if bits >> k & 1 == 1 => 1.0,
            _ => -1.0,
        })
        .collect()
}

/// Independent binary SVMs, one per output bit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinearSvmModel {
    /// One SVM per button.
    pub outputs: Vec<BinarySvm>,
}

impl LinearSvmModel {
    /// Bit `k` is set when output `k`'s decision value is positive.
    pub fn predict_bits(&self, x: FeatureRow<'_>) -> u32 {
        self.outputs.iter().enumerate().fold(0, |bits, (k, svm)| {
            if svm.decision(x) > 0.0 {
                bits | 1 << k
            } else {
                bits
            }
        })
    }
}

impl Policy for LinearSvmModel {
    fn act(&self, features: FeatureRow<'_>) -> Action {
        Action::Buttons(self.predict_bits(features))
    }
}

/// How each binary SVM is trained.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum Solver {
    /// Stochastic gradient descent ([`train_binary`]), on every row as it comes.
    #[default]
    Sgd,
    /// Dual coordinate descent to the exact optimum ([`train_binary_dual`]). On a growing
    /// aggregate each fit starts from the last fit's dual solution, so refits cost little more
    /// than the new rows (the multiclass learner also merges identical rows into one weighted
    /// row).
    Dual {
        /// Passes over the data at most.
        max_passes: u32,
        /// Stop when the projected gradients spread less than this.
        eps: f64,
    },
}

impl Solver {
    /// Checks the dual solver's settings (`learner` names the learner in errors).
    pub fn check(&self, learner: &'static str) -> Result<(), LearnerError> {
        if let Solver::Dual { max_passes, eps } = *self {
            check_parameter(
                learner,
                "max_passes",
                ">= 1",
                f64::from(max_passes),
                max_passes >= 1,
            )?;
            check_parameter(learner, "eps", "> 0", eps, eps > 0.0)?;
        }
        Ok(())
    }

    /// The dual solver with LIBLINEAR's stopping tolerance (0.1) and at most 1,000 passes.
    pub const DUAL: Solver = Solver::Dual {
        max_passes: 1000,
        eps: 0.1,
    };
}

/// Buttons whose positive rows can be given their own weight ([`LinearSvm::positive_weights`]).
pub const WEIGHTED_BUTTONS: usize = 8;

/// Learner of one linear SVM per button.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinearSvm {
    /// `lambda` and the SGD settings.
    pub params: SvmParams,
    /// The solver.
    pub solver: Solver,
    /// How much each button's pressed rows count against its released ones (1: equally; a
    /// cost-sensitive SVM, LIBLINEAR's `-wi`, for a button whose presses are rare and costly to
    /// miss).
    #[serde(default = "unit_weights")]
    pub positive_weights: [f64; WEIGHTED_BUTTONS],
}

fn unit_weights() -> [f64; WEIGHTED_BUTTONS] {
    [1.0; WEIGHTED_BUTTONS]
}

impl Default for LinearSvm {
    fn default() -> LinearSvm {
        LinearSvm {
            params: SvmParams::default(),
            solver: Solver::default(),
            positive_weights: unit_weights(),
        }
    }
}

/// What a [`LinearSvm`] keeps between fits on a growing aggregate: the last model (SGD warm
/// starts) and each output's dual variables (the dual solver).
#[derive(Clone, Debug, Default)]
pub struct LinearSvmWarm {
    /// The last model (SGD's warm start).
    pub model: Option<LinearSvmModel>,
    alphas: Vec<Vec<f64>>,
}

impl LinearSvm {
    /// Checks the SVM and solver settings.
    pub fn check(&self) -> Result<(), LearnerError> {
        self.params.check()?;
        self.solver.check(NAME)?;
        for &w in &self.positive_weights {
            check_parameter(NAME, "positive_weights", "> 0", w, w.is_finite() && w > 0.0)?;
        }
        Ok(())
    }

    /// Checks the settings and that `data` has button actions and usable rows; returns the
    /// number of buttons.
    fn buttons_of(&self, data: &Dataset) -> Result<u8, LearnerError> {
        self.params.check()?;
        let ActionSpace::Buttons(n) = data.action_space() else {
            return Err(LearnerError::WrongActions {
                learner: NAME,
                expected: "button",
                found: data.action_space(),
            });
        };
        check_rows(NAME, data, 0)?;
        Ok(n)
    }

    /// Fits by dual coordinate descent, each output starting from its dual variables in `alphas`
    /// (rows past those start at 0), which are replaced by the new solution.
    pub fn fit_dual(
        &self,
        data: &Dataset,
        alphas: &mut Vec<Vec<f64>>,
        max_passes: u32,
        eps: f64,
        seed: u64,
    ) -> Result<LinearSvmModel, LearnerError> {
        check_parameter(NAME, "eps", "> 0", eps, eps > 0.0)?;
        let n = usize::from(self.buttons_of(data)?);
        alphas.resize(n, Vec::new());
        let rows: Vec<usize> = (0..data.len()).collect();
        let outputs = alphas
            .par_iter_mut()
            .enumerate()
            .map(|(k, alpha)| {
                let targets = button_targets(data, k);
                let pressed = self.positive_weights.get(k).copied().unwrap_or(1.0);
                let weights: Vec<f64> = targets
                    .iter()
                    .map(|&t| if t > 0.0 { pressed } else { 1.0 })
                    .collect();
                train_binary_dual(
                    data,
                    &rows,
                    &targets,
                    &weights,
                    self.params.lambda,
                    max_passes,
                    eps,
                    seed::derive(seed, &[k as u64]),
                    alpha,
                )
            })
            .collect();
        Ok(LinearSvmModel { outputs })
    }

    /// Fits by SGD, starting from `warm` (the last model) when the settings ask for it.
    pub fn fit_warm(
        &self,
        data: &Dataset,
        warm: &mut Option<LinearSvmModel>,
        seed: u64,
    ) -> Result<LinearSvmModel, LearnerError> {
        let n = self.buttons_of(data)?;
        let dim = data.feature_space().dim();
        let rows: Vec<usize> = (0..data.len()).collect();
        let outputs = (0..usize::from(n))
            .into_par_iter()
            .map(|k| {
                let targets = button_targets(data, k);
                let start = match warm.as_ref() {
                    Some(previous)
                        if self.params.warm_start && previous.outputs[k].weights.len() == dim =>
                    {
                        previous.outputs[k].clone()
                    }
                    _ => BinarySvm::zeros(dim),
                };
                train_binary_weighted(
                    data,
                    &rows,
                    &targets,
                    self.positive_weights.get(k).copied().unwrap_or(1.0),
                    &self.params,
                    start,
                    seed::derive(seed, &[k as u64]),
                )
            })
            .collect();
        let model = LinearSvmModel { outputs };
        *warm = Some(model.clone());
        Ok(model)
    }
}

impl Learner for LinearSvm {
    type Model = LinearSvmModel;
    type Warm = LinearSvmWarm;

    fn check(&self) -> Result<(), LearnError> {
        Ok(LinearSvm::check(self)?)
    }

    fn fit(
        &self,
        data: &Dataset,
        warm: &mut Self::Warm,
        seed: u64,
    ) -> Result<LinearSvmModel, LearnError> {
        Ok(match self.solver {
            Solver::Sgd => self.fit_warm(data, &mut warm.model, seed)?,
            Solver::Dual { max_passes, eps } => {
                self.fit_dual(data, &mut warm.alphas, max_passes, eps, seed)?
            }
        })
    }
}

/// Trains one binary SVM exactly, by dual coordinate descent (Hsieh et al. 2008, as in
/// LIBLINEAR's L1-loss solver): the same objective as [`train_binary`], with row `k` counted
/// `weights[k]` times (`(lambda/2)|w|^2 + (1/sum w) sum_k w_k hinge_k`), and the bias learned as
/// the weight of a constant feature. Stops when the projected gradients' spread falls under
/// `eps` or after `max_passes` passes. `alpha` holds the dual variables: given from an earlier
/// solution of a problem whose rows were a prefix of these (missing ones start at 0), it warm
/// starts the solver, and it returns the solution.
#[allow(clippy::too_many_arguments)]
pub fn train_binary_dual(
    data: &Dataset,
    rows: &[usize],
    targets: &[f64],
    weights: &[f64],
    lambda: f64,
    max_passes: u32,
    eps: f64,
    seed: u64,
    alpha: &mut Vec<f64>,
) -> BinarySvm {
    let dim = data.feature_space().dim();
    let total: f64 = weights.iter().sum();
    let upper: Vec<f64> = weights.iter().map(|w| w / (lambda * total)).collect();
    // Diagonal of the dual Hessian: |x|^2 plus 1 for the bias feature.
    let diag: Vec<f64> = rows
        .iter()
        .map(|&r| {
            let mut q = 1.0;
            data.row(r).for_each(|_, v| q += v * v);
            q
        })
        .collect();
    let n = rows.len();
    alpha.resize(n, 0.0);
    let mut w = vec![0.0f64; dim];
    let mut bias = 0.0f64;
    for k in 0..n {
        alpha[k] = alpha[k].clamp(0.0, upper[k]);
        if alpha[k] > 0.0 {
            let step = alpha[k] * targets[k];
            data.row(rows[k]).for_each(|j, v| w[j] += step * v);
            bias += step;
        }
    }
    let mut index: Vec<usize> = (0..n).collect();
    let mut rng = seed::rng(seed, &[]);
    let mut steps = 0u64;
    // Shrinking, as LIBLINEAR does: rows whose multiplier sits at a bound and whose gradient
    // says it will stay there leave the active set; all come back for a final check.
    let mut active = n;
    let (mut pg_max_old, mut pg_min_old) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut passes = 0;
    while passes < max_passes {
        passes += 1;
        index[..active].shuffle(&mut rng);
        let (mut pg_max, mut pg_min) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut s = 0;
        while s < active {
            let k = index[s];
            let x = data.row(rows[k]);
            let y = targets[k];
            let g = y * (x.dot(&w) + bias) - 1.0;
            steps += 1;
            let pg = if alpha[k] == 0.0 {
                if g > pg_max_old {
                    active -= 1;
                    index.swap(s, active);
                    continue;
                }
                g.min(0.0)
            } else if alpha[k] >= upper[k] {
                if g < pg_min_old {
                    active -= 1;
                    index.swap(s, active);
                    continue;
                }
                g.max(0.0)
            } else {
                g
            };
            pg_max = pg_max.max(pg);
            pg_min = pg_min.min(pg);
            if pg.abs() > 1e-12 {
                let old = alpha[k];
                alpha[k] = (old - g / diag[k]).clamp(0.0, upper[k]);
                let step = (alpha[k] - old) * y;
                x.for_each(|j, v| w[j] += step * v);
                bias += step;
            }
            s += 1;
        }
        if pg_max - pg_min <= eps {
            if active == n {
                break;
            }
            active = n;
            (pg_max_old, pg_min_old) = (f64::INFINITY, f64::NEG_INFINITY);
            continue;
        }
        pg_max_old = if pg_max <= 0.0 { f64::INFINITY } else { pg_max };
        pg_min_old = if pg_min >= 0.0 {
            f64::NEG_INFINITY
        } else {
            pg_min
        };
    }
    BinarySvm {
        weights: w,
        bias,
        steps,
    }
}
