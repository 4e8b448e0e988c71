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
/// How many rows ahead of the one they learn from the solvers ask for a row to be brought into
/// cache: on `bench learners`' svm-sparse-4, 2 was faster than 4 or 8 and about as fast as 1.
const PREFETCH_AHEAD: usize = 2;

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
    /// Old rows the dual solver's online update revisits per new row ([`OnlineBinary::update_dual`];
    /// 0: the old rows' dual variables stay as they were).
    #[serde(default = "default_online_replay")]
    pub online_replay: u32,
}

fn default_online_replay() -> u32 {
    SvmParams::default().online_replay
}

impl Default for SvmParams {
    fn default() -> Self {
        SvmParams {
            lambda: SvmParams::DEFAULT_LAMBDA,
            max_epochs: 100,
            tol: 1e-2,
            patience: 5,
            warm_start: false,
            online_replay: 2,
        }
    }
}

impl SvmParams {
    /// The regularisation unless a task says otherwise (Mario's `svm_lambda`, OCR's
    /// `--lambda`, Python's `train` with an SVM): declared once, here.
    pub const DEFAULT_LAMBDA: f64 = 1e-4;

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
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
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
        for (position, &k) in order.iter().enumerate() {
            if let Some(&ahead) = order.get(position + PREFETCH_AHEAD) {
                data.prefetch_row(rows[ahead]);
            }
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
/// starts) and each output's dual variables (the dual solver); or, updated online, each
/// output's model and the rows' summed weights.
#[derive(Clone, Debug, Default)]
pub struct LinearSvmWarm {
    /// The last model (SGD's warm start).
    pub model: Option<LinearSvmModel>,
    alphas: Vec<Vec<f64>>,
    online: Vec<OnlineBinary>,
    /// Every row the online updates have seen (the dual solver revisits some of them).
    seen: Option<Dataset>,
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

impl LinearSvm {
    /// Updates each output with `batch` alone, from what `warm` kept of the updates before:
    /// by SGD, continuing from the last weights and step count over the new rows; by the dual
    /// solver, with [`OnlineBinary::update_dual`].
    pub fn update_online(
        &self,
        batch: &Dataset,
        warm: &mut LinearSvmWarm,
        seed: u64,
    ) -> Result<LinearSvmModel, LearnerError> {
        self.check()?;
        let n = usize::from(self.buttons_of(batch)?);
        let rows: Vec<usize> = (0..batch.len()).collect();
        // The dual solver revisits old rows: it keeps them, the batch's after the earlier ones.
        let mut kept_rows = rows.clone();
        if let Solver::Dual { .. } = self.solver {
            let seen = warm
                .seen
                .get_or_insert_with(|| Dataset::new(batch.feature_space(), batch.action_space()));
            if seen.feature_space() != batch.feature_space()
                || seen.action_space() != batch.action_space()
            {
                *seen = Dataset::new(batch.feature_space(), batch.action_space());
                warm.online.clear();
            }
            kept_rows.iter_mut().for_each(|r| *r += seen.len());
            seen.append(batch);
        }
        warm.online.resize(n, OnlineBinary::default());
        let seen = warm.seen.as_ref();
        let outputs = warm
            .online
            .par_iter_mut()
            .enumerate()
            .map(|(k, state)| {
                let targets = button_targets(batch, k);
                let pressed = self.positive_weights.get(k).copied().unwrap_or(1.0);
                let seed = seed::derive(seed, &[k as u64]);
                match self.solver {
                    Solver::Sgd => Ok(state
                        .update_sgd(batch, &rows, &targets, pressed, &self.params, seed)
                        .clone()),
                    Solver::Dual { max_passes, eps } => {
                        let weights: Vec<f64> = targets
                            .iter()
                            .map(|&t| if t > 0.0 { pressed } else { 1.0 })
                            .collect();
                        state
                            .update_dual(
                                seen.expect("kept for the dual solver"),
                                &kept_rows,
                                &targets,
                                &weights,
                                self.params.online_replay as usize * batch.len(),
                                self.params.lambda,
                                max_passes,
                                eps,
                                seed,
                            )
                            .cloned()
                    }
                }
            })
            .collect::<Result<_, _>>()?;
        Ok(LinearSvmModel { outputs })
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

    fn update(
        &self,
        batch: &Dataset,
        warm: &mut Self::Warm,
        seed: u64,
    ) -> Result<LinearSvmModel, LearnError> {
        Ok(self.update_online(batch, warm, seed)?)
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
    let steps = dual_descent(
        data, rows, targets, &upper, max_passes, eps, seed, alpha, &mut w, &mut bias,
    );
    BinarySvm {
        weights: w,
        bias,
        steps,
    }
}

/// One binary SVM's online state: the model so far, the summed weights of the rows it has
/// seen, and, for the dual solver, which rows of the kept data are its, with their targets,
/// weights and dual variables (to be revisited).
#[derive(Clone, Debug, Default)]
pub struct OnlineBinary {
    svm: BinarySvm,
    total: f64,
    rows: Vec<usize>,
    targets: Vec<f64>,
    weights: Vec<f64>,
    alphas: Vec<f64>,
}

impl OnlineBinary {
    /// The state before any update, for `dim` features.
    pub fn new(dim: usize) -> OnlineBinary {
        OnlineBinary {
            svm: BinarySvm::zeros(dim),
            ..OnlineBinary::default()
        }
    }

    /// The model so far.
    pub fn model(&self) -> &BinarySvm {
        &self.svm
    }

    /// Starts over if the model so far is not of `dim` features.
    fn fit_width(&mut self, dim: usize) {
        if self.svm.weights.len() != dim {
            *self = OnlineBinary::new(dim);
        }
    }

    /// Updates by SGD over `rows` of `data` alone (with their `targets`, pressed rows counted
    /// `positive_weight` times), continuing from the last weights and step count.
    pub fn update_sgd(
        &mut self,
        data: &Dataset,
        rows: &[usize],
        targets: &[f64],
        positive_weight: f64,
        params: &SvmParams,
        seed: u64,
    ) -> &BinarySvm {
        self.fit_width(data.feature_space().dim());
        let start = std::mem::take(&mut self.svm);
        self.svm = train_binary_weighted(data, rows, targets, positive_weight, params, start, seed);
        &self.svm
    }

    /// Updates by the dual solver with `new_rows` of `data` (the data kept so far, in which the
    /// rows of the earlier updates still stand where they were), with their `new_targets` and
    /// `new_weights`. The rows seen before keep their dual variables, rescaled by `old total /
    /// new total` so that they stay within their bounds (which rescales the weights they make);
    /// the new rows' variables start at 0; the solver then visits the new rows and `replay` old
    /// rows drawn afresh (whose variables move too). The features read are the new and the
    /// replayed rows' only, so the cost follows the new data; with `replay` 0 the old variables
    /// stay as they were. Arguments out of range (a row past `data`, a target other than -1
    /// or +1, a weight that is negative or not finite, lists of different lengths, `lambda`
    /// or `eps` not above 0, no pass) are refused, the state untouched.
    #[allow(clippy::too_many_arguments)]
    pub fn update_dual(
        &mut self,
        data: &Dataset,
        new_rows: &[usize],
        new_targets: &[f64],
        new_weights: &[f64],
        replay: usize,
        lambda: f64,
        max_passes: u32,
        eps: f64,
        seed: u64,
    ) -> Result<&BinarySvm, LearnerError> {
        check_parameter(NAME, "lambda", "> 0", lambda, lambda > 0.0)?;
        Solver::Dual { max_passes, eps }.check(NAME)?;
        for (what, n) in [
            ("new_targets", new_targets.len()),
            ("new_weights", new_weights.len()),
        ] {
            let range = "one for each new row";
            check_parameter(NAME, what, range, n as f64, n == new_rows.len())?;
        }
        let rows = data.len();
        // The earlier updates' rows too: `data` must be the data they were kept in.
        if let Some(&r) = self.rows.iter().max() {
            check_parameter(NAME, "data", "holding the earlier rows", r as f64, r < rows)?;
        }
        for &r in new_rows {
            check_parameter(NAME, "new_rows", "rows of the data", r as f64, r < rows)?;
        }
        for &t in new_targets {
            check_parameter(NAME, "new_targets", "-1 or +1", t, t == 1.0 || t == -1.0)?;
        }
        for &w in new_weights {
            check_parameter(NAME, "new_weights", ">= 0", w, w >= 0.0)?;
        }
        self.fit_width(data.feature_space().dim());
        let new_from = self.rows.len();
        self.rows.extend_from_slice(new_rows);
        self.targets.extend_from_slice(new_targets);
        self.weights.extend_from_slice(new_weights);
        let total = self.total + new_weights.iter().sum::<f64>();
        if total > 0.0 {
            let ratio = self.total / total;
            self.svm.weights.iter_mut().for_each(|w| *w *= ratio);
            self.svm.bias *= ratio;
            self.alphas.iter_mut().for_each(|a| *a *= ratio);
        }
        self.alphas.resize(self.rows.len(), 0.0);
        let mut rng = seed::rng(seed, &[seed::salt::REPLAY]);
        let mut visited: Vec<usize> = if replay >= new_from {
            (0..new_from).collect()
        } else {
            rand::seq::index::sample(&mut rng, new_from, replay).into_vec()
        };
        visited.sort_unstable();
        visited.extend(new_from..self.rows.len());
        let data_rows: Vec<usize> = visited.iter().map(|&p| self.rows[p]).collect();
        let targets: Vec<f64> = visited.iter().map(|&p| self.targets[p]).collect();
        let upper: Vec<f64> = visited
            .iter()
            .map(|&p| self.weights[p] / (lambda * total))
            .collect();
        let mut alpha: Vec<f64> = visited.iter().map(|&p| self.alphas[p]).collect();
        let steps = dual_descent(
            data,
            &data_rows,
            &targets,
            &upper,
            max_passes,
            eps,
            seed,
            &mut alpha,
            &mut self.svm.weights,
            &mut self.svm.bias,
        );
        for (&p, a) in visited.iter().zip(alpha) {
            self.alphas[p] = a;
        }
        self.svm.steps += steps;
        self.total = total;
        Ok(&self.svm)
    }
}

/// Dual coordinate descent over `rows`, whose dual variables `alpha` (within `[0, upper]`)
/// already make up their share of `w` and `bias` (with whatever else `w` holds); returns the
/// coordinate steps taken.
#[allow(clippy::too_many_arguments)]
fn dual_descent(
    data: &Dataset,
    rows: &[usize],
    targets: &[f64],
    upper: &[f64],
    max_passes: u32,
    eps: f64,
    seed: u64,
    alpha: &mut [f64],
    w: &mut [f64],
    bias: &mut f64,
) -> u64 {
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
            // The row two steps on, unless shrinking swaps it: a hint either way.
            if let Some(&ahead) = index[..active].get(s + PREFETCH_AHEAD) {
                data.prefetch_row(rows[ahead]);
            }
            let k = index[s];
            let x = data.row(rows[k]);
            let y = targets[k];
            let g = y * (x.dot(w) + *bias) - 1.0;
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
                *bias += step;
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
    steps
}
