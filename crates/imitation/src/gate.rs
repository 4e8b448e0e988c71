//! Gates: which of the states a learner visits the expert is asked to label, for the gated
//! DAgger variants that spend the expert's labels where they matter (HG-DAgger's takeovers,
//! EnsembleDAgger's disagreements). The roll-outs ([`crate::rollout`]) apply a gate; this module
//! says what "off" and "unsure" mean for each kind of action.

use crate::policy::LearnedPolicy;
use crate::space::{Action, ActionSpace};

/// How a gated roll-out picks the states the expert labels. With no learned policy yet (the
/// first iteration) there is no gate: the expert drives and labels every state, as in DAgger.
pub enum Gate<'a, M> {
    /// HG-DAgger: the expert watches every decision the learner takes and takes over, its own
    /// action played and its state labelled, wherever the learner's action is off the expert's
    /// by more than `margin` ([`action_gap`]); elsewhere the learner drives and nothing is
    /// labelled.
    Takeover {
        /// The largest gap between the learner's and the expert's action that the expert lets
        /// pass (`None`: [`default_margin`] of the action space).
        margin: Option<f64>,
    },
    /// EnsembleDAgger's query rule: the learner drives; at each decision `members` (fits on
    /// resamples of the data) vote, and where they disagree ([`ensemble_spread`] above zero)
    /// among the most of the episode so far, the expert is asked for the state's label after
    /// the roll-out. The threshold follows the label budget: a state is asked for while its
    /// spread ranks within the episode's top `share` of spreads so far and the episode has
    /// asked for fewer than `share` of its states (rounded up).
    Uncertain {
        /// The ensemble's fits.
        members: &'a [LearnedPolicy<M>],
        /// The most of an episode's states that are labelled, as a share of those visited.
        share: f64,
    },
}

// By hand: a derive would ask the model itself to be `Copy`, not just the slice.
impl<M> Clone for Gate<'_, M> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<M> Copy for Gate<'_, M> {}

/// HG-DAgger's margin where its name gives none: for buttons a quarter (the expert takes over
/// where more than a quarter of them differ: two of Mario's four; at none, where any one
/// differs, it took over so often that its labels were nearly all corrections and its
/// policies got stuck, docs/algorithms.md), for classes none (another class is the one
/// mistake there is), for a real action 0.3 (steering 0.3 of a full lock away, beyond a
/// person's own unsteadiness).
pub fn default_margin(space: ActionSpace) -> f64 {
    match space {
        ActionSpace::Buttons(_) => 0.25,
        ActionSpace::Classes(_) => 0.0,
        ActionSpace::Continuous | ActionSpace::Reals(_) => 0.3,
    }
}

/// How far apart two actions are, on a scale where 1 is "wholly different": the share of
/// buttons that differ, 1 for another class, the absolute difference of real actions (steering
/// runs over [-1, 1], so two full locks apart is 2), for several real numbers the mean of
/// their absolute differences. Actions of different kinds are 1 apart.
pub fn action_gap(a: Action, b: Action, space: ActionSpace) -> f64 {
    match (a, b) {
        (Action::Buttons(a), Action::Buttons(b)) => {
            let buttons = match space {
                ActionSpace::Buttons(n) => u32::from(n.max(1)),
                _ => 1,
            };
            f64::from((a ^ b).count_ones()) / f64::from(buttons)
        }
        (Action::Class(a), Action::Class(b)) => f64::from(u8::from(a != b)),
        (Action::Continuous(a), Action::Continuous(b)) => f64::from((a - b).abs()),
        (Action::Reals(a), Action::Reals(b)) if a.as_slice().len() == b.as_slice().len() => {
            let gaps = a.as_slice().iter().zip(b.as_slice());
            let sum: f64 = gaps.map(|(x, y)| f64::from((x - y).abs())).sum();
            sum / a.as_slice().len().max(1) as f64
        }
        _ => 1.0,
    }
}

