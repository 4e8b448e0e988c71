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
    Ridge(RidgeModel),
    LinearSvm(LinearSvmModel),
    Multiclass(MulticlassModel),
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
    pub path: PathBuf,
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

pub fn save(path: &Path, model: &SavedModel) -> Result<(), ModelFileError> {
    let doc = Document {
        format: FORMAT.into(),
        version: VERSION,
        model: model.clone(),
    };
    let text = serde_json::to_string(&doc).map_err(|e| problem(path, e.to_string()))?;
    // Write beside the target, then rename: an interrupted save never leaves half a model.
    let partial = path.with_extension("partial");
    std::fs::write(&partial, text).map_err(|e| problem(path, format!("cannot write: {e}")))?;
    std::fs::rename(&partial, path).map_err(|e| problem(path, format!("cannot write: {e}")))
}

pub fn load(path: &Path) -> Result<SavedModel, ModelFileError> {
    let text =
        std::fs::read_to_string(path).map_err(|e| problem(path, format!("cannot read: {e}")))?;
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
        None => Ok(()),
    }
}

/// Checks that the arrays of a model agree with each other.
fn check(model: &SavedModel) -> Result<(), String> {
    match model {
        SavedModel::Ridge(m) => finite("weights", &m.weights).and(finite("bias", &[m.bias])),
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
