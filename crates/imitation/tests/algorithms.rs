//! The mechanics of each algorithm, on Kääriäinen's chain with a majority-table learner.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use imitation::seed::Rng;
use imitation::theory::{self, Chain, ChainExpert, MajorityLearner, MajorityTable, TheoryConfig};
use imitation::{
    best_index, mixture_weights, train, train_with, Action, ActionSpace, Actor, Algorithm,
    BetaSchedule, Budget, ConfigError, Dataset, Env, EpisodeMetric, EpisodeSpec, Expert,
    FeatureSpace, Features, LearnError, Learner, Progress, TrainConfig, TrainError,
};

fn config(iterations: u32, episodes: usize) -> TrainConfig {
    TrainConfig {
        iterations,
        budget: Budget::Episodes(episodes),
        validation: Budget::Episodes(200),
        test: Budget::Episodes(200),
        diagnostics: Budget::Episodes(0),
        seed: 42,
        eval_seed: None,
        mixture: Default::default(),
        update: imitation::Update::Refit,
    }
}

fn chain() -> Chain {
    Chain::new(20, 0.02).unwrap()
}

/// A majority learner that records the size of every dataset it is fitted on, and of every
/// batch it is updated with.
#[derive(Default)]
struct Recording {
    sizes: Mutex<Vec<usize>>,
    updates: Mutex<Vec<usize>>,
}

impl Learner for Recording {
    type Model = MajorityTable;
    type Warm = <MajorityLearner as Learner>::Warm;

    fn fit(
        &self,
        data: &Dataset,
        warm: &mut Self::Warm,
        seed: u64,
    ) -> Result<MajorityTable, LearnError> {
        self.sizes.lock().unwrap().push(data.len());
        MajorityLearner.fit(data, warm, seed)
    }

    fn update(
        &self,
        batch: &Dataset,
        warm: &mut Self::Warm,
        seed: u64,
    ) -> Result<MajorityTable, LearnError> {
        self.updates.lock().unwrap().push(batch.len());
        MajorityLearner.fit(batch, warm, seed)
    }
}

#[test]
fn online_updates_see_each_iteration_once_and_refits_see_the_aggregate() {
    for algo in ["sup", "dagger"] {
        let algorithm: Algorithm = algo.parse().unwrap();
        let online = TrainConfig {
            update: imitation::Update::Online,
            ..config(4, 50)
        };
        let learner = Recording::default();
        let trained = train(&chain(), &ChainExpert, &learner, &algorithm, &online).unwrap();
        let updates = learner.updates.lock().unwrap().clone();
        assert!(learner.sizes.lock().unwrap().is_empty(), "{algo}: refitted");
        // One update an iteration, with that iteration's rows alone.
        let per_iteration: Vec<usize> = (1..=4)
            .map(|i| {
                (0..trained.dataset.len())
                    .filter(|&r| trained.dataset.provenance(r).iteration == i)
                    .count()
            })
            .collect();
        assert_eq!(updates, per_iteration, "{algo}");

        let learner = Recording::default();
        train(&chain(), &ChainExpert, &learner, &algorithm, &config(4, 50)).unwrap();
        assert!(
            learner.updates.lock().unwrap().is_empty(),
            "{algo}: updated"
        );
        let sizes = learner.sizes.lock().unwrap().clone();
        let aggregate: Vec<usize> = per_iteration
            .iter()
            .scan(0, |sum, n| {
                *sum += n;
                Some(*sum)
            })
            .collect();
        assert_eq!(sizes, aggregate, "{algo}");
    }
    // The mixtures fit each new member on its iteration's data, as before.
    let learner = Recording::default();
    let online = TrainConfig {
        update: imitation::Update::Online,
        ..config(3, 50)
    };
    train(
        &chain(),
        &ChainExpert,
        &learner,
        &"smile:0.1".parse().unwrap(),
        &online,
    )
    .unwrap();
    assert!(learner.updates.lock().unwrap().is_empty());
    assert_eq!(learner.sizes.lock().unwrap().len(), 3);
}

