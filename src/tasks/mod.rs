//! The lab's experiments as one shape: a [`Task`] is a game (its env and expert), a learner and
//! the settings that make them. Each task is one file here (`mario.rs`, `kart.rs`) and one line
//! of the task list below, which declares its module and which the command line's
//! [`registry`](crate::commands::registry) reads; the experiment runner, `sweep`, `frames` and
//! the help text are written once over the trait.
//!
//! Settings become work in two steps, as linfa's params do: a task's `Config` (what
//! `config.toml` holds, every field defaulted in its `Default`, the one place defaults live) is
//! checked once into a [`Plan`] that holds the typed algorithms, the train configuration, the
//! env, the expert and the learner; a plan cannot exist unchecked.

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

use std::fmt::Debug;

use anyhow::Result;
use imitation::{Algorithm, Budget, Env, Expert, Learner, TrainConfig};
use learners::SavedModel;
use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::config::{self, out_of_range};

/// An experiment of the lab.
pub trait Task: 'static {
    /// The subcommand (`mario`).
    const NAME: &'static str;
    /// The subcommand's help line.
    const ABOUT: &'static str;
    /// `sweep`'s help line for the task.
    const SWEEP_ABOUT: &'static str;
    /// `frames`' help line for the task.
    const FRAMES_ABOUT: &'static str;
    /// What the metric is called on plots (`distance travelled`).
    const Y_LABEL: &'static str;
    /// What a test episode is called in the headline (`test stages`).
    const TEST_EPISODES: &'static str;
    /// The settings, as written to `config.toml`.
    type Config: Clone + Debug + Default + PartialEq + Serialize + DeserializeOwned + Send + Sync;
    /// The fields a configuration file must set, each with what a file without it meant: a
    /// default of an older lab that no longer exists (none unless the task had one).
    const REQUIRED_FIELDS: &'static [config::Required] = &[];
    /// Defaults of the task's own for some choices of its settings (Mario's Rapier game: a
    /// smaller run): what neither a file nor a flag sets comes from the first that applies.
    fn other_defaults() -> Vec<config::OtherDefaults<Self::Config>> {
        Vec::new()
    }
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
    /// Checks the settings that are this task's own, naming `source` in errors.
    fn check(config: &Self::Config, source: &str) -> Result<()>;
    /// The env, expert and learner of checked settings (refusing input files whose content
    /// is not the one [`Task::pin_inputs`] recorded).
    fn build(config: &Self::Config) -> Result<Parts<Self>>;
    /// Makes a fresh run's input files (a level, a track) safe to resume from: their paths
    /// absolute and their contents' hashes recorded in the settings.
    fn pin_inputs(_config: &mut Self::Config) -> Result<()> {
        Ok(())
    }
    /// The plot's title.
    fn title(config: &Self::Config) -> String;
    /// The person, when the expert is one (`--expert person`): a run serves them the page.
    fn person(_expert: &Self::Expert) -> Option<&dyn crate::person::Sitting> {
        None
    }
    /// What a sweep of this task varies.
    fn axis() -> Axis<Self::Config>;
    /// Everything a sweep of this task can vary, the default ([`Task::axis`]) first; a sweep
    /// takes one of their flags.
    fn axes() -> Vec<Axis<Self::Config>> {
        vec![Self::axis()]
    }

    /// Who the expert is, in reports (`the planner`).
    const EXPERT_NAME: &'static str;
    /// Decisions `frames` records unless told.
    const FRAMES_DECISIONS: u32 = 400;
    /// A picture of `state`, for `frames`.
    fn picture(env: &Self::Env, state: &State<Self>) -> Result<Frame>;
    /// How a `frames` episode stands at its end.
    fn frames_report(env: &Self::Env, state: &State<Self>) -> FramesReport;
    /// Pictures a whole decision shows with `frames --every-step`: its start and the
    /// [`Task::pictures_between`] it (so the GIF plays this many times the env's decision rate).
    /// 1: the task draws only at decisions.
    const FRAMES_PER_DECISION: u32 = 1;
    /// The pictures of the game steps inside the decision `action` takes from `state`, the
    /// decision's own start excluded: [`Task::FRAMES_PER_DECISION`] less one of them (fewer
    /// where the game ends inside the decision); none unless the task draws between decisions.
    fn pictures_between(
        _env: &Self::Env,
        _state: &State<Self>,
        _action: &imitation::Action,
    ) -> Result<Vec<Frame>> {
        Ok(Vec::new())
    }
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
}

/// How supervised learning and DAgger fit each iteration (`--update`).
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum UpdateChoice {
    /// On every iteration's data so far (warm-started where the learner can).
    #[default]
    Refit,
    /// The last model updated with the new iteration's data alone: the no-regret online
    /// learner of the paper's reduction, each iteration costing what is new.
    Online,
}

