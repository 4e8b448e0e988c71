//! The aggregated dataset: features stored compactly (CSR for sparse binary rows), the expert's
//! label for every row, and where each row came from.

use crate::space::{Action, ActionSpace, FeatureRow, FeatureSpace};

/// Who chose the action that was taken in the state of a row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Actor {
    /// The expert acted.
    Expert,
    /// The learned policy acted.
    Learner,
}

/// Where a row came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Provenance {
    /// Training iteration, counted from 1.
    pub iteration: u32,
    /// Probability that the expert acted at each step of the episode (`beta_i` for DAgger).
    pub beta: f64,
    /// Who acted in this state.
    pub actor: Actor,
    /// Episode index within its iteration, and step within the episode.
    pub episode: u64,
    /// The step within the episode, from 0.
    pub step: u32,
}

#[derive(Clone, Debug, PartialEq)]
enum Store {
    /// Row `i` is `indices[indptr[i]..indptr[i + 1]]`.
    Sparse { indptr: Vec<u64>, indices: Vec<u32> },
    /// Row `i` is `values[i * dim..(i + 1) * dim]`.
    Dense { values: Vec<f32> },
}

/// Rows of features with the expert's action for each.
#[derive(Clone, Debug, PartialEq)]
pub struct Dataset {
    features: FeatureSpace,
    actions: ActionSpace,
    store: Store,
    labels: Vec<Action>,
    provenance: Vec<Provenance>,
}

impl Dataset {
    /// An empty dataset of features of kind `features` and actions of kind `actions`.
    pub fn new(features: FeatureSpace, actions: ActionSpace) -> Dataset {
        let store = match features {
            FeatureSpace::SparseBinary { .. } => Store::Sparse {
                indptr: vec![0],
                indices: Vec::new(),
            },
            FeatureSpace::Dense { .. } => Store::Dense { values: Vec::new() },
        };
        Dataset {
            features,
            actions,
            store,
            labels: Vec::new(),
            provenance: Vec::new(),
        }
    }

    /// The kind of its features.
    pub fn feature_space(&self) -> FeatureSpace {
        self.features
    }

    /// The kind of its actions.
    pub fn action_space(&self) -> ActionSpace {
        self.actions
    }

    /// The number of rows.
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    /// Whether it has no rows.
    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    /// Appends one row. Panics if the row's kind or width does not match the dataset, which is a
    /// bug in an environment, not bad user input.
    pub fn push(&mut self, row: FeatureRow<'_>, label: Action, provenance: Provenance) {
        let dim = self.features.dim();
        match (&mut self.store, row) {
            (Store::Sparse { indptr, indices }, FeatureRow::Sparse(set)) => {
                debug_assert!(
                    set.windows(2).all(|w| w[0] < w[1]),
                    "sparse rows must be sorted"
                );
                assert!(
                    set.last().is_none_or(|&j| (j as usize) < dim),
                    "feature index out of range"
                );
                indices.extend_from_slice(set);
                indptr.push(indices.len() as u64);
            }
            (Store::Dense { values }, FeatureRow::Dense(row)) => {
                assert_eq!(row.len(), dim, "dense row width");
                values.extend_from_slice(row);
            }
            _ => panic!("feature row kind does not match the dataset's feature space"),
        }
        self.labels.push(label);
        self.provenance.push(provenance);
    }

    /// Appends every row of `other`.
    pub fn append(&mut self, other: &Dataset) {
        assert_eq!(self.features, other.features, "feature spaces differ");
        for i in 0..other.len() {
            self.push(other.row(i), other.labels[i], other.provenance[i]);
        }
    }

    /// Row `i`'s features.
    pub fn row(&self, i: usize) -> FeatureRow<'_> {
        match &self.store {
            Store::Sparse { indptr, indices } => {
                FeatureRow::Sparse(&indices[indptr[i] as usize..indptr[i + 1] as usize])
            }
            Store::Dense { values } => {
                let dim = self.features.dim();
                FeatureRow::Dense(&values[i * dim..(i + 1) * dim])
            }
        }
    }

    /// Asks the processor to start loading row `i` into cache, for a reader that knows which
    /// row it reads next (a shuffled SGD epoch): a sparse row's first cache lines are otherwise
    /// a miss at every step. Only a hint: nothing observable changes.
    pub fn prefetch_row(&self, i: usize) {
        match self.row(i) {
            FeatureRow::Sparse(indices) => prefetch(indices.as_ptr().cast(), size_of_val(indices)),
            FeatureRow::Dense(values) => prefetch(values.as_ptr().cast(), size_of_val(values)),
        }
    }

    /// Row `i`'s label: the expert's action.
    pub fn label(&self, i: usize) -> Action {
        self.labels[i]
    }

    /// Replaces row `i`'s label (a roll-out labels some rows after the episode).
    pub fn set_label(&mut self, i: usize, label: Action) {
        self.labels[i] = label;
    }

    /// Every row's label, in order.
    pub fn labels(&self) -> &[Action] {
        &self.labels
    }

    /// Where row `i` came from.
    pub fn provenance(&self, i: usize) -> &Provenance {
        &self.provenance[i]
    }

    /// For sparse data: the CSR arrays `(indptr, indices)`; `None` for dense data.
    pub fn csr(&self) -> Option<(&[u64], &[u32])> {
        match &self.store {
            Store::Sparse { indptr, indices } => Some((indptr, indices)),
            Store::Dense { .. } => None,
        }
    }

    /// For dense data: all rows back to back, row-major; `None` for sparse data.
    pub fn dense_values(&self) -> Option<&[f32]> {
        match &self.store {
            Store::Dense { values } => Some(values),
            Store::Sparse { .. } => None,
        }
    }

    /// The rows whose indices `keep` lists, in that order.
    pub fn select(&self, keep: impl IntoIterator<Item = usize>) -> Dataset {
        let mut out = Dataset::new(self.features, self.actions);
        for i in keep {
            out.push(self.row(i), self.labels[i], self.provenance[i]);
        }
        out
    }

    /// Bytes held by the feature store, to check that storage stays compact.
    pub fn feature_bytes(&self) -> usize {
        match &self.store {
            Store::Sparse { indptr, indices } => indptr.len() * 8 + indices.len() * 4,
            Store::Dense { values } => values.len() * 4,
        }
    }
}

