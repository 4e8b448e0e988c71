//! What a learned policy sees (features) and what any policy does (actions).

use serde::{Deserialize, Serialize};

/// The shape of the features an environment shows a learned policy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FeatureSpace {
    /// Sparse binary features: a row is the sorted list of the indices that are set.
    SparseBinary {
        /// The number of features.
        dim: usize,
    },
    /// Dense real features: a row is `dim` numbers.
    Dense {
        /// The number of features.
        dim: usize,
    },
}

impl FeatureSpace {
    /// The number of features.
    pub fn dim(&self) -> usize {
        match *self {
            FeatureSpace::SparseBinary { dim } | FeatureSpace::Dense { dim } => dim,
        }
    }

    /// An empty buffer of the right kind, for [`crate::Env::observe`] to fill.
    pub fn buffer(&self) -> Features {
        match *self {
            FeatureSpace::SparseBinary { .. } => Features::Sparse(Vec::new()),
            FeatureSpace::Dense { dim } => Features::Dense(vec![0.0; dim]),
        }
    }
}

/// An owned feature row, reused between steps to avoid allocation.
#[derive(Clone, Debug, PartialEq)]
pub enum Features {
    /// The sorted indices of the features that are set.
    Sparse(Vec<u32>),
    /// Every feature's value.
    Dense(Vec<f32>),
}

impl Features {
    /// The row, borrowed.
    pub fn row(&self) -> FeatureRow<'_> {
        match self {
            Features::Sparse(indices) => FeatureRow::Sparse(indices),
            Features::Dense(values) => FeatureRow::Dense(values),
        }
    }
}

/// A borrowed feature row: what a learned policy is given to act on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FeatureRow<'a> {
    /// Sorted indices of the features that are 1.
    Sparse(&'a [u32]),
    /// Every feature's value.
    Dense(&'a [f32]),
}

impl FeatureRow<'_> {
    /// `w . x` for a dense weight vector. Four partial sums break the chain of dependent
    /// additions (a sparse dot is otherwise bound by the adder's latency); the order of the
    /// additions is fixed, so results are reproducible.
    pub fn dot(&self, weights: &[f64]) -> f64 {
        let mut acc = [0.0f64; 4];
        match *self {
            FeatureRow::Sparse(indices) => {
                let mut chunks = indices.chunks_exact(4);
                for c in &mut chunks {
                    for k in 0..4 {
                        acc[k] += weights[c[k] as usize];
                    }
                }
                for (k, &j) in chunks.remainder().iter().enumerate() {
                    acc[k] += weights[j as usize];
                }
            }
            FeatureRow::Dense(values) => {
                let weights = &weights[..values.len()];
                let mut xs = values.chunks_exact(4);
                let mut ws = weights.chunks_exact(4);
                for (x, w) in (&mut xs).zip(&mut ws) {
                    for k in 0..4 {
                        acc[k] += f64::from(x[k]) * w[k];
                    }
                }
                for (k, (&x, &w)) in xs.remainder().iter().zip(ws.remainder()).enumerate() {
                    acc[k] += f64::from(x) * w;
                }
            }
        }
        (acc[0] + acc[1]) + (acc[2] + acc[3])
    }

    /// Calls `f(index, value)` for every non-zero entry (every entry of a dense row).
    pub fn for_each(&self, mut f: impl FnMut(usize, f64)) {
        match *self {
            FeatureRow::Sparse(indices) => indices.iter().for_each(|&j| f(j as usize, 1.0)),
            FeatureRow::Dense(values) => values
                .iter()
                .enumerate()
                .for_each(|(j, &x)| f(j, f64::from(x))),
        }
    }

    /// The number of entries stored (set features; every entry of a dense row).
    pub fn nnz(&self) -> usize {
        match *self {
            FeatureRow::Sparse(indices) => indices.len(),
            FeatureRow::Dense(values) => values.len(),
        }
    }
}

/// The kind of action an environment takes. The trainers never look inside an action.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ActionSpace {
    /// One real number (kart steering in [-1, 1]).
    Continuous,
    /// `n` independent on/off buttons (platformer: left, right, jump, speed).
    Buttons(u8),
    /// One of `n` classes (OCR: a letter).
    Classes(u32),
    /// `n` real numbers, 2 to [`MAX_REALS`] (a Gymnasium `Box` action of several: a walker's
    /// joint torques).
    Reals(u8),
}

/// The most numbers a [`Reals`] action holds: enough for most continuous-control tasks (a
/// walker's or an ant's joints), few enough that an action stays a small `Copy` value.
pub const MAX_REALS: usize = 16;

/// Several real numbers, one action: the first `len` of `values` (the rest 0).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reals {
    len: u8,
    values: [f32; MAX_REALS],
}

impl Reals {
    /// The action of `values`; `None` for more than [`MAX_REALS`] of them.
    pub fn new(values: &[f32]) -> Option<Reals> {
        if values.len() > MAX_REALS {
            return None;
        }
        let mut all = [0.0; MAX_REALS];
        all[..values.len()].copy_from_slice(values);
        Some(Reals {
            len: values.len() as u8,
            values: all,
        })
    }

    /// The numbers.
    pub fn as_slice(&self) -> &[f32] {
        &self.values[..usize::from(self.len)]
    }
}

/// One action, of the kind its [`ActionSpace`] says.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Action {
    /// A real number (kart steering in [-1, 1]).
    Continuous(f32),
    /// Bit `k` set means button `k` is held.
    Buttons(u32),
    /// A class, from 0.
    Class(u32),
    /// Several real numbers.
    Reals(Reals),
}

impl Action {
    /// The number, for a continuous action.
    pub fn as_continuous(&self) -> Option<f32> {
        match *self {
            Action::Continuous(v) => Some(v),
            _ => None,
        }
    }

    /// The class, for a class action.
    pub fn as_class(&self) -> Option<u32> {
        match *self {
            Action::Class(c) => Some(c),
            _ => None,
        }
    }

    /// Whether this action fits `space`.
    pub fn fits(&self, space: ActionSpace) -> bool {
        match (*self, space) {
            (Action::Continuous(v), ActionSpace::Continuous) => v.is_finite(),
            (Action::Buttons(bits), ActionSpace::Buttons(n)) => u64::from(bits) >> n == 0,
            (Action::Class(c), ActionSpace::Classes(n)) => c < n,
            (Action::Reals(r), ActionSpace::Reals(n)) => {
                usize::from(n) == r.as_slice().len() && r.as_slice().iter().all(|v| v.is_finite())
            }
            _ => false,
        }
    }
}
