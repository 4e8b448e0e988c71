//! A sweep's finished cells gathered: `results.csv` with the swept value's column, `final.png`,
//! the paired comparisons and the report.

use std::io::Write;
use std::path::Path;

use anyhow::{bail, Context, Result};
use imitation::Summary;

use crate::config;
use crate::experiment::{expert_reference, read_returned};
use crate::plot::{learning_curves, XAxis};
use crate::results::{print_table, ResultRow};
use crate::tasks::Task;

use super::*;

/// What a finished cell's folder holds for the merge: each algorithm's rows with its returned
/// one, and the expert's reference.
pub(super) struct CellRows {
    algos: Vec<(Vec<ResultRow>, ResultRow)>,
    expert: Option<ResultRow>,
}

/// Reads a finished cell's folder back, as the merge needs it and as `run-cell` checks it:
/// each algorithm's checkpoint whole, the expert's reference wherever the cell has test
/// episodes (every cell plays the expert on the first of them, so a missing one is named, not
/// left out), and every part made with the cell's own settings.
pub(super) fn read_cell<T: Task>(folder: &Path, cell: &Cell<T::Config>) -> Result<CellRows> {
    let settings = config::write(&cell.config);
    let mut algos = Vec::new();
    for algo in T::protocol(&cell.config).algos {
        algos.push(read_returned(folder, algo)?);
        crate::experiment::check_made_with(folder, algo, &settings)?;
    }
    let expert = expert_reference(folder)?;
    match expert {
        Some(_) => crate::experiment::check_made_with(folder, "expert", &settings)?,
        None if T::protocol(&cell.config).test.value > 0 => bail!(
            "{}: missing, though the cell's run writes it",
            folder.join(crate::run_folder::EXPERT_FILE).display()
        ),
        None => {}
    }
    Ok(CellRows { algos, expert })
}

/// Gathers the sweep in `dir` (see [`merge()`]), after finding its task.
pub fn merge_of<T: Task>(dir: &Path) -> Result<()> {
    merge::<T>(dir)
}

