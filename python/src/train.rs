//! `dagger_lab.train`'s core: the lab's trainers and learners on a Gymnasium env (see
//! [`crate::gym`]), each run's records and returned policy handed back to Python, and the
//! policies' `predict`, `save` and `load` (the CLI's policy files).

use std::panic::AssertUnwindSafe;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use imitation::{
    Algorithm, Budget, FeatureSpace, Features, IterationRecord, LearnedPolicy, Learner,
    TrainConfig, Update,
};
use learners::model_file::{self, SavedModel, SavedPolicy};
use learners::{LinearSvm, Multiclass, Reduction, Ridge, SvmParams};
use numpy::{AllowTypeChange, PyArrayLike1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::gym::{ActionKind, GymEnv, PyExpert, Stopped};
use crate::vector::VectorSlots;

/// A vector env as `Plan` takes it: the env, its sub-envs' number, its observations' splitter,
/// its actions' stacker, and the action of a slot without an episode.
type VectorArguments = (Py<PyAny>, usize, Py<PyAny>, Py<PyAny>, Py<PyAny>);
use crate::run_folder::RunFolders;

pyo3::create_exception!(
    _core,
    TrainingError,
    PyRuntimeError,
    "A run stopped by its env, its expert or its data: the message names the algorithm, seed, \
     iteration, episode, step and the offending value; `result` holds the runs finished before."
);

/// The learners by the names `train(learner=...)` takes.
#[derive(Clone, Copy, Debug)]
pub(crate) enum LearnerChoice {
    Ridge(Ridge),
    Svm(LinearSvm),
    Multiclass(Multiclass),
}

/// The episodes a budget of episodes names (0 for any other budget).
pub(crate) fn episodes_of(budget: Budget) -> usize {
    match budget {
        Budget::Episodes(n) => n,
        _ => 0,
    }
}

impl LearnerChoice {
    /// Its name, as `train(learner=...)` takes it.
    pub(crate) fn name(&self) -> &'static str {
        match self {
            LearnerChoice::Ridge(_) => "ridge",
            LearnerChoice::Svm(_) => "svm",
            LearnerChoice::Multiclass(m) if m.reduction == Reduction::OneVsOne => "all-pairs",
            LearnerChoice::Multiclass(_) => "one-vs-rest",
        }
    }

    /// Its regulariser.
    pub(crate) fn lambda(&self) -> f64 {
        match self {
            LearnerChoice::Ridge(l) => l.lambda,
            LearnerChoice::Svm(l) => l.params.lambda,
            LearnerChoice::Multiclass(l) => l.params.lambda,
        }
    }

    /// The learner `name` names (`None`: the action space's own), `lambda` its regulariser.
    fn of(name: Option<&str>, lambda: Option<f64>, actions: ActionKind) -> PyResult<Self> {
        let name = name.unwrap_or(match actions {
            ActionKind::Discrete { .. } => "all-pairs",
            ActionKind::MultiBinary(_) => "svm",
            ActionKind::Real { .. } | ActionKind::Reals { .. } => "ridge",
        });
        let svm = |lambda: Option<f64>| SvmParams {
            lambda: lambda.unwrap_or(SvmParams::default().lambda),
            ..SvmParams::default()
        };
        let choice = match name {
            "ridge" => LearnerChoice::Ridge(Ridge {
                lambda: lambda.unwrap_or(Ridge::default().lambda),
            }),
            "svm" => LearnerChoice::Svm(LinearSvm {
                params: svm(lambda),
                ..LinearSvm::default()
            }),
            "all-pairs" | "one-vs-rest" => LearnerChoice::Multiclass(Multiclass {
                reduction: if name == "all-pairs" {
                    Reduction::OneVsOne
                } else {
                    Reduction::OneVsRest
                },
                params: svm(lambda),
                ..Multiclass::default()
            }),
            other => {
                return Err(PyValueError::new_err(format!(
                    "learner must be 'ridge', 'svm', 'all-pairs' or 'one-vs-rest', got {other:?}"
                )))
            }
        };
        let fits = matches!(
            (choice, actions),
            (
                LearnerChoice::Ridge(_),
                ActionKind::Real { .. } | ActionKind::Reals { .. }
            ) | (LearnerChoice::Svm(_), ActionKind::MultiBinary(_))
                | (LearnerChoice::Multiclass(_), ActionKind::Discrete { .. })
        );
        if !fits {
            return Err(PyValueError::new_err(format!(
                "learner {name:?} does not fit the action space {:?}: ridge fits a Box, svm a \
                 MultiBinary, all-pairs and one-vs-rest a Discrete",
                actions.space()
            )));
        }
        let checked = match choice {
            LearnerChoice::Ridge(l) => Learner::check(&l),
            LearnerChoice::Svm(l) => Learner::check(&l),
            LearnerChoice::Multiclass(l) => Learner::check(&l),
        };
        checked.map_err(|e| PyValueError::new_err(format!("learner {name:?}: {e}")))?;
        Ok(choice)
    }
}