#[test]
fn a_learner_without_an_online_update_is_refused_by_name() {
    let online = TrainConfig {
        update: imitation::Update::Online,
        ..config(2, 50)
    };
    let err = train(
        &chain(),
        &ChainExpert,
        &MajorityLearner,
        &Algorithm::Supervised,
        &online,
    )
    .err()
    .expect("refused");
    assert!(
        matches!(&err, TrainError::Learner { iteration: 1, .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains("no online update"), "{err}");
}

fn expert_share(data: &Dataset, iteration: u32) -> f64 {
    let rows: Vec<_> = (0..data.len())
        .map(|i| data.provenance(i))
        .filter(|p| p.iteration == iteration)
        .collect();
    rows.iter().filter(|p| p.actor == Actor::Expert).count() as f64 / rows.len() as f64
}

#[test]
fn dagger_mixes_expert_and_learner_at_every_step() {
    let algo: Algorithm = "dagger:0.5".parse().unwrap();
    let trained = train(
        &chain(),
        &ChainExpert,
        &MajorityLearner,
        &algo,
        &config(3, 400),
    )
    .unwrap();
    let data = &trained.dataset;
    assert_eq!(expert_share(data, 1), 1.0, "beta_1 = 1");
    for (iteration, beta) in [(2, 0.5), (3, 0.25)] {
        let share = expert_share(data, iteration);
        assert!(
            (share - beta).abs() < 0.03,
            "iteration {iteration}: expert acted {share}, beta {beta}"
        );
        assert_eq!(trained.records[iteration as usize - 1].beta, beta);
    }
    // Per-step mixing: within one episode of iteration 2 both the expert and the learner act.
    let episode0: Vec<Actor> = (0..data.len())
        .map(|i| data.provenance(i))
        .filter(|p| p.iteration == 2 && p.episode == 0)
        .map(|p| p.actor)
        .collect();
    assert_eq!(episode0.len(), 20, "every visited state is labelled");
    assert!(
        episode0.contains(&Actor::Expert) && episode0.contains(&Actor::Learner),
        "{episode0:?}"
    );
}

/// A task whose expert's action is known from a row's provenance: at step `t` of episode `k`
/// the expert says class `(k + t) % 2`. The features show only the step, so a learned policy
/// cannot follow the expert and often acts otherwise.
struct Parity;

#[derive(Clone)]
struct ParityState {
    index: u64,
    step: u32,
}

const PARITY_STEPS: u32 = 10;

impl Env for Parity {
    type State = ParityState;

    fn feature_space(&self) -> FeatureSpace {
        FeatureSpace::SparseBinary {
            dim: PARITY_STEPS as usize,
        }
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Classes(2)
    }

    fn metric_name(&self) -> &'static str {
        "steps"
    }

    fn higher_is_better(&self) -> bool {
        true
    }

    fn reset(&self, episode: &EpisodeSpec) -> ParityState {
        ParityState {
            index: episode.index,
            step: 0,
        }
    }

    fn observe(&self, state: &ParityState, features: &mut Features) {
        if let Features::Sparse(set) = features {
            set.clear();
            set.push(state.step);
        }
    }

    fn step(&self, state: &mut ParityState, _: Action) -> Progress {
        state.step += 1;
        if state.step >= PARITY_STEPS {
            Progress::Done
        } else {
            Progress::Running
        }
    }

    fn metric(&self, state: &ParityState) -> EpisodeMetric {
        EpisodeMetric {
            value: f64::from(state.step),
            weight: 1.0,
        }
    }
}

/// The parity expert, counting how often it is asked.
#[derive(Default)]
struct ParityExpert {
    asked: AtomicUsize,
}

impl Expert<Parity> for ParityExpert {
    fn act(&self, _: &Parity, state: &ParityState, _: &mut Rng) -> Action {
        self.asked.fetch_add(1, Ordering::Relaxed);
        Action::Class(((state.index + u64::from(state.step)) % 2) as u32)
    }
}

#[test]
fn every_label_is_the_experts_action_whoever_acted() {
    let algo: Algorithm = "dagger:0.5".parse().unwrap();
    let trained = train(
        &Parity,
        &ParityExpert::default(),
        &MajorityLearner,
        &algo,
        &config(3, 40),
    )
    .unwrap();
    let data = &trained.dataset;
    let learner_rows = (0..data.len())
        .filter(|&i| data.provenance(i).actor == Actor::Learner)
        .count();
    assert!(
        learner_rows > 20,
        "the learner acted in {learner_rows} rows"
    );
    for i in 0..data.len() {
        let p = data.provenance(i);
        let expected = Action::Class(((p.episode + u64::from(p.step)) % 2) as u32);
        assert_eq!(data.label(i), expected, "row {i}: {p:?}");
    }
}

#[test]
fn a_point_budget_asks_the_expert_only_for_the_states_it_keeps() {
    // DAgger with beta I(i=1): from iteration 2 on the learner does all the acting, so the
    // expert is asked only for labels, and only for the 95 states kept (9 whole episodes and
    // half of a tenth), however many episodes a parallel batch plays.
    let algo: Algorithm = "dagger".parse().unwrap();
    let expert = ParityExpert::default();
    let mut config = config(3, 0);
    config.budget = Budget::Points(95);
    config.validation = Budget::Episodes(5);
    let mut asked_after = Vec::new();
    let trained = train_with(
        &Parity,
        &expert,
        &MajorityLearner,
        &algo,
        &config,
        &mut |_, _| asked_after.push(expert.asked.load(Ordering::Relaxed)),
    )
    .unwrap();
    assert_eq!(
        trained
            .records
            .iter()
            .map(|r| r.new_points)
            .collect::<Vec<_>>(),
        [95, 95, 95]
    );
    assert_eq!(asked_after[1] - asked_after[0], 95);
    assert_eq!(asked_after[2] - asked_after[1], 95);
    // Where the expert acts it is asked for every step it plays, but an episode stops once it
    // has all the points still wanted.
    assert!(
        asked_after[0] >= 95 && asked_after[0] <= 95 + 10 * 64,
        "{asked_after:?}"
    );
}

#[test]
fn dagger_first_only_hands_over_after_iteration_one() {
    let algo: Algorithm = "dagger".parse().unwrap();
    let trained = train(
        &chain(),
        &ChainExpert,
        &MajorityLearner,
        &algo,
        &config(3, 100),
    )
    .unwrap();
    assert_eq!(expert_share(&trained.dataset, 1), 1.0);
    assert_eq!(expert_share(&trained.dataset, 2), 0.0);
    assert_eq!(expert_share(&trained.dataset, 3), 0.0);
}

#[test]
fn dagger_and_supervised_retrain_on_the_whole_aggregate() {
    for name in ["sup", "dagger"] {
        let learner = Recording::default();
        let algo: Algorithm = name.parse().unwrap();
        let trained = train(&chain(), &ChainExpert, &learner, &algo, &config(4, 50)).unwrap();
        let sizes = learner.sizes.lock().unwrap().clone();
        assert_eq!(sizes, vec![1000, 2000, 3000, 4000], "{name}");
        let points: Vec<usize> = trained.records.iter().map(|r| r.data_points).collect();
        assert_eq!(points, sizes);
        assert!(trained.records.iter().all(|r| r.new_points == 1000));
    }
}

#[test]
fn smile_and_searn_fit_each_policy_on_its_own_iteration() {
    for name in ["smile:0.3", "searn:0.3"] {
        let learner = Recording::default();
        let algo: Algorithm = name.parse().unwrap();
        let trained = train(&chain(), &ChainExpert, &learner, &algo, &config(3, 600)).unwrap();
        assert_eq!(*learner.sizes.lock().unwrap(), vec![12_000; 3], "{name}");
        // Roll-ins use the expert with its mixture weight (1 - alpha)^(n-1).
        for (iteration, share) in [(1, 1.0), (2, 0.7), (3, 0.49)] {
            let got = expert_share(&trained.dataset, iteration);
            assert!(
                (got - share).abs() < 0.02,
                "{name} iteration {iteration}: {got}"
            );
        }
        // The returned mixture leaves the expert out and its weights sum to 1.
        let weights: Vec<f64> = trained.policy.models().iter().map(|(w, _)| *w).collect();
        assert_eq!(weights.len(), 3);
        assert!((weights.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }
}

/// The mixture experiments' rule: drawn per episode, one actor plays a whole training episode
/// (the expert's share over episodes still the mixture's weight); fitted on the aggregate, each
/// new member sees every iteration's data so far. DAgger keeps its per-step mixing.
#[test]
fn a_mixture_drawn_per_episode_keeps_one_actor_and_one_fitted_on_the_aggregate_sees_it_all() {
    let mut rule = config(3, 600);
    rule.mixture = imitation::MixtureRule {
        draw: imitation::MixtureDraw::Episode,
        fit_on_aggregate: true,
    };
    let learner = Recording::default();
    let algo: Algorithm = "smile:0.3".parse().unwrap();
    let trained = train(&chain(), &ChainExpert, &learner, &algo, &rule).unwrap();
    assert_eq!(*learner.sizes.lock().unwrap(), vec![12_000, 24_000, 36_000]);
    let data = &trained.dataset;
    for iteration in [2, 3] {
        let mut episodes = std::collections::BTreeMap::<u64, Vec<Actor>>::new();
        for p in (0..data.len()).map(|i| data.provenance(i)) {
            if p.iteration == iteration {
                episodes.entry(p.episode).or_default().push(p.actor);
            }
        }
        for actors in episodes.values() {
            assert!(actors.iter().all(|a| *a == actors[0]), "{actors:?}");
        }
        let expert = episodes.values().filter(|a| a[0] == Actor::Expert).count();
        let share = expert as f64 / episodes.len() as f64;
        let weight = [0.7, 0.49][iteration as usize - 2];
        assert!(
            (share - weight).abs() < 0.06,
            "iteration {iteration}: {share}"
        );
    }
    // DAgger ignores the rule: its mixing stays per step.
    let dagger: Algorithm = "dagger:0.5".parse().unwrap();
    let trained = train(&chain(), &ChainExpert, &MajorityLearner, &dagger, &rule).unwrap();
    let episode0: Vec<Actor> = (0..trained.dataset.len())
        .map(|i| trained.dataset.provenance(i))
        .filter(|p| p.iteration == 2 && p.episode == 0)
        .map(|p| p.actor)
        .collect();
    assert!(episode0.contains(&Actor::Expert) && episode0.contains(&Actor::Learner));
}

#[test]
fn mixture_weights_follow_the_update_rules() {
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    // SMILe: pihat_k gets alpha (1-alpha)^(k-1), the expert (1-alpha)^n.
    let (expert, learned) = mixture_weights(&Algorithm::Smile { alpha: 0.1 }, 3).unwrap();
    assert!(close(expert, 0.9f64.powi(3)));
    for (k, w) in learned.iter().enumerate() {
        assert!(close(*w, 0.1 * 0.9f64.powi(k as i32)));
    }
    // SEARN: pihat_k gets alpha (1-alpha)^(n-k), the expert (1-alpha)^n.
    let (expert, learned) = mixture_weights(&Algorithm::Searn { alpha: 0.4 }, 3).unwrap();
    assert!(close(expert, 0.6f64.powi(3)));
    assert!(
        close(learned[0], 0.4 * 0.36) && close(learned[1], 0.4 * 0.6) && close(learned[2], 0.4)
    );
    // Alpha 1: only the newest policy.
    let (expert, learned) = mixture_weights(&Algorithm::Searn { alpha: 1.0 }, 2).unwrap();
    assert_eq!((expert, learned), (0.0, vec![0.0, 1.0]));
    // No mixture, no weights (and no panic).
    for other in ["sup", "dagger", "dagger:0.5", "forward"] {
        assert_eq!(mixture_weights(&other.parse().unwrap(), 3), None);
    }
}

#[test]
fn forward_training_fits_one_policy_per_step_on_states_of_the_earlier_ones() {
    let env = Chain::new(5, 0.05).unwrap();
    let learner = Recording::default();
    let trained = train(
        &env,
        &ChainExpert,
        &learner,
        &Algorithm::Forward,
        &config(7, 300),
    )
    .unwrap();
    let data = &trained.dataset;
    for i in 0..data.len() {
        let p = data.provenance(i);
        assert_eq!(p.step, p.iteration - 1, "iteration t labels only step t-1");
        assert_eq!(
            p.actor,
            Actor::Expert,
            "the expert acts from the labelled step on"
        );
    }
    // Five steps, five policies; iterations 6 and 7 find no step left to train.
    assert_eq!(*learner.sizes.lock().unwrap(), vec![300; 5]);
    assert_eq!(trained.policy.models().len(), 5);
    assert_eq!(trained.records[6].new_points, 0);
}

#[test]
fn dagger_returns_the_best_policy_on_validation() {
    let algo: Algorithm = "dagger".parse().unwrap();
    let trained = train(
        &chain(),
        &ChainExpert,
        &MajorityLearner,
        &algo,
        &config(5, 100),
    )
    .unwrap();
    let scores: Vec<f64> = trained
        .records
        .iter()
        .map(|r| r.validation.unwrap().mean)
        .collect();
    let best = best_index(&scores, false).unwrap();
    assert_eq!(trained.selected_iteration, best as u32 + 1);
    assert!(scores.iter().all(|&s| s >= scores[best]));
    // Other algorithms return their last policy and never run validation episodes.
    let sup = train(
        &chain(),
        &ChainExpert,
        &MajorityLearner,
        &Algorithm::Supervised,
        &config(3, 100),
    )
    .unwrap();
    assert_eq!(sup.selected_iteration, 3);
    assert!(sup.records.iter().all(|r| r.validation.is_none()));
}

#[test]
fn best_index_prefers_the_first_of_equals_and_skips_nan() {
    assert_eq!(best_index(&[3.0, 1.0, 1.0, 2.0], false), Some(1));
    assert_eq!(best_index(&[3.0, 5.0, 5.0], true), Some(1));
    assert_eq!(best_index(&[f64::NAN, 2.0], true), Some(1));
    assert_eq!(best_index(&[], true), None);
}

#[test]
fn out_of_range_settings_are_errors_not_panics() {
    let bad = |c: TrainConfig| {
        train(
            &chain(),
            &ChainExpert,
            &MajorityLearner,
            &Algorithm::Supervised,
            &c,
        )
        .err()
    };
    assert!(matches!(
        bad(config(0, 10)),
        Some(TrainError::Config(ConfigError::NoIterations))
    ));
    let mut c = config(1, 0);
    assert!(matches!(
        bad(c.clone()),
        Some(TrainError::Config(ConfigError::EmptyBudget("budget")))
    ));
    c.budget = Budget::Episodes(1);
    c.test = Budget::Points(5);
    assert!(matches!(
        bad(c),
        Some(TrainError::Config(ConfigError::PointsForEvaluation("test")))
    ));
    let wild = Algorithm::Dagger(BetaSchedule::Custom {
        name: "wild".into(),
        beta: Arc::new(f64::from),
    });
    let err = train(
        &chain(),
        &ChainExpert,
        &MajorityLearner,
        &wild,
        &config(3, 10),
    )
    .err()
    .unwrap();
    assert!(
        err.to_string()
            .contains("beta = 2 at iteration 2 is outside [0, 1]"),
        "{err}"
    );
}

#[test]
fn point_budgets_collect_exactly_that_many_states() {
    let mut c = config(2, 1);
    c.budget = Budget::Points(1234);
    let trained = train(
        &chain(),
        &ChainExpert,
        &MajorityLearner,
        &"dagger".parse().unwrap(),
        &c,
    )
    .unwrap();
    assert_eq!(trained.records[0].new_points, 1234);
    assert_eq!(trained.records[1].data_points, 2468);
}

fn records_on(threads: usize, algo: &str) -> Vec<imitation::IterationRecord> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let algo: Algorithm = algo.parse().unwrap();
    pool.install(|| {
        train(
            &chain(),
            &ChainExpert,
            &MajorityLearner,
            &algo,
            &config(3, 300),
        )
        .unwrap()
        .records
    })
}

#[test]
fn same_seed_same_results_whatever_the_thread_count() {
    for algo in [
        "sup",
        "dagger:0.5",
        "smile:0.1",
        "searn:0.4",
        "forward",
        "hg-dagger:0",
        "ensemble-dagger:0.5",
    ] {
        let one = records_on(1, algo);
        assert_eq!(one, records_on(2, algo), "{algo}: 1 vs 2 threads");
        assert_eq!(one, records_on(3, algo), "{algo}: 1 vs 3 threads");
        assert_eq!(one, records_on(1, algo), "{algo}: twice");
    }
}

/// The theory check on a short run: supervised learning compounds its errors quadratically in
/// the horizon and matches Kääriäinen's closed form; DAgger's grow linearly, as 2 epsilon T.
#[test]
fn theory_slopes_and_closed_forms() {
    let cfg = TheoryConfig {
        epsilon: 0.004,
        iterations: 6,
        episodes: 1_500,
        validation_episodes: 3_000,
        test_episodes: 30_000,
        seed: 3,
    };
    let horizons = [10u32, 20, 40];
    let (mut sup, mut dagger) = (Vec::new(), Vec::new());
    for &t in &horizons {
        let s = theory::measure(&Algorithm::Supervised, t, &cfg).unwrap();
        let d = theory::measure(&"dagger".parse().unwrap(), t, &cfg).unwrap();
        let (want_s, want_d) = (
            theory::copy_mistakes(t, cfg.epsilon),
            theory::reading_mistakes(t, cfg.epsilon),
        );
        // Within the 95% interval, widened a little for the handful of checks made here.
        let slack = |sum: &imitation::Summary| 1.5 * (sum.ci_high - sum.mean);
        assert!(
            (s.mean - want_s).abs() < slack(&s),
            "sup T={t}: {} vs closed form {want_s}",
            s.mean
        );
        assert!(
            (d.mean - want_d).abs() < slack(&d),
            "dagger T={t}: {} vs {want_d}",
            d.mean
        );
        sup.push(s.mean);
        dagger.push(d.mean);
    }
    let xs: Vec<f64> = horizons.iter().map(|&t| f64::from(t)).collect();
    let (slope_sup, slope_dagger) = (
        theory::log_log_slope(&xs, &sup),
        theory::log_log_slope(&xs, &dagger),
    );
    assert!(
        (1.75..2.1).contains(&slope_sup),
        "supervised slope {slope_sup}"
    );
    assert!(
        (0.85..1.15).contains(&slope_dagger),
        "dagger slope {slope_dagger}"
    );
}

/// Rows of `data` from `iteration`.
fn rows_of(data: &Dataset, iteration: u32) -> Vec<usize> {
    (0..data.len())
        .filter(|&i| data.provenance(i).iteration == iteration)
        .collect()
}

#[test]
fn hg_dagger_labels_only_the_states_where_the_expert_took_over() {
    // On Parity the learner sees only the step, so it is off the expert at about half the
    // states: there the expert takes over, acts and labels; elsewhere nothing is labelled.
    let expert = ParityExpert::default();
    let mut asked_after = Vec::new();
    let trained = train_with(
        &Parity,
        &expert,
        &MajorityLearner,
        &"hg-dagger".parse().unwrap(),
        &config(3, 40),
        &mut |_, _| asked_after.push(expert.asked.load(Ordering::Relaxed)),
    )
    .unwrap();
    let data = &trained.dataset;
    let visited = 40 * PARITY_STEPS as usize;
    assert_eq!(
        rows_of(data, 1).len(),
        visited,
        "the first roll-in is the expert's, whole"
    );
    for iteration in [2, 3] {
        let rows = rows_of(data, iteration);
        assert!(
            rows.len() > visited / 4 && rows.len() < visited * 3 / 4,
            "iteration {iteration}: {} takeovers of {visited} states",
            rows.len()
        );
        for &i in &rows {
            let p = data.provenance(i);
            assert_eq!(
                p.actor,
                Actor::Expert,
                "row {i}: a takeover is the expert's"
            );
            let expected = Action::Class(((p.episode + u64::from(p.step)) % 2) as u32);
            assert_eq!(data.label(i), expected);
        }
    }
    // The expert watched every decision, labelled or not (plus the validation and test
    // episodes, where it is never asked).
    assert_eq!(asked_after[1] - asked_after[0], visited);
    let labels: Vec<usize> = trained.records.iter().map(|r| r.expert_labels).collect();
    let points: Vec<usize> = trained.records.iter().map(|r| r.data_points).collect();
    assert_eq!(labels, points);
    assert!(
        labels[2] < 3 * visited,
        "DAgger labels {}: {labels:?}",
        3 * visited
    );
}

#[test]
fn a_margin_wider_than_any_gap_never_takes_over_and_zero_takes_over_at_every_difference() {
    let run = |algo: &str| {
        train(
            &Parity,
            &ParityExpert::default(),
            &MajorityLearner,
            &algo.parse().unwrap(),
            &config(3, 40),
        )
        .unwrap()
    };
    let never = run("hg-dagger:1");
    let new: Vec<usize> = never.records.iter().map(|r| r.new_points).collect();
    assert_eq!(new, [400, 0, 0], "a class gap is at most 1");
    let always = run("hg-dagger:0");
    assert!(always.records[1].new_points > 0);
    assert_eq!(
        always.records[1].new_points,
        run("hg-dagger:0.99").records[1].new_points,
        "on classes any margin below 1 is the same gate"
    );
}

#[test]
fn ensemble_dagger_labels_at_most_its_share_of_each_roll_out() {
    let expert = ParityExpert::default();
    let mut c = config(3, 0);
    c.budget = Budget::Points(400);
    let trained = train(
        &Parity,
        &expert,
        &MajorityLearner,
        &"ensemble-dagger:0.2".parse().unwrap(),
        &c,
    )
    .unwrap();
    let new: Vec<usize> = trained.records.iter().map(|r| r.new_points).collect();
    assert_eq!(new[0], 400, "the first roll-in labels all it visits");
    for (k, &n) in new.iter().enumerate().skip(1) {
        // 40 roll-outs of 10 states, at most ceil(0.2 * 10) = 2 labels each.
        assert!(n <= 80, "iteration {}: {n} labels", k + 1);
        assert!(n > 0, "the members disagree on a parity they cannot see");
    }
    for i in rows_of(&trained.dataset, 2) {
        let p = trained.dataset.provenance(i);
        assert_eq!(
            p.actor,
            Actor::Learner,
            "the learner drives; the gate only asks"
        );
        let expected = Action::Class(((p.episode + u64::from(p.step)) % 2) as u32);
        assert_eq!(trained.dataset.label(i), expected, "row {i}");
    }
    assert_eq!(trained.records[2].expert_labels, new.iter().sum::<usize>());
}

#[test]
fn under_a_gate_a_point_budget_counts_the_states_visited() {
    // One thread plays one roll-out at a time, so none is played past the budget: the expert,
    // watching every decision, is asked exactly once per state counted.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let expert = ParityExpert::default();
    let mut c = config(2, 0);
    c.budget = Budget::Points(123);
    c.validation = Budget::Episodes(0);
    let mut asked_after = Vec::new();
    let trained = pool.install(|| {
        train_with(
            &Parity,
            &expert,
            &MajorityLearner,
            &"hg-dagger".parse().unwrap(),
            &c,
            &mut |_, _| asked_after.push(expert.asked.load(Ordering::Relaxed)),
        )
        .unwrap()
    });
    assert_eq!(trained.records[0].new_points, 123);
    assert_eq!(asked_after[1] - asked_after[0], 123);
    assert!(trained.records[1].new_points < 123);
}

/// The parity expert whose aim is always class 0: its hand gives the parity, but it judges
/// the learner against class 0 ([`Expert::intends`]).
struct AimsAtZero;

impl Expert<Parity> for AimsAtZero {
    fn act(&self, _: &Parity, state: &ParityState, _: &mut Rng) -> Action {
        Action::Class(((state.index + u64::from(state.step)) % 2) as u32)
    }

    fn intends(&self, _: &Parity, _: &ParityState, _: &imitation::Query) -> Option<Action> {
        Some(Action::Class(0))
    }
}

#[test]
fn a_takeover_is_judged_on_the_experts_aim_and_labelled_with_its_action() {
    let trained = train(
        &Parity,
        &AimsAtZero,
        &MajorityLearner,
        &"hg-dagger".parse().unwrap(),
        &config(2, 41),
    )
    .unwrap();
    let data = &trained.dataset;
    // The learner sees only the step, and the parity of 41 episodes has a majority at every
    // step (class 1 at the odd ones): exactly there, in all 41 episodes, the expert takes over.
    let mut per_step = [0usize; PARITY_STEPS as usize];
    for i in rows_of(data, 2) {
        per_step[data.provenance(i).step as usize] += 1;
    }
    assert_eq!(per_step, [0, 41, 0, 41, 0, 41, 0, 41, 0, 41]);
    // The labels are what its hand does, not its aim.
    let ones = rows_of(data, 2)
        .into_iter()
        .filter(|&i| data.label(i) == Action::Class(1))
        .count();
    assert!(ones > 0);
}
