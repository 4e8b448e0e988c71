//! `dagger-lab sweep mario|kart`: a grid of independent experiments, one *cell* per value of
//! the task's swept setting (the stage difficulty, the track) and replicate seed, each in its
//! own sub-folder, gathered into `results.csv` (the swept value, and the seed when there are
//! replicates, as extra first columns) and `final.png`, the returned policies' metric against
//! the swept value.
//!
//! A sweep is planned, its cells run, and their results merged, always through the same code:
//! `plan.json` holds every cell's full settings; `sweep run-cell DIR K` runs one cell (skipping
//! a finished one, resuming an interrupted one, one task at a time per cell); `sweep merge DIR`
//! gathers the finished cells. A plain sweep does all three on this machine; `--plan` writes the
//! plan and a SLURM job array (`sweep.sbatch`, see [`slurm`]) instead, one array task per cell.

mod slurm;

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::{ArgMatches, Args, FromArgMatches};
use imitation::Summary;
use serde::{Deserialize, Serialize};

use super::experiment::ExperimentArgs;
use crate::config;
use crate::experiment::{expert_reference, read_returned, run_plan, RunOptions};
use crate::plot::{learning_curves, XAxis};
use crate::results::{print_table, ResultRow};
use crate::run_folder::claim_out_dir;
use crate::tasks::{Axis, Flags, Plan, Task};
pub use slurm::SlurmFlags;

/// Test episodes the expert plays (at most) in each experiment of a sweep, for the reference
/// line.
const EXPERT_EPISODES: usize = 48;

/// The file in a sweep's folder that holds every cell's settings.
pub const PLAN_FILE: &str = "plan.json";

/// The folder in a sweep's folder where cells record that they finished or failed.
const CELLS_FOLDER: &str = "cells";

/// Most replicate seeds a sweep takes.
const MAX_SEEDS: u32 = 1000;

/// A sweep of task `T`: its own flag, named by the task's [`Axis`], `--seeds`, `--plan` and the
/// SLURM options, and every flag of the task's experiment, which apply to each experiment of
/// the sweep.
#[derive(Debug)]
pub struct SweepArgs<T: Task> {
    /// The swept setting's column: the axis whose flag was given, or the task's first.
    pub column: &'static str,
    /// The swept values, when given.
    pub values: Option<Vec<String>>,
    /// Whether the swept setting's own flag (`--difficulty`) was given, which a sweep refuses.
    pub single_given: bool,
    /// Replicates of every value, with seeds `seed`, `seed + 1`, ...
    pub seeds: Option<u32>,
    /// Write the plan and the SLURM job array into this folder instead of running.
    pub plan: Option<PathBuf>,
    /// The job array's SLURM options.
    pub slurm: SlurmFlags,
    /// The experiment's flags.
    pub base: ExperimentArgs<T>,
}

impl<T: Task> FromArgMatches for SweepArgs<T> {
    fn from_arg_matches(matches: &ArgMatches) -> Result<Self, clap::Error> {
        let axes = T::axes();
        let axis = axes
            .iter()
            .find(|a| matches.contains_id(a.flag))
            .unwrap_or(&axes[0]);
        Ok(SweepArgs {
            column: axis.column,
            values: matches.get_one::<Vec<String>>(axis.flag).cloned(),
            single_given: matches.contains_id(axis.field),
            seeds: matches.get_one::<u32>("seeds").copied(),
            plan: matches.get_one::<PathBuf>("plan").cloned(),
            slurm: SlurmFlags::from_arg_matches(matches)?,
            base: ExperimentArgs::from_arg_matches(matches)?,
        })
    }

    fn update_from_arg_matches(&mut self, matches: &ArgMatches) -> Result<(), clap::Error> {
        *self = SweepArgs::from_arg_matches(matches)?;
        Ok(())
    }
}

impl<T: Task> Args for SweepArgs<T> {
    fn augment_args(command: clap::Command) -> clap::Command {
        let axes = T::axes();
        // The sweep's own flags first, as its help shows them: one flag an axis, at most one
        // of them given.
        let mut command = command;
        for axis in &axes {
            let others: Vec<&str> = axes
                .iter()
                .map(|a| a.flag)
                .filter(|f| *f != axis.flag)
                .collect();
            command = command.arg(
                clap::Arg::new(axis.flag)
                    .long(axis.flag)
                    .value_name(axis.value_name)
                    .help(axis.help)
                    .value_parser(clap::builder::ValueParser::new(axis.parse))
                    .conflicts_with_all(others),
            );
        }
        let command = command
            .arg(
                clap::Arg::new("seeds")
                    .long("seeds")
                    .value_name("N")
                    .help(
                        "Replicates of every value, trained with seeds seed, seed+1, ... and \
                         scored on the first seed's validation and test episodes (results.csv \
                         gains a seed column; the final figure's intervals span the seeds) \
                         [default: 1]",
                    )
                    .value_parser(clap::value_parser!(u32).range(1..=i64::from(MAX_SEEDS))),
            )
            .arg(
                clap::Arg::new("plan")
                    .long("plan")
                    .value_name("DIR")
                    .help(
                        "Write the plan (plan.json) and a SLURM job array (sweep.sbatch) into \
                         DIR instead of running; then `sbatch DIR/sweep.sbatch` and `sweep \
                         merge DIR`",
                    )
                    .value_parser(clap::value_parser!(PathBuf))
                    .conflicts_with_all(["out", "resume"]),
            );
        let command = SlurmFlags::augment_args(command);
        ExperimentArgs::<T>::augment_args(command).mut_arg("out", |out| {
            out.required_unless_present_any(["resume", "plan"])
        })
    }