/// The action kind Python describes: `("discrete", n, start)`, `("multibinary", n)`,
/// `("box", low, high, scalar)` for one number or `("box", lows, highs)` for several.
fn action_kind(spec: &Bound<'_, PyAny>) -> PyResult<ActionKind> {
    let kind: String = spec.get_item(0)?.extract()?;
    if kind == "box" && spec.len()? == 3 {
        let (lows, highs): (Vec<f32>, Vec<f32>) =
            (spec.get_item(1)?.extract()?, spec.get_item(2)?.extract()?);
        let n = lows.len();
        if !(2..=imitation::MAX_REALS).contains(&n) || highs.len() != n {
            return Err(PyValueError::new_err(format!(
                "a Box action of {n} numbers is not supported: 1 to {} numbers are",
                imitation::MAX_REALS
            )));
        }
        let (mut low, mut high) = ([0.0; imitation::MAX_REALS], [0.0; imitation::MAX_REALS]);
        low[..n].copy_from_slice(&lows);
        high[..n].copy_from_slice(&highs);
        return Ok(ActionKind::Reals {
            n: n as u8,
            low,
            high,
        });
    }
    Ok(match kind.as_str() {
        "discrete" => ActionKind::Discrete {
            n: spec.get_item(1)?.extract()?,
            start: spec.get_item(2)?.extract()?,
        },
        "multibinary" => ActionKind::MultiBinary(spec.get_item(1)?.extract()?),
        "box" => ActionKind::Real {
            low: spec.get_item(1)?.extract()?,
            high: spec.get_item(2)?.extract()?,
            scalar: spec.get_item(3)?.extract()?,
        },
        other => {
            return Err(PyValueError::new_err(format!(
                "unknown action kind {other:?}"
            )))
        }
    })
}

/// A returned policy: it acts on observations (encoded as in training) or on feature rows.
#[pyclass(module = "dagger_lab._core")]
pub(crate) struct Policy {
    saved: SavedPolicy,
    policy: LearnedPolicy<SavedModel>,
    /// Observation to features, where the policy came from a run (a loaded one has none:
    /// `dagger_lab.load` gives it the env's encoder).
    encode: Option<Py<PyAny>>,
    features: FeatureSpace,
    actions: Option<ActionKind>,
    /// Draws the member of a mixture (SMILe, SEARN) at each decision.
    rng: Mutex<imitation::seed::Rng>,
}

impl Policy {
    fn new(
        saved: SavedPolicy,
        encode: Option<Py<PyAny>>,
        features: FeatureSpace,
        actions: Option<ActionKind>,
    ) -> Policy {
        Policy {
            policy: saved.to_policy(),
            saved,
            encode,
            features,
            actions,
            rng: Mutex::new(imitation::seed::rng(0, &[])),
        }
    }

