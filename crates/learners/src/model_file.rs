//! Saved models: a small JSON document with a format name and version, checked when loaded.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::multiclass::{pairs, MulticlassModel, Reduction};
use crate::ridge::RidgeModel;
use crate::svm::LinearSvmModel;

/// The `format` field of every model file.
pub const FORMAT: &str = "dagger-lab model";
/// The version this build writes and reads.
pub const VERSION: u32 = 1;

/// Any model the learners fit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SavedModel {
    /// A ridge regression.
    Ridge(RidgeModel),
    /// One linear SVM per button.
    LinearSvm(LinearSvmModel),
    /// A multiclass SVM.
    Multiclass(MulticlassModel),
}

impl SavedModel {
    /// How many features the model reads.
    pub fn features(&self) -> usize {
        match self {
            SavedModel::Ridge(m) => m.weights.len(),
            SavedModel::LinearSvm(m) => m.outputs.first().map_or(0, |o| o.weights.len()),
            SavedModel::Multiclass(m) => m.dim,
        }
    }

    /// The actions it chooses among: a number, one of its outputs' buttons, one of its classes.
    pub fn action_space(&self) -> imitation::ActionSpace {
        use imitation::ActionSpace;
        match self {
            SavedModel::Ridge(m) => m.action_space(),
            SavedModel::LinearSvm(m) => {
                ActionSpace::Buttons(u8::try_from(m.outputs.len()).unwrap_or(u8::MAX))
            }
            SavedModel::Multiclass(m) => ActionSpace::Classes(m.classes),
        }
    }
}

#[derive(Serialize, Deserialize)]
struct Header {
    format: String,
    version: u32,
}

#[derive(Serialize, Deserialize)]
struct Document {
    format: String,
    version: u32,
    model: SavedModel,
}

/// A model file that could not be written or read.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {problem}")]
pub struct ModelFileError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong.
    pub problem: String,
}

fn problem(path: &Path, problem: impl Into<String>) -> ModelFileError {
    ModelFileError {
        path: path.to_path_buf(),
        problem: problem.into(),
    }
}

fn located(e: &serde_json::Error) -> String {
    format!("line {}, column {}: {}", e.line(), e.column(), e)
}

/// Writes `model` to `path` as JSON, atomically.
pub fn save(path: &Path, model: &SavedModel) -> Result<(), ModelFileError> {
    let doc = Document {
        format: FORMAT.into(),
        version: VERSION,
        model: model.clone(),
    };
    write_json(path, &doc)
}

/// Writes `value` as JSON beside `path`, then renames it there: an interrupted save never
/// leaves half a file.
fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), ModelFileError> {
    let text = serde_json::to_string(value).map_err(|e| problem(path, e.to_string()))?;
    imitation::files::write_atomically(path, text.as_bytes())
        .map_err(|e| problem(path, format!("cannot write: {e}")))
}

/// The text of a model or policy file, bounded by [`imitation::files::MAX_INPUT_BYTES`].
fn read_model_text(path: &Path) -> Result<String, ModelFileError> {
    imitation::files::read_text_bounded(path, imitation::files::MAX_INPUT_BYTES)
        .map_err(|p| problem(path, p))
}

/// Reads a model written by [`save`], checking its shapes.
pub fn load(path: &Path) -> Result<SavedModel, ModelFileError> {
    let text = read_model_text(path)?;
    parse(&text).map_err(|p| problem(path, p))
}

/// Parses and checks the text of a model file.
pub fn parse(text: &str) -> Result<SavedModel, String> {
    let header: Header = serde_json::from_str(text)
        .map_err(|e| format!("not a dagger-lab model file: {}", located(&e)))?;
    if header.format != FORMAT {
        return Err(format!(
            "field `format` is {:?}, expected {FORMAT:?}",
            header.format
        ));
    }
    if header.version != VERSION {
        return Err(format!(
            "field `version` is {}, this build reads version {VERSION} (re-train or use a matching dagger-lab)",
            header.version
        ));
    }
    let doc: Document = serde_json::from_str(text).map_err(|e| located(&e))?;
    check(&doc.model)?;
    Ok(doc.model)
}

fn finite(field: &str, values: &[f64]) -> Result<(), String> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(format!("field `{field}`: entry {i} is not a finite number")),
        None => match values.iter().position(|v| v.abs() > MAX_WEIGHT) {
            // A sum of a few thousand such products would overflow to infinity, then NaN.
            Some(i) => Err(format!(
                "field `{field}`: entry {i} is {}, beyond +-{MAX_WEIGHT:e}, the largest a \
                 model's score can add up without overflowing",
                values[i]
            )),
            None => Ok(()),
        },
    }
}

