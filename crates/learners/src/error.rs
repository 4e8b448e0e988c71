//! What a learner refuses, and why.

use imitation::{ActionSpace, Dataset, FeatureRow, FeatureSpace};

/// Bad input to a learner: each names what is wrong and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LearnerError {
    #[error("{learner}: the dataset is empty")]
    /// There are no rows to fit.
    Empty {
        /// The learner.
        learner: &'static str,
    },
    #[error("{learner}: row {row}, feature {feature} is {value} (features must be finite)")]
    /// A feature is NaN or infinite.
    NonFiniteFeature {
        /// The learner.
        learner: &'static str,
        /// The row.
        row: usize,
        /// The feature.
        feature: usize,
        /// Its value.
        value: f32,
    },
    #[error("{learner}: row {row} has label {label} (labels must be finite)")]
    /// A label is NaN or infinite.
    NonFiniteLabel {
        /// The learner.
        learner: &'static str,
        /// The row.
        row: usize,
        /// Its value.
        label: f32,
    },
    #[error("{learner}: row {row} has a label that is not {expected}")]
    /// A label of the wrong kind or out of range.
    BadLabel {
        /// The learner.
        learner: &'static str,
        /// The row.
        row: usize,
        /// What the learner takes.
        expected: &'static str,
    },
    #[error("{learner}: needs {expected} actions, the dataset has {found:?}")]
    /// Actions of a kind the learner does not fit.
    WrongActions {
        /// The learner.
        learner: &'static str,
        /// The kind it fits.
        expected: &'static str,
        /// The kind it was given.
        found: ActionSpace,
    },
    #[error("{learner}: needs {expected} features, the dataset has {found:?}")]
    /// Features of a kind the learner does not fit.
    WrongFeatures {
        /// The learner.
        learner: &'static str,
        /// The kind it fits.
        expected: &'static str,
        /// The kind it was given.
        found: FeatureSpace,
    },
    #[error("{learner}: the dataset has {found} features, the warm-start state {expected}")]
    /// Features of another width than the model's.
    DimensionMismatch {
        /// The learner.
        learner: &'static str,
        /// The model's width.
        expected: usize,
        /// The width given.
        found: usize,
    },
    #[error("{learner}: {what} must be {range}, got {value}")]
    /// A setting out of range.
    BadParameter {
        /// The learner.
        learner: &'static str,
        /// The setting.
        what: &'static str,
        /// Its range.
        range: &'static str,
        /// The value given.
        value: f64,
    },
    #[error("{learner}: the regularised normal equations are not positive definite (features too large or lambda too small?)")]
    /// The normal equations could not be solved.
    NotPositiveDefinite {
        /// The learner.
        learner: &'static str,
    },
}

/// Checks that `value` lies in `range` (as a human reads it: "> 0", "in (0, 1]").
pub(crate) fn check_parameter(
    learner: &'static str,
    what: &'static str,
    range: &'static str,
    value: f64,
    ok: bool,
) -> Result<(), LearnerError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(LearnerError::BadParameter {
            learner,
            what,
            range,
            value,
        })
    }
}

/// Checks rows `from..` of `data` for non-finite dense features.
pub(crate) fn check_rows(
    learner: &'static str,
    data: &Dataset,
    from: usize,
) -> Result<(), LearnerError> {
    if data.is_empty() {
        return Err(LearnerError::Empty { learner });
    }
    for row in from..data.len() {
        if let FeatureRow::Dense(values) = data.row(row) {
            if let Some((feature, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite())
            {
                return Err(LearnerError::NonFiniteFeature {
                    learner,
                    row,
                    feature,
                    value,
                });
            }
        }
    }
    Ok(())
}
