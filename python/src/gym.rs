//! A Gymnasium env and a Python expert as the lab's [`Env`] and [`Expert`]: what lets the
//! lab's trainers run on any env a user writes in Python.
//!
//! The env is stepped from Python (the GIL taken for each call); everything else (roll-out
//! bookkeeping, labels, fits, evaluation) runs in Rust with the GIL released. A Gymnasium env
//! keeps its state inside itself and cannot be cloned, so an episode leases one live env from
//! a pool (made by the user's factory) and a [`GymState`]'s clone is a snapshot: its
//! observation and features, enough to be labelled, not stepped.

use std::sync::{Arc, Mutex};

use imitation::{
    Action, ActionSpace, Env, EpisodeMetric, EpisodeSpec, Expert, FeatureSpace, Features, Progress,
    Query, Reals, Split, MAX_REALS,
};
use numpy::{AllowTypeChange, PyArray1, PyArrayLike1};
use pyo3::prelude::*;

use crate::vector::VectorSlots;

/// An action space of Gymnasium's that the learners can fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum ActionKind {
    /// `Discrete(n, start)`: a class.
    Discrete { n: u32, start: i64 },
    /// `MultiBinary(n)`: buttons.
    MultiBinary(u8),
    /// `Box` of one number (shape `()` or `(1,)`): a real action within `[low, high]`.
    Real { low: f32, high: f32, scalar: bool },
    /// `Box` of shape `(n,)`, `n` from 2 to [`MAX_REALS`]: `n` numbers, number `k` within
    /// `[low[k], high[k]]` (the first `n` of each array).
    Reals {
        n: u8,
        low: [f32; MAX_REALS],
        high: [f32; MAX_REALS],
    },
}

impl ActionKind {
    pub(crate) fn space(self) -> ActionSpace {
        match self {
            ActionKind::Discrete { n, .. } => ActionSpace::Classes(n),
            ActionKind::MultiBinary(n) => ActionSpace::Buttons(n),
            ActionKind::Real { .. } => ActionSpace::Continuous,
            ActionKind::Reals { n, .. } => ActionSpace::Reals(n),
        }
    }

    /// The action as the env takes it.
    pub(crate) fn to_python(self, py: Python<'_>, action: Action) -> PyResult<Py<PyAny>> {
        Ok(match (self, action) {
            (ActionKind::Discrete { start, .. }, Action::Class(c)) => (start + i64::from(c))
                .into_pyobject(py)?
                .into_any()
                .unbind(),
            (ActionKind::MultiBinary(n), Action::Buttons(bits)) => {
                let held: Vec<i8> = (0..n).map(|k| ((bits >> k) & 1) as i8).collect();
                PyArray1::from_vec(py, held).into_any().unbind()
            }
            (ActionKind::Real { scalar: true, .. }, Action::Continuous(v)) => {
                v.into_pyobject(py)?.into_any().unbind()
            }
            (ActionKind::Real { .. }, Action::Continuous(v)) => {
                PyArray1::from_vec(py, vec![v]).into_any().unbind()
            }
            (ActionKind::Reals { .. }, Action::Reals(r)) => {
                PyArray1::from_slice(py, r.as_slice()).into_any().unbind()
            }
            (kind, action) => {
                return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "{action:?} is not an action of {kind:?}"
                )))
            }
        })
    }

    /// An expert's (or a user's) action, checked against the space: `Err` says what is wrong.
    pub(crate) fn action_of(self, value: &Bound<'_, PyAny>) -> Result<Action, String> {
        let numbers = || -> Result<Vec<f64>, String> {
            let array: PyArrayLike1<'_, f64, AllowTypeChange> = value
                .extract()
                .map_err(|_| "not a number or a 1-D array of numbers".to_string())?;
            Ok(array.as_array().to_vec())
        };
        match self {
            ActionKind::Discrete { n, start } => {
                let class: i64 = match value.extract::<i64>() {
                    Ok(c) if !value.is_instance_of::<pyo3::types::PyFloat>() => c,
                    _ => return Err(format!("not a whole number (Discrete({n}, start={start}))")),
                };
                match u32::try_from(class - start) {
                    Ok(c) if c < n => Ok(Action::Class(c)),
                    _ => Err(format!(
                        "{class} is outside Discrete({n}, start={start}) ({start} to {})",
                        start + i64::from(n) - 1
                    )),
                }
            }
            ActionKind::MultiBinary(n) => {
                let held = numbers()?;
                if held.len() != usize::from(n) {
                    return Err(format!("{} values for MultiBinary({n})", held.len()));
                }
                let mut bits = 0u32;
                for (k, &x) in held.iter().enumerate() {
                    match x {
                        1.0 => bits |= 1 << k,
                        0.0 => {}
                        _ => return Err(format!("entry {k} is {x}, not 0 or 1 (MultiBinary)")),
                    }
                }
                Ok(Action::Buttons(bits))
            }
            ActionKind::Real { low, high, .. } => {
                let values = match value.extract::<f64>() {
                    Ok(v) => vec![v],
                    Err(_) => numbers()?,
                };
                let [v] = values[..] else {
                    return Err(format!("{} values for a Box of one number", values.len()));
                };
                let v = v as f32;
                if !v.is_finite() || v < low || v > high {
                    return Err(format!("{v} is outside the Box [{low}, {high}]"));
                }
                Ok(Action::Continuous(v))
            }
            ActionKind::Reals { n, low, high } => {
                let values = numbers()?;
                if values.len() != usize::from(n) {
                    return Err(format!("{} values for a Box of {n} numbers", values.len()));
                }
                let values: Vec<f32> = values.iter().map(|&v| v as f32).collect();
                for (k, &v) in values.iter().enumerate() {
                    if !v.is_finite() || v < low[k] || v > high[k] {
                        return Err(format!(
                            "entry {k} is {v}, outside the Box's [{}, {}]",
                            low[k], high[k]
                        ));
                    }
                }
                Ok(Action::Reals(
                    Reals::new(&values).expect("at most MAX_REALS"),
                ))
            }
        }
    }
}

