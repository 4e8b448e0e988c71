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
        /// pass.
        margin: f64,
    },
    /// EnsembleDAgger's query rule: the learner drives; each visited state is scored by how
    /// much `members` (fits on resamples of the data) disagree there ([`ensemble_spread`]), and
    /// only each episode's `share` most disputed states (those whose spread is above zero) are
    /// labelled, so that the threshold follows the label budget the share sets.
    Uncertain {
        /// The ensemble's fits.
        members: &'a [LearnedPolicy<M>],
        /// The most states of an episode that are labelled, as a share of the states visited.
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

/// How far apart two actions are, on a scale where 1 is "wholly different": the share of
/// buttons that differ, 1 for another class, the absolute difference of real actions (steering
/// runs over [-1, 1], so two full locks apart is 2). Actions of different kinds are 1 apart.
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
        _ => 1.0,
    }
}

/// How much an ensemble's actions at one state disagree, 0 when they all agree: for buttons the
/// mean over buttons of `4 p (1 - p)` (`p`: the share of members pressing it; 1 at an even
/// split), for classes the share of members outside the commonest class, for a real action the
/// members' standard deviation.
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
            let mean = values.iter().sum::<f64>() / n;
            (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
        }
    }
}

/// The rows of an episode's first `kept` states that an [`Gate::Uncertain`] gate labels: the
/// `ceil(share * kept)` with the largest `spread`, of those above zero, in row order (ties go
/// to the earlier state).
pub fn most_disputed(spread: &[f64], kept: usize, share: f64) -> Vec<usize> {
    let kept = kept.min(spread.len());
    let wanted = (share * kept as f64).ceil() as usize;
    let mut rows: Vec<usize> = (0..kept).filter(|&r| spread[r] > 0.0).collect();
    // Stable: equal spreads keep row order, so the earlier state wins a tie.
    rows.sort_by(|&a, &b| spread[b].total_cmp(&spread[a]));
    rows.truncate(wanted);
    rows.sort_unstable();
    rows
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
    fn the_most_disputed_share_of_the_kept_states_is_labelled_in_row_order() {
        let spread = [0.1, 0.0, 0.9, 0.5, 0.5, 0.7, 0.0, 1.0];
        // Six kept, a half of them: 0.9, 0.7 and the first 0.5.
        assert_eq!(most_disputed(&spread, 6, 0.5), vec![2, 3, 5]);
        // States all members agree on are never asked for, whatever the share.
        assert_eq!(most_disputed(&spread, 8, 1.0), vec![0, 2, 3, 4, 5, 7]);
        assert_eq!(most_disputed(&spread, 0, 0.5), Vec::<usize>::new());
    }
}
