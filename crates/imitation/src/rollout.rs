//! Running episodes: who acts at each step, which states get the expert's label, in parallel and
//! deterministically (an episode's randomness depends only on its own seed).
//!
//! A state in which the learned policy acts needs the expert only for its label, so its label is
//! asked for after the roll-out, and only for the states a point budget keeps: an expert that
//! plans is the costly part of a roll-out, and labelling states that are then dropped is waste.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use rand::Rng as _;
use rayon::prelude::*;

use crate::dataset::{Actor, Dataset, Provenance};
use crate::env::{Ask, Env, EpisodeMetric, EpisodeSpec, Expert, Policy, Progress, Query, Split};
use crate::gate::{EpisodeGate, Gate, Verdict};
use crate::policy::LearnedPolicy;
use crate::seed;
use crate::space::Action;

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

/// Thread time spent in the expert and in the environment's features, summed over threads.
#[derive(Debug, Default)]
pub struct Clock {
    expert_ns: AtomicU64,
    features_ns: AtomicU64,
}

impl Clock {
    fn time<T>(counter: &AtomicU64, work: impl FnOnce() -> T) -> T {
        let started = Instant::now();
        let out = work();
        counter.fetch_add(started.elapsed().as_nanos() as u64, Ordering::Relaxed);
        out
    }

    /// Time spent in [`Expert::act`].
    pub fn expert(&self) -> Duration {
        Duration::from_nanos(self.expert_ns.load(Ordering::Relaxed))
    }

    /// Time spent in [`Env::observe`].
    pub fn features(&self) -> Duration {
        Duration::from_nanos(self.features_ns.load(Ordering::Relaxed))
    }
}

/// Who acts in a roll-out: the expert with probability `expert_weight` at each step, otherwise
/// the learned policy.
pub struct Controller<'a, M> {
    /// The probability that the expert acts at each step (beta).
    pub expert_weight: f64,
    /// The learned policy that acts otherwise (`None`: the expert always acts).
    pub learned: Option<&'a LearnedPolicy<M>>,
    /// Which states are labelled.
    pub labels: Labels,
    /// Where to add the time spent in the expert and the features, if anywhere.
    pub clock: Option<&'a Clock>,
    /// Whether who acts (the expert or a mixture's member) is drawn once per episode rather
    /// than at each decision.
    pub draw: MixtureDraw,
    /// Which of the learner's states the expert labels, for the gated trainers (`None`: as
    /// `labels` says). Under a gate a point budget counts the states visited, labelled or not.
    pub gate: Option<Gate<'a, M>>,
}

/// When a stochastic mixture (the mixing policy's expert-or-learner, SMILe's and SEARN's
/// members) draws who acts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "settings", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum MixtureDraw {
    /// At every decision, as SMILe and SEARN define their mixtures.
    #[default]
    Decision,
    /// Once per episode, the drawn member playing the whole episode (an experiment on why
    /// the mixtures lag: a member drawn at a decision can end a jump another began).
    Episode,
}

/// One finished episode.
pub struct Episode {
    /// Its score.
    pub metric: EpisodeMetric,
    /// Decisions taken.
    pub steps: u32,
    /// How the episode ended, in the environment's words ([`Env::outcome`]).
    pub outcome: Option<&'static str>,
    /// Labelled states, when the controller asked for any.
    pub samples: Option<Dataset>,
    /// The states counted against a point budget: the labelled ones, or under a gate every
    /// state visited until the budget was met.
    pub counted: usize,
}

/// An episode whose learner-acted states still wait for the expert's label.
struct Unlabelled<S> {
    episode: Episode,
    /// Each state to label: its row in the samples, the state, its step, the learned
    /// policy's action there and, under an ensemble's gate, the members' spread.
    pending: Vec<(usize, S, u32, Action, Option<f64>)>,
    /// Under a gate, the rows of the samples it keeps, in order: where the expert took over or
    /// is asked (every visited state has a row, so that a point budget counts it).
    gated: Option<Vec<usize>>,
}

/// The expert's answer at `query` (its step of its episode): its randomness depends on the
/// episode and step alone, so a label asked for later is the label asked for at once.
fn ask<E: Env, X: Expert<E>>(
    env: &E,
    expert: &X,
    state: &E::State,
    query: &Query,
    clock: Option<&Clock>,
) -> Action {
    ask_watching(env, expert, state, query, clock, None)
}

