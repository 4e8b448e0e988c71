//! What the page and the run say to each other, shared by the [`server`](super::server) (which
//! passes requests on) and the [`desk`](super::desk) (which answers them): the kinds of
//! actions and how they are written, the label the page posts, the work requests and their
//! refusals.

use anyhow::Result;
use imitation::{Action, ActionSpace, Split};
use serde_json::{json, Value};

/// How long the page waits, at most, for an answer before it hears "busy, ask again".
pub const PATIENCE: std::time::Duration = std::time::Duration::from_secs(20);

/// What the page answers with: the kart's steering or Mario's buttons.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActionKind {
    /// One number in [-1, 1].
    Steering,
    /// This many buttons, each held or not.
    Buttons(u8),
}

impl ActionKind {
    /// The kind of actions `space` holds, if a person can give them at the page.
    pub fn of(space: ActionSpace) -> Result<Self> {
        match space {
            ActionSpace::Continuous => Ok(ActionKind::Steering),
            ActionSpace::Buttons(n) => Ok(ActionKind::Buttons(n)),
            ActionSpace::Classes(_) => {
                anyhow::bail!("a person labels steering or buttons at the page, not classes")
            }
            ActionSpace::Reals(n) => {
                anyhow::bail!(
                    "a person labels steering or buttons at the page, not {n} real numbers"
                )
            }
        }
    }

    /// An action as the page and the API show it.
    pub fn to_json(self, action: Action) -> Value {
        match (self, action) {
            (ActionKind::Steering, Action::Continuous(x)) => json!({ "steering": x }),
            (ActionKind::Buttons(n), Action::Buttons(bits)) => {
                json!({ "buttons": (0..n).map(|k| bits >> k & 1 == 1).collect::<Vec<bool>>() })
            }
            (_, other) => json!({ "other": format!("{other:?}") }),
        }
    }

    /// An action as the labels' files write it: the steering's shortest exact decimal, or
    /// one `0`/`1` a button.
    pub fn to_text(self, action: Action) -> String {
        match (self, action) {
            (ActionKind::Steering, Action::Continuous(x)) => x.to_string(),
            (ActionKind::Buttons(n), Action::Buttons(bits)) => (0..n)
                .map(|k| if bits >> k & 1 == 1 { '1' } else { '0' })
                .collect(),
            (_, other) => format!("{other:?}"),
        }
    }

    /// Reads [`ActionKind::to_text`] back; the error says what was expected.
    pub fn parse_text(self, text: &str) -> Result<Action, String> {
        match self {
            ActionKind::Steering => match text.parse::<f32>() {
                Ok(x) if x.is_finite() && (-1.0..=1.0).contains(&x) => Ok(Action::Continuous(x)),
                _ => Err(format!("`{text}` is not a steering in [-1, 1]")),
            },
            ActionKind::Buttons(n) => {
                let bits: Option<Vec<u32>> = text
                    .chars()
                    .map(|c| match c {
                        '0' => Some(0),
                        '1' => Some(1),
                        _ => None,
                    })
                    .collect();
                match bits {
                    Some(bits) if bits.len() == usize::from(n) => Ok(Action::Buttons(
                        bits.iter().enumerate().map(|(k, b)| b << k).sum(),
                    )),
                    _ => Err(format!("`{text}` is not {n} buttons written as 0 or 1")),
                }
            }
        }
    }

    /// The action a posted label gives, checked: the error is the 4xx answer's message.
    pub fn parse_post(self, post: &LabelPost) -> Result<Action, String> {
        match (self, post.steering, &post.buttons) {
            (ActionKind::Steering, Some(x), None) => {
                if x.is_finite() && (-1.0..=1.0).contains(&x) {
                    Ok(Action::Continuous(x as f32))
                } else {
                    Err(format!("steering {x} is outside [-1, 1]"))
                }
            }
            (ActionKind::Buttons(n), None, Some(buttons)) => {
                if buttons.len() != usize::from(n) {
                    return Err(format!(
                        "{} buttons given; this game has {n}: [left, right, jump, speed]",
                        buttons.len()
                    ));
                }
                Ok(Action::Buttons(
                    buttons
                        .iter()
                        .enumerate()
                        .map(|(k, &held)| u32::from(held) << k)
                        .sum(),
                ))
            }
            (ActionKind::Steering, _, _) => Err(format!("this run's actions are steering: {POST_FORMAT}")),
            (ActionKind::Buttons(n), _, _) => Err(format!(
                "this run's actions are {n} buttons: post {{\"id\": N, \"buttons\": [left, right, jump, speed]}}"
            )),
        }
    }
}