    fn augment_args_for_update(command: clap::Command) -> clap::Command {
        SweepArgs::<T>::augment_args(command)
    }
}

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
struct PlanHeader {
    lab_version: String,
    task: String,
}

/// `sweep run-cell DIR K`.
#[derive(clap::Args, Debug)]
pub struct RunCellArgs {
    /// The sweep's folder (where plan.json is).
    pub dir: PathBuf,
    /// The cell, from 0 (the SLURM array task id).
    pub cell: usize,
}

/// `sweep merge DIR`.
#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// The sweep's folder (where plan.json is).
    pub dir: PathBuf,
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

fn read_plan_text(path: &Path) -> Result<String> {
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
fn read_plan<T: Task>(dir: &Path) -> Result<(SweepPlan<T::Config>, String)> {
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
fn check_plan<T: Task>(plan: &SweepPlan<T::Config>) -> Result<(), String> {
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
fn axis_of<T: Task>(column: &str) -> Option<Axis<T::Config>> {
    T::axes().into_iter().find(|a| a.column == column)
}

/// What a cell's `K.finished` mark holds: its folder and a fingerprint of its settings, so
/// that a cell whose settings were edited in `plan.json` since no longer counts as finished.
fn finished_mark<C: Serialize>(cell: &Cell<C>) -> String {
    format!(
        "{}\n{}\n",
        cell.folder,
        imitation::files::content_hash(config::write(&cell.config).as_bytes())
    )
}

/// Whether cell `k` finished, with the settings it has now.
fn finished_as_planned<C: Serialize>(dir: &Path, k: usize, cell: &Cell<C>) -> Result<bool, String> {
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

/// Runs the sweep the flags ask for.
pub fn run<T: Task>(args: &SweepArgs<T>) -> Result<()> {
    let axis = axis_of::<T>(args.column).expect("the column of one of the task's axes");
    if args.single_given {
        bail!(
            "sweep {} takes --{}, not --{}",
            T::NAME,
            axis.flag,
            axis.field.replace('_', "-")
        );
    }
    if args.plan.is_none() && args.slurm.any_given() {
        bail!("the --slurm-* options go with --plan DIR (they are written into its sweep.sbatch)");
    }
    slurm::check_flags(&args.slurm)?;
    let mut run = args.base.run.clone();
    if let Some(dir) = &args.plan {
        run.out = Some(dir.clone());
    }
    let more_given = args.values.is_some() || args.seeds.is_some();
    let resolved = run.resolve(
        more_given,
        false,
        T::REQUIRED_FIELDS,
        &T::other_defaults(),
        |c: &mut T::Config| args.base.settings.apply(c),
    )?;
    let out = resolved.out.clone();
    if resolved.resume {
        // The plan is the one saved there; every cell not finished runs.
        let (plan, _) = read_plan::<T>(&out)?;
        for k in 0..plan.cells.len() {
            run_cell::<T>(&out, k, true)?;
        }
        return merge::<T>(&out);
    }
    let values = args.values.clone().unwrap_or_else(axis.default);
    let plan = make_plan::<T>(&resolved, values, args.seeds.unwrap_or(1), &axis)?;
    let mut ours = vec![
        PLAN_FILE,
        slurm::SCRIPT_FILE,
        slurm::LOGS_FOLDER,
        CELLS_FOLDER,
        "results.csv",
        "final.png",
        crate::run_folder::REPORT_FILE,
        "*.partial",
        "*.partial.png",
    ];
    let sub_folders = format!("{}-*", axis.column);
    ours.push(&sub_folders);
    let again = format!(
        "give --resume {} to go on with the sweep there",
        out.display()
    );
    claim_out_dir(&out, &ours, resolved.overwrite, &again)?;
    let path = out.join(PLAN_FILE);
    let json = serde_json::to_string_pretty(&plan).context("cannot write the plan")? + "\n";
    // The script before the plan: a plan is there only with its script (a full disk in
    // between leaves a script whose cells say the plan is missing).
    let script = match args.plan {
        Some(_) => Some(slurm::write_script(
            &out,
            T::NAME,
            plan.cells.len(),
            &args.slurm,
        )?),
        None => None,
    };
    imitation::files::write_atomically(&path, json.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))?;
    if let Some(script) = script {
        println!("wrote {} ({} cells)", path.display(), plan.cells.len());
        println!("wrote {}", script.display());
        println!("submit: sbatch {}", script.display());
        println!(
            "then, when its tasks are done: dagger-lab sweep merge {}",
            out.display()
        );
        return Ok(());
    }
    for k in 0..plan.cells.len() {
        run_cell::<T>(&out, k, true)?;
    }
    merge::<T>(&out)
}

/// A cell's folder name.
fn sub_folder(column: &str, k: usize, point: &str, seed: Option<u64>) -> String {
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
fn make_plan<T: Task>(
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
fn cell_mark(dir: &Path, k: usize, what: &str) -> PathBuf {
    dir.join(CELLS_FOLDER).join(format!("{k}.{what}"))
}

/// Runs cell `k` of the sweep in `dir` (see [`run_cell`]), after finding its task.
pub fn run_cell_of<T: Task>(dir: &Path, k: usize) -> Result<()> {
    run_cell::<T>(dir, k, false)
}

/// Runs cell `k` of the sweep in `dir`, unless it has finished: resumes it if a run of it was
/// interrupted, and waits for any other process running the same cell, so that a requeued or
/// duplicated task does no harm.
fn run_cell<T: Task>(dir: &Path, k: usize, local: bool) -> Result<()> {
    let (plan, source) = read_plan::<T>(dir)?;
    let Some(cell) = plan.cells.get(k) else {
        bail!(
            "{source}: no cell {k} (it has {}, numbered 0 to {})",
            plan.cells.len(),
            plan.cells.len() - 1
        );
    };
    let marks = dir.join(CELLS_FOLDER);
    std::fs::create_dir_all(&marks)
        .with_context(|| format!("cannot create {}", marks.display()))?;
    let lock_path = cell_mark(dir, k, "lock");
    let lock = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&lock_path)
        .with_context(|| format!("cannot open {}", lock_path.display()))?;
    // Rust's own file lock (flock on Unix): held until `lock` is dropped at the end.
    lock.lock()
        .with_context(|| format!("cannot lock {}", lock_path.display()))?;
    let what = match plan.seeds {
        1 => format!("{} {}", plan.column, cell.point),
        _ => format!("{} {}, seed {}", plan.column, cell.point, cell.seed),
    };
    let folder = dir.join(&cell.folder);
    let finished = cell_mark(dir, k, "finished");
    let stale = match finished_as_planned(dir, k, cell) {
        // A finished cell's folder must still read back whole, as the merge will read it.
        Ok(true) => match read_cell::<T>(&folder, cell) {
            Ok(_) => {
                eprintln!(
                    "cell {k} ({what}): finished before, in {}",
                    folder.display()
                );
                return Ok(());
            }
            Err(e) => Some(format!("{e:#}: running it again")),
        },
        Ok(false) => None,
        Err(stale) => Some(stale),
    };
    if let Some(stale) = stale {
        eprintln!("cell {k} ({what}): {stale}");
        std::fs::remove_file(&finished)
            .with_context(|| format!("cannot remove {}", finished.display()))?;
    }
    eprintln!("cell {k} ({what}): {}", folder.display());
    let failed = cell_mark(dir, k, "failed");
    let _ = std::fs::remove_file(&failed);
    let ran = (|| {
        let checked = Plan::<T>::new(cell.config.clone(), &source)?;
        let resume = folder.join(crate::run_folder::CONFIG_FILE).exists();
        let expert_episodes =
            (T::protocol(checked.config()).test.value as usize).min(EXPERT_EPISODES);
        // The sweep owns its sub-folders: one without a configuration starts afresh.
        let options = RunOptions {
            resume,
            overwrite: true,
            progress: local,
            expert_episodes,
            person: None,
        };
        run_plan(&checked, &folder, options).map(|_| ())
    })();
    match ran {
        Ok(()) => imitation::files::write_atomically(&finished, finished_mark(cell).as_bytes())
            .with_context(|| format!("cannot write {}", finished.display())),
        Err(e) => {
            let _ = imitation::files::write_atomically(&failed, format!("{e:#}\n").as_bytes());
            Err(e.context(format!("cell {k} ({what}) failed")))
        }
    }
}

/// What a finished cell's folder holds for the merge: each algorithm's rows with its returned
/// one, and the expert's reference.
struct CellRows {
    algos: Vec<(Vec<ResultRow>, ResultRow)>,
    expert: Option<ResultRow>,
}

/// Reads a finished cell's folder back, as the merge needs it and as `run-cell` checks it:
/// each algorithm's checkpoint whole, the expert's reference wherever the cell has test
/// episodes (every cell plays the expert on the first of them, so a missing one is named, not
/// left out), and every part made with the cell's own settings.
fn read_cell<T: Task>(folder: &Path, cell: &Cell<T::Config>) -> Result<CellRows> {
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

/// Gathers the sweep in `dir` (see [`merge`]), after finding its task.
pub fn merge_of<T: Task>(dir: &Path) -> Result<()> {
    merge::<T>(dir)
}

/// Writes the sweep's `results.csv`, `final.png` and `report.html` from its finished cells,
/// or fails naming the cells that have not finished.
fn merge<T: Task>(dir: &Path) -> Result<()> {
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
fn sweep_paired<T: Task>(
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
fn pool_replicates<C>(finals: Vec<(&Cell<C>, ResultRow)>, seeds: u32) -> Vec<ResultRow> {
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
