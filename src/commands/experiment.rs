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

/// A task's experiment command: its settings and run flags (shared with `sweep`), and
/// `--seeds`.
#[derive(Args, Debug)]
pub struct ExperimentCommand<T: Task> {
    /// The settings, `--config`, `--resume`, `--out`.
    #[command(flatten)]
    pub experiment: ExperimentArgs<T>,
    /// Independent training runs with seeds S, S+1, ... (S: `--seed`), everything else
    /// shared, the validation and test episodes included: DIR/seed-K/ each, pooled into
    /// DIR/results.csv (the across-seed mean and its 95% interval), DIR/curves.png (bands over
    /// seeds) and DIR/paired.csv (each algorithm against sup on the same test episodes).
    #[arg(long, conflicts_with = "resume", value_parser = clap::value_parser!(u32).range(1..=i64::from(crate::seeds::MAX_SEEDS)))]
    pub seeds: Option<u32>,
    /// How the page of `--expert person` is served.
    #[command(flatten)]
    pub person: crate::person::PersonOptions,
    /// Print, at the end, where each algorithm trained in this run spent its time (the run
    /// writes it to DIR/timings.json either way).
    #[arg(long)]
    pub verbose: bool,
}

impl<T: Task> ExperimentArgs<T> {
    /// The configuration these flags ask for.
    pub fn resolve(&self) -> Result<config::Resolved<T::Config>> {
        self.run.resolve(
            false,
            true,
            T::REQUIRED_FIELDS,
            &T::other_defaults(),
            |c: &mut T::Config| self.settings.apply(c),
        )
    }
}

/// Runs the experiment the flags ask for and prints its summary.
pub fn run<T: Task>(command: &ExperimentCommand<T>) -> Result<()> {
    let args = &command.experiment;
    let seeds = match &args.run.resume {
        Some(dir) => crate::seeds::seeds_of(dir)?,
        None => command.seeds,
    };
    let person_given = command.person != crate::person::PersonOptions::default();
    match seeds {
        Some(_) if person_given => {
            anyhow::bail!(
                "{}, which --seeds cannot be (a person labels one run at a time)",
                crate::person::FLAGS_NEED_PERSON
            )
        }
        Some(seeds) => crate::seeds::run_seeds::<T>(args.resolve()?, seeds, command.verbose),
        None => crate::experiment::run_and_report::<T>(
            args.resolve()?,
            command.person.clone(),
            person_given,
            command.verbose,
        ),
    }
}
