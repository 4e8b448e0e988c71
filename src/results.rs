//! The results every experiment command keeps: the rows of `results.csv` (one per algorithm
//! and iteration), of `outcomes.csv` and `disagreement.csv`, a finished algorithm with the
//! summary table printed at a run's end, and the atomic CSV writer they share.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use imitation::{IterationRecord, Summary};
use serde::{Deserialize, Serialize};

/// One row of `results.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResultRow {
    pub algo: String,
    pub iteration: u32,
    /// Training samples used so far.
    pub data_points: usize,
    /// Labels the expert gave so far ([`IterationRecord::expert_labels`]): the cost of a run
    /// whose expert is a person, and the unit the gated trainers save on.
    pub expert_labels: usize,
    pub metric: String,
    pub mean: f64,
    pub ci_low: f64,
    pub ci_high: f64,
    /// Evaluation episodes (or folds) behind the mean.
    pub n: usize,
}

impl ResultRow {
    pub fn new(
        algo: &str,
        iteration: u32,
        (data_points, expert_labels): (usize, usize),
        metric: &str,
        summary: &Summary,
    ) -> ResultRow {
        ResultRow {
            algo: algo.to_string(),
            iteration,
            data_points,
            expert_labels,
            metric: metric.to_string(),
            mean: summary.mean,
            ci_low: summary.ci_low,
            ci_high: summary.ci_high,
            n: summary.n,
        }
    }

    pub fn from_record(algo: &str, metric: &str, record: &IterationRecord) -> ResultRow {
        ResultRow::new(
            algo,
            record.iteration,
            (record.data_points, record.expert_labels),
            metric,
            &record.test,
        )
    }
}

/// Writes serialisable rows as CSV with a header line to `path`, through a file beside it that
/// is renamed into place, so an interrupted write never leaves half a file.
pub fn write_csv<T: Serialize>(path: &Path, rows: &[T]) -> Result<PathBuf> {
    write_csv_with(path, csv::WriterBuilder::new(), |writer| {
        rows.iter().try_for_each(|row| writer.serialize(row))
    })?;
    Ok(path.to_path_buf())
}

/// Writes a CSV file atomically, its records written by `fill` to a writer made by `builder`
/// (for files whose rows are not one serialisable type).
pub fn write_csv_with(
    path: &Path,
    builder: csv::WriterBuilder,
    fill: impl FnOnce(&mut csv::Writer<Vec<u8>>) -> csv::Result<()>,
) -> Result<()> {
    let cannot = || format!("cannot write {}", path.display());
    let mut writer = builder.from_writer(Vec::new());
    fill(&mut writer).with_context(cannot)?;
    let bytes = writer
        .into_inner()
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
    imitation::files::write_atomically(path, &bytes).with_context(cannot)
}

/// Writes `DIR/results.csv`.
pub fn write_results(dir: &Path, rows: &[ResultRow]) -> Result<PathBuf> {
    write_csv(&dir.join("results.csv"), rows)
}