/// [`ask`], where the expert watches the learner propose `proposed` ([`Expert::watch`]).
fn ask_watching<E: Env, X: Expert<E>>(
    env: &E,
    expert: &X,
    state: &E::State,
    query: &Query,
    clock: Option<&Clock>,
    proposed: Option<Action>,
) -> Action {
    let mut rng = seed::expert_rng(query.episode.seed, query.step);
    let mut answer = || match proposed {
        Some(proposed) => expert.watch(env, state, &mut rng, query, proposed),
        None => expert.act_at(env, state, &mut rng, query),
    };
    let action = match clock {
        Some(clock) => Clock::time(&clock.expert_ns, answer),
        None => answer(),
    };
    check_expert_action(env, action);
    action
}

/// Stops on an expert's action outside the env's action space: a broken contract between an
/// expert and its game, not bad input.
fn check_expert_action<E: Env>(env: &E, action: Action) {
    let space = env.action_space();
    assert!(
        action.fits(space),
        "{}",
        action_outside("the expert", action, space)
    );
}

/// Plays one episode to its end, or until `cap` states are labelled; the states where the
/// learned policy acted are left for [`label`].
fn roll_out<E, X, M>(
    env: &E,
    expert: &X,
    controller: &Controller<M>,
    spec: &EpisodeSpec,
    cap: usize,
) -> Unlabelled<E::State>
where
    E: Env,
    X: Expert<E>,
    M: Policy,
{
    let mut state = env.reset(spec);
    let mut features = env.feature_space().buffer();
    let mut mixing = seed::rng(spec.seed, &[seed::salt::MIXING]);
    // Drawn per episode: every decision draws from the same two streams, started afresh.
    let sticky = (controller.draw == MixtureDraw::Episode).then(|| {
        (
            seed::rng(spec.seed, &[seed::salt::MIXING_EPISODE, 0]),
            seed::rng(spec.seed, &[seed::salt::MIXING_EPISODE, 1]),
        )
    });
    let mut samples = match controller.labels {
        Labels::Never => None,
        _ => Some(Dataset::new(env.feature_space(), env.action_space())),
    };
    let mut pending = Vec::new();
    let mut step: u32 = 0;
    let space = env.action_space();
    // A gate acts only where a learned policy drives and every state is a candidate label.
    let gate = match (controller.gate, controller.learned, controller.labels) {
        (Some(gate), Some(_), Labels::Every) => Some(gate),
        _ => None,
    };
    let mut watch = gate.map(EpisodeGate::new);
    let mut gated = gate.map(|_| Vec::new());
    loop {
        match controller.clock {
            Some(clock) => Clock::time(&clock.features_ns, || env.observe(&state, &mut features)),
            None => env.observe(&state, &mut features),
        }
        let expert_acts = match (controller.labels, controller.learned) {
            (Labels::AtStep(t), _) if step >= t => true,
            (_, None) => true,
            _ => {
                let w = controller.expert_weight;
                // Drawn only when the weight leaves a choice, as before per-episode draws.
                let mut draw = || match &sticky {
                    Some((expert_draw, _)) => expert_draw.clone().random::<f64>(),
                    None => mixing.random::<f64>(),
                };
                w >= 1.0 || (w > 0.0 && draw() < w)
            }
        };
        let label_here = match controller.labels {
            Labels::Never => false,
            Labels::Every => true,
            Labels::AtStep(t) => step == t,
        };
        let mut expert_acts = expert_acts;
        // An ensemble's spread where its gate asks for the state's label.
        let mut uncertainty = None;
        let action = match controller.learned {
            Some(policy) if !expert_acts => {
                let action = match &sticky {
                    Some((_, member)) => {
                        policy.act(features.row(), step as usize, &mut member.clone())
                    }
                    None => policy.act(features.row(), step as usize, &mut mixing),
                };
                assert!(
                    action.fits(space),
                    "{}",
                    action_outside("the learned policy", action, space)
                );
                match (watch.as_mut(), gated.as_mut()) {
                    (Some(watch), Some(rows)) => {
                        let query = Query {
                            episode: *spec,
                            step,
                            drives: true,
                        };
                        let asked = || {
                            let proposed = Some(action);
                            ask_watching(env, expert, &state, &query, controller.clock, proposed)
                        };
                        let aim = || expert.intends(env, &state, &query);
                        let row = samples.as_ref().map_or(0, Dataset::len);
                        match watch.verdict(action, features.row(), space, aim, asked) {
                            Verdict::Passed => action,
                            Verdict::TakenOver(answer) => {
                                expert_acts = true;
                                rows.push(row);
                                answer
                            }
                            Verdict::Ask(spread) => {
                                rows.push(row);
                                uncertainty = Some(spread);
                                action
                            }
                        }
                    }
                    _ => action,
                }
            }
            _ => {
                let query = Query {
                    episode: *spec,
                    step,
                    drives: true,
                };
                ask(env, expert, &state, &query, controller.clock)
            }
        };
        if let (true, Some(samples)) = (label_here, samples.as_mut()) {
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
            // The learner's action holds the row's place until the expert's label comes (under
            // a gate only where it asks; its other learner rows are dropped unlabelled).
            if !expert_acts && (gated.is_none() || uncertainty.is_some()) {
                pending.push((samples.len(), state.clone(), step, action, uncertainty));
            }
            samples.push(features.row(), action, provenance);
        }
        let stop_here = matches!(controller.labels, Labels::AtStep(t) if step == t);
        let progress = env.step(&mut state, action);
        step += 1;
        let full = samples.as_ref().is_some_and(|s| s.len() >= cap);
        if stop_here || full || progress == Progress::Done {
            break;
        }
    }
    let counted = samples.as_ref().map_or(0, Dataset::len);
    Unlabelled {
        episode: Episode {
            metric: env.metric(&state),
            steps: step,
            outcome: env.outcome(&state),
            samples,
            counted,
        },
        pending,
        gated,
    }
}

