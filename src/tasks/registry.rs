//! The one list of the lab's tasks. Each line makes a task a subcommand of `dagger-lab`, of
//! `dagger-lab sweep` and of `dagger-lab frames`, with its defaults in their help: adding a
//! task is a file in `tasks/` and a line here.

use std::path::Path;

use anyhow::Result;

use super::{kart, mario, with_task_defaults, Task};
use crate::commands::experiment::{self, ExperimentCommand};
use crate::commands::frames::{self, FramesArgs};
use crate::commands::sweep::{self, SweepArgs};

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

register_tasks! {
    Mario => mario::Mario,
    Kart => kart::Kart,
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_task_is_called_by_its_name() {
        for (subcommand, name) in super::names() {
            assert_eq!(subcommand, name);
        }
    }
}
