//! The paper's algorithms, by name (`sup`, `dagger`, `dagger:0.5`, `smile:0.1`, `searn:0.4`,
//! `forward`), and the gated DAgger variants that ask for fewer labels (`hg-dagger`,
//! `ensemble-dagger`), checked when parsed, and what each does in an iteration: one module each
//! (`supervised.rs`, `dagger.rs`, `mixture.rs` for SMILe and SEARN, `forward.rs`, `gated.rs`)
//! behind one internal trait, `Procedure`, over which [`crate::train_with`] is a plain loop.

mod dagger;
mod forward;
mod gated;
mod mixture;
mod supervised;

pub use mixture::{mixture_weights, MixtureRule};

use std::fmt;
use std::str::FromStr;
use std::sync::Arc;

use crate::dataset::Dataset;
use crate::env::{LearnError, Learner};
use crate::gate::Gate;
use crate::policy::LearnedPolicy;
use crate::rollout::{Labels, MixtureDraw};

/// What one algorithm does in an iteration. The training loop is the same for all: roll in
/// with [`roll_in`](Procedure::roll_in)'s expert share, label, add the batch to the aggregate,
/// [`fit`](Procedure::fit), evaluate, and at the end return the last policy or, where
/// [`picks_on_validation`](Procedure::picks_on_validation), the best on validation.
pub(crate) trait Procedure<L: Learner> {
    /// The probability that the expert acts in iteration `iteration`'s roll-in (from 1;
    /// `learned`: whether a learned policy exists yet), and which visited states are labelled.
    fn roll_in(&self, iteration: u32, learned: bool) -> Result<(f64, Labels), StepError>;
    /// The iteration's policy, from its new `batch` and the `aggregate` of every batch so far
    /// (the batch included), fitted with `seed`.
    fn fit(
        &mut self,
        learner: &L,
        batch: &Dataset,
        aggregate: &Dataset,
        seed: u64,
    ) -> Result<LearnedPolicy<L::Model>, StepError>;
    /// Whether the returned policy is the best on validation (DAgger's rule), not the last.
    fn picks_on_validation(&self) -> bool {
        false
    }
    /// When the roll-outs' mixture of expert and learner draws who acts (per decision, but for
    /// SMILe and SEARN under another [`MixtureRule`]).
    fn draw(&self) -> MixtureDraw {
        MixtureDraw::Decision
    }
    /// Which of the learner's states the expert labels in the next roll-in (`None`: as
    /// [`roll_in`](Procedure::roll_in)'s labels say): the gated variants' rule.
    fn gate(&self) -> Option<Gate<'_, L::Model>> {
        None
    }
}

/// Why an iteration stopped; the loop adds the algorithm and the iteration.
pub(crate) enum StepError {
    /// Nothing was collected to fit on.
    NoData,
    /// The learner failed.
    Learner(LearnError),
    /// A beta schedule left [0, 1], with this value.
    BetaOutOfRange(f64),
}

impl From<LearnError> for StepError {
    fn from(e: LearnError) -> Self {
        StepError::Learner(e)
    }
}

/// The procedure of `algorithm`, SMILe's and SEARN's under `mixture`.
pub(crate) fn procedure<'a, L: Learner + 'a>(
    algorithm: &Algorithm,
    mixture: MixtureRule,
    update: Update,
) -> Box<dyn Procedure<L> + 'a> {
    match algorithm {
        Algorithm::Supervised => Box::new(supervised::Supervised::<L>::new(update)),
        Algorithm::Dagger(schedule) => Box::new(dagger::Dagger::<L>::new(schedule.clone(), update)),
        Algorithm::Smile { alpha } => Box::new(mixture::Mixture::<L>::new(
            mixture::Rule::Smile,
            *alpha,
            mixture,
        )),
        Algorithm::Searn { alpha } => Box::new(mixture::Mixture::<L>::new(
            mixture::Rule::Searn,
            *alpha,
            mixture,
        )),
        Algorithm::Forward => Box::new(forward::Forward::<L>::default()),
        Algorithm::HgDagger { margin } => Box::new(gated::HgDagger::<L>::new(*margin, update)),
        Algorithm::EnsembleDagger { share } => Box::new(gated::EnsembleDagger::<L>::new(
            *share,
            ENSEMBLE_MEMBERS,
            update,
        )),
    }
}

