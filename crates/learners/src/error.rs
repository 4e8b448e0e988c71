//! What a learner refuses, and why.

use imitation::{ActionSpace, Dataset, FeatureRow, FeatureSpace};

/// Bad input to a learner: each names what is wrong and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LearnerError {
    #[error("{learner}: the dataset is empty")]
    Empty { learner: &'static str },
    #[error("{learner}: row {row}, feature {feature} is {value} (features must be finite)")]
    NonFiniteFeature {
        learner: &'static str,
        row: usize,
        feature: usize,
        value: f32,
    },
    #[error("{learner}: row {row} has label {label} (labels must be finite)")]
    NonFiniteLabel {
        learner: &'static str,
        row: usize,
        label: f32,
    },
    #[error("{learner}: row {row} has a label that is not {expected}")]
    BadLabel {
        learner: &'static str,
        row: usize,
        expected: &'static str,
    },
    #[error("{learner}: needs {expected} actions, the dataset has {found:?}")]
    WrongActions {
        learner: &'static str,
        expected: &'static str,
        found: ActionSpace,
    },
    #[error("{learner}: needs {expected} features, the dataset has {found:?}")]
    WrongFeatures {
        learner: &'static str,
        expected: &'static str,
        found: FeatureSpace,
    },
    #[error("{learner}: the dataset has {found} features, the warm-start state {expected}")]
    DimensionMismatch {
        learner: &'static str,
        expected: usize,
        found: usize,
    },
    #[error("{learner}: {what} must be {range}, got {value}")]
    BadParameter {
        learner: &'static str,
        what: &'static str,
        range: &'static str,
        value: f64,
    },
    #[error("{learner}: the regularised normal equations are not positive definite (features too large or lambda too small?)")]
    NotPositiveDefinite { learner: &'static str },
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
