//! `dagger-lab mario`: the paper's Mario experiment on the platformer. Every algorithm trains
//! 4 independent linear SVMs (lambda 1e-4; solved exactly by dual coordinate descent, or by SGD
//! as in the paper) on the 27,152 features from the planner's labels, and is scored by the
//! distance its policy travels on test stages.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use imitation::{Algorithm, Budget, TrainConfig};
use learners::{LinearSvm, Solver, SvmParams};
use platformer::generator::TOP_DIFFICULTY;
use platformer::planner::Planner;
use platformer::task::MarioTask;
use platformer::Level;
use serde::{Deserialize, Serialize};

use crate::config;
use crate::experiment::{self, Experiment, Finished, Settings};

/// How the 4 button SVMs are trained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum SvmSolver {
    /// Stochastic gradient descent, as the paper.
    Sgd,
    /// Dual coordinate descent to the exact optimum of the same objective.
    Dual,
}

/// The experiment's settings, as written to `config.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MarioConfig {
    pub algos: Vec<String>,
    pub iterations: u32,
    /// Labelled decisions collected per iteration.
    pub points: u64,
    pub difficulty: u32,
    /// Test stages scored for every iteration's policy (the same stages for every algorithm).
    pub eval_stages: u64,
    /// Validation stages on which DAgger picks its best iteration.
    pub validation_stages: u64,
    /// Test stages replayed with the planner labelling every state, by each iteration's policy
    /// and by the planner, to measure the policy's disagreement with it (0: not measured; at
    /// most `eval_stages` are used).
    pub diagnostic_stages: u64,
    /// Game seconds a stage lasts.
    pub time_limit: u32,
    pub seed: u64,
    /// A level file to play instead of generated stages.
    pub level: Option<PathBuf>,
    pub svm_lambda: f64,
    /// Start each SVM fit on a grown aggregate from the last fit's weights (SGD only).
    pub svm_warm_start: bool,
    pub svm_solver: SvmSolver,
    /// The dual solver's stopping tolerance: the spread of its projected gradients.
    pub svm_dual_tolerance: f64,
    /// The planner's children simulated per decision.
    pub planner_budget: u64,
}

impl Default for MarioConfig {
    fn default() -> MarioConfig {
        MarioConfig {
            algos: "sup,smile:0.1,searn:0.4,searn:1.0,dagger,dagger:0.5,dagger:0.9"
                .split(',')
                .map(String::from)
                .collect(),
            iterations: 20,
            points: 5_000,
            difficulty: 1,
            eval_stages: 400,
            validation_stages: 100,
            diagnostic_stages: 8,
            time_limit: 60,
            seed: 1,
            level: None,
            svm_lambda: 1e-4,
            svm_warm_start: false,
            svm_solver: SvmSolver::Dual,
            svm_dual_tolerance: 1.0,
            planner_budget: Planner::default().budget as u64,
        }
    }
}

impl MarioConfig {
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
        if !(1..=10_000_000).contains(&self.points) {
            return bad("points", "1 to 10000000", self.points.to_string());
        }
        if self.difficulty > TOP_DIFFICULTY {
            return bad(
                "difficulty",
                &format!("0 to {TOP_DIFFICULTY}"),
                self.difficulty.to_string(),
            );
        }
        if !(2..=100_000).contains(&self.eval_stages) {
            return bad(
                "eval_stages",
                "2 to 100000 (a confidence interval needs 2)",
                self.eval_stages.to_string(),
            );
        }
        if self.validation_stages > 100_000 {
            return bad(
                "validation_stages",
                "0 to 100000",
                self.validation_stages.to_string(),
            );
        }
        if self.diagnostic_stages > 100_000 {
            return bad(
                "diagnostic_stages",
                "0 to 100000",
                self.diagnostic_stages.to_string(),
            );
        }
        if !(1..=999).contains(&self.time_limit) {
            return bad(
                "time_limit",
                "1 to 999 seconds",
                self.time_limit.to_string(),
            );
        }
        if !(self.svm_lambda.is_finite() && self.svm_lambda > 0.0) {
            return bad(
                "svm_lambda",
                "a positive number",
                self.svm_lambda.to_string(),
            );
        }
        if !(self.svm_dual_tolerance.is_finite() && self.svm_dual_tolerance > 0.0) {
            return bad(
                "svm_dual_tolerance",
                "a positive number",
                self.svm_dual_tolerance.to_string(),
            );
        }
        if !(10..=10_000_000).contains(&self.planner_budget) {
            return bad(
                "planner_budget",
                "10 to 10000000",
                self.planner_budget.to_string(),
            );
        }
        Ok(algos)
    }

    pub fn task(&self) -> Result<MarioTask> {
        let mut task = match &self.level {
            Some(path) => MarioTask::fixed(Level::load(path)?)?,
            None => MarioTask::generated(self.difficulty),
        };
        task.set_time_limit(self.time_limit)?;
        Ok(task)
    }

    pub fn train_config(&self) -> TrainConfig {
        TrainConfig {
            iterations: self.iterations,
            budget: Budget::Points(self.points as usize),
            validation: Budget::Episodes(self.validation_stages as usize),
            test: Budget::Episodes(self.eval_stages as usize),
            diagnostics: Budget::Episodes(self.diagnostic_stages.min(self.eval_stages) as usize),
            seed: self.seed,
        }
    }

    pub fn planner(&self) -> Planner {
        Planner {
            budget: self.planner_budget as usize,
            ..Planner::default()
        }
    }

    pub fn learner(&self) -> LinearSvm {
        LinearSvm {
            params: SvmParams {
                lambda: self.svm_lambda,
                warm_start: self.svm_warm_start,
                ..SvmParams::default()
            },
            solver: match self.svm_solver {
                SvmSolver::Sgd => Solver::Sgd,
                SvmSolver::Dual => Solver::Dual {
                    max_passes: 1000,
                    eps: self.svm_dual_tolerance,
                },
            },
        }
    }
}

