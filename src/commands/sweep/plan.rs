//! A sweep's plan (`plan.json`): made from the flags, read back and checked as a whole, and
//! the marks that say how each cell ended.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};

use crate::config;
use crate::tasks::{Axis, Plan, Task};

use super::*;

/// A sweep's plan, as `plan.json` holds it: every cell's full settings.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepPlan<C> {
    /// The version of the lab that wrote it (a cell is run only by the same version).
    pub lab_version: String,
    /// The task's name (`mario`).
    pub task: String,
    /// The swept setting's column (`difficulty`).
    pub column: String,
    /// The swept values, as given (difficulties or tracks).
    pub points: Vec<String>,
    /// Replicates of each value.
    pub seeds: u32,
    /// The settings every cell shares but the swept value and the seed.
    pub base: C,
    /// The cells, value by value, each value's replicates in order.
    pub cells: Vec<Cell<C>>,
}

/// One experiment of a sweep.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cell<C> {
    /// The swept value.
    pub point: String,
    /// Where the value is in the sweep's list, from 0.
    pub point_index: usize,
    /// The run's seed.
    pub seed: u64,
    /// The cell's sub-folder, relative to the sweep's folder.
    pub folder: String,
    /// Its full, checked settings (input files pinned).
    pub config: C,
}

/// What `run-cell` and `merge` read first, to find the task.
#[derive(Deserialize)]
pub(super) struct PlanHeader {
    lab_version: String,
    task: String,
}

/// The task of the plan in `dir`, checked to be from this version of the lab.
pub fn read_header(dir: &Path) -> Result<String> {
    let path = dir.join(PLAN_FILE);
    let text = read_plan_text(&path)?;
    let header: PlanHeader = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a sweep plan", path.display()))?;
    let ours = env!("CARGO_PKG_VERSION");
    if header.lab_version != ours {
        bail!(
            "{}: written by dagger-lab {}, and this is {ours}: plan the sweep again with this \
             version (results are only comparable from one version)",
            path.display(),
            header.lab_version
        );
    }
    Ok(header.task)
}

pub(super) fn read_plan_text(path: &Path) -> Result<String> {
    imitation::files::read_text_bounded(path, imitation::files::MAX_INPUT_BYTES)
        .map_err(anyhow::Error::msg)
        .with_context(|| {
            format!(
                "cannot read {} (is this a sweep's folder? `sweep <task> --plan DIR` or a plain \
             sweep writes it)",
                path.display()
            )
        })
}

/// Reads the plan of task `T` in `dir`.
pub(super) fn read_plan<T: Task>(dir: &Path) -> Result<(SweepPlan<T::Config>, String)> {
    let path = dir.join(PLAN_FILE);
    let source = path.display().to_string();
    let text = read_plan_text(&path)?;
    let plan: SweepPlan<T::Config> =
        serde_json::from_str(&text).with_context(|| format!("{source}: not a {} plan", T::NAME))?;
    if plan.task != T::NAME || plan.cells.is_empty() {
        bail!("{source}: not a {} sweep with cells", T::NAME);
    }
    check_plan::<T>(&plan).map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    Ok((plan, source))
}

/// Checks a plan as a whole, since a hand-edited `plan.json` can be typed right and still
/// wrong: cells that write outside the sweep or into one folder, a cell for a value or seed
/// the plan does not have (or two for one), a cell whose settings disagree with its value.
pub(super) fn check_plan<T: Task>(plan: &SweepPlan<T::Config>) -> Result<(), String> {
    if !(1..=MAX_SEEDS).contains(&plan.seeds) {
        return Err(format!("seeds is {}, not 1 to {MAX_SEEDS}", plan.seeds));
    }
    if plan.points.is_empty() {
        return Err("points is empty".into());
    }
    crate::tasks::refuse_repeated(&plan.points, "points", "value").map_err(|e| e.to_string())?;
    let expected = plan.points.len() * plan.seeds as usize;
    if plan.cells.len() != expected {
        return Err(format!(
            "{} cells, where {} points of {} seeds make {expected}",
            plan.cells.len(),
            plan.points.len(),
            plan.seeds
        ));
    }
    let Some(axis) = axis_of::<T>(&plan.column) else {
        let columns: Vec<String> = T::axes()
            .iter()
            .map(|a| format!("{:?}", a.column))
            .collect();
        return Err(format!(
            "column is {:?}, where a {} sweep's is {}",
            plan.column,
            T::NAME,
            if columns.len() == 1 {
                columns[0].clone()
            } else {
                format!("one of {}", columns.join(", "))
            }
        ));
    };
    // Each value as the sweep's flag writes it ("2", not "02" or "+2"), so that a label cannot
    // be changed under a cell that finished with the same settings.
    for point in &plan.points {
        match (axis.parse)(point) {
            Ok(values) if values == [point.clone()] => {}
            written => {
                return Err(format!(
                    "points: {point:?} is not one value as --{} writes it{}",
                    axis.flag,
                    written
                        .ok()
                        .map(|v| format!(" ({})", v.join(",")))
                        .unwrap_or_default()
                ))
            }
        }
    }
    // The base whole, as a configuration is (a cell's settings are checked when it runs).
    Plan::<T>::check(&plan.base, "base").map_err(|e| format!("{e:#}"))?;
    let first_seed = T::protocol(&plan.base).seed;
    let mut folders = std::collections::HashSet::new();
    for (k, cell) in plan.cells.iter().enumerate() {
        let bad = |problem: String| Err(format!("cell {k}: {problem}"));
        let plain = !cell.folder.is_empty()
            && cell.folder != "."
            && cell.folder != ".."
            && !cell.folder.contains(['/', '\\', '\0']);
        if !plain {
            return bad(format!(
                "folder {:?} is not a plain name (a cell writes only in its own sub-folder of \
                 the sweep)",
                cell.folder
            ));
        }
        if [PLAN_FILE, CELLS_FOLDER, slurm::LOGS_FOLDER].contains(&cell.folder.as_str())
            || !folders.insert(cell.folder.clone())
        {
            return bad(format!("folder {:?} is not the cell's own", cell.folder));
        }
        if plan.points.get(cell.point_index) != Some(&cell.point) {
            return bad(format!(
                "point {:?} at point_index {} is not in points at that place",
                cell.point, cell.point_index
            ));
        }
        // Cells go value by value, each value's seeds in order, so that the merged rows
        // (and a cell's number, which names its marks) mean one thing.
        let (place, replicate) = (k / plan.seeds as usize, k % plan.seeds as usize);
        let seed = first_seed.wrapping_add(replicate as u64);
        if cell.point_index != place || cell.seed != seed {
            return bad(format!(
                "a cell for point {:?} and seed {}, where cell {k} is for point {:?} and seed \
                 {seed} (cells go value by value, each value's seeds in order)",
                cell.point, cell.seed, plan.points[place]
            ));
        }
        if T::protocol(&cell.config).seed != cell.seed {
            return bad(format!(
                "its config's seed is {}, the cell's {}",
                T::protocol(&cell.config).seed,
                cell.seed
            ));
        }
        let mut at_point = cell.config.clone();
        (axis.set)(&mut at_point, &cell.point).map_err(|e| format!("cell {k}: {e:#}"))?;
        let field = |c: &T::Config| {
            toml::Value::try_from(c)
                .ok()
                .and_then(|v| v.get(axis.field).cloned())
        };
        if field(&at_point) != field(&cell.config) {
            return bad(format!(
                "its config's {} is not its point, {:?}",
                axis.field, cell.point
            ));
        }
    }
    Ok(())
}

