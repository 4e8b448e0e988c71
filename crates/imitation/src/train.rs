//! The training loop shared by every algorithm: roll in, label with the expert, fit, evaluate.

use std::time::{Duration, Instant};

use crate::algo::{procedure, Algorithm, MixtureRule, StepError, Update};
use crate::dataset::Dataset;
use crate::env::{Env, EpisodeMetric, Expert, LearnError, Learner, Policy, Split};
use crate::policy::LearnedPolicy;
use crate::rollout::{run_split, Budget, Clock, Controller, Episode, Labels, MixtureDraw};
use crate::seed;
use crate::space::{Action, ActionSpace};
use crate::stats::Summary;

/// How long to train and how to measure it.
#[derive(Clone, Debug)]
pub struct TrainConfig {
    /// Training iterations (at least 1).
    pub iterations: u32,
    /// Data collected per iteration.
    pub budget: Budget,
    /// Episodes that pick DAgger's returned policy (`Episodes(0)`: return the last one).
    pub validation: Budget,
    /// Episodes that measure each iteration's policy.
    pub test: Budget,
    /// The first this many test episodes are played again with every state labelled by the
    /// expert, by each iteration's policy and once by the expert, to measure how often the
    /// policy disagrees with the expert on its own states and on the expert's (`Episodes(0)`:
    /// not measured).
    pub diagnostics: Budget,
    /// The run's seed: every episode's and fit's seed derives from it, but for the
    /// validation and test episodes' when `eval_seed` is set.
    pub seed: u64,
    /// The seed of the validation and test episodes (and of the diagnostics on them), when
    /// not `seed`: runs with other training seeds then score on the very same episodes, so
    /// that their policies can be compared episode by episode.
    pub eval_seed: Option<u64>,
    /// How SMILe's and SEARN's mixtures are drawn and fitted: as they are defined (the
    /// default), or otherwise, for experiments on why they lag.
    pub mixture: MixtureRule,
    /// How supervised learning and DAgger fit each iteration: on the whole aggregate, or by an
    /// online update with the iteration's data alone.
    pub update: Update,
}

impl Default for TrainConfig {
    /// 10 iterations of 10 episodes, 100 test episodes, no validation (the last policy is
    /// returned) and no disagreement roll-outs, seed 1; the mixtures as defined, fits on the
    /// aggregate. A starting point: set the budgets a task needs.
    fn default() -> Self {
        TrainConfig {
            iterations: 10,
            budget: Budget::Episodes(10),
            validation: Budget::Episodes(0),
            test: Budget::Episodes(100),
            diagnostics: Budget::Episodes(0),
            seed: 1,
            eval_seed: None,
            mixture: MixtureRule::default(),
            update: Update::Refit,
        }
    }
}

/// A parameter out of range; the name is the config field's.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    #[error("iterations must be at least 1")]
    /// `iterations` is 0.
    NoIterations,
    #[error("{0}: the budget must be more than zero episodes or points")]
    /// A budget of nothing, for the field named.
    EmptyBudget(&'static str),
    #[error("{0}: evaluation counts episodes, not points")]
    /// An evaluation budget counted in points, for the field named.
    PointsForEvaluation(&'static str),
}

impl TrainConfig {
    /// The seed validation and test episodes derive from.
    pub fn eval_seed(&self) -> u64 {
        self.eval_seed.unwrap_or(self.seed)
    }

    /// Checks that the trainers can run this configuration.
    pub fn check(&self) -> Result<(), ConfigError> {
        if self.iterations == 0 {
            return Err(ConfigError::NoIterations);
        }
        if matches!(self.budget, Budget::Episodes(0) | Budget::Points(0)) {
            return Err(ConfigError::EmptyBudget("budget"));
        }
        if matches!(self.test, Budget::Episodes(0)) {
            return Err(ConfigError::EmptyBudget("test"));
        }
        for (name, budget) in [
            ("validation", self.validation),
            ("test", self.test),
            ("diagnostics", self.diagnostics),
        ] {
            if matches!(budget, Budget::Points(_)) {
                return Err(ConfigError::PointsForEvaluation(name));
            }
        }
        Ok(())
    }
}

#[derive(Debug, thiserror::Error)]
/// Why training stopped.
pub enum TrainError {
    #[error(transparent)]
    /// The configuration is unusable.
    Config(#[from] ConfigError),
    #[error("{algorithm}: beta = {beta} at iteration {iteration} is outside [0, 1]")]
    /// A beta schedule left [0, 1].
    BetaOutOfRange {
        /// The algorithm.
        algorithm: String,
        /// The iteration, from 1.
        iteration: u32,
        /// The value of beta.
        beta: f64,
    },
    #[error("{algorithm}, iteration {iteration}: the learner failed: {source}")]
    /// The learner failed to fit.
    Learner {
        /// The algorithm.
        algorithm: String,
        /// The iteration, from 1.
        iteration: u32,
        /// The learner's error.
        source: LearnError,
    },
    #[error(
        "{algorithm}, iteration {iteration}: no data was collected, so there is nothing to fit"
    )]
    /// Nothing was collected to fit on.
    NoData {
        /// The algorithm.
        algorithm: String,
        /// The iteration, from 1.
        iteration: u32,
    },
}