    fn act(&self, features: &Features, step: usize) -> imitation::Action {
        let mut rng = self.rng.lock().expect("rng lock");
        self.policy.act(features.row(), step, &mut rng)
    }
}

#[pymethods]
impl Policy {
    /// The algorithm that trained it, as results files write it (`dagger`, `smile:0.1`).
    #[getter]
    fn algorithm(&self) -> String {
        self.saved.algorithm.clone()
    }

    /// The number of features it reads.
    #[getter]
    fn n_features(&self) -> usize {
        self.features.dim()
    }

    /// The action for observation `obs` (at decision `step` of an episode: forward
    /// training's policy is one per step).
    #[pyo3(signature = (obs, step = 0))]
    pub(crate) fn predict(
        &self,
        py: Python<'_>,
        obs: &Bound<'_, PyAny>,
        step: usize,
    ) -> PyResult<Py<PyAny>> {
        let Some(encode) = &self.encode else {
            return Err(PyRuntimeError::new_err(
                "this policy knows no observation space: load it with dagger_lab.load(path, env) \
                 or call predict_features",
            ));
        };
        let encoded = encode.call1(py, (obs,))?;
        self.predict_features(py, encoded.bind(py), step)
    }

    /// The action for a feature row: a float array (dense features) or the indices set
    /// (sparse ones).
    #[pyo3(signature = (row, step = 0))]
    fn predict_features(
        &self,
        py: Python<'_>,
        row: &Bound<'_, PyAny>,
        step: usize,
    ) -> PyResult<Py<PyAny>> {
        let features = match self.features {
            FeatureSpace::Dense { dim } => {
                let values: PyArrayLike1<'_, f32, AllowTypeChange> = row.extract()?;
                let values = values.as_array().to_vec();
                if values.len() != dim {
                    return Err(PyValueError::new_err(format!(
                        "the policy reads {dim} features, got {}",
                        values.len()
                    )));
                }
                Features::Dense(values)
            }
            FeatureSpace::SparseBinary { dim } => {
                let mut set: Vec<u32> = row.extract()?;
                if let Some(j) = set.iter().find(|&&j| j as usize >= dim) {
                    return Err(PyValueError::new_err(format!(
                        "feature index {j} is outside the policy's 0 to {}",
                        dim - 1
                    )));
                }
                set.sort_unstable();
                set.dedup();
                Features::Sparse(set)
            }
        };
        let action = self.act(&features, step);
        match self.actions {
            Some(kind) => kind.to_python(py, action),
            None => Ok(match action {
                imitation::Action::Class(c) => c.into_pyobject(py)?.into_any().unbind(),
                imitation::Action::Buttons(b) => b.into_pyobject(py)?.into_any().unbind(),
                imitation::Action::Continuous(v) => v.into_pyobject(py)?.into_any().unbind(),
                imitation::Action::Reals(r) => numpy::PyArray1::from_slice(py, r.as_slice())
                    .into_any()
                    .unbind(),
            }),
        }
    }

    /// Writes the policy as the CLI's policy file (atomically): `dagger-lab` loads it too.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        model_file::save_policy(&path, &self.saved)
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }
}

/// Reads a policy file (the CLI's or `Policy.save`'s); `encode`, `actions` as `train` gives
/// them, for `predict` on observations; `sparse` where its features are the indices set (the
/// file does not say).
#[pyfunction]
#[pyo3(signature = (path, encode = None, actions = None, sparse = false))]
fn load_policy(
    path: PathBuf,
    encode: Option<Py<PyAny>>,
    actions: Option<&Bound<'_, PyAny>>,
    sparse: bool,
) -> PyResult<Policy> {
    let saved = model_file::load_policy(&path).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let model = match &saved.policy {
        learners::PolicyParts::Single { model } => model,
        learners::PolicyParts::Mixture { models, .. }
        | learners::PolicyParts::PerStep { models } => models.first().ok_or_else(|| {
            PyValueError::new_err(format!("{}: a policy of no models", path.display()))
        })?,
    };
    let dim = model.features();
    let features = if sparse {
        FeatureSpace::SparseBinary { dim }
    } else {
        FeatureSpace::Dense { dim }
    };
    let actions = actions.map(action_kind).transpose()?;
    if let Some(kind) = actions {
        if kind.space() != model.action_space() {
            return Err(PyValueError::new_err(format!(
                "{}: the policy acts in {:?}, the env in {:?}",
                path.display(),
                model.action_space(),
                kind.space()
            )));
        }
    }
    Ok(Policy::new(saved, encode, features, actions))
}