/// Where an env or expert failed: the first failure of a run, kept for the caller to raise.
pub(crate) struct Failure {
    /// What failed, where, with the offending value.
    pub(crate) message: String,
    /// The Python exception behind it, if one was raised.
    pub(crate) cause: Option<PyErr>,
}

/// The payload the roll-outs unwind with after a failure is recorded: the training is stopped
/// (the `Env` and `Expert` traits have no error path) and the binding catches it.
pub(crate) struct Stopped;

/// Where in a run something happened, as an error message says it.
fn at(episode: &EpisodeSpec, step: u32) -> String {
    let split = match episode.split {
        Split::Train => format!("training iteration {}", episode.iteration),
        Split::Validation => "validation".to_string(),
        Split::Test => "test".to_string(),
    };
    format!("{split}, episode {}, step {step}", episode.index)
}

/// The observation as features, and what an expert that reads the env answered there.
struct Seen {
    obs: Py<PyAny>,
    features: Features,
    /// The label of an expert that reads the live env, asked as a training episode's state
    /// was reached (it cannot be asked later: the env has moved on).
    label: Option<Action>,
}

/// One episode's env, leased from the pool (or a vector env's slot) and handed back when the
/// episode ends.
struct Lease {
    env: Option<Py<PyAny>>,
    pool: Arc<Mutex<Vec<Py<PyAny>>>>,
    /// A vector env's slot, and the slots.
    slot: Option<(usize, Arc<VectorSlots>)>,
}

impl Drop for Lease {
    fn drop(&mut self) {
        if let Some(env) = self.env.take() {
            self.pool.lock().expect("pool lock").push(env);
        }
        if let Some((k, slots)) = self.slot.take() {
            slots.release(k);
        }
    }
}

/// How a Gymnasium episode ends, in results files' words: the env terminated it, truncated it,
/// or it ran to `max_steps` without either.
pub(crate) const OUTCOMES: [&str; 3] = ["terminated", "truncated", "cut"];

/// An episode: its last observation, its return so far and, while it runs, its live env.
pub(crate) struct GymState {
    seen: Arc<Seen>,
    lease: Option<Lease>,
    episode: EpisodeSpec,
    steps: u32,
    reward: f64,
    end: Option<&'static str>,
}

impl GymState {
    /// Episode `episode` at its start: its first observation seen, on its leased env.
    fn start(seen: Seen, lease: Lease, episode: &EpisodeSpec) -> GymState {
        GymState {
            seen: Arc::new(seen),
            lease: Some(lease),
            episode: *episode,
            steps: 0,
            reward: 0.0,
            end: None,
        }
    }
}

impl Clone for GymState {
    /// A snapshot: the observation and features (for a label), without the live env.
    fn clone(&self) -> Self {
        GymState {
            seen: Arc::clone(&self.seen),
            lease: None,
            episode: self.episode,
            steps: self.steps,
            reward: self.reward,
            end: self.end,
        }
    }
}