/// What happened in one iteration.
#[derive(Clone, Debug, PartialEq)]
pub struct IterationRecord {
    /// The iteration, from 1.
    pub iteration: u32,
    /// Probability that the expert acted at each step of this iteration's roll-outs.
    pub beta: f64,
    /// Labelled states collected in this iteration, and in all iterations so far.
    pub new_points: usize,
    /// Rows in the data the iteration's policy was fitted on.
    pub data_points: usize,
    /// Labels the expert gave in this iteration and the ones before it: every state labelled
    /// for training (the validation, test and diagnostic episodes are measurements, not
    /// counted). For DAgger it equals the states labelled; the gated variants give fewer.
    pub expert_labels: usize,
    /// The iteration's policy on the validation episodes (DAgger with validation only).
    pub validation: Option<Summary>,
    /// The iteration's policy on the test episodes.
    pub test: Summary,
    /// Its metric on each test episode, in episode order (for comparisons episode by episode).
    pub test_values: Vec<f64>,
    /// How its test episodes ended ([`Env::outcome`]): each outcome with its count, in order
    /// of first appearance; empty for tasks that name no outcomes.
    pub outcomes: Vec<(&'static str, usize)>,
    /// How often the policy disagrees with the expert, when measured.
    pub disagreement: Option<Disagreement>,
}

/// How often a policy's action differs from the expert's label, per action component (each
/// button; the class; for a real action, the mean absolute difference).
#[derive(Clone, Debug, PartialEq)]
pub struct Disagreement {
    /// On the states the policy reaches itself.
    pub own: Vec<f64>,
    /// On the states the expert reaches.
    pub expert: Vec<f64>,
}

/// Where a run's time went: wall-clock time per phase, and thread time (summed over threads)
/// spent in the expert and in computing features, whatever the phase.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TimeSpent {
    /// Training roll-outs with their labels.
    pub roll_in: Duration,
    /// Fitting the learner.
    pub fit: Duration,
    /// Test and validation episodes.
    pub evaluation: Duration,
    /// The disagreement measurements.
    pub diagnostics: Duration,
    /// Thread time the expert spent labelling, summed over threads.
    pub expert_threads: Duration,
    /// Thread time spent computing features, summed over threads.
    pub features_threads: Duration,
}

impl TimeSpent {
    /// The sum of two runs' times.
    pub fn add(&mut self, other: &TimeSpent) {
        self.roll_in += other.roll_in;
        self.fit += other.fit;
        self.evaluation += other.evaluation;
        self.diagnostics += other.diagnostics;
        self.expert_threads += other.expert_threads;
        self.features_threads += other.features_threads;
    }
}

