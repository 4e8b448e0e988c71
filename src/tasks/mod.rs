//! The lab's experiments as one shape: a [`Task`] is a game (its env and expert), a learner and
//! the settings that make them. Each task is one module here (`mario/`, `kart.rs`) and one line
//! of the task list below, which declares its module and which the command line's
//! [`registry`](crate::commands::registry) reads; the experiment runner, `sweep`, `frames` and
//! the help text are written once over the trait.
//!
//! Settings become work in two steps, as linfa's params do: a task's `Config` (what
//! `config.toml` holds, every field defaulted in its `Default`, the one place defaults live) is
//! checked once into a [`Plan`] that holds the typed algorithms, the train configuration, the
//! env, the expert and the learner; a plan cannot exist unchecked.
//!
//! `plan` checks settings into a [`Plan`]; `help` puts each setting's default in its flag's
//! help.

pub mod stages;

/// Declares each task's module and [`for_each_task`], which hands the list to a macro. (The
/// leading `$` lets the inner macro take arguments of its own.)
macro_rules! task_list {
    ($d:tt $($module:ident::$task:ident as $variant:ident),+ $(,)?) => {
        $(pub mod $module;)+

        /// Calls the macro `$callback!` with every task, as `Variant => path::to::Task`: the
        /// subcommand's name and the type.
        macro_rules! for_each_task {
            ($d callback:ident) => {
                $d callback! { $($variant => crate::tasks::$module::$task),+ }
            };
        }
        pub(crate) use for_each_task;
    };
}

// The lab's tasks: `dagger-lab mario`, `dagger-lab sweep mario`, `dagger-lab frames mario`, ...
task_list! {$
    mario::Mario as Mario,
    kart::Kart as Kart,
}

mod help;
mod plan;
pub use help::*;
pub use plan::*;

use std::fmt::Debug;

use anyhow::Result;
use imitation::{Env, Expert, Learner};
use learners::SavedModel;
use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::config::{self};

/// An experiment of the lab: a core every task says (its names, settings, game, expert and
/// learner: ten items), and capabilities with defaults that a task overrides where it has
/// them (how its reports name things, sweep axes, pictures, a person as the expert, older
/// files' defaults).
pub trait Task: 'static {
    // The core.

    /// The subcommand (`mario`).
    const NAME: &'static str;
    /// The subcommand's help line.
    const ABOUT: &'static str;
    /// The settings, as written to `config.toml`.
    type Config: Clone + Debug + Default + PartialEq + Serialize + DeserializeOwned + Send + Sync;
    /// The settings as flags: every field an `Option`, `None` when not given.
    type Flags: clap::Args + Debug + Default + Flags<Self::Config>;
    /// The game.
    type Env: Env;
    /// Its expert.
    type Expert: Expert<Self::Env>;
    /// The learner every algorithm fits.
    type Learner: Learner<Model: Into<SavedModel>>;
    /// The settings every experiment shares, read from a configuration.
    fn protocol(config: &Self::Config) -> Protocol<'_>;
    /// Sets the seed every episode and fit of a run derives from (a sweep's replicates), and
    /// the validation and test episodes' own seed (`None`: `seed`'s).
    fn set_seeds(config: &mut Self::Config, seed: u64, eval_seed: Option<u64>);
    /// The env, expert and learner of checked settings (refusing input files whose content
    /// is not the one [`Task::pin_inputs`] recorded).
    fn build(config: &Self::Config) -> Result<Parts<Self>>;

    // Checking settings and reading older files.

    /// Checks the settings that are this task's own, naming `source` in errors (beyond the
    /// shared ones, which the plan checks: none unless the task has such).
    fn check(_config: &Self::Config, _source: &str) -> Result<()> {
        Ok(())
    }
    /// Makes a fresh run's input files (a level, a track) safe to resume from: their paths
    /// absolute and their contents' hashes recorded in the settings.
    fn pin_inputs(_config: &mut Self::Config) -> Result<()> {
        Ok(())
    }
    /// The fields a configuration file must set, each with what a file without it meant: a
    /// default of an older lab that no longer exists (none unless the task had one).
    const REQUIRED_FIELDS: &'static [config::Required] = &[];
    /// Defaults of the task's own for some choices of its settings (Mario's Rapier game: a
    /// smaller run): what neither a file nor a flag sets comes from the first that applies.
    fn other_defaults() -> Vec<config::OtherDefaults<Self::Config>> {
        Vec::new()
    }

    // How reports name things.

    /// The plot's title (the subcommand's name unless the task says more).
    fn title(_config: &Self::Config) -> String {
        Self::NAME.to_string()
    }
    /// What the metric is called on plots (`distance travelled`).
    const Y_LABEL: &'static str = "score";
    /// What a test episode is called in the headline (`test stages`).
    const TEST_EPISODES: &'static str = "test episodes";
    /// Who the expert is, in reports (`the planner`).
    const EXPERT_NAME: &'static str = "the expert";

    // Sweeps.

    /// `sweep`'s help line for the task.
    const SWEEP_ABOUT: &'static str = "The task over one of its settings and seeds";
    /// Everything a sweep of this task can vary, its default first; a sweep takes one of
    /// their flags (none: `sweep` refuses the task).
    fn axes() -> Vec<Axis<Self::Config>> {
        Vec::new()
    }

    // Pictures.

    /// `frames`' help line for the task.
    const FRAMES_ABOUT: &'static str = "PNG frames of an episode, headless";
    /// How the task draws an episode, for `frames` and the report's animations (`None`: it
    /// draws nothing; `frames` refuses it and its report has no animations).
    fn drawing() -> Option<Drawing<Self>> {
        None
    }

    // A person as the expert.

    /// The person, when the expert is one (`--expert person`): a run serves them the page.
    fn person(_expert: &Self::Expert) -> Option<&dyn crate::person::Sitting> {
        None
    }
}