impl UpdateChoice {
    /// The trainer's setting.
    pub fn update(self) -> imitation::Update {
        match self {
            UpdateChoice::Refit => imitation::Update::Refit,
            UpdateChoice::Online => imitation::Update::Online,
        }
    }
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

/// Checked settings, ready to run.
pub struct Plan<T: Task> {
    config: T::Config,
    algos: Vec<Algorithm>,
    train: TrainConfig,
    parts: Parts<T>,
}

impl<T: Task> Plan<T> {
    /// Checks `config` (naming `source`, a file or the command line, in errors) and builds
    /// what it asks for.
    pub fn new(config: T::Config, source: &str) -> Result<Plan<T>> {
        let (algos, train) = Self::check(&config, source)?;
        let parts = T::build(&config)?;
        parts
            .learner
            .check()
            .map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
        // The report's animations play at the env's rate: a task's env must have one, and
        // a run should not learn that only once it has trained.
        decision_rate::<T>(&parts.env)?;
        Ok(Plan {
            config,
            algos,
            train,
            parts,
        })
    }

    /// Checks `config` as [`Plan::new`] does, without building anything: its algorithms and
    /// how they train.
    pub fn check(config: &T::Config, source: &str) -> Result<(Vec<Algorithm>, TrainConfig)> {
        let protocol = T::protocol(config);
        let algos = check_protocol(&protocol, source)?;
        T::check(config, source)?;
        let train = train_config(&protocol);
        train.check()?;
        Ok((algos, train))
    }

    /// Checks the settings of a fresh run after recording its input files (see
    /// [`Task::pin_inputs`]); a resumed run uses [`Plan::new`] on the settings it saved.
    pub fn fresh(mut config: T::Config, source: &str) -> Result<Plan<T>> {
        T::pin_inputs(&mut config)?;
        Plan::new(config, source)
    }

    /// The settings it was made from.
    pub fn config(&self) -> &T::Config {
        &self.config
    }

    /// The algorithms to run, in order.
    pub fn algos(&self) -> &[Algorithm] {
        &self.algos
    }

    /// How every algorithm trains and is measured.
    pub fn train(&self) -> &TrainConfig {
        &self.train
    }

    /// The env, expert and learner.
    pub fn parts(&self) -> &Parts<T> {
        &self.parts
    }

    /// The line printed above the summary table.
    pub fn headline(&self) -> String {
        // A task with a fixed set of test episodes (level files) plays each once at most, and
        // says when the test count cuts the set short.
        let asked = T::protocol(&self.config).test.value;
        let held = imitation::Env::split_size(&self.parts.env, imitation::Split::Test);
        let test = held.map_or(asked, |n| asked.min(n as u64));
        let cut = match held {
            Some(n) if n as u64 > asked => {
                format!(" (of the {n} in the test split: the test count is {asked})")
            }
            _ => String::new(),
        };
        format!(
            "{}: {} on {test} {}{cut}",
            T::title(&self.config),
            T::Y_LABEL,
            T::TEST_EPISODES
        )
    }
}

/// An input file's path made absolute (so that a resume from another folder finds it) and its
/// content's hash, for [`Task::pin_inputs`].
pub fn pin(path: &std::path::Path) -> Result<(std::path::PathBuf, String)> {
    let absolute = std::path::absolute(path)
        .map_err(|e| anyhow::anyhow!("{}: cannot resolve the path: {e}", path.display()))?;
    let bytes = imitation::files::read_pinned(&absolute, None).map_err(anyhow::Error::msg)?;
    Ok((absolute, imitation::files::content_hash(&bytes)))
}

/// Checks the shared settings; returns the typed algorithms.
fn check_protocol(p: &Protocol, source: &str) -> Result<Vec<Algorithm>> {
    if p.algos.is_empty() {
        return Err(out_of_range(source, "algos", "a non-empty list", "[]"));
    }
    let algos = parse_algos(p.algos, source)?;
    refuse_repeats(&algos, &config::where_set(source, "algos"))?;
    if !(1..=1_000).contains(&p.iterations) {
        return Err(out_of_range(
            source,
            "iterations",
            "1 to 1000",
            p.iterations,
        ));
    }
    in_range(source, p.budget, 1, "")?;
    in_range(source, p.test, 2, " (a confidence interval needs 2)")?;
    in_range(source, p.validation, 0, "")?;
    if let Some(d) = p.diagnostics {
        in_range(source, d, 0, "")?;
    }
    Ok(algos)
}

fn in_range(source: &str, s: Count, min: u64, why: &str) -> Result<()> {
    if (min..=s.max).contains(&s.value) {
        return Ok(());
    }
    let expected = format!("{min} to {}{why}", s.max);
    Err(out_of_range(source, s.field, &expected, s.value))
}

/// The trainers' configuration of checked shared settings.
fn train_config(p: &Protocol) -> TrainConfig {
    let episodes = |s: Count| Budget::Episodes(s.value as usize);
    TrainConfig {
        iterations: p.iterations,
        budget: if p.budget_is_points {
            Budget::Points(p.budget.value as usize)
        } else {
            episodes(p.budget)
        },
        validation: episodes(p.validation),
        test: episodes(p.test),
        diagnostics: match p.diagnostics {
            Some(d) => Budget::Episodes(d.value.min(p.test.value) as usize),
            None => Budget::Episodes(0),
        },
        seed: p.seed,
        eval_seed: p.eval_seed,
        mixture: p.mixture,
        update: p.update,
    }
}

/// Refuses a list of algorithms that names one twice (both would write the same files);
/// `setting` names where the list came from.
pub fn refuse_repeats<A: std::fmt::Display>(algos: &[A], setting: &str) -> Result<()> {
    refuse_repeated(algos, setting, "algorithm")
}

/// Refuses a list that names one `item` (an algorithm, a swept value) twice, naming it and
/// `setting`, where the list came from.
pub fn refuse_repeated<A: std::fmt::Display>(items: &[A], setting: &str, item: &str) -> Result<()> {
    let mut seen = std::collections::HashSet::new();
    match items
        .iter()
        .map(A::to_string)
        .find(|a| !seen.insert(a.clone()))
    {
        Some(twice) => Err(anyhow::anyhow!(
            "{setting}: `{twice}` is given twice (each {item} runs once)"
        )),
        None => Ok(()),
    }
}

/// Parses algorithm names from a configuration, naming the entry that is wrong.
pub fn parse_algos(names: &[String], source: &str) -> Result<Vec<Algorithm>> {
    names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            name.parse::<Algorithm>().map_err(|e| {
                let algos = config::where_set(source, "algos");
                anyhow::anyhow!("{algos}, entry {}: {e}", k + 1)
            })
        })
        .collect()
}

