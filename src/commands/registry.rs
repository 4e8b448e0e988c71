//! The lab's tasks as the command line's subcommands: each task of the task list (in
//! `src/tasks/mod.rs`) becomes a subcommand of `dagger-lab`, of `dagger-lab sweep` and of
//! `dagger-lab frames`, with its defaults in their help: adding a task is a file in `tasks/` and
//! a line of that list. It belongs to the command line: the tasks know
//! nothing of it, and the commands it dispatches to do not import it back.

use std::path::Path;

use anyhow::Result;

use super::experiment::{self, ExperimentCommand};
use super::frames::{self, FramesArgs};
use super::sweep::{self, MergeArgs, RunCellArgs, SweepArgs};
use crate::tasks::{for_each_task, with_task_defaults, Task};

/// Writes the subcommand enums and their dispatch for the tasks listed.
macro_rules! register_tasks {
    ($($variant:ident => $task:ty),+ $(,)?) => {
        /// The experiments, one subcommand per task (`dagger-lab mario`).
        #[derive(clap::Subcommand, Debug)]
        pub enum TaskCommand {
            $(
                #[command(about = <$task as Task>::ABOUT)]
                #[allow(missing_docs)]
                $variant(ExperimentCommand<$task>),
            )+
        }

        /// The sweeps, one subcommand per task (`dagger-lab sweep mario`).
        #[derive(clap::Subcommand, Debug)]
        pub enum SweepTask {
            $(
                #[command(about = <$task as Task>::SWEEP_ABOUT)]
                #[allow(missing_docs)]
                $variant(SweepArgs<$task>),
            )+
        }

        /// The frames, one subcommand per task (`dagger-lab frames mario`).
        #[derive(clap::Subcommand, Debug)]
        pub enum FramesTask {
            $(
                #[command(about = <$task as Task>::FRAMES_ABOUT)]
                #[allow(missing_docs)]
                $variant(FramesArgs<$task>),
            )+
        }

        impl TaskCommand {
            /// Runs the experiment.
            pub fn run(&self) -> Result<()> {
                match self {
                    $(TaskCommand::$variant(args) => experiment::run(args),)+
                }
            }
        }

        impl SweepTask {
            /// Runs the sweep.
            pub fn run(&self) -> Result<()> {
                match self {
                    $(SweepTask::$variant(args) => sweep::run(args),)+
                }
            }
        }

        /// Runs cell `k` of the planned sweep in `dir` of the task named `task`.
        pub fn run_cell(task: &str, dir: &Path, k: usize) -> Result<()> {
            $(if task == <$task as Task>::NAME {
                return sweep::run_cell_of::<$task>(dir, k);
            })+
            unknown_task(task, dir)
        }

        /// Merges the planned sweep in `dir` of the task named `task`.
        pub fn merge(task: &str, dir: &Path) -> Result<()> {
            $(if task == <$task as Task>::NAME {
                return sweep::merge_of::<$task>(dir);
            })+
            unknown_task(task, dir)
        }

        fn unknown_task(task: &str, dir: &Path) -> Result<()> {
            let known = [$(<$task as Task>::NAME),+];
            anyhow::bail!(
                "{}: a sweep of `{task}`, which this lab does not have (it has {})",
                dir.join(sweep::PLAN_FILE).display(),
                known.join(", ")
            )
        }

        impl FramesTask {
            /// Plays and draws the episode.
            pub fn run(&self) -> Result<()> {
                match self {
                    $(FramesTask::$variant(args) => frames::run(args),)+
                }
            }
        }

        /// The command line with every task's defaults in its help.
        pub fn with_defaults(command: clap::Command) -> clap::Command {
            $(let command = with_task_defaults::<$task>(command);)+
            command
        }

        /// Every task's subcommand name, as clap spells it, with the task's own name.
        #[cfg(test)]
        pub fn names() -> Vec<(String, &'static str)> {
            vec![$((
                stringify!($variant).to_lowercase(),
                <$task as Task>::NAME,
            )),+]
        }
    };
}

/// `dagger-lab sweep`: which task to sweep, or a planned sweep's cell or merge.
#[derive(clap::Args, Debug)]
pub struct SweepCommand {
    /// What to do.
    #[command(subcommand)]
    pub action: SweepAction,
}

/// A sweep of a task, or one step of a planned sweep.
#[derive(clap::Subcommand, Debug)]
pub enum SweepAction {
    /// Sweeps a task.
    #[command(flatten)]
    Task(Box<SweepTask>),
    /// Runs one cell of a planned sweep (what each task of `sweep.sbatch` does): skips it if
    /// it finished, resumes it if it was interrupted.
    RunCell(RunCellArgs),
    /// Gathers a planned sweep's finished cells into results.csv, final.png and report.html;
    /// fails, naming them, while any cell has not finished.
    Merge(MergeArgs),
}

impl SweepCommand {
    /// Runs what was asked.
    pub fn run(&self) -> Result<()> {
        match &self.action {
            SweepAction::Task(task) => task.run(),
            SweepAction::RunCell(args) => {
                let task = sweep::read_header(&args.dir)?;
                run_cell(&task, &args.dir, args.cell)
            }
            SweepAction::Merge(args) => {
                let task = sweep::read_header(&args.dir)?;
                merge(&task, &args.dir)
            }
        }
    }
}

/// `dagger-lab frames`: which task to play.
#[derive(clap::Args, Debug)]
pub struct FramesCommand {
    /// The task.
    #[command(subcommand)]
    pub task: FramesTask,
}

for_each_task!(register_tasks);

#[cfg(test)]
mod tests {
    #[test]
    fn every_task_is_called_by_its_name() {
        for (subcommand, name) in super::names() {
            assert_eq!(subcommand, name);
        }
    }
}