/// EnsembleDAgger's label share when its name gives none (`ensemble-dagger`): at most this share
/// of each roll-out's states is labelled after the first iteration (0.4: on Mario the share at
/// which it reached DAgger's interval, docs/algorithms.md).
pub const ENSEMBLE_SHARE: f64 = 0.4;
/// The fits in EnsembleDAgger's ensemble, each on its own bootstrap resample of the aggregate.
pub const ENSEMBLE_MEMBERS: usize = 5;

/// How supervised learning and DAgger bring their policy up to date with an iteration's data
/// (named `refit` and `online` on a command line and in a configuration file).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "settings", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Update {
    /// Fit on the whole aggregate (warm-started where the learner can).
    #[default]
    Refit,
    /// Update the last model with the new iteration's data alone (`Learner::update`): the
    /// no-regret online learner of the paper's reduction, each iteration costing what is new.
    Online,
}

/// How much DAgger trusts the expert at iteration `i` (counted from 1).
#[derive(Clone)]
pub enum BetaSchedule {
    /// `beta_i = I(i = 1)`: the expert only in the first iteration.
    FirstOnly,
    /// `beta_i = p^(i-1)`, `p` in [0, 1].
    Decay(f64),
    /// Any schedule; values outside [0, 1] are an error when training.
    Custom {
        /// Its name, as written in results files (`dagger:0.5`).
        name: String,
        /// beta as a function of the iteration, counted from 1.
        beta: Arc<dyn Fn(u32) -> f64 + Send + Sync>,
    },
}

impl BetaSchedule {
    /// beta at `iteration` (from 1): the probability that the expert acts.
    pub fn beta(&self, iteration: u32) -> f64 {
        match self {
            BetaSchedule::FirstOnly => f64::from(u8::from(iteration == 1)),
            BetaSchedule::Decay(p) => p.powi(iteration as i32 - 1),
            BetaSchedule::Custom { beta, .. } => beta(iteration),
        }
    }
}

impl fmt::Debug for BetaSchedule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BetaSchedule::FirstOnly => write!(f, "FirstOnly"),
            BetaSchedule::Decay(p) => write!(f, "Decay({p})"),
            BetaSchedule::Custom { name, .. } => write!(f, "Custom({name})"),
        }
    }
}

/// A training algorithm of the paper.
#[derive(Clone, Debug)]
pub enum Algorithm {
    /// Behaviour cloning: train on the expert's own trajectories, more of them every iteration.
    Supervised,
    /// Dataset aggregation: roll in with `beta_i expert + (1 - beta_i) learner` (chosen at every
    /// step), label every visited state with the expert, retrain on everything, return the best
    /// policy on validation.
    Dagger(BetaSchedule),
    /// Stochastic mixing: `pi_n = pi_{n-1} + alpha (1-alpha)^(n-1) (pihat_n - pi_0)`, each new
    /// policy trained on the last iteration's data; returns the mixture without the expert.
    Smile {
        /// The weight of each new policy in the mixture, in (0, 1].
        alpha: f64,
    },
    /// SEARN with the expert as cost-to-go: `pi_n = (1-alpha) pi_{n-1} + alpha pihat_n`.
    Searn {
        /// The weight of each new policy in the mixture, in (0, 1].
        alpha: f64,
    },
    /// One policy per time step, step `t`'s trained on states reached by the policies of steps
    /// before it (iteration `t` trains step `t - 1`, counted from 0).
    Forward,
    /// HG-DAgger: after the first iteration the learner drives and the expert takes over, and
    /// labels, only where the learner's action is off by more than `margin`.
    HgDagger {
        /// The gap the expert lets pass ([`crate::gate::action_gap`]), at least 0; `None`: the
        /// action space's default ([`crate::gate::default_margin`]).
        margin: Option<f64>,
    },
    /// EnsembleDAgger's query rule: after the first iteration the learner drives, and the
    /// expert labels (after the roll-out) the states where [`ENSEMBLE_MEMBERS`] bootstrap fits
    /// disagree most, at most `share` of each roll-out.
    EnsembleDagger {
        /// The most of a roll-out's states that are labelled, in (0, 1].
        share: f64,
    },
}