/// Prints rows as an aligned table, the way every command shows its results.
pub fn print_table<S: AsRef<str>>(header: &[S], rows: &[Vec<String>]) {
    let widths: Vec<usize> = (0..header.len())
        .map(|c| {
            rows.iter()
                .map(|r| r[c].len())
                .chain([header[c].as_ref().len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |cells: Vec<&str>| {
        let padded: Vec<String> = cells
            .iter()
            .zip(&widths)
            .map(|(c, w)| format!("{c:>w$}"))
            .collect();
        println!("{}", padded.join("  "));
    };
    line(header.iter().map(AsRef::as_ref).collect());
    for row in rows {
        line(row.iter().map(String::as_str).collect());
    }
}

/// The median of `values` (sorted in place); NaN for none.
pub fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    let m = values.len() / 2;
    if values.len() % 2 == 1 {
        values[m]
    } else {
        (values[m - 1] + values[m]) / 2.0
    }
}

/// One row of `outcomes.csv`: how many test episodes of an iteration's policy ended this way.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutcomeRow {
    pub algo: String,
    pub iteration: u32,
    pub outcome: String,
    pub episodes: usize,
}

/// One row of `disagreement.csv`: the share of states where an action component (a button, by
/// its index in the action) differs from the expert's label, on the policy's own states
/// (`states = own`) or the expert's (`states = expert`); for a real action, the mean absolute
/// difference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DisagreementRow {
    pub algo: String,
    pub iteration: u32,
    pub states: String,
    pub component: usize,
    pub rate: f64,
}

pub fn outcome_rows(algo: &str, record: &IterationRecord) -> Vec<OutcomeRow> {
    record
        .outcomes
        .iter()
        .map(|&(outcome, episodes)| OutcomeRow {
            algo: algo.to_string(),
            iteration: record.iteration,
            outcome: outcome.to_string(),
            episodes,
        })
        .collect()
}

pub fn disagreement_rows(algo: &str, record: &IterationRecord) -> Vec<DisagreementRow> {
    let Some(d) = &record.disagreement else {
        return Vec::new();
    };
    let side = |states: &str, rates: &[f64]| {
        rates
            .iter()
            .enumerate()
            .map(|(component, &rate)| DisagreementRow {
                algo: algo.to_string(),
                iteration: record.iteration,
                states: states.to_string(),
                component,
                rate,
            })
            .collect::<Vec<_>>()
    };
    let mut rows = side("own", &d.own);
    rows.extend(side("expert", &d.expert));
    rows
}

/// One algorithm's finished run.
pub struct Finished {
    pub algo: String,
    pub rows: Vec<ResultRow>,
    pub outcomes: Vec<OutcomeRow>,
    pub disagreement: Vec<DisagreementRow>,
    /// Where its time went, when it was trained in this run (not kept from a checkpoint).
    pub time: Option<imitation::TimeSpent>,
    /// The iteration whose policy the algorithm returns (DAgger: its best on validation).
    pub selected_iteration: u32,
    /// The returned policy's metric on each test episode (empty when a checkpoint from before
    /// they were kept does not have them).
    pub test_values: Vec<f64>,
}

impl Finished {
    /// An algorithm's finished run from its iterations' records (`metric`: the env's name
    /// for its score), the iteration `selected_iteration` returned.
    pub fn of(
        algo: &str,
        metric: &str,
        records: &[IterationRecord],
        selected_iteration: u32,
    ) -> Finished {
        Finished {
            algo: algo.to_string(),
            rows: records
                .iter()
                .map(|r| ResultRow::from_record(algo, metric, r))
                .collect(),
            outcomes: records.iter().flat_map(|r| outcome_rows(algo, r)).collect(),
            disagreement: records
                .iter()
                .flat_map(|r| disagreement_rows(algo, r))
                .collect(),
            time: None,
            selected_iteration,
            test_values: records
                .iter()
                .find(|r| r.iteration == selected_iteration)
                .map(|r| r.test_values.clone())
                .unwrap_or_default(),
        }
    }

    /// The row of the iteration whose policy the algorithm returns (the last if it is missing).
    pub fn returned(&self) -> &ResultRow {
        self.rows
            .iter()
            .find(|r| r.iteration == self.selected_iteration)
            .or(self.rows.last())
            .expect("a finished algorithm has rows")
    }
}

/// The summary table every experiment prints, its header and rows: first, last and returned
/// iteration's metric, the data and the expert's labels at the end (and, where a machine
/// stands in for a person who would spend `seconds_per_label` a label, their person-minutes).
pub fn summary_table(
    finished: &[Finished],
    seconds_per_label: Option<f64>,
) -> (Vec<String>, Vec<Vec<String>>) {
    let mut header: Vec<String> = [
        "algo",
        "iteration 1",
        "last (95% CI)",
        "returned (95% CI)",
        "returned iteration",
        "data points",
        "expert labels",
    ]
    .map(String::from)
    .to_vec();
    if let Some(s) = seconds_per_label {
        header.push(format!("person-minutes ({s} s a label)"));
    }
    let rows = finished
        .iter()
        .map(|f| {
            let first = &f.rows[0];
            let last = f.rows.last().expect("rows");
            let returned = f.returned();
            let mut row = vec![
                f.algo.clone(),
                format!("{:.2}", first.mean),
                format!("{:.2} [{:.2}, {:.2}]", last.mean, last.ci_low, last.ci_high),
                format!(
                    "{:.2} [{:.2}, {:.2}]",
                    returned.mean, returned.ci_low, returned.ci_high
                ),
                f.selected_iteration.to_string(),
                last.data_points.to_string(),
                last.expert_labels.to_string(),
            ];
            if let Some(s) = seconds_per_label {
                row.push(format!("{:.1}", last.expert_labels as f64 * s / 60.0));
            }
            row
        })
        .collect();
    (header, rows)
}
