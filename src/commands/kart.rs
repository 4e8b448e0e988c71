//! `dagger-lab kart`: the paper's kart experiment. Every algorithm fits ridge regression
//! (lambda 1e-3) from the 1,425 LAB features of the rendered view to the pure-pursuit expert's
//! steering, one lap of data an iteration, and is scored by falls per lap on test laps that
//! start at seeded points of the track.

use anyhow::Result;
use clap::Args;
use imitation::{Algorithm, Budget, TrainConfig};
use kart::{KartTask, PurePursuit, Track};
use learners::Ridge;
use serde::{Deserialize, Serialize};

use crate::config;
use crate::experiment::{self, Experiment, Finished, Settings};

/// The experiment's settings, as written to `config.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KartConfig {
    pub algos: Vec<String>,
    pub iterations: u32,
    /// A built-in track (oval, kidney, star) or a track file.
    pub track: String,
    /// Laps of training data per iteration.
    pub train_laps: u64,
    /// Test laps for every iteration's policy, each from a seeded start.
    pub eval_laps: u64,
    /// Validation laps on which DAgger picks its best iteration.
    pub validation_laps: u64,
    pub seed: u64,
    pub ridge_lambda: f64,
}

impl Default for KartConfig {
    fn default() -> KartConfig {
        KartConfig {
            algos: ["sup", "smile:0.1", "dagger"].map(String::from).to_vec(),
            iterations: 20,
            track: "star".into(),
            train_laps: 1,
            eval_laps: 6,
            validation_laps: 2,
            seed: 1,
            ridge_lambda: 1e-3,
        }
    }
}

impl KartConfig {
    /// Checks every field; `source` names where the values came from in errors.
    pub fn check(&self, source: &str) -> Result<Vec<Algorithm>> {
        let bad = |field: &str, expected: &str, found: String| {
            Err(config::out_of_range(source, field, expected, found))
        };
        if self.algos.is_empty() {
            return bad("algos", "a non-empty list", "[]".into());
        }
        let algos = super::parse_algos(&self.algos, source)?;
        if !(1..=1_000).contains(&self.iterations) {
            return bad("iterations", "1 to 1000", self.iterations.to_string());
        }
        if !(1..=1_000).contains(&self.train_laps) {
            return bad("train_laps", "1 to 1000", self.train_laps.to_string());
        }
        if !(2..=10_000).contains(&self.eval_laps) {
            return bad(
                "eval_laps",
                "2 to 10000 (a confidence interval needs 2)",
                self.eval_laps.to_string(),
            );
        }
        if self.validation_laps > 10_000 {
            return bad(
                "validation_laps",
                "0 to 10000",
                self.validation_laps.to_string(),
            );
        }
        if !(self.ridge_lambda.is_finite() && self.ridge_lambda > 0.0) {
            return bad(
                "ridge_lambda",
                "a positive number",
                self.ridge_lambda.to_string(),
            );
        }
        Ok(algos)
    }

    pub fn task(&self) -> Result<KartTask> {
        let track = Track::named_or_file(&self.track)?;
        let mut task = KartTask::new(track, 1)?;
        task.random_starts = true;
        Ok(task)
    }

    pub fn train_config(&self) -> TrainConfig {
        TrainConfig {
            iterations: self.iterations,
            budget: Budget::Episodes(self.train_laps as usize),
            validation: Budget::Episodes(self.validation_laps as usize),
            test: Budget::Episodes(self.eval_laps as usize),
            diagnostics: Budget::Episodes(0),
            seed: self.seed,
        }
    }

    pub fn learner(&self) -> Ridge {
        Ridge {
            lambda: self.ridge_lambda,
        }
    }
}

#[derive(Args, Debug, Default)]
pub struct KartArgs {
    /// Algorithms, comma-separated [default: sup,smile:0.1,dagger].
    #[arg(long, value_delimiter = ',')]
    pub algos: Option<Vec<String>>,
    /// Training iterations [default: 20].
    #[arg(long)]
    pub iterations: Option<u32>,
    /// A built-in track (oval, kidney, star) or a track file [default: star].
    #[arg(long)]
    pub track: Option<String>,
    /// Laps of training data per iteration [default: 1].
    #[arg(long)]
    pub train_laps: Option<u64>,
    /// Test laps for each iteration's policy [default: 6].
    #[arg(long)]
    pub eval_laps: Option<u64>,
    /// Validation laps for DAgger's choice of iteration [default: 2].
    #[arg(long)]
    pub validation_laps: Option<u64>,
    #[arg(long)]
    pub seed: Option<u64>,
    /// Ridge regularisation [default: 1e-3].
    #[arg(long)]
    pub ridge_lambda: Option<f64>,
    #[command(flatten)]
    pub run: config::RunFlags,
}

impl KartArgs {
    /// The configuration these flags ask for.
    pub fn resolve(&self) -> Result<config::Resolved<KartConfig>> {
        self.run.resolve(false, true, |c| self.apply(c))
    }

    /// The same for a sweep, where `more_given` says whether the sweep's own flags were given
    /// (they cannot go with `--resume` either); resuming, the sweep reads its own file, so
    /// the configuration returned is the default.
    pub fn resolve_for_sweep(&self, more_given: bool) -> Result<config::Resolved<KartConfig>> {
        self.run.resolve(more_given, false, |c| self.apply(c))
    }

    /// Copies the settings given as flags into `c`; says whether there were any.
    fn apply(&self, c: &mut KartConfig) -> bool {
        config::overlay!(
            self,
            c,
            [
                algos,
                iterations,
                track,
                train_laps,
                eval_laps,
                validation_laps,
                seed,
                ridge_lambda
            ]
        )
    }
}

pub fn run(args: &KartArgs) -> Result<()> {
    experiment::run_and_report(args.resolve()?)
}

impl Settings for KartConfig {
    fn title(&self) -> String {
        format!("Kart, {}", self.track)
    }

    fn y_label(&self) -> &'static str {
        "falls per lap"
    }

    fn headline(&self) -> String {
        format!(
            "{}: falls per lap on {} test laps",
            self.title(),
            self.eval_laps
        )
    }

    fn test_episodes(&self) -> usize {
        self.eval_laps as usize
    }

    fn run_in(&self, source: &str, experiment: &Experiment) -> Result<Vec<Finished>> {
        let algos = self.check(source)?;
        let task = self.task()?;
        experiment.run(
            &task,
            &PurePursuit::default(),
            &self.learner(),
            &algos,
            &self.train_config(),
        )
    }
}
