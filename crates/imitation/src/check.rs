//! A conformance check for [`Env`] and [`Expert`] implementations, in the spirit of
//! Gymnasium's `check_env`: a new game plugged into the lab runs it in its tests before it
//! trains anything.
//!
//! [`check_env`] plays a few episodes of every split with the expert and checks what the
//! trainers rely on without checking it themselves:
//!
//! - `reset` is a function of the [`EpisodeSpec`]: two resets, stepped with the same actions,
//!   show the same features and end with the same metric and outcome;
//! - every feature row fits the [`FeatureSpace`]: sparse rows strictly increasing and below
//!   `dim`, dense rows exactly `dim` finite numbers;
//! - every expert action fits the [`ActionSpace`] (of the right kind and in range);
//! - episodes end within `max_steps`; the metric is finite with a positive, finite weight;
//! - splits of a fixed size say so consistently.

use crate::env::{Env, EpisodeSpec, Expert, Progress, Split};
use crate::seed;
use crate::space::{Action, ActionSpace, FeatureSpace, Features};

/// What [`check_env`] found wrong, with the episode and step where it found it.
#[derive(Debug, thiserror::Error)]
#[error("{split:?} episode {index}, step {step}: {problem}")]
pub struct EnvCheckError {
    /// The split of the episode that failed.
    pub split: Split,
    /// Its index within the split.
    pub index: u64,
    /// The step at which the problem showed (the number of actions taken before it).
    pub step: u32,
    /// What is wrong, in words.
    pub problem: String,
}

/// How much [`check_env`] plays.
#[derive(Clone, Copy, Debug)]
pub struct CheckSize {
    /// Episodes of each split.
    pub episodes: u64,
    /// Steps after which an episode that has not ended is an error.
    pub max_steps: u32,
}

impl Default for CheckSize {
    fn default() -> CheckSize {
        CheckSize {
            episodes: 3,
            max_steps: 100_000,
        }
    }
}

/// Checks `env` and `expert` as the module describes, playing `size.episodes` episodes of
/// each split (fewer where a split holds fewer) with the expert, twice each.
pub fn check_env<E: Env, X: Expert<E>>(
    env: &E,
    expert: &X,
    size: CheckSize,
) -> Result<(), EnvCheckError> {
    let features = env.feature_space();
    let actions = env.action_space();
    for split in [Split::Train, Split::Validation, Split::Test] {
        let episodes = match env.split_size(split) {
            Some(n) => size.episodes.min(n as u64),
            None => size.episodes,
        };
        for index in 0..episodes {
            let iteration = u32::from(split == Split::Train);
            let spec = EpisodeSpec::new(0x0c4e_c4e0, split, iteration, index);
            let fail = |step: u32, problem: String| EnvCheckError {
                split,
                index,
                step,
                problem,
            };
            let first = play_checked(env, expert, &spec, features, actions, size, &fail)?;
            let second = play_checked(env, expert, &spec, features, actions, size, &fail)?;
            if first != second {
                let step = first
                    .rows
                    .iter()
                    .zip(&second.rows)
                    .position(|(a, b)| a != b)
                    .unwrap_or(first.rows.len().min(second.rows.len()));
                return Err(fail(
                    step as u32,
                    "two resets of the same episode, given the same actions, differ: reset and \
                     step must depend only on the episode's spec (its seed) and the actions"
                        .into(),
                ));
            }
        }
    }
    Ok(())
}

/// One episode's observable trace.
#[derive(PartialEq)]
struct Trace {
    rows: Vec<Features>,
    actions: Vec<Action>,
    metric: (u64, u64),
    outcome: Option<&'static str>,
}

fn play_checked<E: Env, X: Expert<E>>(
    env: &E,
    expert: &X,
    spec: &EpisodeSpec,
    features: FeatureSpace,
    actions: ActionSpace,
    size: CheckSize,
    fail: &dyn Fn(u32, String) -> EnvCheckError,
) -> Result<Trace, EnvCheckError> {
    let mut state = env.reset(spec);
    let mut buffer = features.buffer();
    let mut trace = Trace {
        rows: Vec::new(),
        actions: Vec::new(),
        metric: (0, 0),
        outcome: None,
    };
    let mut step = 0u32;
    loop {
        env.observe(&state, &mut buffer);
        check_row(&buffer, features).map_err(|p| fail(step, p))?;
        trace.rows.push(buffer.clone());
        let mut rng = seed::expert_rng(spec.seed, step);
        let action = expert.act(env, &state, &mut rng);
        if !action.fits(actions) {
            return Err(fail(
                step,
                format!("the expert's action {action:?} is outside the action space {actions:?}"),
            ));
        }
        trace.actions.push(action);
        let progress = env.step(&mut state, action);
        step += 1;
        if progress == Progress::Done {
            break;
        }
        if step >= size.max_steps {
            return Err(fail(
                step,
                format!("the episode has not ended after {} steps", size.max_steps),
            ));
        }
    }
    let metric = env.metric(&state);
    if !metric.value.is_finite() {
        return Err(fail(step, format!("the metric is {}", metric.value)));
    }
    if !(metric.weight.is_finite() && metric.weight > 0.0) {
        return Err(fail(
            step,
            format!(
                "the metric's weight is {}, not a positive number",
                metric.weight
            ),
        ));
    }
    trace.metric = (metric.value.to_bits(), metric.weight.to_bits());
    trace.outcome = env.outcome(&state);
    if trace.outcome == Some("") {
        return Err(fail(step, "the outcome is an empty word".into()));
    }
    Ok(trace)
}

/// Whether a filled feature buffer fits its space; the problem in words if not.
fn check_row(row: &Features, space: FeatureSpace) -> Result<(), String> {
    match (row, space) {
        (Features::Sparse(indices), FeatureSpace::SparseBinary { dim }) => {
            if let Some(&j) = indices.iter().find(|&&j| j as usize >= dim) {
                return Err(format!(
                    "sparse feature {j} is not below the dimension {dim}"
                ));
            }
            if let Some(w) = indices.windows(2).find(|w| w[0] >= w[1]) {
                return Err(format!(
                    "sparse features must be strictly increasing, found {} then {}",
                    w[0], w[1]
                ));
            }
            Ok(())
        }
        (Features::Dense(values), FeatureSpace::Dense { dim }) => {
            if values.len() != dim {
                return Err(format!(
                    "a dense row has {} numbers, the space says {dim}",
                    values.len()
                ));
            }
            if let Some(j) = values.iter().position(|v| !v.is_finite()) {
                return Err(format!("dense feature {j} is {}", values[j]));
            }
            Ok(())
        }
        _ => Err(format!("a row of the wrong kind for {space:?}")),
    }
}
