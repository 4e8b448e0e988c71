//! Running episodes: who acts at each step, which states get the expert's label, in parallel and
//! deterministically (an episode's randomness depends only on its own seed).

use rand::Rng as _;
use rayon::prelude::*;

use crate::dataset::{Actor, Dataset, Provenance};
use crate::env::{Env, EpisodeMetric, EpisodeSpec, Expert, Policy, Progress, Split};
use crate::policy::LearnedPolicy;
use crate::seed;

/// Which visited states are labelled with the expert's action.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Labels {
    /// None (evaluation).
    Never,
    /// Every visited state (supervised, DAgger, SMILe, SEARN).
    Every,
    /// Only the state at this step, after which the episode ends (forward training). The expert
    /// acts from this step on, the learned policy before it.
    AtStep(u32),
}

/// Who acts in a roll-out: the expert with probability `expert_weight` at each step, otherwise
/// the learned policy.
pub struct Controller<'a, M> {
    pub expert_weight: f64,
    pub learned: Option<&'a LearnedPolicy<M>>,
    pub labels: Labels,
}

/// One finished episode.
pub struct Episode {
    pub metric: EpisodeMetric,
    pub steps: u32,
    /// Labelled states, when the controller asked for any.
    pub samples: Option<Dataset>,
}

/// Seeds of an episode: one for the environment, one for choosing who acts, one for the expert.
fn spec(run_seed: u64, split: Split, iteration: u32, index: u64) -> EpisodeSpec {
    let iteration = if split == Split::Train { iteration } else { 0 };
    EpisodeSpec {
        split,
        iteration,
        index,
        seed: seed::derive(run_seed, &[split.code(), u64::from(iteration), index]),
    }
}

/// Runs one episode to its end.
pub fn run_episode<E, X, M>(
    env: &E,
    expert: &X,
    controller: &Controller<M>,
    spec: &EpisodeSpec,
) -> Episode
where
    E: Env,
    X: Expert<E>,
    M: Policy,
{
    let mut state = env.reset(spec);
    let mut features = env.feature_space().buffer();
    let mut mixing = seed::rng(spec.seed, &[1]);
    let mut expert_rng = seed::rng(spec.seed, &[2]);
    let mut samples = match controller.labels {
        Labels::Never => None,
        _ => Some(Dataset::new(env.feature_space(), env.action_space())),
    };
    let mut step: u32 = 0;
    loop {
        env.observe(&state, &mut features);
        let expert_acts = match (controller.labels, controller.learned) {
            (Labels::AtStep(t), _) if step >= t => true,
            (_, None) => true,
            _ => {
                let w = controller.expert_weight;
                w >= 1.0 || (w > 0.0 && mixing.random::<f64>() < w)
            }
        };
        let label_here = match controller.labels {
            Labels::Never => false,
            Labels::Every => true,
            Labels::AtStep(t) => step == t,
        };
        let expert_action =
            (expert_acts || label_here).then(|| expert.act(env, &state, &mut expert_rng));
        let action = match (expert_action, controller.learned) {
            (Some(a), _) if expert_acts => a,
            (_, Some(policy)) => policy.act(features.row(), step as usize, &mut mixing),
            _ => unreachable!("the expert acts when there is no learned policy"),
        };
        if label_here {
            let provenance = Provenance {
                iteration: spec.iteration,
                beta: controller.expert_weight,
                actor: if expert_acts {
                    Actor::Expert
                } else {
                    Actor::Learner
                },
                episode: spec.index,
                step,
            };
            let label = expert_action.expect("labelled states have the expert's action");
            samples
                .as_mut()
                .expect("labelling")
                .push(features.row(), label, provenance);
        }
        let stop_here = matches!(controller.labels, Labels::AtStep(t) if step == t);
        let progress = env.step(&mut state, action);
        step += 1;
        if stop_here || progress == Progress::Done {
            break;
        }
    }
    Episode {
        metric: env.metric(&state),
        steps: step,
        samples,
    }
}

/// How much data one training iteration collects.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Budget {
    /// This many episodes.
    Episodes(usize),
    /// Episodes until this many labelled states are collected; the last episode is cut to fit.
    Points(usize),
    /// Every episode of the split (fixed sets such as OCR words).
    WholeSplit,
}

/// Episodes run per parallel batch when collecting a number of points; results do not depend on it.
const BATCH: usize = 64;
/// Give up on a point budget after this many episodes in a row with no labelled state.
const MAX_EMPTY_EPISODES: usize = 10_000;

/// Runs the episodes of `split` that `budget` asks for, in parallel, and returns them in order.
pub fn run_split<E, X, M>(
    env: &E,
    expert: &X,
    controller: &Controller<M>,
    run_seed: u64,
    split: Split,
    iteration: u32,
    budget: Budget,
) -> Vec<Episode>
where
    E: Env,
    X: Expert<E>,
    M: Policy,
{
    let limit = env.split_size(split);
    let run = |index: usize| {
        let spec = spec(run_seed, split, iteration, index as u64);
        run_episode(env, expert, controller, &spec)
    };
    let run_range =
        |range: std::ops::Range<usize>| range.into_par_iter().map(run).collect::<Vec<_>>();
    match budget {
        Budget::Episodes(n) => run_range(0..limit.map_or(n, |l| n.min(l))),
        Budget::WholeSplit => run_range(0..limit.unwrap_or(0)),
        Budget::Points(points) => {
            let mut episodes = Vec::new();
            let (mut have, mut empty_run, mut next) = (0usize, 0usize, 0usize);
            'batches: while have < points && empty_run < MAX_EMPTY_EPISODES {
                let end = limit.map_or(next + BATCH, |l| (next + BATCH).min(l));
                if end <= next {
                    break;
                }
                for mut episode in run_range(next..end) {
                    let got = episode.samples.as_ref().map_or(0, Dataset::len);
                    empty_run = if got == 0 { empty_run + 1 } else { 0 };
                    if have + got > points {
                        let keep = points - have;
                        episode.samples = episode.samples.map(|s| s.select(0..keep));
                    }
                    have += episode.samples.as_ref().map_or(0, Dataset::len);
                    episodes.push(episode);
                    if have >= points {
                        break 'batches;
                    }
                }
                next = end;
            }
            episodes
        }
    }
}
