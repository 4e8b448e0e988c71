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
//!
//! `plan` makes and checks `plan.json`; `merge` gathers the cells' results.

mod merge;
mod plan;
mod slurm;
pub use merge::merge_of;
use merge::{merge, read_cell};
use plan::*;
pub use plan::{read_header, Cell, SweepPlan};

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::{ArgMatches, Args, FromArgMatches};

use super::experiment::ExperimentArgs;
use crate::experiment::{run_plan, RunOptions};
use crate::run_folder::claim_out_dir;
use crate::tasks::{Flags, Plan, Task};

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

/// A sweep of task `T`: its own flag, named by the task's [`Axis`](crate::tasks::Axis), `--seeds`, `--plan` and the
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
        let Some(axis) = axes
            .iter()
            .find(|a| matches.contains_id(a.flag))
            .or(axes.first())
        else {
            return Err(clap::Error::raw(
                clap::error::ErrorKind::InvalidSubcommand,
                format!(
                    "the {} task has nothing to sweep (Task::axes is empty)\n",
                    T::NAME
                ),
            ));
        };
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