/// What a finished run keeps: its records and its returned policy, saved.
pub(crate) struct Run {
    pub(crate) records: Vec<IterationRecord>,
    pub(crate) selected_iteration: u32,
    pub(crate) time: imitation::TimeSpent,
    pub(crate) saved: SavedPolicy,
}

/// An iteration's record as Python receives it: one value per column.
pub(crate) fn iteration_dict<'py>(
    py: Python<'py>,
    records: &[IterationRecord],
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let column =
        |f: &dyn Fn(&IterationRecord) -> f64| -> Vec<f64> { records.iter().map(f).collect() };
    out.set_item("iteration", column(&|r| f64::from(r.iteration)))?;
    out.set_item("beta", column(&|r| r.beta))?;
    out.set_item("data_points", column(&|r| r.data_points as f64))?;
    out.set_item("expert_labels", column(&|r| r.expert_labels as f64))?;
    out.set_item("mean", column(&|r| r.test.mean))?;
    out.set_item("ci_low", column(&|r| r.test.ci_low))?;
    out.set_item("ci_high", column(&|r| r.test.ci_high))?;
    out.set_item(
        "validation",
        column(&|r| r.validation.map_or(f64::NAN, |v| v.mean)),
    )?;
    let scores: Vec<Vec<f64>> = records.iter().map(|r| r.test_values.clone()).collect();
    out.set_item("scores", scores)?;
    Ok(out)
}

/// What `train` and `Trainer` were asked for, checked: the env and expert, the learner, the
/// algorithms and seeds, the configuration and the threads to run on.
pub(crate) struct Plan {
    env: Arc<GymEnv>,
    expert: Arc<PyExpert>,
    encode: Py<PyAny>,
    features: FeatureSpace,
    actions: ActionKind,
    pub(crate) learner: LearnerChoice,
    pub(crate) algorithms: Vec<Algorithm>,
    pub(crate) seeds: Vec<u64>,
    /// Every setting but the seed.
    pub(crate) config: TrainConfig,
    threads: usize,
}

impl Plan {
    /// The env the runs play.
    pub(crate) fn env(&self) -> &GymEnv {
        &self.env
    }

    /// The expert's action at `obs`, on the live `env` (outside the roll-outs: the report's
    /// animations).
    pub(crate) fn expert_answer(
        &self,
        py: Python<'_>,
        obs: &Py<PyAny>,
        env: &Py<PyAny>,
    ) -> PyResult<Py<PyAny>> {
        match (&self.expert.call, self.env.reading_expert()) {
            (Some(call), _) => call.call1(py, (obs.bind(py),)),
            (None, Some(reading)) => reading.call1(py, (obs.bind(py), env.bind(py))),
            (None, None) => Err(PyRuntimeError::new_err("the plan has no expert")),
        }
    }

    /// A policy of this plan's env, from its saved form.
    pub(crate) fn policy(&self, py: Python<'_>, saved: SavedPolicy) -> Policy {
        Policy::new(
            saved,
            Some(self.encode.clone_ref(py)),
            self.features,
            Some(self.actions),
        )
    }