/// How much an ensemble's actions at one state disagree, 0 when they all agree: for buttons the
/// mean over buttons of `4 p (1 - p)` (`p`: the share of members pressing it; 1 at an even
/// split), for classes the share of members outside the commonest class, for a real action the
/// members' standard deviation (for several real numbers, its mean over them).
pub fn ensemble_spread(actions: &[Action], space: ActionSpace) -> f64 {
    let k = actions.len();
    if k < 2 {
        return 0.0;
    }
    let n = k as f64;
    match space {
        ActionSpace::Buttons(buttons) => {
            let mut sum = 0.0;
            for b in 0..buttons {
                let pressed = actions
                    .iter()
                    .filter(|a| matches!(a, Action::Buttons(m) if m >> b & 1 == 1))
                    .count() as f64;
                let p = pressed / n;
                sum += 4.0 * p * (1.0 - p);
            }
            sum / f64::from(buttons.max(1))
        }
        ActionSpace::Classes(_) => {
            let most = actions
                .iter()
                .map(|a| actions.iter().filter(|b| *b == a).count())
                .max()
                .unwrap_or(0) as f64;
            1.0 - most / n
        }
        ActionSpace::Continuous => {
            let values: Vec<f64> = actions
                .iter()
                .map(|a| match a {
                    Action::Continuous(v) => f64::from(*v),
                    _ => 0.0,
                })
                .collect();
            standard_deviation(&values)
        }
        ActionSpace::Reals(len) => {
            let spreads = (0..usize::from(len)).map(|k| {
                let values: Vec<f64> = actions
                    .iter()
                    .map(|a| match a {
                        Action::Reals(r) => r.as_slice().get(k).map_or(0.0, |v| f64::from(*v)),
                        _ => 0.0,
                    })
                    .collect();
                standard_deviation(&values)
            });
            spreads.sum::<f64>() / f64::from(len.max(1))
        }
    }
}

/// The sample standard deviation of at least two values.
fn standard_deviation(values: &[f64]) -> f64 {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// A gate's memory over one episode: who drives at each decision.
pub(crate) struct EpisodeGate<'a, M> {
    gate: Gate<'a, M>,
    /// Takeover: whether the expert holds the wheel since the last decision.
    holding: bool,
    /// Uncertain: the episode's spreads so far, sorted, and the states labelled.
    spreads: Vec<f64>,
    labelled: usize,
    /// Uncertain: a stream for the members' `act`, never drawn from (they are single fits).
    unused: crate::seed::Rng,
}

impl<'a, M: crate::env::Policy> EpisodeGate<'a, M> {
    pub(crate) fn new(gate: Gate<'a, M>) -> Self {
        EpisodeGate {
            gate,
            holding: false,
            spreads: Vec::new(),
            labelled: 0,
            unused: crate::seed::rng(0, &[crate::seed::salt::GATE]),
        }
    }

    /// What happens at a decision where the learner proposes `proposed`. `expert` asks the
    /// expert for its action, `intended` for its aim ([`crate::Expert::intends`]): a takeover
    /// gate watches every decision (on the aim where the expert has one of its own, else on
    /// the action); an ensemble never asks during the roll-out.
    pub(crate) fn verdict(
        &mut self,
        proposed: Action,
        features: crate::space::FeatureRow<'_>,
        space: ActionSpace,
        intended: impl FnOnce() -> Option<Action>,
        mut expert: impl FnMut() -> Action,
    ) -> Verdict {
        match self.gate {
            Gate::Takeover { margin } => {
                let margin = margin.unwrap_or_else(|| default_margin(space));
                // The expert is asked once at most: for its action where that is its aim, or
                // (an aim of its own) only where the aim says "take over".
                let (aim, answer) = match intended() {
                    Some(aim) => (aim, None),
                    None => {
                        let answer = expert();
                        (answer, Some(answer))
                    }
                };
                // Once it has the wheel the expert keeps it until the learner would be back
                // within half the margin: a takeover is a recovery, not one decision.
                let limit = if self.holding { margin / 2.0 } else { margin };
                self.holding = action_gap(proposed, aim, space) > limit;
                match self.holding {
                    true => Verdict::TakenOver(answer.unwrap_or_else(expert)),
                    false => Verdict::Passed,
                }
            }
            Gate::Uncertain { members, share } => {
                let votes: Vec<Action> = members
                    .iter()
                    .map(|m| m.act(features, 0, &mut self.unused))
                    .collect();
                let spread = ensemble_spread(&votes, space);
                let place = self.spreads.partition_point(|&s| s < spread);
                self.spreads.insert(place, spread);
                let seen = self.spreads.len();
                let wanted = (share * seen as f64).ceil() as usize;
                let above = seen - self.spreads.partition_point(|&s| s <= spread);
                if spread > 0.0 && above < wanted && self.labelled < wanted {
                    self.labelled += 1;
                    Verdict::Ask(spread)
                } else {
                    Verdict::Passed
                }
            }
        }
    }
}