/// Writes the sweep's `results.csv`, `final.png` and `report.html` from its finished cells,
/// or fails naming the cells that have not finished.
pub(super) fn merge<T: Task>(dir: &Path) -> Result<()> {
    let (plan, source) = read_plan::<T>(dir)?;
    let axis = axis_of::<T>(&plan.column).expect("a read plan's column is checked");
    let column = plan.column.as_str();
    let mut missing = Vec::new();
    for (k, cell) in plan.cells.iter().enumerate() {
        let failed = cell_mark(dir, k, "failed");
        let state = if let Err(stale) = finished_as_planned(dir, k, cell) {
            stale
        } else if cell_mark(dir, k, "finished").exists() {
            continue;
        } else if let Ok(error) = std::fs::read_to_string(&failed) {
            format!("failed: {}", error.lines().next().unwrap_or(""))
        } else if dir
            .join(&cell.folder)
            .join(crate::run_folder::CONFIG_FILE)
            .exists()
        {
            "started, not finished (still running, or interrupted: run it again)".to_string()
        } else {
            "not started".to_string()
        };
        missing.push(format!("  cell {k} ({}): {state}", cell.folder));
    }
    if !missing.is_empty() {
        bail!(
            "{source}: {} of {} cells have not finished, so nothing was merged:\n{}",
            missing.len(),
            plan.cells.len(),
            missing.join("\n")
        );
    }
    // Each cell's rows, and its returned policies' and the expert's rows at the value's x.
    let mut all: Vec<(&Cell<T::Config>, ResultRow)> = Vec::new();
    let mut finals: Vec<(&Cell<T::Config>, ResultRow)> = Vec::new();
    for cell in &plan.cells {
        let folder = dir.join(&cell.folder);
        let read = read_cell::<T>(&folder, cell)?;
        // The plot's x rides in `iteration`: the difficulty, or the value's place (from 1).
        let x = (axis.x)(&cell.point).unwrap_or(cell.point_index as u32 + 1);
        for (rows, returned) in read.algos {
            all.extend(rows.into_iter().map(|r| (cell, r)));
            finals.push((
                cell,
                ResultRow {
                    iteration: x,
                    ..returned
                },
            ));
        }
        if let Some(expert) = read.expert {
            finals.push((
                cell,
                ResultRow {
                    iteration: x,
                    ..expert
                },
            ));
        }
    }
    let replicated = plan.seeds > 1;
    let path = dir.join("results.csv");
    let mut builder = csv::WriterBuilder::new();
    builder.has_headers(false);
    crate::results::write_csv_with(&path, builder, |writer| {
        let mut header = vec![column];
        if replicated {
            header.push("seed");
        }
        header.extend([
            "algo",
            "iteration",
            "data_points",
            "expert_labels",
            "metric",
            "mean",
            "ci_low",
            "ci_high",
            "n",
        ]);
        writer.write_record(&header)?;
        // The swept value (and seed), then the row as in every results.csv.
        all.iter().try_for_each(|(cell, r)| {
            if replicated {
                writer.serialize((&cell.point, cell.seed, r))
            } else {
                writer.serialize((&cell.point, r))
            }
        })
    })?;
    let paired = sweep_paired::<T>(&plan, dir)?;
    if !paired.is_empty() {
        let path = dir.join(crate::run_folder::PAIRED_FILE);
        let mut builder = csv::WriterBuilder::new();
        builder.has_headers(false);
        crate::results::write_csv_with(&path, builder, |writer| {
            writer.write_record([
                column,
                "algo",
                "baseline",
                "seed",
                "mean_difference",
                "ci_low",
                "ci_high",
                "n",
            ])?;
            paired
                .iter()
                .try_for_each(|(point, row)| writer.serialize((point, row)))
        })?;
        println!(
            "paired differences with {} on the same test episodes (pooled over seeds):",
            crate::experiment::BASELINE
        );
        let table: Vec<Vec<String>> = paired
            .iter()
            .filter(|(_, p)| p.seed == "pooled" || plan.seeds == 1)
            .map(|(point, p)| {
                vec![
                    point.clone(),
                    p.algo.clone(),
                    format!(
                        "{:.2} [{:.2}, {:.2}]",
                        p.mean_difference, p.ci_low, p.ci_high
                    ),
                    p.n.to_string(),
                ]
            })
            .collect();
        print_table(&[column, "algo", "mean difference (95% CI)", "n"], &table);
    }
    let mut finals = pool_replicates(finals, plan.seeds);
    let title = (axis.title)(T::Y_LABEL, &plan.points);
    // One series per algorithm, the expert's last.
    finals.sort_by_key(|r| r.algo == "expert");
    learning_curves(
        &dir.join("final.png"),
        &finals,
        XAxis::Other(axis.x_label),
        &title,
        T::Y_LABEL,
        &Default::default(),
    )?;
    let table: Vec<Vec<String>> = finals
        .iter()
        .map(|r| {
            vec![
                r.iteration.to_string(),
                r.algo.clone(),
                format!("{:.2} [{:.2}, {:.2}]", r.mean, r.ci_low, r.ci_high),
            ]
        })
        .collect();
    let returned_header = if replicated {
        format!(
            "returned policy (mean of {} seeds, 95% CI over seeds)",
            plan.seeds
        )
    } else {
        "returned policy (95% CI)".to_string()
    };
    let header = [column, "algo", returned_header.as_str()];
    print_table(&header, &table);
    // The sweep's page: its figure and table, and each experiment's own page.
    let mut body = crate::report::figure("final.png", &title);
    body += &crate::report::table(&header, &table);
    body += "<h2>The experiments</h2>\n<ul>\n";
    for cell in &plan.cells {
        let seed = if replicated {
            format!(", seed {}", cell.seed)
        } else {
            String::new()
        };
        body += &format!(
            "<li><a href=\"{}/{}\">{column} {}{}</a></li>\n",
            crate::report::escape(&cell.folder),
            crate::run_folder::REPORT_FILE,
            crate::report::escape(&cell.point),
            seed,
        );
    }
    body += "</ul>\n";
    let report = dir.join(crate::run_folder::REPORT_FILE);
    let page = crate::report::page(&format!("{} sweep: {}", T::NAME, title), &body);
    imitation::files::write_atomically(&report, page.as_bytes())
        .with_context(|| format!("cannot write {}", report.display()))?;
    let mut stdout = std::io::stdout().lock();
    writeln!(stdout, "wrote {}", path.display())?;
    writeln!(stdout, "report: {}", report.display())?;
    Ok(())
}