/// Why an algorithm name was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AlgorithmError {
    #[error(
        "unknown algorithm `{0}` (expected sup, dagger, dagger:P, smile:A, searn:A, forward, \
         hg-dagger, hg-dagger:M, ensemble-dagger or ensemble-dagger:S)"
    )]
    /// A name that is none of the algorithms.
    Unknown(String),
    #[error("`{name}`: {what} must be a number in {range}, got `{value}`")]
    /// A parameter outside its range.
    OutOfRange {
        /// The algorithm's name.
        name: String,
        /// Which parameter (`alpha`, `beta decay`).
        what: &'static str,
        /// The range it must be in.
        range: &'static str,
        /// The value given.
        value: String,
    },
    #[error("`{0}` takes a parameter, as in `{0}:0.1`")]
    /// An algorithm that needs a parameter was given none (`smile`).
    MissingParameter(String),
    #[error("`{0}` takes no parameter")]
    /// An algorithm that takes no parameter was given one (`sup:0.5`).
    UnexpectedParameter(String),
}

fn parse_in(
    name: &str,
    value: &str,
    what: &'static str,
    range: &'static str,
    ok: impl Fn(f64) -> bool,
) -> Result<f64, AlgorithmError> {
    match value.parse::<f64>() {
        Ok(v) if v.is_finite() && ok(v) => Ok(v),
        _ => Err(AlgorithmError::OutOfRange {
            name: name.to_string(),
            what,
            range,
            value: value.to_string(),
        }),
    }
}

impl FromStr for Algorithm {
    type Err = AlgorithmError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let text = text.trim();
        let (head, param) = match text.split_once(':') {
            Some((h, p)) => (h, Some(p)),
            None => (text, None),
        };
        let alpha = |p: Option<&str>| match p {
            None => Err(AlgorithmError::MissingParameter(head.to_string())),
            Some(p) => parse_in(text, p, "alpha", "(0, 1]", |a| a > 0.0 && a <= 1.0),
        };
        let none = |p: Option<&str>, a: Algorithm| match p {
            None => Ok(a),
            Some(_) => Err(AlgorithmError::UnexpectedParameter(head.to_string())),
        };
        match head {
            "sup" => none(param, Algorithm::Supervised),
            "forward" => none(param, Algorithm::Forward),
            "dagger" => match param {
                None => Ok(Algorithm::Dagger(BetaSchedule::FirstOnly)),
                Some(p) => parse_in(text, p, "beta decay", "[0, 1]", |b| {
                    (0.0..=1.0).contains(&b)
                })
                .map(|p| Algorithm::Dagger(BetaSchedule::Decay(p))),
            },
            "hg-dagger" => match param {
                None => Ok(Algorithm::HgDagger { margin: None }),
                Some(p) => parse_in(text, p, "margin", "[0, 2]", |m| (0.0..=2.0).contains(&m)).map(
                    |margin| Algorithm::HgDagger {
                        margin: Some(margin),
                    },
                ),
            },
            "ensemble-dagger" => match param {
                None => Ok(Algorithm::EnsembleDagger {
                    share: ENSEMBLE_SHARE,
                }),
                Some(p) => parse_in(text, p, "label share", "(0, 1]", |a| a > 0.0 && a <= 1.0)
                    .map(|share| Algorithm::EnsembleDagger { share }),
            },
            "smile" => alpha(param).map(|alpha| Algorithm::Smile { alpha }),
            "searn" => alpha(param).map(|alpha| Algorithm::Searn { alpha }),
            _ => Err(AlgorithmError::Unknown(text.to_string())),
        }
    }
}