    /// The thread pool runs play on. Each worker keeps one Python thread state for its life
    /// (attached once, then detached): without it every call into the env would make and drop
    /// a thread state, which cost more than CartPole's step.
    pub(crate) fn pool(&self) -> PyResult<rayon::ThreadPool> {
        rayon::ThreadPoolBuilder::new()
            .num_threads(self.threads)
            .spawn_handler(|worker| {
                std::thread::Builder::new()
                    .spawn(move || Python::attach(|py| py.detach(|| worker.run())))
                    .map(|_| ())
            })
            .build()
            .map_err(|e| {
                PyRuntimeError::new_err(format!("cannot start {} threads: {e}", self.threads))
            })
    }

    /// Runs `algorithm` on `seed`, calling `on_iteration` with each iteration's record and
    /// (when asked) policy; a failure in the env or expert unwinds with [`Stopped`].
    pub(crate) fn run(
        &self,
        algorithm: &Algorithm,
        seed: u64,
        on_iteration: &mut dyn FnMut(&IterationRecord, &dyn Fn() -> SavedPolicy),
    ) -> Result<Run, String> {
        let config = TrainConfig {
            seed,
            ..self.config.clone()
        };
        let (env, expert) = (self.env.as_ref(), self.expert.as_ref());
        match self.learner {
            LearnerChoice::Ridge(l) => run_one(env, expert, &l, algorithm, &config, on_iteration),
            LearnerChoice::Svm(l) => run_one(env, expert, &l, algorithm, &config, on_iteration),
            LearnerChoice::Multiclass(l) => {
                run_one(env, expert, &l, algorithm, &config, on_iteration)
            }
        }
    }

    /// The Python exception for a failure of `algorithm` on `seed` (the env's, if it recorded
    /// one; else `message`), with `runs` finished before it.
    pub(crate) fn stopped(
        &self,
        py: Python<'_>,
        algorithm: &Algorithm,
        seed: u64,
        message: Option<String>,
        runs: Vec<Py<PyDict>>,
    ) -> PyErr {
        let (message, cause) = match self.env.take_failure() {
            Some(failure) => (failure.message, failure.cause),
            None => (message.unwrap_or_else(|| "stopped".into()), None),
        };
        let error = TrainingError::new_err(format!("{algorithm}, seed {seed}: {message}"));
        if let Some(cause) = cause {
            error.set_cause(py, Some(cause));
        }
        let _ = error.value(py).setattr("runs", runs);
        error
    }
}

/// Trains `learner` with `algorithm` on the env.
fn run_one<L>(
    env: &GymEnv,
    expert: &PyExpert,
    learner: &L,
    algorithm: &Algorithm,
    config: &TrainConfig,
    on_iteration: &mut dyn FnMut(&IterationRecord, &dyn Fn() -> SavedPolicy),
) -> Result<Run, String>
where
    L: Learner,
    L::Model: Into<SavedModel>,
{
    let name = algorithm.to_string();
    let trained = imitation::train_with(
        env,
        expert,
        learner,
        algorithm,
        config,
        &mut |record, policy| on_iteration(record, &|| SavedPolicy::of(&name, policy)),
    )
    .map_err(|e| e.to_string())?;
    Ok(Run {
        saved: SavedPolicy::of(&name, &trained.policy),
        records: trained.records,
        selected_iteration: trained.selected_iteration,
        time: trained.time,
    })
}

/// One algorithm's run on one seed, as Python receives it, and its returned policy.
pub(crate) fn run_dict(
    py: Python<'_>,
    plan: &Plan,
    name: &str,
    seed: u64,
    run: &Run,
) -> PyResult<(Py<PyDict>, Py<Policy>)> {
    let out = PyDict::new(py);
    out.set_item("algorithm", name)?;
    out.set_item("seed", seed)?;
    out.set_item("selected_iteration", run.selected_iteration)?;
    out.set_item("iterations", iteration_dict(py, &run.records)?)?;
    let t = &run.time;
    out.set_item(
        "seconds",
        (t.roll_in + t.fit + t.evaluation + t.diagnostics).as_secs_f64(),
    )?;
    let policy = Py::new(py, plan.policy(py, run.saved.clone()))?;
    out.set_item("policy", policy.clone_ref(py))?;
    Ok((out.unbind(), policy))
}