/// Each value's paired comparisons with the baseline on its test episodes: every cell's, and
/// with replicates the pooled and across-seed rows (see [`crate::experiment::PairedRow`]).
pub(super) fn sweep_paired<T: Task>(
    plan: &SweepPlan<T::Config>,
    dir: &Path,
) -> Result<Vec<(String, crate::experiment::PairedRow)>> {
    use crate::experiment::{paired_differences, paired_row, read_test_values, BASELINE};
    let mut rows = Vec::new();
    for (k, point) in plan.points.iter().enumerate() {
        let cells: Vec<&Cell<T::Config>> =
            plan.cells.iter().filter(|c| c.point_index == k).collect();
        let Some(first) = cells.first() else { continue };
        let algos = T::protocol(&first.config).algos;
        if !algos.iter().any(|a| a == BASELINE) {
            return Ok(Vec::new());
        }
        for algo in algos.iter().filter(|a| *a != BASELINE) {
            let (mut pooled, mut per_seed) = (Vec::new(), Vec::new());
            for cell in &cells {
                let folder = dir.join(&cell.folder);
                let (Some(ours), Some(baseline)) = (
                    read_test_values(&folder, algo)?,
                    read_test_values(&folder, BASELINE)?,
                ) else {
                    continue;
                };
                if let Some(d) = paired_differences(&ours, &baseline) {
                    rows.push((point.clone(), paired_row(algo, &cell.seed.to_string(), &d)));
                    per_seed.push(d.iter().sum::<f64>() / d.len() as f64);
                    pooled.extend(d);
                }
            }
            if cells.len() > 1 && per_seed.len() == cells.len() {
                rows.push((point.clone(), paired_row(algo, "pooled", &pooled)));
                rows.push((point.clone(), paired_row(algo, "across seeds", &per_seed)));
            }
        }
    }
    Ok(rows)
}

/// The final figure's rows: with one seed, each cell's rows as they are; with replicates, one
/// row per value and algorithm, the mean of its replicates' means with a 95% interval over
/// them (`n` is then the number of seeds).
pub(super) fn pool_replicates<C>(finals: Vec<(&Cell<C>, ResultRow)>, seeds: u32) -> Vec<ResultRow> {
    if seeds <= 1 {
        return finals.into_iter().map(|(_, r)| r).collect();
    }
    let mut pooled: Vec<(usize, ResultRow, Vec<f64>)> = Vec::new();
    for (cell, row) in finals {
        match pooled
            .iter_mut()
            .find(|(k, r, _)| *k == cell.point_index && r.algo == row.algo)
        {
            Some((_, _, means)) => means.push(row.mean),
            None => {
                let mean = row.mean;
                pooled.push((cell.point_index, row, vec![mean]));
            }
        }
    }
    pooled
        .into_iter()
        .map(|(_, row, means)| {
            let summary = Summary::of(&means);
            ResultRow {
                mean: summary.mean,
                ci_low: summary.ci_low,
                ci_high: summary.ci_high,
                n: summary.n,
                ..row
            }
        })
        .collect()
}
