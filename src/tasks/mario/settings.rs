//! The `mario` task's settings: `MarioConfig` (what `config.toml` holds and the flags set),
//! the choices it names (games, generators, level formats, experts, solvers) and the names
//! they no longer take.

use std::path::PathBuf;

use anyhow::Result;
use learners::SvmParams;
use platformer::generator::{StageGenerator, TOP_DIFFICULTY};
use platformer::level_file::{LevelFormat, ReadFormat};
use platformer::planner::Planner;

use serde::{Deserialize, Serialize};

use imitation::{MixtureDraw, Update};
use crate::config::{named_value, Required, Retired, RetiringParser};

/// The games of the lab, as an error about an old name lists them.
macro_rules! the_games {
    () => {
        "the games are `framework` (the Mario AI Framework's game) and `rapier` (the lab's \
         physics platformer, which replaces the old one)"
    };
}

/// What `game` no longer takes.
pub(super) const RETIRED_GAMES: &[Retired] = &[(
    "ours",
    concat!("the lab's old platformer was removed; ", the_games!()),
)];

/// What `generator` no longer takes.
pub(super) const RETIRED_GENERATORS: &[Retired] = &[(
    "ours",
    concat!(
        "the lab's old generator was removed with the lab's old platformer (",
        the_games!(),
        "); the generator is `comp2009`, the 2009 Mario AI competition's"
    ),
)];

/// What a level format choice no longer takes.
pub(super) const RETIRED_FORMATS: &[Retired] = &[(
    "ours",
    "the lab's own level format is called `lab` now (`auto` tells it by its header line)",
)];

/// The game seconds a stage may last: what `time_limit` takes, and the `--time-limit` flags
/// of `expert mario` and `bench planner` (the framework's timer counts to 999).
pub const TIME_LIMIT_RANGE: std::ops::RangeInclusive<u32> = 1..=999;

/// A choice's name, as its flag and a configuration file write it (`fire`, `framework`).
pub fn choice_name<E: clap::ValueEnum>(choice: &E) -> String {
    choice
        .to_possible_value()
        .map_or_else(String::new, |v| v.get_name().to_string())
}

/// The names a choice takes, in its order (`small`, `big`, `fire`).
pub fn choice_names<E: clap::ValueEnum>() -> Vec<String> {
    E::value_variants().iter().map(choice_name).collect()
}

/// The choice `name` names, if one does.
pub fn choice_named<E: clap::ValueEnum>(name: &str) -> Option<E> {
    E::from_str(name, false).ok()
}

/// The time limit's flag parser, over [`TIME_LIMIT_RANGE`].
pub fn time_limit_parser() -> clap::builder::RangedI64ValueParser<u32> {
    let (low, high) = TIME_LIMIT_RANGE.into_inner();
    clap::value_parser!(u32).range(i64::from(low)..=i64::from(high))
}

/// Which game the `mario` task plays (a variant a game; the lab's old platformer, `ours`,
/// was removed, and `rapier`, the lab's physics platformer, replaces it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Game {
    /// The Mario AI Framework's game, tick for tick (docs/framework-mario.md).
    #[default]
    Framework,
    /// The lab's physics platformer on rapier2d (docs/platformer.md).
    Rapier,
}

impl<'de> Deserialize<'de> for Game {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Game, D::Error> {
        named_value(deserializer, RETIRED_GAMES)
    }
}

impl Game {
    /// The flag's parser: the games' names, and a clear error for the old platformer's.
    pub fn parser() -> RetiringParser<Game> {
        RetiringParser::new(RETIRED_GAMES)
    }

    /// The game in a few words, for titles and tables.
    pub fn describe(self) -> &'static str {
        match self {
            Game::Framework => "the framework's game",
            Game::Rapier => "the Rapier game",
        }
    }
}

/// The planner for `game`: `budget` children a decision, or the game's own number
/// ([`platformer::planner::FRAMEWORK_BUDGET`], [`platformer::rapier::env::RAPIER_BUDGET`];
/// docs/platformer.md).
pub fn planner_budget_help(lead: &str) -> String {
    use platformer::{planner::FRAMEWORK_BUDGET, rapier::env::RAPIER_BUDGET};
    format!(
        "{lead} (unset: the game's own, {FRAMEWORK_BUDGET} on the framework's game, \
         {RAPIER_BUDGET} on the Rapier game)"
    )
}