/// What a gate makes of one of the learner's decisions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Verdict {
    /// The learner's action stands and the state is not labelled.
    Passed,
    /// The expert took over: this, its action, is played and is the state's label.
    TakenOver(Action),
    /// The learner's action stands and the expert labels the state after the roll-out; the
    /// ensemble's spread there, for a person to see.
    Ask(f64),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_are_shares_of_buttons_classes_or_distances() {
        let buttons = ActionSpace::Buttons(4);
        assert_eq!(
            action_gap(Action::Buttons(0b0011), Action::Buttons(0b0110), buttons),
            0.5
        );
        assert_eq!(
            action_gap(Action::Class(2), Action::Class(2), ActionSpace::Classes(5)),
            0.0
        );
        assert_eq!(
            action_gap(Action::Class(1), Action::Class(2), ActionSpace::Classes(5)),
            1.0
        );
        let gap = action_gap(
            Action::Continuous(-0.25),
            Action::Continuous(0.5),
            ActionSpace::Continuous,
        );
        assert!((gap - 0.75).abs() < 1e-9);
    }

    #[test]
    fn spread_is_zero_when_members_agree_and_largest_at_an_even_split() {
        let space = ActionSpace::Buttons(2);
        let same = [Action::Buttons(0b01); 4];
        assert_eq!(ensemble_spread(&same, space), 0.0);
        let split = [
            Action::Buttons(0b01),
            Action::Buttons(0b01),
            Action::Buttons(0b00),
            Action::Buttons(0b00),
        ];
        // Button 0 split evenly (1), button 1 never pressed (0).
        assert_eq!(ensemble_spread(&split, space), 0.5);
        let classes = [Action::Class(1), Action::Class(1), Action::Class(3)];
        let spread = ensemble_spread(&classes, ActionSpace::Classes(4));
        assert!((spread - 1.0 / 3.0).abs() < 1e-12);
        let steering = [Action::Continuous(0.0), Action::Continuous(1.0)];
        let sd = ensemble_spread(&steering, ActionSpace::Continuous);
        assert!((sd - 0.5f64.sqrt()).abs() < 1e-6);
    }

    #[test]
    fn actions_of_several_numbers_fit_their_space_and_are_compared_number_by_number() {
        use crate::{Reals, MAX_REALS};
        let reals = |v: &[f32]| Action::Reals(Reals::new(v).unwrap());
        let (a, b) = (reals(&[0.0, 1.0]), reals(&[0.5, 0.0]));
        assert!(a.fits(ActionSpace::Reals(2)));
        assert!(!a.fits(ActionSpace::Reals(3)) && !a.fits(ActionSpace::Continuous));
        assert!(!reals(&[f32::NAN, 0.0]).fits(ActionSpace::Reals(2)));
        assert!(Reals::new(&[0.0; MAX_REALS + 1]).is_none());
        // The mean of the numbers' gaps: (0.5 + 1) / 2.
        assert_eq!(action_gap(a, b, ActionSpace::Reals(2)), 0.75);
        assert_eq!(action_gap(a, reals(&[0.0]), ActionSpace::Reals(2)), 1.0);
        // The mean of the numbers' standard deviations: number 0 agrees, number 1 is 0 and 1.
        let spread = ensemble_spread(&[a, reals(&[0.0, 0.0])], ActionSpace::Reals(2));
        assert!((spread - 0.5f64.sqrt() / 2.0).abs() < 1e-12);
        assert_eq!(default_margin(ActionSpace::Reals(2)), 0.3);
    }
}