/// The largest magnitude of a stored weight, bias or mixture weight.
pub const MAX_WEIGHT: f64 = 1e12;

/// The fields a policy file holds at its top level.
const POLICY_FIELDS: [&str; 4] = ["format", "version", "algorithm", "policy"];

/// Checks that the arrays of a model agree with each other.
fn check(model: &SavedModel) -> Result<(), String> {
    match model {
        SavedModel::Ridge(m) => {
            finite("weights", &m.weights)?;
            finite("bias", &[m.bias])?;
            if m.outputs() > imitation::MAX_REALS {
                return Err(format!(
                    "field `further`: {} outputs in all, at most {} are supported",
                    m.outputs(),
                    imitation::MAX_REALS
                ));
            }
            for (k, o) in m.further.iter().enumerate() {
                if o.weights.len() != m.weights.len() {
                    return Err(format!(
                        "field `further[{k}].weights`: {} values, `weights` has {}",
                        o.weights.len(),
                        m.weights.len()
                    ));
                }
                finite(&format!("further[{k}].weights"), &o.weights)?;
                finite(&format!("further[{k}].bias"), &[o.bias])?;
            }
            Ok(())
        }
        SavedModel::LinearSvm(m) => {
            let dim = m.outputs.first().map_or(0, |o| o.weights.len());
            for (k, o) in m.outputs.iter().enumerate() {
                if o.weights.len() != dim {
                    return Err(format!(
                        "field `outputs[{k}].weights`: {} values, output 0 has {dim}",
                        o.weights.len()
                    ));
                }
                finite(&format!("outputs[{k}].weights"), &o.weights)?;
            }
            Ok(())
        }
        SavedModel::Multiclass(m) => {
            let models = match m.reduction {
                Reduction::OneVsOne => pairs(m.classes).len(),
                Reduction::OneVsRest => m.classes as usize,
            };
            if m.classes < 2 {
                return Err(format!(
                    "field `classes` is {}, at least 2 are needed",
                    m.classes
                ));
            }
            if m.bias.len() != models {
                return Err(format!(
                    "field `bias`: {} values, expected {models} for {} classes",
                    m.bias.len(),
                    m.classes
                ));
            }
            if m.weights.len() != models * m.dim {
                return Err(format!(
                    "field `weights`: {} values, expected {} ({} features x {models} models)",
                    m.weights.len(),
                    models * m.dim,
                    m.dim
                ));
            }
            finite("weights", &m.weights).and(finite("bias", &m.bias))
        }
    }
}

/// The `format` field of every policy file.
pub const POLICY_FORMAT: &str = "dagger-lab policy";

/// A trained policy as saved: the algorithm that made it and its models.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SavedPolicy {
    /// The algorithm, as written in results files (`dagger`, `smile:0.1`).
    pub algorithm: String,
    /// Its models and how they act.
    pub policy: PolicyParts,
}

/// How a policy's models act (see [`imitation::LearnedPolicy`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PolicyParts {
    /// One model acts.
    Single {
        /// The model.
        model: SavedModel,
    },
    /// A model drawn per episode with these weights (SMILe, SEARN).
    Mixture {
        /// Each model's probability.
        weights: Vec<f64>,
        /// The models.
        models: Vec<SavedModel>,
    },
    /// One model per step (forward training).
    PerStep {
        /// The models, step by step.
        models: Vec<SavedModel>,
    },
}

#[derive(Serialize, Deserialize)]
struct PolicyDocument {
    format: String,
    version: u32,
    #[serde(flatten)]
    saved: SavedPolicy,
}

impl imitation::Policy for SavedModel {
    fn act(&self, features: imitation::FeatureRow<'_>) -> imitation::Action {
        match self {
            SavedModel::Ridge(m) => m.act(features),
            SavedModel::LinearSvm(m) => m.act(features),
            SavedModel::Multiclass(m) => m.act(features),
        }
    }
}