/// Each outcome of `episodes` with its count, in order of first appearance.
pub fn tally_outcomes(episodes: &[Episode]) -> Vec<(&'static str, usize)> {
    let mut counts: Vec<(&'static str, usize)> = Vec::new();
    for outcome in episodes.iter().filter_map(|e| e.outcome) {
        match counts.iter_mut().find(|(name, _)| *name == outcome) {
            Some((_, n)) => *n += 1,
            None => counts.push((outcome, 1)),
        }
    }
    counts
}

/// The number of components [`disagreement`] reports for an action space.
pub fn action_components(space: ActionSpace) -> usize {
    match space {
        ActionSpace::Buttons(n) | ActionSpace::Reals(n) => usize::from(n),
        ActionSpace::Continuous | ActionSpace::Classes(_) => 1,
    }
}

/// How often `policy` disagrees with the labels of `data`, per action component: the share of
/// rows where each button (or the class) differs, or the mean absolute difference of a real
/// action (of each of several). A mixture draws its component per row from a seed of the row's episode and step.
pub fn disagreement<M: Policy>(policy: &LearnedPolicy<M>, data: &Dataset, seed: u64) -> Vec<f64> {
    let components = action_components(data.action_space());
    let mut sums = vec![0.0f64; components];
    for i in 0..data.len() {
        let p = data.provenance(i);
        let mut rng = seed::rng(
            seed,
            &[seed::salt::DISAGREEMENT, p.episode, u64::from(p.step)],
        );
        let acted = policy.act(data.row(i), p.step as usize, &mut rng);
        match (acted, data.label(i)) {
            (Action::Buttons(a), Action::Buttons(b)) => {
                for (k, sum) in sums.iter_mut().enumerate() {
                    *sum += f64::from((a ^ b) >> k & 1);
                }
            }
            (Action::Class(a), Action::Class(b)) => sums[0] += f64::from(u8::from(a != b)),
            (Action::Continuous(a), Action::Continuous(b)) => sums[0] += f64::from((a - b).abs()),
            (Action::Reals(a), Action::Reals(b)) => {
                for ((sum, x), y) in sums.iter_mut().zip(a.as_slice()).zip(b.as_slice()) {
                    *sum += f64::from((x - y).abs());
                }
            }
            _ => sums.iter_mut().for_each(|s| *s += 1.0),
        }
    }
    let n = data.len().max(1) as f64;
    sums.into_iter().map(|s| s / n).collect()
}

/// A finished run.
pub struct Trained<M> {
    /// One record per iteration.
    pub records: Vec<IterationRecord>,
    /// The policy the algorithm returns (DAgger's best on validation, the others' last).
    pub policy: LearnedPolicy<M>,
    /// The iteration whose policy is returned (DAgger: the best on validation), from 1.
    pub selected_iteration: u32,
    /// Every labelled state collected, with its provenance.
    pub dataset: Dataset,
    /// Where the time went.
    pub time: TimeSpent,
}

/// Mean (and CI) of a metric over episodes, weighted as the environment says.
pub fn summarise(metrics: &[EpisodeMetric]) -> Summary {
    let values: Vec<f64> = metrics.iter().map(|m| m.value).collect();
    let weights: Vec<f64> = metrics.iter().map(|m| m.weight).collect();
    Summary::weighted(&values, &weights)
}

/// Runs `policy` on the episodes of `split` and returns each episode's metric, in order.
pub fn evaluate<E, X, M>(
    env: &E,
    expert: &X,
    policy: &LearnedPolicy<M>,
    split: Split,
    episodes: Budget,
    seed: u64,
) -> Vec<EpisodeMetric>
where
    E: Env,
    X: Expert<E>,
    M: Policy,
{
    evaluate_drawn(
        env,
        expert,
        policy,
        split,
        episodes,
        seed,
        MixtureDraw::Decision,
    )
}

/// [`evaluate`], a mixture drawing who acts as `draw` says.
fn evaluate_drawn<E, X, M>(
    env: &E,
    expert: &X,
    policy: &LearnedPolicy<M>,
    split: Split,
    episodes: Budget,
    seed: u64,
    draw: MixtureDraw,
) -> Vec<EpisodeMetric>
where
    E: Env,
    X: Expert<E>,
    M: Policy,
{
    play_drawn(env, expert, Some(policy), split, episodes, seed, draw)
        .into_iter()
        .map(|e| e.metric)
        .collect()
}

/// Who plays alone: `actor`, or the expert when it is `None`.
fn alone<'a, M>(
    actor: Option<&'a LearnedPolicy<M>>,
    labels: Labels,
    clock: Option<&'a Clock>,
    draw: MixtureDraw,
) -> Controller<'a, M> {
    Controller {
        expert_weight: if actor.is_some() { 0.0 } else { 1.0 },
        learned: actor,
        labels,
        clock,
        draw,
        gate: None,
    }
}