/// The task's axis whose results' column is `column`.
pub(super) fn axis_of<T: Task>(column: &str) -> Option<Axis<T::Config>> {
    T::axes().into_iter().find(|a| a.column == column)
}

/// What a cell's `K.finished` mark holds: its folder and a fingerprint of its settings, so
/// that a cell whose settings were edited in `plan.json` since no longer counts as finished.
pub(super) fn finished_mark<C: Serialize>(cell: &Cell<C>) -> String {
    format!(
        "{}\n{}\n",
        cell.folder,
        imitation::files::content_hash(config::write(&cell.config).as_bytes())
    )
}

/// Whether cell `k` finished, with the settings it has now.
pub(super) fn finished_as_planned<C: Serialize>(
    dir: &Path,
    k: usize,
    cell: &Cell<C>,
) -> Result<bool, String> {
    let Ok(mark) = std::fs::read_to_string(cell_mark(dir, k, "finished")) else {
        return Ok(false);
    };
    if mark == finished_mark(cell) {
        Ok(true)
    } else {
        Err(format!(
            "finished with other settings (its config in {PLAN_FILE} was edited since, or its \
             mark): run it again"
        ))
    }
}

/// A cell's folder name.
pub(super) fn sub_folder(column: &str, k: usize, point: &str, seed: Option<u64>) -> String {
    let safe: String = point
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect();
    match seed {
        None => format!("{column}-{k:02}-{safe}"),
        Some(seed) => format!("{column}-{k:02}-{safe}-seed-{seed}"),
    }
}

/// Checks (and pins the inputs of) every cell's settings: a plan cannot hold a cell that
/// would be refused when it runs.
pub(super) fn make_plan<T: Task>(
    resolved: &config::Resolved<T::Config>,
    points: Vec<String>,
    seeds: u32,
    axis: &Axis<T::Config>,
) -> Result<SweepPlan<T::Config>> {
    if points.is_empty() {
        bail!("{}: nothing to sweep over", resolved.source);
    }
    let flag = format!("--{}", axis.flag);
    crate::tasks::refuse_repeated(&points, &flag, "value")?;
    let base = resolved.config.clone();
    if let Some(why) = (axis.inert)(&base) {
        bail!(
            "{flag}: the {} does nothing to this run ({why}), so every point would be the \
             same run; sweep generated stages, or run the files once without sweep",
            axis.column
        );
    }
    let first_seed = T::protocol(&base).seed;
    crate::seeds::check_seed_range(first_seed, seeds)?;
    // Replicates train on their own seeds and score on the same stages (the first seed's),
    // so that the paired differences between algorithms are over the same episodes.
    let eval_seed = T::protocol(&base)
        .eval_seed
        .or((seeds > 1).then_some(first_seed));
    let mut cells = Vec::new();
    for (k, point) in points.iter().enumerate() {
        for replicate in 0..u64::from(seeds) {
            let mut config = base.clone();
            (axis.set)(&mut config, point)?;
            let seed = first_seed.wrapping_add(replicate);
            T::set_seeds(&mut config, seed, eval_seed);
            let plan = Plan::<T>::fresh(config, &resolved.source)?;
            cells.push(Cell {
                point: point.clone(),
                point_index: k,
                seed,
                folder: sub_folder(axis.column, k, point, (seeds > 1).then_some(seed)),
                config: plan.config().clone(),
            });
        }
    }
    Ok(SweepPlan {
        lab_version: env!("CARGO_PKG_VERSION").to_string(),
        task: T::NAME.to_string(),
        column: axis.column.to_string(),
        points,
        seeds,
        base,
        cells,
    })
}

/// Where cell `k` records how it ended: `K.finished` once it has, `K.failed` (the error)
/// when its last run failed, and `K.lock`, held while a task runs it.
pub(super) fn cell_mark(dir: &Path, k: usize, what: &str) -> PathBuf {
    dir.join(CELLS_FOLDER).join(format!("{k}.{what}"))
}
