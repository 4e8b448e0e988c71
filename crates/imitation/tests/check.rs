//! `check_env` passes the chain and catches each kind of broken environment or expert, and the
//! roll-outs refuse an action of the wrong kind instead of playing it as 0.

use imitation::theory::{Chain, ChainExpert, MajorityLearner};
use imitation::{
    check_env, Action, ActionSpace, Algorithm, Budget, CheckSize, Env, EpisodeMetric, EpisodeSpec,
    Expert, FeatureSpace, Features, Progress, TrainConfig,
};

/// Which way [`Faulty`] is broken.
#[derive(Clone, Copy, PartialEq)]
enum Fault {
    None,
    UnsortedFeatures,
    FeatureOutOfRange,
    ShortDenseRow,
    WrongKindAction,
    ButtonOutOfRange,
    ResetNotDeterministic,
    NeverEnds,
    NanMetric,
}

/// A ten-step task with two buttons whose features show the step.
struct Faulty {
    fault: Fault,
    resets: std::sync::atomic::AtomicU64,
}

impl Faulty {
    fn new(fault: Fault) -> Faulty {
        Faulty {
            fault,
            resets: Default::default(),
        }
    }
}

#[derive(Clone)]
struct FaultyState {
    step: u32,
    start: u32,
}

impl Env for Faulty {
    type State = FaultyState;

    fn feature_space(&self) -> FeatureSpace {
        match self.fault {
            Fault::ShortDenseRow => FeatureSpace::Dense { dim: 3 },
            _ => FeatureSpace::SparseBinary { dim: 20 },
        }
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Buttons(2)
    }

    fn metric_name(&self) -> &'static str {
        "steps"
    }

    fn higher_is_better(&self) -> bool {
        true
    }

    fn reset(&self, _: &EpisodeSpec) -> FaultyState {
        let n = self
            .resets
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let start = if self.fault == Fault::ResetNotDeterministic {
            (n % 2) as u32
        } else {
            0
        };
        FaultyState { step: 0, start }
    }

    fn observe(&self, state: &FaultyState, features: &mut Features) {
        match features {
            Features::Sparse(set) => {
                set.clear();
                match self.fault {
                    Fault::UnsortedFeatures => set.extend([state.step + 1, 0]),
                    Fault::FeatureOutOfRange => set.push(20),
                    _ => set.push((state.start + state.step) % 20),
                }
            }
            Features::Dense(values) => {
                values.clear();
                values.extend([1.0, 2.0]);
            }
        }
    }

    fn step(&self, state: &mut FaultyState, action: Action) -> Progress {
        assert!(matches!(action, Action::Buttons(_)), "{action:?}");
        state.step += 1;
        if state.step >= 10 && self.fault != Fault::NeverEnds {
            Progress::Done
        } else {
            Progress::Running
        }
    }

    fn metric(&self, state: &FaultyState) -> EpisodeMetric {
        EpisodeMetric {
            value: if self.fault == Fault::NanMetric {
                f64::NAN
            } else {
                f64::from(state.step)
            },
            weight: 1.0,
        }
    }
}

struct FaultyExpert;

impl Expert<Faulty> for FaultyExpert {
    fn act(&self, env: &Faulty, state: &FaultyState, _: &mut imitation::seed::Rng) -> Action {
        match env.fault {
            Fault::WrongKindAction => Action::Class(1),
            Fault::ButtonOutOfRange => Action::Buttons(0b100),
            _ => Action::Buttons(state.step % 4),
        }
    }
}

fn problem(fault: Fault) -> String {
    let size = CheckSize {
        episodes: 2,
        max_steps: 1_000,
    };
    match check_env(&Faulty::new(fault), &FaultyExpert, size) {
        Ok(()) => String::new(),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_sound_env_and_the_chain_pass() {
    assert_eq!(problem(Fault::None), "");
    let chain = Chain::new(20, 0.05).unwrap();
    check_env(&chain, &ChainExpert, CheckSize::default()).unwrap();
}

#[test]
fn each_fault_is_named_with_its_episode_and_step() {
    let cases = [
        (Fault::UnsortedFeatures, "strictly increasing"),
        (Fault::FeatureOutOfRange, "not below the dimension 20"),
        (Fault::ShortDenseRow, "has 2 numbers, the space says 3"),
        (Fault::WrongKindAction, "outside the action space"),
        (Fault::ButtonOutOfRange, "Buttons(4) is outside"),
        (
            Fault::ResetNotDeterministic,
            "two resets of the same episode",
        ),
        (Fault::NeverEnds, "not ended after 1000 steps"),
        (Fault::NanMetric, "the metric is NaN"),
    ];
    for (fault, expected) in cases {
        let message = problem(fault);
        assert!(message.contains(expected), "{message}");
        assert!(message.starts_with("Train episode 0, step "), "{message}");
    }
}

#[test]
fn training_refuses_an_expert_action_of_the_wrong_kind() {
    let env = Faulty::new(Fault::WrongKindAction);
    let config = TrainConfig {
        iterations: 1,
        budget: Budget::Episodes(1),
        validation: Budget::Episodes(0),
        test: Budget::Episodes(2),
        diagnostics: Budget::Episodes(0),
        seed: 1,
        eval_seed: None,
        mixture: Default::default(),
        update: imitation::Update::Refit,
    };
    let trained = std::panic::catch_unwind(|| {
        imitation::train(
            &env,
            &FaultyExpert,
            &MajorityLearner,
            &Algorithm::Supervised,
            &config,
        )
        .map(|_| ())
    });
    let panic = trained.expect_err("a wrong-kind action must stop the run");
    let message = panic.downcast_ref::<String>().cloned().unwrap_or_default();
    assert!(
        message.contains("the expert chose Class(1), outside the environment's action space"),
        "{message}"
    );
}