/// A label as the page posts it (`POST /api/label`).
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabelPost {
    /// The frame's id, from `/api/next`.
    pub id: u64,
    /// The kart's steering.
    pub steering: Option<f64>,
    /// Mario's buttons: left, right, jump, speed.
    pub buttons: Option<Vec<bool>>,
}

/// A request the page's answer cannot meet: its HTTP status and why.
#[derive(Debug)]
pub struct Refusal {
    /// 400, 404, 409, 410, 413, 500.
    pub status: u16,
    /// What went wrong, for the page and for a script.
    pub message: String,
}

impl Refusal {
    /// A refusal with `status`, saying `message`.
    pub fn new(status: u16, message: impl Into<String>) -> Self {
        Refusal {
            status,
            message: message.into(),
        }
    }
}

/// Where a request's answer goes.
pub type Reply<T> = tokio::sync::oneshot::Sender<T>;

/// Which page asks: its `dagger_lab_client` cookie, set when it was opened ("" for a script
/// without one: every such script is one asker). Two pages labelling at once get frames of
/// their own, and each undoes its own labels.
pub type Client = String;

/// What the page asks of the run.
pub enum Work {
    /// The frame that needs an action next (or that the run needs none).
    Next(Client, Reply<Value>),
    /// Every frame of the open request, with the labels given so far (the scrub bar).
    Frames(Reply<Value>),
    /// A frame's picture, as PNG.
    Image(u64, Reply<Result<Vec<u8>, Refusal>>),
    /// A label.
    Label(LabelPost, Client, Reply<Result<Value, Refusal>>),
    /// Withdraw the last label the asker gave in the open request.
    Undo(Client, Reply<Result<Value, Refusal>>),
    /// The machine expert's action on a frame (only with `--serve-expert-answers`).
    MachineAnswer(u64, Reply<Result<Value, Refusal>>),
}

impl Work {
    /// Whether its asker has stopped waiting for the answer.
    pub fn abandoned(&self) -> bool {
        match self {
            Work::Next(_, reply) | Work::Frames(reply) => reply.is_closed(),
            Work::Image(_, reply) => reply.is_closed(),
            Work::Label(_, _, reply) | Work::Undo(_, reply) | Work::MachineAnswer(_, reply) => {
                reply.is_closed()
            }
        }
    }
}

/// How a label is posted, for the refusals' messages.
pub const POST_FORMAT: &str =
    "post {\"id\": N, \"steering\": x} (the kart) or {\"id\": N, \"buttons\": [left, right, jump, speed]} (Mario)";

/// The splits' names in the labels' files, in the summary's order, and the name of frames
/// asked outside the roll-outs (the report's animation).
pub const SPLIT_NAMES: [&str; 4] = ["train", "validation", "test", "report"];

/// A split's place in [`SPLIT_NAMES`], by name.
pub fn split_rank(name: &str) -> Option<u8> {
    SPLIT_NAMES.iter().position(|n| *n == name).map(|k| k as u8)
}

/// A frame's mode on the page and in the labels' files: `drive` (the answer is played) or
/// `label` (a state the learned policy visited).
pub fn mode_name(drives: bool) -> &'static str {
    if drives {
        "drive"
    } else {
        "label"
    }
}

/// A split's name on the page and in the labels' files.
pub fn split_name(split: Split) -> &'static str {
    match split {
        Split::Train => "train",
        Split::Validation => "validation",
        Split::Test => "test",
    }
}