#[derive(Args, Debug, Default)]
pub struct MarioArgs {
    /// Algorithms, comma-separated: sup, dagger, dagger:P, smile:A, searn:A, forward
    /// [default: sup,smile:0.1,searn:0.4,searn:1.0,dagger,dagger:0.5,dagger:0.9].
    #[arg(long, value_delimiter = ',')]
    pub algos: Option<Vec<String>>,
    /// Training iterations [default: 20].
    #[arg(long)]
    pub iterations: Option<u32>,
    /// Labelled decisions collected per iteration [default: 5000].
    #[arg(long)]
    pub points: Option<u64>,
    /// Difficulty of the generated stages, 0 to 10 [default: 1].
    #[arg(long)]
    pub difficulty: Option<u32>,
    /// Test stages for each iteration's policy [default: 400].
    #[arg(long)]
    pub eval_stages: Option<u64>,
    /// Validation stages for DAgger's choice of iteration [default: 100].
    #[arg(long)]
    pub validation_stages: Option<u64>,
    /// Test stages replayed with planner labels to measure disagreement, 0 for none [default: 8].
    #[arg(long)]
    pub diagnostic_stages: Option<u64>,
    /// Game seconds per stage [default: 60].
    #[arg(long)]
    pub time_limit: Option<u32>,
    #[arg(long)]
    pub seed: Option<u64>,
    /// Play this level file in every episode instead of generated stages.
    #[arg(long)]
    pub level: Option<PathBuf>,
    /// The SVMs' regularisation [default: 1e-4].
    #[arg(long)]
    pub svm_lambda: Option<f64>,
    /// Start each SVM fit from the last fit's weights (true or false) [default: false].
    #[arg(long)]
    pub svm_warm_start: Option<bool>,
    /// How the SVMs are trained: dual (exact) or sgd (as the paper) [default: dual].
    #[arg(long, value_enum)]
    pub svm_solver: Option<SvmSolver>,
    /// The dual solver's stopping tolerance [default: 1.0].
    #[arg(long)]
    pub svm_dual_tolerance: Option<f64>,
    /// The planner's children simulated per decision [default: 6000].
    #[arg(long)]
    pub planner_budget: Option<u64>,
    #[command(flatten)]
    pub run: config::RunFlags,
}

impl MarioArgs {
    /// The configuration these flags ask for.
    pub fn resolve(&self) -> Result<config::Resolved<MarioConfig>> {
        self.run.resolve(false, true, |c| self.apply(c))
    }

    /// The same for a sweep, where `more_given` says whether the sweep's own flags were given
    /// (they cannot go with `--resume` either); resuming, the sweep reads its own file, so
    /// the configuration returned is the default.
    pub fn resolve_for_sweep(&self, more_given: bool) -> Result<config::Resolved<MarioConfig>> {
        self.run.resolve(more_given, false, |c| self.apply(c))
    }

    /// Copies the settings given as flags into `c`; says whether there were any.
    fn apply(&self, c: &mut MarioConfig) -> bool {
        let level = self
            .level
            .as_ref()
            .inspect(|level| c.level = Some((*level).clone()));
        config::overlay!(
            self,
            c,
            [
                algos,
                iterations,
                points,
                difficulty,
                eval_stages,
                validation_stages,
                diagnostic_stages,
                time_limit,
                seed,
                svm_lambda,
                svm_warm_start,
                svm_solver,
                svm_dual_tolerance,
                planner_budget
            ]
        ) || level.is_some()
    }
}

pub fn run(args: &MarioArgs) -> Result<()> {
    experiment::run_and_report(args.resolve()?)
}

impl Settings for MarioConfig {
    fn title(&self) -> String {
        match &self.level {
            Some(level) => format!("Mario, {}", level.display()),
            None => format!("Mario, difficulty {}", self.difficulty),
        }
    }

    fn y_label(&self) -> &'static str {
        "distance travelled"
    }

    fn headline(&self) -> String {
        format!(
            "{}: distance travelled on {} test stages",
            self.title(),
            self.eval_stages
        )
    }

    fn test_episodes(&self) -> usize {
        self.eval_stages as usize
    }

    fn run_in(&self, source: &str, experiment: &Experiment) -> Result<Vec<Finished>> {
        let algos = self.check(source)?;
        let task = self.task()?;
        experiment.run(
            &task,
            &self.planner(),
            &self.learner(),
            &algos,
            &self.train_config(),
        )
    }
}