/// Every field of a task's default configuration as the help text shows it (`[default: 20]`),
/// by field name; lists are joined with commas, as the flags take them.
pub fn help_defaults<C: Serialize + Default>() -> Vec<(String, String)> {
    help_defaults_of(&C::default())
}

/// Every field of `config` as the help text shows it, by field name ([`help_defaults`]).
pub fn help_defaults_of<C: Serialize>(config: &C) -> Vec<(String, String)> {
    let table = toml::Table::try_from(config).expect("configurations are tables");
    table
        .into_iter()
        .map(|(field, value)| {
            let shown = match value {
                toml::Value::String(s) => s,
                toml::Value::Array(items) => items
                    .iter()
                    .map(|v| match v {
                        toml::Value::String(s) => s.clone(),
                        other => other.to_string(),
                    })
                    .collect::<Vec<_>>()
                    .join(","),
                other => other.to_string(),
            };
            (field, shown)
        })
        .collect()
}

/// Each field's default as its flag's help shows it: the plain one, and that of each choice
/// with defaults of its own where it differs (`5000; with --game rapier: 1000`).
pub fn shown_defaults<T: Task>() -> Vec<(String, String)> {
    let others: Vec<_> = T::other_defaults()
        .into_iter()
        .map(|other| (other.field, other.when(), help_defaults_of(&other.config)))
        .collect();
    help_defaults::<T::Config>()
        .into_iter()
        .map(|(field, plain)| {
            let mut shown = plain.clone();
            for (chosen, when, defaults) in &others {
                let own = defaults.iter().find(|(f, v)| *f == field && *v != plain);
                if let Some((_, own)) = own.filter(|_| field != *chosen) {
                    shown = format!("{shown}; with {when}: {own}");
                }
            }
            (field, shown)
        })
        .collect()
}

/// Adds `[default: ...]`, from the task's `Default`, to the help of every flag that sets a
/// field of its configuration: defaults are written once, in the code that uses them.
pub fn with_defaults<T: Task>(mut command: clap::Command) -> clap::Command {
    for (field, shown) in shown_defaults::<T>() {
        let id = field.clone();
        if command.get_arguments().any(|a| a.get_id() == id.as_str()) {
            command = command.mut_arg(id, |arg| {
                let help = arg.get_help().map(ToString::to_string).unwrap_or_default();
                arg.help(
                    format!("{help} [default: {shown}]")
                        .trim_start()
                        .to_string(),
                )
            });
        }
    }
    command
}

/// The command line with task `T`'s defaults in the help of its settings' flags, wherever
/// they stand: `mario`, `sweep mario`, `frames mario`.
pub fn with_task_defaults<T: Task>(command: clap::Command) -> clap::Command {
    command
        .mut_subcommand(T::NAME, with_defaults::<T>)
        .mut_subcommand("sweep", |sweep| {
            sweep.mut_subcommand(T::NAME, with_defaults::<T>)
        })
        .mut_subcommand("frames", |frames| {
            frames.mut_subcommand(T::NAME, |c| {
                with_defaults::<T>(c).mut_arg("decisions", |arg| {
                    let help = arg.get_help().map(ToString::to_string).unwrap_or_default();
                    arg.help(format!("{help} [default: {}]", T::FRAMES_DECISIONS))
                })
            })
        })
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
        assert_eq!(plan.train().test, Budget::Episodes(400));
    }
}
