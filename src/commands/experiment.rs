//! `dagger-lab mario`, `dagger-lab kart`, ...: one experiment of a [`Task`], from its flags or
//! a configuration file, into an output folder (see [`crate::experiment`]).

use anyhow::Result;
use clap::Args;

use crate::config::{self, RunFlags};
use crate::tasks::{Flags, Task};

/// A task's settings as flags, and where the run goes.
#[derive(Args, Debug)]
pub struct ExperimentArgs<T: Task> {
    /// The task's settings.
    #[command(flatten)]
    pub settings: T::Flags,
    /// `--config`, `--resume`, `--out`.
    #[command(flatten)]
    pub run: RunFlags,
}

impl<T: Task> ExperimentArgs<T> {
    /// The configuration these flags ask for.
    pub fn resolve(&self) -> Result<config::Resolved<T::Config>> {
        self.run
            .resolve(false, true, |c: &mut T::Config| self.settings.apply(c))
    }
}

/// Runs the experiment the flags ask for and prints its summary.
pub fn run<T: Task>(args: &ExperimentArgs<T>) -> Result<()> {
    crate::experiment::run_and_report::<T>(args.resolve()?)
}