impl SavedPolicy {
    /// The saved form of `policy`, trained by `algorithm`.
    pub fn of<M: Clone + Into<SavedModel>>(
        algorithm: &str,
        policy: &imitation::LearnedPolicy<M>,
    ) -> SavedPolicy {
        use imitation::LearnedPolicy as P;
        let saved = |m: &std::sync::Arc<M>| m.as_ref().clone().into();
        let policy = match policy {
            P::Single(m) => PolicyParts::Single { model: saved(m) },
            P::Mixture(parts) => PolicyParts::Mixture {
                weights: parts.iter().map(|(w, _)| *w).collect(),
                models: parts.iter().map(|(_, m)| saved(m)).collect(),
            },
            P::PerStep(models) => PolicyParts::PerStep {
                models: models.iter().map(saved).collect(),
            },
        };
        SavedPolicy {
            algorithm: algorithm.to_string(),
            policy,
        }
    }

    /// The policy, ready to act.
    pub fn to_policy(&self) -> imitation::LearnedPolicy<SavedModel> {
        use imitation::LearnedPolicy as P;
        use std::sync::Arc;
        match &self.policy {
            PolicyParts::Single { model } => P::Single(Arc::new(model.clone())),
            PolicyParts::Mixture { weights, models } => P::Mixture(
                weights
                    .iter()
                    .zip(models)
                    .map(|(w, m)| (*w, Arc::new(m.clone())))
                    .collect(),
            ),
            PolicyParts::PerStep { models } => {
                P::PerStep(models.iter().map(|m| Arc::new(m.clone())).collect())
            }
        }
    }

    fn models(&self) -> Vec<&SavedModel> {
        match &self.policy {
            PolicyParts::Single { model } => vec![model],
            PolicyParts::Mixture { models, .. } | PolicyParts::PerStep { models } => {
                models.iter().collect()
            }
        }
    }
}

impl From<RidgeModel> for SavedModel {
    fn from(m: RidgeModel) -> SavedModel {
        SavedModel::Ridge(m)
    }
}

impl From<LinearSvmModel> for SavedModel {
    fn from(m: LinearSvmModel) -> SavedModel {
        SavedModel::LinearSvm(m)
    }
}

impl From<MulticlassModel> for SavedModel {
    fn from(m: MulticlassModel) -> SavedModel {
        SavedModel::Multiclass(m)
    }
}

/// Writes a policy file (atomically, like [`save`]).
pub fn save_policy(path: &Path, policy: &SavedPolicy) -> Result<(), ModelFileError> {
    let doc = PolicyDocument {
        format: POLICY_FORMAT.into(),
        version: VERSION,
        saved: policy.clone(),
    };
    write_json(path, &doc)
}

/// Reads and checks a policy file.
pub fn load_policy(path: &Path) -> Result<SavedPolicy, ModelFileError> {
    let text = read_model_text(path)?;
    parse_policy(&text).map_err(|p| problem(path, p))
}

/// Parses and checks the text of a policy file.
pub fn parse_policy(text: &str) -> Result<SavedPolicy, String> {
    let header: Header = serde_json::from_str(text)
        .map_err(|e| format!("not a dagger-lab policy file: {}", located(&e)))?;
    if header.format != POLICY_FORMAT {
        return Err(format!(
            "field `format` is {:?}, expected {POLICY_FORMAT:?}",
            header.format
        ));
    }
    if header.version != VERSION {
        return Err(format!(
            "field `version` is {}, this build reads version {VERSION}",
            header.version
        ));
    }
    let doc: PolicyDocument = serde_json::from_str(text).map_err(|e| located(&e))?;
    // `flatten` lets unknown fields through: they are refused here, by name.
    let top: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(text).map_err(|e| located(&e))?;
    if let Some(unknown) = top.keys().find(|k| !POLICY_FIELDS.contains(&k.as_str())) {
        return Err(format!(
            "unknown field `{unknown}` (a policy file holds {})",
            POLICY_FIELDS.map(|f| format!("`{f}`")).join(", ")
        ));
    }
    let saved = doc.saved;
    if let Err(e) = saved.algorithm.parse::<imitation::Algorithm>() {
        return Err(format!("field `algorithm`: {e}"));
    }
    if let PolicyParts::Mixture { weights, models } = &saved.policy {
        if weights.len() != models.len() || models.is_empty() {
            return Err(format!(
                "field `policy.weights`: {} weights for {} models",
                weights.len(),
                models.len()
            ));
        }
        finite("policy.weights", weights)?;
        if weights.iter().any(|w| *w < 0.0) {
            return Err("field `policy.weights`: a weight is negative".into());
        }
    }
    if saved.models().is_empty() {
        return Err("field `policy.models`: no models".into());
    }
    for (k, model) in saved.models().into_iter().enumerate() {
        check(model).map_err(|e| format!("model {k}: {e}"))?;
    }
    Ok(saved)
}
