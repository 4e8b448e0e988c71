//! What the run asks the person about: a state, where in the run, and what the learner did or
//! proposes there, as the desk turns it into a frame of the page.

use imitation::{Action, Ask, Query};

/// A state the run asks the person about.
pub struct Asked<'a, S> {
    /// The state.
    pub state: &'a S,
    /// Where in the run (`None`: outside the roll-outs, such as the report's animation).
    pub query: Option<Query>,
    /// The learned policy's action there, for a state it visited (or, where the person
    /// watches it drive, the action it proposes).
    pub learner: Option<Action>,
    /// How much the learner's ensemble disagreed there, where that is why it is asked.
    pub uncertainty: Option<f64>,
}

impl<'a, S> Asked<'a, S> {
    /// A state where the person's action is played.
    pub fn driving(state: &'a S, query: Option<Query>) -> Self {
        Asked {
            state,
            query,
            learner: None,
            uncertainty: None,
        }
    }

    /// A state where the learned policy proposes `proposed` and the person's action is played
    /// (their takeover, or the learner's action handed back).
    pub fn watching(state: &'a S, query: Query, proposed: Action) -> Self {
        Asked {
            state,
            query: Some(query),
            learner: Some(proposed),
            uncertainty: None,
        }
    }

    /// A state the learned policy visited.
    pub fn labelling(ask: &Ask<'a, S>) -> Self {
        Asked {
            state: ask.state,
            query: Some(ask.query),
            learner: Some(ask.learner),
            uncertainty: ask.uncertainty,
        }
    }
}