/// The pictures of the game steps inside a decision ([`Drawing::between`]).
pub type PicturesBetween<T> =
    fn(&<T as Task>::Env, &State<T>, &imitation::Action) -> Result<Vec<Frame>>;

/// How a task draws its episodes ([`Task::drawing`]).
pub struct Drawing<T: Task + ?Sized> {
    /// A picture of a state.
    pub picture: fn(&T::Env, &State<T>) -> Result<Frame>,
    /// How a `frames` episode stands at its end.
    pub report: fn(&T::Env, &State<T>) -> FramesReport,
    /// Decisions `frames` records unless told.
    pub decisions: u32,
    /// Pictures a whole decision shows with `frames --every-step`: its start and the
    /// pictures `between` gives (so the GIF plays this many times the env's decision rate).
    /// 1: the task draws only at decisions.
    pub per_decision: u32,
    /// The pictures of the game steps inside the decision an action takes from a state, the
    /// decision's own start excluded: `per_decision` less one of them (fewer where the game
    /// ends inside the decision).
    pub between: PicturesBetween<T>,
}

impl<T: Task + ?Sized> Drawing<T> {
    /// A task that draws only at decisions, `frames` recording 400 of them unless told.
    pub fn at_decisions(
        picture: fn(&T::Env, &State<T>) -> Result<Frame>,
        report: fn(&T::Env, &State<T>) -> FramesReport,
    ) -> Self {
        Drawing {
            picture,
            report,
            decisions: 400,
            per_decision: 1,
            between: |_, _, _| Ok(Vec::new()),
        }
    }
}

/// The task's drawing, or an error naming the task where it draws nothing.
pub fn drawing_of<T: Task>() -> Result<Drawing<T>> {
    T::drawing().ok_or_else(|| anyhow::anyhow!("the {} task draws no pictures", T::NAME))
}

/// A task's live episode state.
pub type State<T> = <<T as Task>::Env as Env>::State;