/// The planner for `game`: `budget` children a decision, or the game's own number
/// ([`planner_budget_help`] says which).
pub fn game_planner(game: Game, budget: Option<u64>) -> Planner {
    let planner = match game {
        Game::Framework => Planner::default(),
        Game::Rapier => platformer::rapier::env::planner(),
    };
    Planner {
        budget: budget.map_or(planner.budget, |b| b as usize),
        ..planner
    }
}

/// The Rapier game's power for a start power: it has no fire flower, so fire starts big.
pub fn rapier_power(power: StartPower) -> platformer::rapier::Power {
    match power {
        StartPower::Small => platformer::rapier::Power::Small,
        StartPower::Big | StartPower::Fire => platformer::rapier::Power::Big,
    }
}

/// The flag's parser of generators (`platformer`'s [`StageGenerator`]): their names, and a
/// clear error for the old one's.
pub fn generator_parser() -> RetiringParser<StageGenerator> {
    RetiringParser::new(RETIRED_GENERATORS)
}

/// A configuration file's generator, refusing the old one's name by its message.
fn generator_named<'de, D: serde::Deserializer<'de>>(d: D) -> Result<StageGenerator, D::Error> {
    named_value(d, RETIRED_GENERATORS)
}

/// Who labels the `mario` task's states.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum MarioExpert {
    /// The search-based planner, with the whole state.
    #[default]
    Planner,
    /// A person at a browser, with the planner beside them for comparison.
    Person,
}

/// What each new member of SMILe's and SEARN's mixtures is fitted on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum MixtureFitChoice {
    /// Its own iteration's data, as the algorithms define it.
    #[default]
    Iteration,
    /// Every iteration's data so far (an experiment: docs/paper-stages.md).
    Aggregate,
}

/// The fields a `mario` configuration file must set: a file from before the framework's game
/// or the 2009 generator left them out, and meant the lab's old platformer or generator by it
/// (both removed), so no default may stand in.
pub(super) const MARIO_REQUIRED: &[Required] = &[
    (
        "game",
        concat!(
            "a configuration without it is from before the Mario AI Framework's game, and \
             played the lab's old platformer, which was removed; ",
            the_games!(),
            ": set `game = \"framework\"`"
        ),
    ),
    (
        "generator",
        concat!(
            "a configuration without it is from before the 2009 generator, and drew the stages \
             of the lab's old generator, removed with the lab's old platformer (",
            the_games!(),
            "): set `generator = \"comp2009\"` (`comp2009`, the 2009 competition's, is the one \
             generator)"
        ),
    ),
];

/// How the 4 button SVMs are trained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum SvmSolver {
    /// Stochastic gradient descent, as the paper.
    Sgd,
    /// Dual coordinate descent to the exact optimum of the same objective.
    Dual,
}

/// The player's power state when a stage starts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum StartPower {
    /// One hit kills.
    Small,
    /// Two hits kill.
    Big,
    /// Three hits kill (fire, then big, then small), and speed throws fireballs: the Mario AI
    /// Benchmark's default (`-mm 2`), which the paper's experiment ran on, and the lab's.
    #[default]
    Fire,
}

impl StartPower {
    /// The power state as the games number it: 0 small, 1 big, 2 fire.
    pub fn rank(self) -> u8 {
        match self {
            StartPower::Small => 0,
            StartPower::Big => 1,
            StartPower::Fire => 2,
        }
    }
}

/// The flag's parser of the formats to read a level file in (`platformer`'s [`ReadFormat`]):
/// their names, and a clear error for the old name of the lab's.
pub fn read_format_parser() -> RetiringParser<ReadFormat> {
    RetiringParser::new(RETIRED_FORMATS)
}

/// A configuration file's level format, refusing the old name of the lab's by its message.
fn read_format_named<'de, D: serde::Deserializer<'de>>(d: D) -> Result<ReadFormat, D::Error> {
    named_value(d, RETIRED_FORMATS)
}

/// The flag's parser of the formats `level mario` writes (`platformer`'s [`LevelFormat`]):
/// their names, and a clear error for the old name of the lab's.
pub fn written_format_parser() -> RetiringParser<LevelFormat> {
    RetiringParser::new(RETIRED_FORMATS)
}

