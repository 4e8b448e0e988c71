//! The theory check: Kääriäinen's (2006) sequence-prediction chain, quoted in the paper, where a
//! policy fed its own outputs compounds its errors (`Theta(T^2 epsilon)`) unless it is trained
//! where it actually goes (DAgger, `O(T epsilon)`).
//!
//! The chain: a hidden bit `y_0` is given; each step the bit flips with probability `epsilon`
//! (`y_t = y_{t-1} xor s_t`) and the policy must output `y_t`. It sees two things: its own
//! previous output (`y_{t-1}` itself while it has made no mistake) and a noisy reading `x_t` of
//! `y_t`, wrong with probability `2 epsilon`. On the expert's trajectories the previous output is
//! always right, so copying it errs with probability `epsilon` and beats trusting `x_t`: that is
//! what supervised learning picks, and fed its own outputs it stays wrong after every flip, for
//! `T/2 - (1-(1-2 epsilon)^(T+1))/(4 epsilon) + 1/2` expected mistakes over `T` steps. In the
//! states its own policy reaches, DAgger sees the previous output go wrong, learns to trust
//! `x_t`, and makes `2 epsilon T`.

use std::collections::HashMap;

use rand::Rng as _;

use crate::dataset::Dataset;
use crate::env::{Env, EpisodeMetric, EpisodeSpec, Expert, LearnError, Learner, Policy, Progress};
use crate::seed::{self, Rng};
use crate::space::{Action, ActionSpace, FeatureRow, FeatureSpace, Features};

/// Kääriäinen's chain of length `horizon` with flip probability `epsilon`.
#[derive(Clone, Copy, Debug)]
pub struct Chain {
    /// T: steps an episode lasts.
    pub horizon: u32,
    /// The probability that the state flips at each step.
    pub epsilon: f64,
}

/// Everything that changes in a chain episode.
#[derive(Clone, Debug)]
pub struct ChainState {
    step: u32,
    truth: u8,
    reading: u8,
    fed_back: u8,
    mistakes: u32,
    rng: Rng,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
/// Settings outside the chain's range.
pub enum ChainError {
    #[error("horizon must be at least 1")]
    /// The horizon is 0.
    Horizon,
    #[error("epsilon must be in (0, 0.25), got {0}")]
    /// epsilon is outside (0, 0.25).
    Epsilon(f64),
}

impl Chain {
    /// A chain of `horizon` steps flipping with probability `epsilon`, both checked.
    pub fn new(horizon: u32, epsilon: f64) -> Result<Chain, ChainError> {
        if horizon == 0 {
            return Err(ChainError::Horizon);
        }
        // The reading's error 2 epsilon must stay below 1/2 for the reading to carry information.
        if !(epsilon > 0.0 && epsilon < 0.25) {
            return Err(ChainError::Epsilon(epsilon));
        }
        Ok(Chain { horizon, epsilon })
    }

    /// Probability that the reading `x_t` is wrong.
    pub fn reading_error(&self) -> f64 {
        2.0 * self.epsilon
    }

    fn advance(&self, state: &mut ChainState) {
        if state.rng.random::<f64>() < self.epsilon {
            state.truth ^= 1;
        }
        let wrong = state.rng.random::<f64>() < self.reading_error();
        state.reading = state.truth ^ u8::from(wrong);
    }
}

impl Env for Chain {
    type State = ChainState;

    fn feature_space(&self) -> FeatureSpace {
        // [previous output is 0, previous output is 1, reading is 0, reading is 1]
        FeatureSpace::SparseBinary { dim: 4 }
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Classes(2)
    }

    fn metric_name(&self) -> &'static str {
        "mistakes"
    }

    fn higher_is_better(&self) -> bool {
        false
    }

    fn reset(&self, episode: &EpisodeSpec) -> ChainState {
        let mut rng = seed::rng(episode.seed, &[seed::salt::CHAIN_START]);
        let start = u8::from(rng.random::<bool>());
        let mut state = ChainState {
            step: 0,
            truth: start,
            reading: 0,
            fed_back: start,
            mistakes: 0,
            rng,
        };
        self.advance(&mut state);
        state
    }

    fn observe(&self, state: &ChainState, features: &mut Features) {
        if let Features::Sparse(set) = features {
            set.clear();
            set.extend([u32::from(state.fed_back), 2 + u32::from(state.reading)]);
        }
    }

    fn step(&self, state: &mut ChainState, action: Action) -> Progress {
        let output = match action {
            Action::Class(c @ (0 | 1)) => c as u8,
            _ => panic!("the chain takes class 0 or 1, not {action:?}"),
        };
        state.mistakes += u32::from(output != state.truth);
        state.fed_back = output;
        state.step += 1;
        if state.step >= self.horizon {
            return Progress::Done;
        }
        self.advance(state);
        Progress::Running
    }

    fn metric(&self, state: &ChainState) -> EpisodeMetric {
        EpisodeMetric {
            value: f64::from(state.mistakes),
            weight: 1.0,
        }
    }
}

/// The chain's expert: it knows the hidden bit.
pub struct ChainExpert;

impl Expert<Chain> for ChainExpert {
    fn act(&self, _: &Chain, state: &ChainState, _: &mut Rng) -> Action {
        Action::Class(u32::from(state.truth))
    }
}

/// Expected mistakes of the policy that copies its previous output, fed its own outputs:
/// `T/2 - (1-(1-2 epsilon)^(T+1))/(4 epsilon) + 1/2` (Kääriäinen 2006).
pub fn copy_mistakes(horizon: u32, epsilon: f64) -> f64 {
    let t = f64::from(horizon);
    t / 2.0 - (1.0 - (1.0 - 2.0 * epsilon).powf(t + 1.0)) / (4.0 * epsilon) + 0.5
}