/// Cache lines of a row that [`Dataset::prefetch_row`] asks for at most (1 KiB: a sparse row of
/// 256 features; asking for a whole 800-byte row was measured faster than for its first 4 lines).
const PREFETCH_LINES: usize = 16;

/// Asks for the cache lines of `bytes` bytes from `start` (a hint that reads nothing).
#[allow(unsafe_code)]
fn prefetch(start: *const i8, bytes: usize) {
    #[cfg(target_arch = "x86_64")]
    for line in (0..bytes).step_by(64).take(PREFETCH_LINES) {
        // SAFETY: a prefetch is a hint; it never faults or reads into the program, whatever
        // the address (the address is in the row's slice anyway).
        unsafe {
            std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(
                start.wrapping_add(line),
            )
        };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (start, bytes);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn prov(iteration: u32, actor: Actor) -> Provenance {
        Provenance {
            iteration,
            beta: 1.0,
            actor,
            episode: 0,
            step: 0,
        }
    }

    #[test]
    fn sparse_rows_round_trip_and_aggregate() {
        let mut a = Dataset::new(
            FeatureSpace::SparseBinary { dim: 10 },
            ActionSpace::Classes(3),
        );
        a.push(
            FeatureRow::Sparse(&[1, 4]),
            Action::Class(2),
            prov(1, Actor::Expert),
        );
        a.push(
            FeatureRow::Sparse(&[]),
            Action::Class(0),
            prov(1, Actor::Expert),
        );
        let mut b = Dataset::new(
            FeatureSpace::SparseBinary { dim: 10 },
            ActionSpace::Classes(3),
        );
        b.push(
            FeatureRow::Sparse(&[9]),
            Action::Class(1),
            prov(2, Actor::Learner),
        );
        a.append(&b);
        assert_eq!(a.len(), 3);
        assert_eq!(a.row(0), FeatureRow::Sparse(&[1, 4]));
        assert_eq!(a.row(1), FeatureRow::Sparse(&[]));
        assert_eq!(a.row(2), FeatureRow::Sparse(&[9]));
        assert_eq!(a.label(2), Action::Class(1));
        assert_eq!(a.provenance(2).actor, Actor::Learner);
        assert_eq!(a.provenance(2).iteration, 2);
        let (indptr, indices) = a.csr().unwrap();
        assert_eq!(indptr, &[0, 2, 2, 3]);
        assert_eq!(indices, &[1, 4, 9]);
    }

    #[test]
    fn sparse_storage_is_compact() {
        // 5,000 platformer-like rows of 300 set features out of 27,152 cost about 6 MB, not 540 MB.
        let mut d = Dataset::new(
            FeatureSpace::SparseBinary { dim: 27_152 },
            ActionSpace::Buttons(4),
        );
        let row: Vec<u32> = (0..300).map(|k| k * 90).collect();
        for _ in 0..5_000 {
            d.push(
                FeatureRow::Sparse(&row),
                Action::Buttons(5),
                prov(1, Actor::Expert),
            );
        }
        assert!(d.feature_bytes() < 5_000 * 300 * 4 + 5_001 * 8 + 1);
    }

    #[test]
    fn dense_rows_and_select() {
        let mut d = Dataset::new(FeatureSpace::Dense { dim: 2 }, ActionSpace::Continuous);
        for k in 0..4 {
            d.push(
                FeatureRow::Dense(&[k as f32, 1.0]),
                Action::Continuous(k as f32),
                prov(1, Actor::Expert),
            );
        }
        let s = d.select([3, 1]);
        assert_eq!(s.row(0), FeatureRow::Dense(&[3.0, 1.0]));
        assert_eq!(s.label(1), Action::Continuous(1.0));
        assert_eq!(d.dense_values().unwrap().len(), 8);
    }

    #[test]
    #[should_panic(expected = "does not match")]
    fn wrong_row_kind_is_a_bug() {
        let mut d = Dataset::new(FeatureSpace::Dense { dim: 2 }, ActionSpace::Continuous);
        d.push(
            FeatureRow::Sparse(&[0]),
            Action::Continuous(0.0),
            prov(1, Actor::Expert),
        );
    }
}