/// A Gymnasium env as the lab's [`Env`]: its score an episode's return (summed rewards).
pub(crate) struct GymEnv {
    /// Makes a fresh env (`None`: only the one given, in `pool`).
    factory: Option<Py<PyAny>>,
    pool: Arc<Mutex<Vec<Py<PyAny>>>>,
    /// Observation to features: a float32 array of `features.dim()`, or for sparse features a
    /// list of the indices set.
    encode: Py<PyAny>,
    features: FeatureSpace,
    pub(crate) actions: ActionKind,
    /// Decisions after which an episode is cut, where the env sets no limit of its own.
    max_steps: u32,
    /// The expert reads the live env (`expert(obs, env)`), so it is asked at every state.
    expert: Option<Py<PyAny>>,
    /// A vector env whose sub-envs the episodes play on (no pool then).
    vector: Option<Arc<VectorSlots>>,
    failure: Mutex<Option<Failure>>,
}

impl GymEnv {
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        factory: Option<Py<PyAny>>,
        first: Py<PyAny>,
        encode: Py<PyAny>,
        features: FeatureSpace,
        actions: ActionKind,
        max_steps: u32,
        expert_reading_env: Option<Py<PyAny>>,
        vector: Option<VectorSlots>,
    ) -> GymEnv {
        GymEnv {
            factory,
            // A vector env is played through its slots, never as an env of the pool.
            pool: Arc::new(Mutex::new(if vector.is_some() {
                Vec::new()
            } else {
                vec![first]
            })),
            encode,
            features,
            actions,
            max_steps,
            expert: expert_reading_env,
            vector: vector.map(Arc::new),
            failure: Mutex::new(None),
        }
    }

    /// An expert that reads the env, if the plan's does.
    pub(crate) fn reading_expert(&self) -> Option<&Py<PyAny>> {
        self.expert.as_ref()
    }

    /// Calls `f` with an env of the pool (a new one from the factory where the pool is empty),
    /// for an episode played outside the roll-outs (the report's animations); `None` for a
    /// vector env, whose sub-envs are played only through its slots.
    pub(crate) fn with_single_env<R>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&Py<PyAny>) -> PyResult<R>,
    ) -> Option<PyResult<R>> {
        if self.vector.is_some() {
            return None;
        }
        match self.try_lease(py) {
            Ok(Some(lease)) => Some(f(lease.env.as_ref().expect("a leased env"))),
            Ok(None) => None,
            Err(e) => Some(Err(e)),
        }
    }

    /// Records the first failure and stops the run (see [`Stopped`]).
    pub(crate) fn fail(&self, message: String, cause: Option<PyErr>) -> ! {
        let mut slot = self.failure.lock().expect("failure lock");
        if slot.is_none() {
            *slot = Some(Failure { message, cause });
        }
        drop(slot);
        // Not `panic!`: no panic hook, no message on stderr; the binding raises it.
        std::panic::resume_unwind(Box::new(Stopped))
    }

    /// The failure that stopped the run, if one did.
    pub(crate) fn take_failure(&self) -> Option<Failure> {
        self.failure.lock().expect("failure lock").take()
    }

    /// An env from the pool, or a new one from the factory; `None` while the one env given
    /// (no factory) is in use.
    fn try_lease(&self, py: Python<'_>) -> PyResult<Option<Lease>> {
        let pooled = self.pool.lock().expect("pool lock").pop();
        let env = match (pooled, &self.factory) {
            (Some(env), _) => env,
            (None, Some(factory)) => factory.call0(py)?,
            (None, None) => return Ok(None),
        };
        Ok(Some(Lease {
            env: Some(env),
            pool: Arc::clone(&self.pool),
            slot: None,
        }))
    }

    /// An env for `episode` ([`GymEnv::try_lease`]); the run stops where the factory raised.
    fn lease(&self, py: Python<'_>, episode: &EpisodeSpec) -> Lease {
        loop {
            match self.try_lease(py) {
                Ok(Some(lease)) => return lease,
                // One env given and in use: wait for its episode to end (one thread plays).
                Ok(None) => py.detach(std::thread::yield_now),
                Err(e) => self.fail(
                    format!(
                        "making an env for {}: the env factory raised",
                        at(episode, 0)
                    ),
                    Some(e),
                ),
            }
        }
    }

    /// The expert's `answer` at `place` as an action of the space; the run stops (naming the
    /// place and the value) where the expert raised or answered outside the space.
    fn expert_action(&self, py: Python<'_>, answer: PyResult<Py<PyAny>>, place: &str) -> Action {
        let answer = match answer {
            Ok(answer) => answer,
            Err(e) => self.fail(format!("the expert raised at {place}"), Some(e)),
        };
        match self.actions.action_of(answer.bind(py)) {
            Ok(action) => action,
            Err(why) => self.fail(
                format!(
                    "the expert's action at {place} is {}: {why}",
                    answer.bind(py)
                ),
                None,
            ),
        }
    }

    /// The features (and an env-reading expert's label) of `obs`, checked.
    fn see(
        &self,
        py: Python<'_>,
        obs: Py<PyAny>,
        env: &Py<PyAny>,
        episode: &EpisodeSpec,
        step: u32,
    ) -> Seen {
        let place = || at(episode, step);
        let encoded = match self.encode.call1(py, (obs.bind(py),)) {
            Ok(encoded) => encoded,
            Err(e) => self.fail(
                format!(
                    "the observation at {} does not fit the observation space",
                    place()
                ),
                Some(e),
            ),
        };
        let features = match self.features {
            FeatureSpace::Dense { dim } => {
                let values: Vec<f32> =
                    match encoded.extract::<PyArrayLike1<'_, f32, AllowTypeChange>>(py) {
                        Ok(a) => a.as_array().to_vec(),
                        Err(e) => self.fail(
                            format!("the features at {} are not a 1-D array of numbers", place()),
                            Some(e),
                        ),
                    };
                if values.len() != dim {
                    self.fail(
                        format!(
                            "the features at {} have {} values, the first observation had {dim}",
                            place(),
                            values.len()
                        ),
                        None,
                    );
                }
                if let Some(k) = values.iter().position(|v| !v.is_finite()) {
                    self.fail(
                        format!(
                            "the observation at {} holds {} (feature {k}): NaN or infinite",
                            place(),
                            values[k]
                        ),
                        None,
                    );
                }
                Features::Dense(values)
            }
            FeatureSpace::SparseBinary { dim } => {
                let mut set: Vec<u32> = match encoded.extract::<Vec<i64>>(py) {
                    Ok(set) => set
                        .into_iter()
                        .map(|j| match u32::try_from(j) {
                            Ok(j) if (j as usize) < dim => j,
                            _ => self.fail(
                                format!(
                                    "the features at {} set index {j}, outside 0 to {}",
                                    place(),
                                    dim - 1
                                ),
                                None,
                            ),
                        })
                        .collect(),
                    Err(e) => self.fail(
                        format!(
                            "the sparse features at {} are not a list of whole numbers",
                            place()
                        ),
                        Some(e),
                    ),
                };
                set.sort_unstable();
                set.dedup();
                Features::Sparse(set)
            }
        };
        // Only training episodes are labelled (validation and test ones measure a policy).
        let labelled = episode.split == Split::Train;
        let label = self.expert.as_ref().filter(|_| labelled).map(|expert| {
            let answer = expert.call1(py, (obs.bind(py), env.bind(py)));
            self.expert_action(py, answer, &place())
        });
        Seen {
            obs,
            features,
            label,
        }
    }
}