/// `train`'s and `Trainer`'s settings, checked: the one place the core takes them (Python's
/// `dagger_lab._core.Plan`, handed to [`train_gym`] or [`Trainer`]).
#[pyclass(name = "Plan", module = "dagger_lab._core")]
pub(crate) struct CheckedPlan(pub(crate) Arc<Plan>);

#[pymethods]
impl CheckedPlan {
    #[new]
    #[pyo3(signature = (factory, first, encode, dim, sparse, actions, expert, expert_reads_env, algos, learner, lambda_, iterations, points, episodes, validation, test, seeds, update, max_steps, threads, vector = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        factory: Option<Py<PyAny>>,
        first: Py<PyAny>,
        encode: Py<PyAny>,
        dim: usize,
        sparse: bool,
        actions: &Bound<'_, PyAny>,
        expert: Py<PyAny>,
        expert_reads_env: bool,
        algos: Vec<String>,
        learner: Option<String>,
        lambda_: Option<f64>,
        iterations: u32,
        points: Option<usize>,
        episodes: Option<usize>,
        validation: usize,
        test: usize,
        seeds: Vec<u64>,
        update: &str,
        max_steps: u32,
        threads: Option<usize>,
        vector: Option<VectorArguments>,
    ) -> PyResult<CheckedPlan> {
        let actions = action_kind(actions)?;
        let learner = LearnerChoice::of(learner.as_deref(), lambda_, actions)?;
        let algorithms: Vec<Algorithm> = algos
            .iter()
            .map(|name| {
                name.parse()
                    .map_err(|e| PyValueError::new_err(format!("algos: {e}")))
            })
            .collect::<PyResult<_>>()?;
        let update = match update {
            "refit" => Update::Refit,
            "online" => Update::Online,
            other => {
                return Err(PyValueError::new_err(format!(
                    "update must be 'refit' or 'online', got {other:?}"
                )))
            }
        };
        let budget = match (points, episodes) {
            (Some(p), None) if p > 0 => Budget::Points(p),
            (None, Some(e)) if e > 0 => Budget::Episodes(e),
            (None, None) => {
                return Err(PyValueError::new_err(
                    "give points or episodes (data a training iteration collects)",
                ))
            }
            (Some(_), Some(_)) => {
                return Err(PyValueError::new_err("give points or episodes, not both"))
            }
            _ => {
                return Err(PyValueError::new_err(
                    "points and episodes must be at least 1",
                ))
            }
        };
        let features = if sparse {
            FeatureSpace::SparseBinary { dim }
        } else {
            FeatureSpace::Dense { dim }
        };
        let threads = match (threads, factory.is_some(), &vector) {
            (Some(0), _, _) => return Err(PyValueError::new_err("threads must be at least 1")),
            // A vector env steps as many episodes together as threads play them: one a
            // sub-env unless told otherwise.
            (None, _, Some((_, n, ..))) => *n,
            (Some(t), _, Some(_)) => t,
            (_, false, None) => 1,
            (Some(n), true, None) => n,
            // The env's steps take the GIL: one thread is the fastest unless the env or expert
            // releases it (the lab's own games' planner does).
            (None, true, None) => 1,
        };
        if vector.is_some() && expert_reads_env {
            return Err(PyValueError::new_err(
                "an expert that reads the env (expert(obs, env)) cannot read a vector env's \
                 sub-envs: give expert(obs), or a factory of single envs",
            ));
        }
        let vector = vector
            .map(|(venv, n, split, stack, filler)| {
                VectorSlots::new(py, venv, n, split, stack, filler)
            })
            .transpose()?;
        let config = TrainConfig {
            iterations,
            budget,
            validation: Budget::Episodes(validation),
            test: Budget::Episodes(test),
            update,
            ..TrainConfig::default()
        };
        config
            .check()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let reading = expert_reads_env.then(|| expert.clone_ref(py));
        let env = GymEnv::new(
            factory,
            first,
            encode.clone_ref(py),
            features,
            actions,
            max_steps,
            reading,
            vector,
        );
        Ok(CheckedPlan(Arc::new(Plan {
            env: Arc::new(env),
            expert: Arc::new(PyExpert {
                call: (!expert_reads_env).then_some(expert),
            }),
            encode,
            features,
            actions,
            learner,
            algorithms,
            seeds,
            config,
            threads,
        })))
    }
}