/// How `mario --levels DIR` split the folder's level files, recorded when the run started.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LevelSplit {
    /// The files training episodes draw from.
    pub train: Vec<PathBuf>,
    /// The files validation episodes play, each once.
    pub validation: Vec<PathBuf>,
    /// The files test episodes play, each once.
    pub test: Vec<PathBuf>,
    /// A fingerprint of every file's content (resuming refuses a changed one).
    pub hash: String,
}

impl MarioConfig {
    /// The Rapier game's defaults: a run of the seven algorithms that fits in 15 minutes on a
    /// 2-core machine (its planner's labels cost several times the framework game's, whose
    /// protocol would take hours here), on stages with every kind of object (difficulty 4 and
    /// up), with no disagreement roll-outs (a planner search at every state of a test stage);
    /// docs/platformer.md has the runs that chose them.
    pub fn rapier_default() -> MarioConfig {
        MarioConfig {
            game: Game::Rapier,
            iterations: 12,
            points: 800,
            difficulty: 5,
            eval_stages: 60,
            validation_stages: 20,
            diagnostic_stages: 0,
            ..MarioConfig::default()
        }
    }
}

/// The experiment's settings, as written to `config.toml`, and (but the recorded hashes and
/// split) its flags: each declared once, with its default and the one sentence that is both its
/// doc and its help ([`settings_derive`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, settings_derive::Settings)]
#[settings(flags = MarioFlags)]
#[serde(deny_unknown_fields, default)]
pub struct MarioConfig {
    /// Algorithms, comma-separated: sup, dagger, dagger:P, smile:A, searn:A, forward, hg-dagger,
    /// hg-dagger:M, ensemble-dagger, ensemble-dagger:S (docs/algorithms.md)
    #[setting(
        default = "sup,smile:0.1,searn:0.4,searn:1.0,dagger,dagger:0.5,dagger:0.9"
            .split(',')
            .map(String::from)
            .collect(),
        arg(value_delimiter = ',')
    )]
    pub algos: Vec<String>,
    /// Training iterations.
    #[setting(default = 20)]
    pub iterations: u32,
    /// Labelled decisions collected per iteration.
    #[setting(default = 5_000)]
    pub points: u64,
    /// Difficulty of the generated stages, 0 to 10.
    #[setting(default = 1, arg(value_parser = clap::value_parser!(u32).range(0..=i64::from(TOP_DIFFICULTY))))]
    pub difficulty: u32,
    /// Test stages scored for every iteration's policy (the same stages for every algorithm).
    #[setting(default = 400)]
    pub eval_stages: u64,
    /// Validation stages on which DAgger picks its best iteration.
    #[setting(default = 100)]
    pub validation_stages: u64,
    /// Test stages replayed with the planner labelling every state, by each iteration's policy
    /// and by the planner, to measure the policy's disagreement with it (0: not measured; at
    /// most `eval_stages` are used).
    #[setting(default = 8)]
    pub diagnostic_stages: u64,
    /// Game seconds a stage lasts.
    #[setting(default = 60)]
    pub time_limit: u32,
    /// The player's power state when a stage starts: small, big or fire.
    #[setting(default = StartPower::default(), arg(value_enum))]
    pub start_power: StartPower,
    /// The game: framework (the Mario AI Framework's, tick for tick; decisions of 7 ticks, the
    /// time limit on its timer) or rapier (the lab's physics platformer; decisions of 6 steps,
    /// fire starts big; the lab's old platformer, `ours`, was removed).
    // A configuration file must set it (`MARIO_REQUIRED`): one without it is from before the
    // framework's game, and meant the old platformer.
    #[setting(default = Game::default(), arg(value_parser = Game::parser()))]
    pub game: Game,
    /// The stages' generator: comp2009 (the 2009 Mario AI competition's, the paper's; the
    /// lab's old generator, `ours`, was removed).
    // A configuration file must set it (`MARIO_REQUIRED`): one without it is from before the
    // 2009 generator, and meant the old one.
    #[setting(default = StageGenerator::default(), arg(value_parser = generator_parser()))]
    #[serde(deserialize_with = "generator_named")]
    pub generator: StageGenerator,
    /// The run's seed.
    #[setting(default = 1)]
    pub seed: u64,
    /// The seed of the validation and test stages, when not `seed` (`--seeds` runs share
    /// them).
    #[setting(default = None, optional)]
    pub eval_seed: Option<u64>,
    /// A level file to play in every episode instead of generated stages.
    #[setting(default = None, optional, clears(level_hash))]
    pub level: Option<PathBuf>,
    /// The level file's content hash, recorded when the run started (resuming refuses a
    /// level that has changed since).
    #[setting(default = None, no_flag)]
    pub level_hash: Option<String>,
    /// A folder of level files (.txt, in it and its sub-folders) to train, validate and test
    /// on instead of generated stages (split by a shuffle seeded by `seed`: a fifth each for
    /// validation and test, at least one file each).
    #[setting(default = None, optional, clears(level_split), arg(conflicts_with = "level"))]
    pub levels: Option<PathBuf>,
    /// The level file's format: auto (from its content), lab (the lab's own) or marioai (the
    /// Mario AI Framework's).
    #[setting(default = ReadFormat::Auto, arg(value_parser = read_format_parser()))]
    #[serde(deserialize_with = "read_format_named")]
    pub level_format: ReadFormat,
    /// The SVMs' regularisation.
    #[setting(default = SvmParams::DEFAULT_LAMBDA)]
    pub svm_lambda: f64,
    /// Start each SVM fit on a grown aggregate from the last fit's weights (SGD only; true or
    /// false).
    #[setting(default = false)]
    pub svm_warm_start: bool,
    /// How the SVMs are trained: dual (exact) or sgd (as the paper).
    #[setting(default = SvmSolver::Dual, arg(value_enum))]
    pub svm_solver: SvmSolver,
    /// The dual solver's stopping tolerance: the spread of its projected gradients (4: chosen
    /// by the scores it gives, a third of 1.0's run time; LIBLINEAR's own default is 0.1).
    #[setting(default = 4.0)]
    pub svm_dual_tolerance: f64,
    /// Old rows the dual solver revisits per new row when it updates online (`--update
    /// online`; 0: only the new rows).
    #[setting(default = SvmParams::default().online_replay)]
    pub svm_online_replay: u32,
    /// How much a pressed jump counts against a released one in the jump button's SVM (4: a
    /// missed take-off costs more than a needless hop; 1: the paper's plain SVM). With the
    /// dual solver it only bounds a pressed row's dual variable: at the default tolerance 4
    /// the policies came out the same with 1 (docs/paper-stages.md).
    #[setting(default = 4.0)]
    pub svm_jump_weight: f64,
    /// The planner's children simulated per decision (unset: the game's own).
    #[setting(default = None, optional, arg(help = planner_budget_help("The planner's children simulated per decision")))]
    pub planner_budget: Option<u64>,
    /// The Rapier game's gravity, a scale of its default (0.25 to 4).
    #[setting(default = 1.0)]
    pub gravity: f64,
    /// The Rapier game's friction on objects and terrain, a scale of its default (0 to 4).
    #[setting(default = 1.0)]
    pub friction: f64,
    /// The Rapier game's objects' mass (crates, planks, boulders), a scale (0.1 to 10).
    #[setting(default = 1.0)]
    pub mass: f64,
    /// Who labels the states: the planner, or a person (you, at the page `--listen`
    /// serves; the planner answers beside you for the report, and no disagreement
    /// roll-outs are played).
    #[setting(default = MarioExpert::Planner, arg(value_enum))]
    pub expert: MarioExpert,
    /// When SMILe's and SEARN's mixtures draw who acts: decision (their definitions) or
    /// episode (an experiment).
    #[setting(default = MixtureDraw::default(), arg(value_enum))]
    pub mixture_draw: MixtureDraw,
    /// What their new members are fitted on: iteration (their definitions) or aggregate (an
    /// experiment).
    #[setting(default = MixtureFitChoice::default(), arg(value_enum))]
    pub mixture_fit: MixtureFitChoice,
    /// How supervised learning and DAgger fit each iteration: refit (on all the data so far)
    /// or online (the last model updated with the new iteration's data alone).
    #[setting(default = Update::default(), arg(value_enum))]
    pub update: Update,
    /// How `levels` was split (recorded when the run starts).
    #[setting(default = None, no_flag)]
    pub level_split: Option<LevelSplit>,
}