/// Runs `actor` (the expert when `None`) on the episodes of `split`, in order, with nothing
/// labelled.
pub fn play<E, X, M>(
    env: &E,
    expert: &X,
    actor: Option<&LearnedPolicy<M>>,
    split: Split,
    episodes: Budget,
    seed: u64,
) -> Vec<Episode>
where
    E: Env,
    X: Expert<E>,
    M: Policy,
{
    play_drawn(
        env,
        expert,
        actor,
        split,
        episodes,
        seed,
        MixtureDraw::Decision,
    )
}

/// [`play`], a mixture drawing who acts as `draw` says.
fn play_drawn<E, X, M>(
    env: &E,
    expert: &X,
    actor: Option<&LearnedPolicy<M>>,
    split: Split,
    episodes: Budget,
    seed: u64,
    draw: MixtureDraw,
) -> Vec<Episode>
where
    E: Env,
    X: Expert<E>,
    M: Policy,
{
    let controller = alone(actor, Labels::Never, None, draw);
    run_split(env, expert, &controller, seed, split, 0, episodes)
}

/// The states of the first `episodes` test episodes as `actor` plays them (the expert when
/// `None`), every one labelled by the expert.
fn labelled_test_states<E, X, M>(
    env: &E,
    expert: &X,
    actor: Option<&LearnedPolicy<M>>,
    episodes: Budget,
    seed: u64,
    clock: &Clock,
    draw: MixtureDraw,
) -> Dataset
where
    E: Env,
    X: Expert<E>,
    M: Policy,
{
    let controller = alone(actor, Labels::Every, Some(clock), draw);
    let mut data = Dataset::new(env.feature_space(), env.action_space());
    for episode in run_split(env, expert, &controller, seed, Split::Test, 0, episodes) {
        if let Some(samples) = &episode.samples {
            data.append(samples);
        }
    }
    data
}

/// The index of the best score (the first of equals), for "return the best policy on validation".
pub fn best_index(scores: &[f64], higher_is_better: bool) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, &s) in scores.iter().enumerate() {
        let better = match best {
            None => !s.is_nan(),
            Some(b) => {
                if higher_is_better {
                    s > scores[b]
                } else {
                    s < scores[b]
                }
            }
        };
        if better {
            best = Some(i);
        }
    }
    best
}

/// Trains with `algorithm`; see [`train_with`].
pub fn train<E, X, L>(
    env: &E,
    expert: &X,
    learner: &L,
    algorithm: &Algorithm,
    config: &TrainConfig,
) -> Result<Trained<L::Model>, TrainError>
where
    E: Env,
    X: Expert<E>,
    L: Learner,
{
    train_with(env, expert, learner, algorithm, config, &mut |_, _| {})
}

