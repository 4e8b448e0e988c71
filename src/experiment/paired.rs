//! Each algorithm's returned policy against supervised learning's on the same test episodes
//! (`DIR/paired.csv`).

use crate::results::Finished;

/// The algorithm the paired comparisons are against.
pub const BASELINE: &str = "sup";

/// One test episode's metric under an algorithm's returned policy.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeValue {
    /// The test episode's index.
    pub episode: usize,
    pub value: f64,
}

/// An algorithm's returned policy against the baseline's on the same test episodes.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairedRow {
    pub algo: String,
    pub baseline: String,
    /// The training seed, or `pooled` (every seed's episodes together) or `across seeds`
    /// (the per-seed mean differences, with a t interval over the seeds).
    pub seed: String,
    /// Mean of `algo - baseline` over the episodes.
    pub mean_difference: f64,
    pub ci_low: f64,
    pub ci_high: f64,
    /// Paired episodes (or seeds) behind the mean.
    pub n: usize,
}

/// Each algorithm's paired difference with [`BASELINE`] over the test episodes both played
/// (none without the baseline, or for an algorithm whose episodes are not known).
pub fn paired_rows(finished: &[Finished], seed: &str) -> Vec<PairedRow> {
    let Some(baseline) = finished.iter().find(|f| f.algo == BASELINE) else {
        return Vec::new();
    };
    finished
        .iter()
        .filter(|f| f.algo != BASELINE)
        .filter_map(|f| {
            let differences = paired_differences(&f.test_values, &baseline.test_values)?;
            Some(paired_row(&f.algo, seed, &differences))
        })
        .collect()
}

/// `ours - baseline`, episode by episode; `None` unless both played the same episodes.
pub fn paired_differences(ours: &[f64], baseline: &[f64]) -> Option<Vec<f64>> {
    (!ours.is_empty() && ours.len() == baseline.len())
        .then(|| ours.iter().zip(baseline).map(|(a, b)| a - b).collect())
}

/// The row of a paired comparison from its differences.
pub fn paired_row(algo: &str, seed: &str, differences: &[f64]) -> PairedRow {
    let s = imitation::Summary::of(differences);
    PairedRow {
        algo: algo.to_string(),
        baseline: BASELINE.to_string(),
        seed: seed.to_string(),
        mean_difference: s.mean,
        ci_low: s.ci_low,
        ci_high: s.ci_high,
        n: s.n,
    }
}