impl Env for GymEnv {
    type State = GymState;

    fn feature_space(&self) -> FeatureSpace {
        self.features
    }

    fn action_space(&self) -> ActionSpace {
        self.actions.space()
    }

    fn metric_name(&self) -> &'static str {
        "return"
    }

    fn higher_is_better(&self) -> bool {
        true
    }

    fn reset(&self, episode: &EpisodeSpec) -> GymState {
        if let Some(slots) = &self.vector {
            return Python::attach(|py| {
                let k = slots.lease(py);
                let lease = Lease {
                    env: None,
                    pool: Arc::clone(&self.pool),
                    slot: Some((k, Arc::clone(slots))),
                };
                let obs = match slots.reset(py, k, episode.seed) {
                    Ok(obs) => obs,
                    Err(e) => self.fail(
                        format!("the vector env's reset raised at {}", at(episode, 0)),
                        Some(e),
                    ),
                };
                let seen = self.see(py, obs, &slots.venv, episode, 0);
                GymState::start(seen, lease, episode)
            });
        }
        Python::attach(|py| {
            let lease = self.lease(py, episode);
            let env = lease.env.as_ref().expect("a leased env");
            let kwargs = pyo3::types::PyDict::new(py);
            let reset = kwargs
                .set_item("seed", episode.seed)
                .and_then(|()| env.call_method(py, "reset", (), Some(&kwargs)));
            let obs = match reset.and_then(|r| r.extract::<(Py<PyAny>, Py<PyAny>)>(py)) {
                Ok((obs, _info)) => obs,
                Err(e) => self.fail(format!("env.reset raised at {}", at(episode, 0)), Some(e)),
            };
            let seen = self.see(py, obs, env, episode, 0);
            GymState::start(seen, lease, episode)
        })
    }

    fn observe(&self, state: &GymState, features: &mut Features) {
        features.clone_from(&state.seen.features);
    }

    fn step(&self, state: &mut GymState, action: Action) -> Progress {
        let (episode, step) = (state.episode, state.steps);
        let Some(lease) = state.lease.as_ref() else {
            // Roll-outs step only the state they reset; a snapshot has no env.
            panic!("a snapshot of an episode (a cloned state) cannot be stepped")
        };
        let outcome = Python::attach(|py| {
            let (obs, reward, terminated, truncated, env) = match &lease.slot {
                Some((k, slots)) => {
                    let a = match self.actions.to_python(py, action) {
                        Ok(a) => a,
                        Err(e) => {
                            self.fail(format!("the action at {}", at(&episode, step)), Some(e))
                        }
                    };
                    match slots.step(py, *k, a) {
                        Ok(s) => (s.obs, s.reward, s.terminated, s.truncated, &slots.venv),
                        Err(message) => {
                            self.fail(format!("{message}, at {}", at(&episode, step)), None)
                        }
                    }
                }
                None => {
                    let env = lease.env.as_ref().expect("a leased env");
                    let played = self.actions.to_python(py, action).and_then(|a| {
                        env.call_method1(py, "step", (a,))?
                            .extract::<(Py<PyAny>, f64, bool, bool, Py<PyAny>)>(py)
                    });
                    match played {
                        Ok((obs, reward, terminated, truncated, _info)) => {
                            (obs, reward, terminated, truncated, env)
                        }
                        Err(e) => self.fail(
                            format!("env.step raised at {}", at(&episode, step)),
                            Some(e),
                        ),
                    }
                }
            };
            if !reward.is_finite() {
                self.fail(
                    format!("env.step's reward at {} is {reward}", at(&episode, step)),
                    None,
                );
            }
            let seen = self.see(py, obs, env, &episode, step + 1);
            (seen, reward, terminated, truncated)
        });
        let (seen, reward, terminated, truncated) = outcome;
        state.seen = Arc::new(seen);
        state.reward += reward;
        state.steps += 1;
        let [terminated_, truncated_, cut] = OUTCOMES;
        state.end = if terminated {
            Some(terminated_)
        } else if truncated {
            Some(truncated_)
        } else if state.steps >= self.max_steps {
            Some(cut)
        } else {
            None
        };
        if state.end.is_some() {
            // The env goes back to the pool for the next episode.
            state.lease = None;
            Progress::Done
        } else {
            Progress::Running
        }
    }

    fn metric(&self, state: &GymState) -> EpisodeMetric {
        EpisodeMetric::of(state.reward)
    }

    fn outcome(&self, state: &GymState) -> Option<&'static str> {
        state.end
    }
}

/// A Python callable as the expert: `expert(obs)`, or where it reads the env, the label the
/// env asked for as the state was reached.
pub(crate) struct PyExpert {
    /// `expert(obs)`; `None` when the expert reads the env (its labels are in the states).
    pub(crate) call: Option<Py<PyAny>>,
}

impl Expert<GymEnv> for PyExpert {
    fn act(&self, env: &GymEnv, state: &GymState, _: &mut imitation::seed::Rng) -> Action {
        self.answer(env, state, state.steps)
    }

    fn act_at(
        &self,
        env: &GymEnv,
        state: &GymState,
        _: &mut imitation::seed::Rng,
        query: &Query,
    ) -> Action {
        self.answer(env, state, query.step)
    }
}

impl PyExpert {
    fn answer(&self, env: &GymEnv, state: &GymState, step: u32) -> Action {
        if let Some(label) = state.seen.label {
            return label;
        }
        let Some(call) = self.call.as_ref() else {
            let place = at(&state.episode, step);
            env.fail(format!("an expert that reads the env answers on training episodes only, asked at {place}"), None)
        };
        Python::attach(|py| {
            let answer = call.call1(py, (state.seen.obs.bind(py),));
            env.expert_action(py, answer, &at(&state.episode, step))
        })
    }
}