impl fmt::Display for Algorithm {
    /// The name that parses back to this algorithm, as written in results files.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Algorithm::Supervised => write!(f, "sup"),
            Algorithm::Dagger(BetaSchedule::FirstOnly) => write!(f, "dagger"),
            Algorithm::Dagger(BetaSchedule::Decay(p)) => write!(f, "dagger:{p}"),
            Algorithm::Dagger(BetaSchedule::Custom { name, .. }) => write!(f, "dagger:{name}"),
            Algorithm::Smile { alpha } => write!(f, "smile:{alpha}"),
            Algorithm::Searn { alpha } => write!(f, "searn:{alpha}"),
            Algorithm::Forward => write!(f, "forward"),
            Algorithm::HgDagger { margin: None } => write!(f, "hg-dagger"),
            Algorithm::HgDagger {
                margin: Some(margin),
            } => write!(f, "hg-dagger:{margin}"),
            Algorithm::EnsembleDagger { share } if *share == ENSEMBLE_SHARE => {
                write!(f, "ensemble-dagger")
            }
            Algorithm::EnsembleDagger { share } => write!(f, "ensemble-dagger:{share}"),
        }
    }
}

/// Parses a comma-separated list of algorithm names.
pub fn parse_list(list: &str) -> Result<Vec<Algorithm>, AlgorithmError> {
    list.split(',')
        .filter(|s| !s.trim().is_empty())
        .map(str::parse)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for name in [
            "sup",
            "dagger",
            "dagger:0.5",
            "dagger:0.9",
            "smile:0.1",
            "searn:0.4",
            "searn:1",
            "forward",
            "hg-dagger",
            "hg-dagger:0.5",
            "ensemble-dagger",
            "ensemble-dagger:0.1",
        ] {
            let algo: Algorithm = name.parse().unwrap();
            assert_eq!(algo.to_string(), name);
        }
    }

    #[test]
    fn schedules() {
        let first = BetaSchedule::FirstOnly;
        assert_eq!(
            (first.beta(1), first.beta(2), first.beta(9)),
            (1.0, 0.0, 0.0)
        );
        let decay = BetaSchedule::Decay(0.5);
        assert_eq!(
            (decay.beta(1), decay.beta(2), decay.beta(4)),
            (1.0, 0.5, 0.125)
        );
    }

    #[test]
    fn bad_names_and_parameters_are_refused() {
        let err = |s: &str| s.parse::<Algorithm>().unwrap_err().to_string();
        assert!(err("dagger:1.5").contains("beta decay must be a number in [0, 1]"));
        assert!(err("dagger:-0.1").contains("[0, 1]"));
        assert!(err("smile:0").contains("alpha must be a number in (0, 1]"));
        assert!(err("searn:1.01").contains("(0, 1]"));
        assert!(err("searn:nan").contains("(0, 1]"));
        assert!(err("smile").contains("takes a parameter"));
        assert!(err("sup:3").contains("takes no parameter"));
        assert!(err("dogger").contains("unknown algorithm `dogger`"));
        assert!(err("hg-dagger:-1").contains("margin must be a number in [0, 2]"));
        assert!(err("ensemble-dagger:0").contains("label share must be a number in (0, 1]"));
        assert!(err("ensemble-dagger:x").contains("(0, 1]"));
        assert_eq!(
            "ensemble-dagger:0.4"
                .parse::<Algorithm>()
                .unwrap()
                .to_string(),
            "ensemble-dagger"
        );
        assert_eq!(parse_list("sup, dagger:0.5").unwrap().len(), 2);
    }
}