/// Expected mistakes of the policy that trusts the reading: `2 epsilon T`.
pub fn reading_mistakes(horizon: u32, epsilon: f64) -> f64 {
    2.0 * epsilon * f64::from(horizon)
}

/// Least-squares slope of `ln y` against `ln x`.
pub fn log_log_slope(xs: &[f64], ys: &[f64]) -> f64 {
    let lx: Vec<f64> = xs.iter().map(|x| x.ln()).collect();
    let ly: Vec<f64> = ys.iter().map(|y| y.ln()).collect();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let cov: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let var: f64 = lx.iter().map(|x| (x - mx).powi(2)).sum();
    cov / var
}

/// A lookup table from a sparse feature row to its most frequent class: the Bayes-optimal
/// learner for a few discrete features, so the chain measures the algorithms and not the
/// learner. Unseen rows get class 0; ties go to the smaller class.
#[derive(Clone, Debug, Default)]
pub struct MajorityTable {
    classes: u32,
    table: HashMap<Vec<u32>, u32>,
}

impl Policy for MajorityTable {
    fn act(&self, features: FeatureRow<'_>) -> Action {
        let class = match features {
            FeatureRow::Sparse(set) => self.table.get(set).copied().unwrap_or(0),
            FeatureRow::Dense(_) => 0,
        };
        Action::Class(class.min(self.classes.saturating_sub(1)))
    }
}

/// Fits a [`MajorityTable`]; keeps its counts between fits on a growing dataset.
#[derive(Clone, Copy, Debug, Default)]
pub struct MajorityLearner;

/// Counts per feature row and class, and how many rows they cover.
#[derive(Default)]
pub struct MajorityCounts {
    counts: HashMap<Vec<u32>, Vec<u64>>,
    rows_seen: usize,
}

impl Learner for MajorityLearner {
    type Model = MajorityTable;
    type Warm = MajorityCounts;

    fn fit(
        &self,
        data: &Dataset,
        warm: &mut MajorityCounts,
        _seed: u64,
    ) -> Result<MajorityTable, LearnError> {
        let ActionSpace::Classes(classes) = data.action_space() else {
            return Err("a majority table needs class labels".into());
        };
        if data.is_empty() {
            return Err("cannot fit a majority table to an empty dataset".into());
        }
        if warm.rows_seen > data.len() {
            *warm = MajorityCounts::default();
        }
        for i in warm.rows_seen..data.len() {
            let FeatureRow::Sparse(set) = data.row(i) else {
                return Err("a majority table needs sparse features".into());
            };
            let class = data
                .label(i)
                .as_class()
                .ok_or("a majority table needs class labels")?;
            warm.counts
                .entry(set.to_vec())
                .or_insert_with(|| vec![0; classes as usize])[class as usize] += 1;
        }
        warm.rows_seen = data.len();
        let table = warm
            .counts
            .iter()
            .map(|(row, counts)| {
                let best = (0..counts.len())
                    .max_by_key(|&c| (counts[c], std::cmp::Reverse(c)))
                    .unwrap_or(0);
                (row.clone(), best as u32)
            })
            .collect();
        Ok(MajorityTable { classes, table })
    }
}

/// How the theory check trains and measures.
#[derive(Clone, Copy, Debug)]
pub struct TheoryConfig {
    /// The chain's flip probability.
    pub epsilon: f64,
    /// Training iterations.
    pub iterations: u32,
    /// Episodes of data per iteration.
    pub episodes: usize,
    /// Episodes that pick DAgger's returned policy.
    pub validation_episodes: usize,
    /// Episodes that measure each policy.
    pub test_episodes: usize,
    /// The run's seed.
    pub seed: u64,
}

impl Default for TheoryConfig {
    fn default() -> Self {
        TheoryConfig {
            epsilon: 0.002,
            iterations: 10,
            episodes: 2_000,
            validation_episodes: 5_000,
            test_episodes: 40_000,
            seed: 1,
        }
    }
}

/// Why the theory check could not run.
#[derive(Debug, thiserror::Error)]
pub enum TheoryError {
    #[error(transparent)]
    /// The chain's settings are out of range.
    Chain(#[from] ChainError),
    #[error(transparent)]
    /// Training failed.
    Train(#[from] crate::TrainError),
}

/// Trains `algorithm` on the chain of length `horizon` and returns the mistakes of the policy it
/// returns, on the test episodes.
pub fn measure(
    algorithm: &crate::Algorithm,
    horizon: u32,
    config: &TheoryConfig,
) -> Result<crate::Summary, TheoryError> {
    let chain = Chain::new(horizon, config.epsilon)?;
    let train_config = crate::TrainConfig {
        iterations: config.iterations,
        budget: crate::Budget::Episodes(config.episodes),
        validation: crate::Budget::Episodes(config.validation_episodes),
        test: crate::Budget::Episodes(1),
        diagnostics: crate::Budget::Episodes(0),
        seed: config.seed,
        eval_seed: None,
        mixture: Default::default(),
        update: crate::Update::Refit,
    };
    let trained = crate::train(
        &chain,
        &ChainExpert,
        &MajorityLearner,
        algorithm,
        &train_config,
    )?;
    let metrics = crate::evaluate(
        &chain,
        &ChainExpert,
        &trained.policy,
        crate::Split::Test,
        crate::Budget::Episodes(config.test_episodes),
        config.seed,
    );
    Ok(crate::summarise(&metrics))
}