/// Keeps the first `keep[k]` samples of episode `k` and asks the expert, in parallel (or in
/// one batch, for an expert that [labels in batches](Expert::labels_in_batches)), for the
/// labels of the kept states it has not labelled yet.
fn label<E, X>(
    env: &E,
    expert: &X,
    clock: Option<&Clock>,
    specs: &[EpisodeSpec],
    episodes: Vec<Unlabelled<E::State>>,
    keep: &[usize],
) -> Vec<Episode>
where
    E: Env,
    X: Expert<E>,
{
    // Under a gate, the rows of each episode's kept states that stay (in order); the others
    // are dropped unlabelled.
    let chosen: Vec<Option<Vec<usize>>> = episodes
        .iter()
        .enumerate()
        .map(|(k, e)| {
            e.gated
                .as_ref()
                .map(|rows| rows.iter().copied().filter(|&r| r < keep[k]).collect())
        })
        .collect();
    let asks: Vec<(usize, usize, Ask<'_, E::State>)> = episodes
        .iter()
        .enumerate()
        .flat_map(|(k, e)| {
            e.pending
                .iter()
                // Under a gate only the states it asks for wait for a label.
                .filter(move |(row, ..)| *row < keep[k])
                .map(move |(row, state, step, learner, uncertainty)| {
                    let query = Query {
                        episode: specs[k],
                        step: *step,
                        drives: false,
                    };
                    let ask = Ask {
                        state,
                        query,
                        learner: *learner,
                        uncertainty: *uncertainty,
                    };
                    (k, *row, ask)
                })
        })
        .collect();
    let answers: Vec<Action> = if expert.labels_in_batches() && !asks.is_empty() {
        let batch: Vec<Ask<'_, E::State>> = asks.iter().map(|(_, _, ask)| *ask).collect();
        let answers = match clock {
            Some(clock) => Clock::time(&clock.expert_ns, || expert.label_all(env, &batch)),
            None => expert.label_all(env, &batch),
        };
        assert_eq!(
            answers.len(),
            batch.len(),
            "Expert::label_all answered {} of {} states",
            answers.len(),
            batch.len()
        );
        for &action in &answers {
            check_expert_action(env, action);
        }
        answers
    } else {
        asks.par_iter()
            .map(|(_, _, a)| ask(env, expert, a.state, &a.query, clock))
            .collect()
    };
    let places: Vec<(usize, usize)> = asks.iter().map(|&(k, row, _)| (k, row)).collect();
    let mut out: Vec<Episode> = episodes.into_iter().map(|e| e.episode).collect();
    for ((k, row), answer) in places.into_iter().zip(answers) {
        out[k]
            .samples
            .as_mut()
            .expect("pending states belong to labelled episodes")
            .set_label(row, answer);
    }
    for ((episode, &keep), chosen) in out.iter_mut().zip(keep).zip(chosen) {
        if let Some(samples) = episode.samples.as_mut() {
            episode.counted = samples.len().min(keep);
            match chosen {
                Some(rows) => *samples = samples.select(rows),
                None if samples.len() > keep => *samples = samples.select(0..keep),
                None => {}
            }
        }
    }
    out
}

/// Runs one episode to its end, every state it labels labelled.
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
    let played = roll_out(env, expert, controller, spec, usize::MAX);
    label(
        env,
        expert,
        controller.clock,
        &[*spec],
        vec![played],
        &[usize::MAX],
    )
    .pop()
    .expect("one episode")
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

/// Most episodes run per parallel batch when collecting a number of points; results do not
/// depend on the batch sizes.
const BATCH: usize = 64;
/// Give up on a point budget after this many episodes in a row with no labelled state.
const MAX_EMPTY_EPISODES: usize = 10_000;

/// Runs the episodes of `split` that `budget` asks for, in parallel, and returns them in order.
/// With a point budget only the states kept are labelled where the learned policy acted, and an
/// episode stops once it alone has labelled as many states as were still wanted.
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
    let batch =
        |range: std::ops::Range<usize>, cap: usize, keep: &dyn Fn(&[usize]) -> Vec<usize>| {
            let specs: Vec<EpisodeSpec> = range
                .map(|i| EpisodeSpec::new(run_seed, split, iteration, i as u64))
                .collect();
            let played: Vec<Unlabelled<E::State>> = specs
                .par_iter()
                .map(|s| roll_out(env, expert, controller, s, cap))
                .collect();
            let sizes: Vec<usize> = played.iter().map(|p| p.episode.counted).collect();
            label(env, expert, controller.clock, &specs, played, &keep(&sizes))
        };
    let keep_all = |sizes: &[usize]| sizes.to_vec();
    match budget {
        Budget::Episodes(n) => batch(0..limit.map_or(n, |l| n.min(l)), usize::MAX, &keep_all),
        Budget::WholeSplit => batch(0..limit.unwrap_or(0), usize::MAX, &keep_all),
        Budget::Points(points) => {
            let mut episodes: Vec<Episode> = Vec::new();
            let (mut have, mut empty_run, mut next) = (0usize, 0usize, 0usize);
            while have < points && empty_run < MAX_EMPTY_EPISODES {
                // As many episodes as the points per episode so far say are still needed (a
                // few per thread to start), so that few are played only to be dropped; on
                // one thread, one at a time, so that none is (a person who drives plays no
                // episode in vain).
                let threads = rayon::current_num_threads();
                let wanted = if have == 0 {
                    2 * threads
                } else {
                    (points - have).div_ceil(have.div_ceil(episodes.len()))
                };
                let most = if threads == 1 { 1 } else { BATCH };
                let end = next + wanted.clamp(1, most);
                let end = limit.map_or(end, |l| end.min(l));
                if end <= next {
                    break;
                }
                let remaining = points - have;
                let keep = |sizes: &[usize]| {
                    let mut left = remaining;
                    sizes
                        .iter()
                        .map(|&got| {
                            let k = got.min(left);
                            left -= k;
                            k
                        })
                        .collect::<Vec<usize>>()
                };
                for episode in batch(next..end, remaining, &keep) {
                    if have >= points {
                        break;
                    }
                    let got = episode.counted;
                    empty_run = if got == 0 { empty_run + 1 } else { 0 };
                    have += got;
                    episodes.push(episode);
                }
                next = end;
            }
            episodes
        }
    }
}

/// The message for an action that does not fit its space (`imitation::check_env` finds such
/// an action before training; the roll-outs stop on one anyway).
fn action_outside(who: &str, action: Action, space: crate::space::ActionSpace) -> String {
    format!(
        "{who} chose {action:?}, outside the environment's action space {space:?} \
         (imitation::check_env finds this before training)"
    )
}