/// Trains with `algorithm`, calling `on_iteration` after each iteration with its record and
/// the policy it fitted (for progress display, or to hand each policy to a caller that steps
/// through a run).
pub fn train_with<E, X, L>(
    env: &E,
    expert: &X,
    learner: &L,
    algorithm: &Algorithm,
    config: &TrainConfig,
    on_iteration: &mut dyn FnMut(&IterationRecord, &LearnedPolicy<L::Model>),
) -> Result<Trained<L::Model>, TrainError>
where
    E: Env,
    X: Expert<E>,
    L: Learner,
{
    config.check()?;
    let name = algorithm.to_string();
    let mut procedure = procedure::<L>(algorithm, config.mixture, config.update);
    let stopped = |iteration: u32, e: StepError| match e {
        StepError::NoData => TrainError::NoData {
            algorithm: name.clone(),
            iteration,
        },
        StepError::Learner(source) => TrainError::Learner {
            algorithm: name.clone(),
            iteration,
            source,
        },
        StepError::BetaOutOfRange(beta) => TrainError::BetaOutOfRange {
            algorithm: name.clone(),
            iteration,
            beta,
        },
    };
    let mut aggregate = Dataset::new(env.feature_space(), env.action_space());
    let mut expert_labels = 0usize;
    // The learner's latest policy, which the next iteration rolls in with.
    let mut current: Option<LearnedPolicy<L::Model>> = None;
    let mut records = Vec::new();
    let mut candidates: Vec<LearnedPolicy<L::Model>> = Vec::new();
    let use_validation =
        procedure.picks_on_validation() && config.validation != Budget::Episodes(0);
    let clock = Clock::default();
    let mut time = TimeSpent::default();
    let diagnose = config.diagnostics != Budget::Episodes(0);
    let draw = procedure.draw();
    let started = Instant::now();
    let expert_states = diagnose.then(|| {
        labelled_test_states::<E, X, L::Model>(
            env,
            expert,
            None,
            config.diagnostics,
            config.eval_seed(),
            &clock,
            draw,
        )
    });
    time.diagnostics += started.elapsed();

    for iteration in 1..=config.iterations {
        let (beta, labels) = procedure
            .roll_in(iteration, current.is_some())
            .map_err(|e| stopped(iteration, e))?;
        let controller = Controller {
            expert_weight: beta,
            learned: current.as_ref(),
            labels,
            clock: Some(&clock),
            draw,
            // The roll-out applies it only where a learned policy drives.
            gate: procedure.gate(),
        };
        let started = Instant::now();
        let episodes = run_split(
            env,
            expert,
            &controller,
            config.seed,
            Split::Train,
            iteration,
            config.budget,
        );
        let mut batch = Dataset::new(env.feature_space(), env.action_space());
        for samples in episodes.iter().filter_map(|e| e.samples.as_ref()) {
            batch.append(samples);
        }
        let new_points = batch.len();
        expert_labels += new_points;
        aggregate.append(&batch);
        time.roll_in += started.elapsed();
        let started = Instant::now();

        let fit_seed = seed::derive(config.seed, &[seed::salt::FIT, u64::from(iteration)]);
        let candidate = procedure
            .fit(learner, &batch, &aggregate, fit_seed)
            .map_err(|e| stopped(iteration, e))?;
        time.fit += started.elapsed();
        let started = Instant::now();
        let test_episodes = play_drawn(
            env,
            expert,
            Some(&candidate),
            Split::Test,
            config.test,
            config.eval_seed(),
            draw,
        );
        let metrics: Vec<EpisodeMetric> = test_episodes.iter().map(|e| e.metric).collect();
        let test = summarise(&metrics);
        let validation = use_validation.then(|| {
            summarise(&evaluate_drawn(
                env,
                expert,
                &candidate,
                Split::Validation,
                config.validation,
                config.eval_seed(),
                draw,
            ))
        });
        time.evaluation += started.elapsed();
        let started = Instant::now();
        let disagreement = expert_states.as_ref().map(|expert_states| {
            let own = labelled_test_states(
                env,
                expert,
                Some(&candidate),
                config.diagnostics,
                config.eval_seed(),
                &clock,
                draw,
            );
            Disagreement {
                own: disagreement(&candidate, &own, config.eval_seed()),
                expert: disagreement(&candidate, expert_states, config.eval_seed()),
            }
        });
        time.diagnostics += started.elapsed();
        let record = IterationRecord {
            iteration,
            beta,
            new_points,
            data_points: aggregate.len(),
            expert_labels,
            validation,
            test,
            test_values: metrics.iter().map(|m| m.value).collect(),
            outcomes: tally_outcomes(&test_episodes),
            disagreement,
        };
        on_iteration(&record, &candidate);
        records.push(record);
        current = Some(candidate.clone());
        candidates.push(candidate);
    }

    let selected = if use_validation {
        let scores: Vec<f64> = records
            .iter()
            .map(|r| r.validation.map_or(f64::NAN, |v| v.mean))
            .collect();
        best_index(&scores, env.higher_is_better()).unwrap_or(candidates.len() - 1)
    } else {
        candidates.len() - 1
    };
    time.expert_threads = clock.expert();
    time.features_threads = clock.features();
    Ok(Trained {
        selected_iteration: records[selected].iteration,
        policy: candidates.swap_remove(selected),
        records,
        dataset: aggregate,
        time,
    })
}