/// The task's env's decisions a second, the rate its recordings play at.
pub fn decision_rate<T: Task>(env: &T::Env) -> Result<f64> {
    match env.decisions_per_second() {
        Some(rate) if rate.is_finite() && rate > 0.0 => Ok(rate),
        other => anyhow::bail!(
            "the {} task's env declares {} decisions a second (imitation::Env::\
             decisions_per_second), which its frames and report need to play at",
            T::NAME,
            other.map_or("no".to_string(), |r| r.to_string())
        ),
    }
}

/// A picture, RGBA.
pub type Frame = image::RgbaImage;

/// A picture of `width` x `height` RGBA `pixels`, row by row (what the games draw).
pub fn frame(width: u32, height: u32, pixels: Vec<u8>) -> anyhow::Result<Frame> {
    image::RgbaImage::from_raw(width, height, pixels)
        .ok_or_else(|| anyhow::anyhow!("a {width} x {height} picture without as many pixels"))
}

/// What `frames` says of its episode: "wrote N frames of SUBJECT VERB by WHO to DIR ENDING".
pub struct FramesReport {
    /// What was played (the stage's, the track's name).
    pub subject: String,
    /// `played`, `driven`.
    pub verb: &'static str,
    /// How it ended, with its leading punctuation (`: win at distance 4256 of 4256`).
    pub ending: String,
}

/// What a task builds from its settings.
pub struct Parts<T: Task + ?Sized> {
    /// The game.
    pub env: T::Env,
    /// Its expert.
    pub expert: T::Expert,
    /// The learner.
    pub learner: T::Learner,
}

/// The settings every experiment has, as a task's configuration holds them, each with the
/// name of its field (they differ: `eval_stages`, `eval_laps`) and its largest value.
pub struct Protocol<'a> {
    /// Algorithm names, as given.
    pub algos: &'a [String],
    /// Training iterations.
    pub iterations: u32,
    /// What an iteration collects.
    pub budget: Count,
    /// Whether the budget counts labelled decisions (else episodes).
    pub budget_is_points: bool,
    /// Test episodes for every iteration's policy.
    pub test: Count,
    /// Validation episodes for DAgger's choice of iteration.
    pub validation: Count,
    /// Test episodes replayed to measure disagreement with the expert.
    pub diagnostics: Option<Count>,
    /// The run's seed.
    pub seed: u64,
    /// The validation and test episodes' seed, when not `seed` (runs over training seeds).
    pub eval_seed: Option<u64>,
    /// How SMILe's and SEARN's mixtures are drawn and fitted.
    pub mixture: imitation::MixtureRule,
    /// How supervised learning and DAgger fit each iteration.
    pub update: imitation::Update,
    /// Where a machine stands in for a person (the kart's human-like driver): the seconds a
    /// person would spend a label, which turn the run's expert labels into person-minutes.
    pub seconds_per_label: Option<f64>,
}

/// A size setting: its field, its value and its largest allowed value.
#[derive(Clone, Copy)]
pub struct Count {
    /// The field's name in the configuration.
    pub field: &'static str,
    /// Its value.
    pub value: u64,
    /// Its largest allowed value.
    pub max: u64,
}

/// What a sweep varies: one setting, over values given as text.
pub struct Axis<C> {
    /// The results' column and the sub-folders' prefix (`difficulty`).
    pub column: &'static str,
    /// The setting's own flag, which a sweep refuses (`difficulty`).
    pub field: &'static str,
    /// The sweep's flag (`difficulties`) and its value's name in the help (`DIFFICULTIES`).
    pub flag: &'static str,
    /// The flag value's name in the help.
    pub value_name: &'static str,
    /// The flag's help, its default included.
    pub help: &'static str,
    /// Parses the flag's value into the swept values.
    pub parse: fn(&str) -> Result<Vec<String>, String>,
    /// The swept values when the flag is not given.
    pub default: fn() -> Vec<String>,
    /// Sets the swept setting in a configuration.
    pub set: fn(&mut C, &str) -> Result<()>,
    /// Where a value stands on the plot's x axis (its place in the list, from 1, if `None`).
    pub x: fn(&str) -> Option<u32>,
    /// The plot's x-axis label and title.
    pub x_label: &'static str,
    /// The final plot's title, given the y label and the swept values.
    pub title: fn(&str, &[String]) -> String,
    /// Why the setting would do nothing to a configuration's run (`None`: it does), so that a
    /// sweep over it would give the same run under different labels.
    pub inert: fn(&C) -> Option<&'static str>,
}