/// The runs of `train`: every algorithm on every seed, in order. A failure raises
/// [`TrainingError`] naming where it happened, with the finished runs as its `runs`.
#[pyfunction]
#[pyo3(signature = (plan, out = None, overwrite = false, env_name = String::new(), resume = false))]
fn train_gym(
    py: Python<'_>,
    plan: PyRef<'_, CheckedPlan>,
    out: Option<PathBuf>,
    overwrite: bool,
    env_name: String,
    resume: bool,
) -> PyResult<Vec<Py<PyDict>>> {
    let plan = Arc::clone(&plan.0);
    let (folders, mut finished) = match out {
        Some(out) => {
            let (folders, finished) = RunFolders::open(&out, &plan, &env_name, overwrite, resume)?;
            (Some(folders), finished)
        }
        None => (None, Vec::new()),
    };
    // The runs written so far, for the run folders (each rewritten after every run).
    let mut written: Vec<(u64, String, Run)> = Vec::new();
    let pool = plan.pool()?;
    let mut runs = Vec::new();
    for algorithm in &plan.algorithms {
        for &seed in &plan.seeds {
            let name = algorithm.to_string();
            // A run the folder finished before is read back, not trained again.
            if let Some(k) = finished
                .iter()
                .position(|(s, a, _)| *s == seed && *a == name)
            {
                let (_, _, run) = finished.remove(k);
                runs.push(run_dict(py, &plan, &name, seed, &run)?.0);
                written.push((seed, name, run));
                continue;
            }
            let outcome = py.detach(|| {
                std::panic::catch_unwind(AssertUnwindSafe(|| {
                    pool.install(|| plan.run(algorithm, seed, &mut |_, _| {}))
                }))
            });
            match outcome {
                Ok(Ok(run)) => {
                    runs.push(run_dict(py, &plan, &name, seed, &run)?.0);
                    if let Some(folders) = &folders {
                        folders.animate(py, &plan, seed, &name, &run)?;
                        written.push((seed, name, run));
                        folders.write(seed, &written)?;
                        let (_, name, run) = written.last().expect("just written");
                        folders.checkpoint(seed, name, run)?;
                    }
                }
                Ok(Err(message)) => {
                    return Err(plan.stopped(py, algorithm, seed, Some(message), runs))
                }
                Err(payload) if payload.is::<Stopped>() => {
                    return Err(plan.stopped(py, algorithm, seed, None, runs))
                }
                Err(payload) => std::panic::resume_unwind(payload),
            }
        }
    }
    Ok(runs)
}

/// The mean of `values` and its two-sided 95% Student-t interval, as results files give them
/// (`imitation::Summary`): `(mean, low, high)`.
#[pyfunction]
fn summary(values: Vec<f64>) -> (f64, f64, f64) {
    let s = imitation::Summary::of(&values);
    (s.mean, s.ci_low, s.ci_high)
}

/// Adds the training functions and classes to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Policy>()?;
    m.add_class::<CheckedPlan>()?;
    m.add_class::<crate::trainer::Trainer>()?;
    m.add_function(wrap_pyfunction!(train_gym, m)?)?;
    m.add_function(wrap_pyfunction!(load_policy, m)?)?;
    m.add_function(wrap_pyfunction!(summary, m)?)?;
    m.add("TrainingError", m.py().get_type::<TrainingError>())?;
    Ok(())
}
