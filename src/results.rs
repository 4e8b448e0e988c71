//! The results format shared by every experiment command: `DIR/results.csv` with one row per
//! algorithm and iteration.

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
        data_points: usize,
        metric: &str,
        summary: &Summary,
    ) -> ResultRow {
        ResultRow {
            algo: algo.to_string(),
            iteration,
            data_points,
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
            record.data_points,
            metric,
            &record.test,
        )
    }
}

/// Creates `dir` (and its parents) for a command's outputs.
pub fn create_out_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create the output folder {}", dir.display()))
}

/// Whether a file name matches a pattern of [`claim_out_dir`]: a name, or `prefix*suffix`.
fn matches(name: &str, pattern: &str) -> bool {
    match pattern.split_once('*') {
        Some((prefix, suffix)) => {
            name.len() >= prefix.len() + suffix.len()
                && name.starts_with(prefix)
                && name.ends_with(suffix)
        }
        None => name == pattern,
    }
}

/// Makes `dir` the output folder of a fresh run, so that no file of an earlier run stays
/// beside the new ones: a missing or empty folder is created; a folder with anything in it is
/// refused (`again` says how to go on with the run there) unless `overwrite`, which removes
/// what the lab writes there (`ours`: names or `prefix*suffix` patterns) and keeps the rest.
pub fn claim_out_dir(dir: &Path, ours: &[&str], overwrite: bool, again: &str) -> Result<()> {
    let entries: Vec<std::fs::DirEntry> = match std::fs::read_dir(dir) {
        Ok(entries) => entries
            .collect::<std::io::Result<_>>()
            .with_context(|| format!("cannot read {}", dir.display()))?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", dir.display())),
    };
    if !entries.is_empty() && !overwrite {
        let mut names: Vec<String> = entries
            .iter()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        let shown = names.iter().take(3).cloned().collect::<Vec<_>>().join(", ");
        let more = if names.len() > 3 { ", ..." } else { "" };
        anyhow::bail!(
            "{} is not empty ({shown}{more}): {again}, or give --overwrite to replace what the \
             lab wrote there",
            dir.display()
        );
    }
    remove_ours(entries, ours)?;
    create_out_dir(dir)
}

/// Removes the entries whose names match `ours` (names or `prefix*suffix` patterns).
fn remove_ours(entries: Vec<std::fs::DirEntry>, ours: &[&str]) -> Result<()> {
    for entry in entries {
        let name = entry.file_name().to_string_lossy().into_owned();
        if !ours.iter().any(|p| matches(&name, p)) {
            continue;
        }
        let path = entry.path();
        let removed = if path.is_dir() {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
        removed.with_context(|| format!("cannot remove {}", path.display()))?;
    }
    Ok(())
}

/// Removes what writes cut short left in `dir` (`*.partial`, `*.partial.png`), if it exists.
pub fn remove_partials(dir: &Path) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    let entries = entries
        .collect::<std::io::Result<_>>()
        .with_context(|| format!("cannot read {}", dir.display()))?;
    remove_ours(entries, &["*.partial", "*.partial.png"])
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
pub fn print_table(header: &[&str], rows: &[Vec<String>]) {
    let widths: Vec<usize> = (0..header.len())
        .map(|c| {
            rows.iter()
                .map(|r| r[c].len())
                .chain([header[c].len()])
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
    line(header.to_vec());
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