/// A task's flags: copies the settings given into a configuration.
pub trait Flags<C> {
    /// Copies every flag that was given into `config`; says whether there were any.
    fn apply(&self, config: &mut C) -> bool;
}

#[cfg(test)]
mod tests {
    use clap::Args;

    use super::*;

    /// Every field of `T`'s configuration has a flag (but `level`-like optional paths, which
    /// have no default), and every such flag's help shows the field's default.
    fn every_flag_shows_its_default<T: Task>() {
        let command = with_defaults::<T>(T::Flags::augment_args(clap::Command::new(T::NAME)));
        let defaults = shown_defaults::<T>();
        for (field, shown) in &defaults {
            let arg = command
                .get_arguments()
                .find(|a| a.get_id() == field.as_str())
                .unwrap_or_else(|| panic!("{}: field `{field}` has no flag", T::NAME));
            let help = arg.get_help().map(ToString::to_string).unwrap_or_default();
            assert!(
                help.ends_with(&format!("[default: {shown}]")),
                "{}: --{field}: {help}",
                T::NAME
            );
            assert_eq!(
                help.matches("[default:").count(),
                1,
                "{}: --{field} states a default twice: {help}",
                T::NAME
            );
        }
        // Flags without a default are the optional settings, absent from the default file.
        for arg in command.get_arguments() {
            let id = arg.get_id().as_str();
            if !defaults.iter().any(|(f, _)| f == id) {
                let help = arg.get_help().map(ToString::to_string).unwrap_or_default();
                assert!(!help.contains("[default:"), "{}: --{id}: {help}", T::NAME);
            }
        }
        // And the flags, applied, give back the defaults they show.
        let mut config = T::Config::default();
        assert!(!T::Flags::default().apply(&mut config));
        assert_eq!(config, T::Config::default());
    }

    #[test]
    fn every_flag_of_every_task_shows_the_default_of_its_field() {
        macro_rules! check_each {
            ($($variant:ident => $task:ty),+) => {
                $(every_flag_shows_its_default::<$task>();)+
            };
        }
        for_each_task!(check_each);
    }

    #[test]
    fn a_plan_refuses_what_the_trainers_would_choke_on() {
        let refused = |c: mario::MarioConfig| match Plan::<mario::Mario>::new(c, "test.toml") {
            Ok(_) => String::new(),
            Err(e) => format!("{e:#}"),
        };
        let base = mario::MarioConfig::default;
        let err = refused(mario::MarioConfig {
            algos: vec!["sup".into(), "dagger".into(), "sup".into()],
            ..base()
        });
        assert!(err.contains("`sup` is given twice"), "{err}");
        let err = refused(mario::MarioConfig {
            eval_stages: 1,
            ..base()
        });
        assert!(
            err.contains("field `eval_stages` must be 2 to 100000"),
            "{err}"
        );
        let err = refused(mario::MarioConfig {
            points: 0,
            ..base()
        });
        assert!(
            err.contains("field `points` must be 1 to 10000000"),
            "{err}"
        );
        let err = refused(mario::MarioConfig {
            svm_lambda: -1.0,
            ..base()
        });
        assert!(
            err.contains("field `svm_lambda` must be a positive number"),
            "{err}"
        );
        let plan = Plan::<mario::Mario>::new(base(), "test.toml").unwrap();
        assert_eq!(plan.algos().len(), 7);
        assert_eq!(plan.train().test, imitation::Budget::Episodes(400));
    }
}
