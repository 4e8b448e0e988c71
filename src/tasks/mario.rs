//! The `mario` task: the paper's Mario experiment on the platformer. Every algorithm trains
//! 4 independent linear SVMs (lambda 1e-4; solved exactly by dual coordinate descent, or by SGD
//! as in the paper) on the 27,152 features from the planner's labels, and is scored by the
//! distance its policy travels on test stages.

use std::path::PathBuf;

use anyhow::{Context, Result};
use learners::{LinearSvm, Solver, SvmParams};
use platformer::draw;
use platformer::framework::{FrameworkEnv, Map, Maps};
use platformer::generator::TOP_DIFFICULTY;
use platformer::planner::Planner;

use platformer::games::{MarioEnv, MarioEpisode};
use serde::{Deserialize, Serialize};

use super::stages::parse_difficulties;
use super::{Axis, Count, Frame, FramesReport, Parts, Protocol, Task, UpdateChoice};
use crate::config::{self, named_value, OtherDefaults, Required, Retired, RetiringParser};
use crate::person::{Person, Sitting, Teacher};

/// The games of the lab, as an error about an old name lists them.
macro_rules! the_games {
    () => {
        "the games are `framework` (the Mario AI Framework's game) and `rapier` (the lab's \
         physics platformer, which replaces the old one)"
    };
}

/// What `game` no longer takes.
const RETIRED_GAMES: &[Retired] = &[(
    "ours",
    concat!("the lab's old platformer was removed; ", the_games!()),
)];

/// What `generator` no longer takes.
const RETIRED_GENERATORS: &[Retired] = &[(
    "ours",
    concat!(
        "the lab's old generator was removed with the lab's old platformer (",
        the_games!(),
        "); the generator is `comp2009`, the 2009 Mario AI competition's"
    ),
)];

/// What a level format choice no longer takes.
const RETIRED_FORMATS: &[Retired] = &[(
    "ours",
    "the lab's own level format is called `lab` now (`auto` tells it by its header line)",
)];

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

/// The planner for `game`: `budget` children a decision, or the game's own number (6000 on
/// the framework's game, 800 on the Rapier game, whose clone and step cost about a hundred
/// times more; docs/platformer.md).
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

/// Which generator draws the `mario` task's stages.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum GeneratorChoice {
    /// The 2009 Mario AI competition's (the paper's stages; `platformer::comp2009`).
    #[default]
    Comp2009,
}

impl<'de> Deserialize<'de> for GeneratorChoice {
    fn deserialize<D: serde::Deserializer<'de>>(
        deserializer: D,
    ) -> Result<GeneratorChoice, D::Error> {
        named_value(deserializer, RETIRED_GENERATORS)
    }
}

impl GeneratorChoice {
    /// The platformer's generator.
    pub fn generator(self) -> platformer::generator::StageGenerator {
        use platformer::generator::StageGenerator;
        match self {
            GeneratorChoice::Comp2009 => StageGenerator::Comp2009,
        }
    }

    /// The flag's parser: the generators' names, and a clear error for the old one's.
    pub fn parser() -> RetiringParser<GeneratorChoice> {
        RetiringParser::new(RETIRED_GENERATORS)
    }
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

/// When SMILe's and SEARN's mixtures draw who acts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum MixtureDrawChoice {
    /// At every decision, as the algorithms define their mixtures.
    #[default]
    Decision,
    /// Once per episode (an experiment: docs/paper-stages.md).
    Episode,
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
const MARIO_REQUIRED: &[Required] = &[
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

/// The format of a level file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum LevelFormatChoice {
    /// Detected from the content: the lab's starts with `dagger-lab level 1`.
    #[default]
    Auto,
    /// The lab's own (levels/README.md).
    Lab,
    /// The Mario AI Framework's.
    Marioai,
}

impl<'de> Deserialize<'de> for LevelFormatChoice {
    fn deserialize<D: serde::Deserializer<'de>>(
        deserializer: D,
    ) -> Result<LevelFormatChoice, D::Error> {
        named_value(deserializer, RETIRED_FORMATS)
    }
}

impl LevelFormatChoice {
    /// The format to read, `None` to detect it.
    pub fn format(self) -> Option<platformer::level_file::LevelFormat> {
        use platformer::level_file::LevelFormat;
        match self {
            LevelFormatChoice::Auto => None,
            LevelFormatChoice::Lab => Some(LevelFormat::Lab),
            LevelFormatChoice::Marioai => Some(LevelFormat::MarioAi),
        }
    }

    /// The flag's parser: the formats' names, and a clear error for the old name of the
    /// lab's.
    pub fn parser() -> RetiringParser<LevelFormatChoice> {
        RetiringParser::new(RETIRED_FORMATS)
    }
}

/// The format `level mario` writes a stage in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum WrittenFormat {
    /// The lab's own (`levels/README.md`).
    Lab,
    /// The Mario AI Framework's text grid (rows top to bottom, `M` start, `F` exit, enemies as
    /// its letters).
    Marioai,
}

impl WrittenFormat {
    /// The flag's parser: the formats' names, and a clear error for the old name of the
    /// lab's.
    pub fn parser() -> RetiringParser<WrittenFormat> {
        RetiringParser::new(RETIRED_FORMATS)
    }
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
    /// Algorithms, comma-separated: sup, dagger, dagger:P, smile:A, searn:A, forward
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
    #[setting(default = GeneratorChoice::default(), arg(value_parser = GeneratorChoice::parser()))]
    pub generator: GeneratorChoice,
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
    #[setting(default = LevelFormatChoice::Auto, arg(value_parser = LevelFormatChoice::parser()))]
    pub level_format: LevelFormatChoice,
    /// The SVMs' regularisation.
    #[setting(default = 1e-4)]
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
    /// The planner's children simulated per decision (unset: the game's own, 6000 on the
    /// framework's game, 800 on the Rapier game).
    #[setting(default = None, optional)]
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
    #[setting(default = MixtureDrawChoice::default(), arg(value_enum))]
    pub mixture_draw: MixtureDrawChoice,
    /// What their new members are fitted on: iteration (their definitions) or aggregate (an
    /// experiment).
    #[setting(default = MixtureFitChoice::default(), arg(value_enum))]
    pub mixture_fit: MixtureFitChoice,
    /// How supervised learning and DAgger fit each iteration: refit (on all the data so far)
    /// or online (the last model updated with the new iteration's data alone).
    #[setting(default = UpdateChoice::default(), arg(value_enum))]
    pub update: UpdateChoice,
    /// How `levels` was split (recorded when the run starts).
    #[setting(default = None, no_flag)]
    pub level_split: Option<LevelSplit>,
}

/// The paper's Mario experiment.
#[derive(Debug)]
pub struct Mario;

impl Task for Mario {
    const NAME: &'static str = "mario";
    const ABOUT: &'static str =
        "The paper's Mario experiment on the platformer (learning curves, policies, config)";
    const SWEEP_ABOUT: &'static str =
        "The Mario experiment at each difficulty (every `mario` flag applies to each)";
    const FRAMES_ABOUT: &'static str =
        "The Mario game's screen with its HUD (256 pixels wide), one frame per decision";
    const Y_LABEL: &'static str = "distance travelled";
    const TEST_EPISODES: &'static str = "test stages";
    type Config = MarioConfig;
    const REQUIRED_FIELDS: &'static [Required] = MARIO_REQUIRED;
    type Flags = MarioFlags;
    fn other_defaults() -> Vec<OtherDefaults<MarioConfig>> {
        vec![OtherDefaults {
            field: "game",
            config: MarioConfig::rapier_default(),
        }]
    }
    type Env = MarioEnv;
    type Expert = Teacher<MarioEnv, Planner>;
    type Learner = LinearSvm;

    fn protocol(c: &MarioConfig) -> Protocol<'_> {
        let count = |field, value, max| Count { field, value, max };
        Protocol {
            algos: &c.algos,
            iterations: c.iterations,
            budget: count("points", c.points, 10_000_000),
            budget_is_points: true,
            test: count("eval_stages", c.eval_stages, 100_000),
            validation: count("validation_stages", c.validation_stages, 100_000),
            // A person is not asked to label the test stages' states as well.
            diagnostics: (c.expert == MarioExpert::Planner)
                .then(|| count("diagnostic_stages", c.diagnostic_stages, 100_000)),
            seed: c.seed,
            eval_seed: c.eval_seed,
            mixture: imitation::MixtureRule {
                draw: match c.mixture_draw {
                    MixtureDrawChoice::Decision => imitation::MixtureDraw::Decision,
                    MixtureDrawChoice::Episode => imitation::MixtureDraw::Episode,
                },
                fit_on_aggregate: c.mixture_fit == MixtureFitChoice::Aggregate,
            },
            update: c.update.update(),
        }
    }

    fn set_seeds(c: &mut MarioConfig, seed: u64, eval_seed: Option<u64>) {
        (c.seed, c.eval_seed) = (seed, eval_seed);
    }

    fn check(c: &MarioConfig, source: &str) -> Result<()> {
        let bad = |field: &str, expected: &str, found: String| {
            Err(config::out_of_range(source, field, expected, found))
        };
        if c.difficulty > TOP_DIFFICULTY {
            return bad(
                "difficulty",
                &format!("0 to {TOP_DIFFICULTY}"),
                c.difficulty.to_string(),
            );
        }
        if !(1..=999).contains(&c.time_limit) {
            return bad("time_limit", "1 to 999 seconds", c.time_limit.to_string());
        }
        for (field, value) in [
            ("svm_lambda", c.svm_lambda),
            ("svm_dual_tolerance", c.svm_dual_tolerance),
            ("svm_jump_weight", c.svm_jump_weight),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return bad(field, "a positive number", value.to_string());
            }
        }
        if c.level_split.is_some() && c.levels.is_none() {
            return bad(
                "level_split",
                "unset when `levels` is unset (it is the split of a folder of level files)",
                "a split".into(),
            );
        }
        if c.level.is_some() && c.levels.is_some() {
            return bad(
                "levels",
                "unset when `level` is set (one level file, or a folder of them)",
                format!("{:?}", c.levels.as_ref().map(|p| p.display().to_string())),
            );
        }
        if let Some(budget) = c.planner_budget.filter(|b| !(10..=10_000_000).contains(b)) {
            return bad("planner_budget", "10 to 10000000", budget.to_string());
        }
        // The given f64s, not `physics(c)`'s f32 copies: a value that rounds into range in f32
        // is still out of range as written.
        for (field, _, least, most) in physics(c).ranges() {
            let given = match field {
                "gravity" => c.gravity,
                "friction" => c.friction,
                _ => c.mass,
            };
            if !(given.is_finite() && (f64::from(least)..=f64::from(most)).contains(&given)) {
                return bad(field, &format!("{least} to {most}"), given.to_string());
            }
            if c.game == Game::Framework && given != 1.0 {
                return bad(
                    field,
                    "1 on the framework's game (its physics is the framework's; the scales are \
                     the Rapier game's, `game = \"rapier\"`)",
                    given.to_string(),
                );
            }
        }
        if c.game == Game::Rapier && c.level_format == LevelFormatChoice::Marioai {
            return bad(
                "level_format",
                "auto or lab on the Rapier game (it plays its own stage files, not the Mario AI \
                 Framework's)",
                "marioai".into(),
            );
        }
        Ok(())
    }

    fn build(c: &MarioConfig) -> Result<Parts<Mario>> {
        let env = match c.game {
            Game::Framework => MarioEnv::Framework(framework_env(c)?),
            Game::Rapier => MarioEnv::Rapier(rapier_env(c)?),
        };
        let planner = game_planner(c.game, c.planner_budget);
        let expert = match c.expert {
            MarioExpert::Planner => Teacher::Machine(planner),
            MarioExpert::Person => Teacher::Person(Box::new(Person::new(planner, Mario::picture))),
        };
        let learner = LinearSvm {
            params: SvmParams {
                lambda: c.svm_lambda,
                warm_start: c.svm_warm_start,
                online_replay: c.svm_online_replay,
                ..SvmParams::default()
            },
            solver: match c.svm_solver {
                SvmSolver::Sgd => Solver::Sgd,
                SvmSolver::Dual => Solver::Dual {
                    max_passes: 1000,
                    eps: c.svm_dual_tolerance,
                },
            },
            positive_weights: {
                let mut weights = [1.0; learners::svm::WEIGHTED_BUTTONS];
                weights[platformer::Buttons::JUMP_BIT] = c.svm_jump_weight;
                weights
            },
        };
        Ok(Parts {
            env,
            expert,
            learner,
        })
    }

    fn pin_inputs(c: &mut MarioConfig) -> Result<()> {
        if let Some(level) = c.level.as_ref().filter(|l| l.is_file()) {
            let (path, hash) = super::pin(level)?;
            (c.level, c.level_hash) = (Some(path), Some(hash));
        }
        // Derived again for every new run, so that a configuration read from another run
        // (`--config run/config.toml --seed 2`) gets its own seed's split.
        if let Some(levels) = &c.levels {
            // Recorded by its real path, not as typed (`../two/../lv`), for any resume.
            let real = levels
                .canonicalize()
                .with_context(|| format!("--levels {}: cannot resolve", levels.display()))?;
            c.levels = Some(real);
            c.level_split = Some(split_levels(c)?);
        }
        Ok(())
    }

    fn title(c: &MarioConfig) -> String {
        match (&c.level, &c.levels) {
            (Some(level), _) => format!("Mario, {}", level.display()),
            (None, Some(levels)) => format!("Mario, the levels of {}", levels.display()),
            (None, None) => format!(
                "Mario ({}), {} stages, difficulty {}",
                c.game.describe(),
                match (c.game, c.generator) {
                    (Game::Rapier, _) => "generated",
                    (Game::Framework, GeneratorChoice::Comp2009) => "2009",
                },
                c.difficulty
            ),
        }
    }

    const EXPERT_NAME: &'static str = "the planner";

    fn person(expert: &Self::Expert) -> Option<&dyn Sitting> {
        expert.sitting()
    }

    fn picture(_: &MarioEnv, state: &MarioEpisode) -> Result<Frame> {
        let image = state.draw();
        super::frame(image.width as u32, image.height as u32, image.pixels)
    }

    // The framework's game: 6 of its 7 ticks a decision, 28.6 frames a second; the Rapier
    // game: its 6 steps a decision, 30 a second.
    const FRAMES_PER_DECISION: u32 = 6;

    fn pictures_between(
        _: &MarioEnv,
        state: &MarioEpisode,
        action: &imitation::Action,
    ) -> Result<Vec<Frame>> {
        let imitation::Action::Buttons(bits) = *action else {
            anyhow::bail!("the platformer takes button actions, not {action:?}");
        };
        let buttons = platformer::Buttons::from_bits(bits);
        let mut pictures = Vec::new();
        let mut keep = |image: draw::Image| -> Result<()> {
            pictures.push(super::frame(
                image.width as u32,
                image.height as u32,
                image.pixels,
            )?);
            Ok(())
        };
        match state {
            MarioEpisode::Framework(s) => {
                // The decision's later ticks but the middle one, so that a decision is
                // FRAMES_PER_DECISION frames (in its 210 ms, 28.6 a second).
                use platformer::framework::TICKS_PER_DECISION;
                // The decision's own frame and all later ticks but one.
                debug_assert_eq!(TICKS_PER_DECISION - 1, Self::FRAMES_PER_DECISION);
                let skipped = TICKS_PER_DECISION / 2;
                let mut world = s.play.world;
                let keys = platformer::framework::keys(buttons);
                for tick in 1..TICKS_PER_DECISION {
                    world.tick(&s.map, keys);
                    if world.status != platformer::framework::Status::Running {
                        break;
                    }
                    if tick != skipped {
                        keep(platformer::framework::draw::draw(&s.map, &world))?;
                    }
                }
            }
            MarioEpisode::Rapier(s) => {
                // The decision's later steps: with its own frame, its 6 steps in 6 frames (30
                // a second).
                use platformer::rapier::STEPS_PER_DECISION;
                debug_assert_eq!(STEPS_PER_DECISION, Self::FRAMES_PER_DECISION);
                let mut world = s.world.clone();
                for _ in 1..STEPS_PER_DECISION {
                    world.step(buttons);
                    if world.is_over() {
                        break;
                    }
                    keep(platformer::rapier::draw::draw(&s.stage, &world))?;
                }
            }
        }
        Ok(pictures)
    }

    fn frames_report(_: &MarioEnv, state: &MarioEpisode) -> FramesReport {
        let (subject, ending) = match state {
            MarioEpisode::Rapier(s) => (
                s.stage.level.name.clone(),
                format!(
                    ": {} at distance {:.0} of {:.0}",
                    s.ending().unwrap_or("playing"),
                    s.distance(),
                    s.stage_length()
                ),
            ),
            MarioEpisode::Framework(s) => (
                s.map.name.clone(),
                format!(
                    ": {} at distance {:.0} of {:.0}",
                    s.ending().unwrap_or("playing"),
                    s.play.distance(&s.map),
                    s.map.length()
                ),
            ),
        };
        FramesReport {
            subject,
            verb: "played",
            ending,
        }
    }

    fn axis() -> Axis<MarioConfig> {
        Axis {
            column: "difficulty",
            field: "difficulty",
            flag: "difficulties",
            value_name: "DIFFICULTIES",
            help: "Difficulties: a list (0,5,10) or a range (0-10) [default: 0-10]",
            parse: |text| {
                Ok(parse_difficulties(text)?
                    .0
                    .iter()
                    .map(u32::to_string)
                    .collect())
            },
            default: || (0..=TOP_DIFFICULTY).map(|d| d.to_string()).collect(),
            set: |c, value| {
                c.difficulty = value.parse().context("a difficulty")?;
                Ok(())
            },
            x: |value| value.parse().ok(),
            x_label: "difficulty",
            title: |y_label, _| format!("{y_label} of the returned policies by difficulty"),
            inert: |c| {
                if c.level.is_some() {
                    Some("--level plays one level file in every episode")
                } else if c.levels.is_some() {
                    Some("--levels plays the folder's level files")
                } else {
                    None
                }
            },
        }
    }

    fn axes() -> Vec<Axis<MarioConfig>> {
        vec![Self::axis(), gravity_axis()]
    }
}

/// The Rapier game's physics scales in `c`.
fn physics(c: &MarioConfig) -> platformer::rapier::Physics {
    platformer::rapier::Physics {
        gravity: c.gravity as f32,
        friction: c.friction as f32,
        mass: c.mass as f32,
    }
}

/// A sweep over the Rapier game's gravity scale: a setting only a physics engine gives.
fn gravity_axis() -> Axis<MarioConfig> {
    Axis {
        column: "gravity",
        field: "gravity",
        flag: "gravities",
        value_name: "SCALES",
        help: "The Rapier game's gravity scales (0.25 to 4), a list (0.5,1,2) [default: \
               0.5,0.75,1,1.5,2]; `--game rapier` only",
        parse: parse_gravities,
        default: || {
            ["0.5", "0.75", "1", "1.5", "2"]
                .map(String::from)
                .to_vec()
        },
        set: |c, value| {
            c.gravity = value.parse().context("a gravity scale")?;
            Ok(())
        },
        x: |_| None,
        x_label: "gravity scale",
        title: |y_label, values| {
            format!(
                "{y_label} of the returned policies by gravity scale ({})",
                values.join(", ")
            )
        },
        inert: |c| {
            (c.game != Game::Rapier)
                .then_some("gravity is the Rapier game's (give --game rapier)")
        },
    }
}

/// Gravity scales, comma-separated, each written as the sweep writes it (`0.5`, not `.50`).
fn parse_gravities(text: &str) -> Result<Vec<String>, String> {
    let (least, most) = (0.25, 4.0);
    let mut values = Vec::new();
    for part in text.split(',') {
        let value: f64 = part
            .trim()
            .parse()
            .map_err(|_| format!("`{part}` is not a gravity scale (a number {least} to {most})"))?;
        if !(least..=most).contains(&value) {
            return Err(format!(
                "gravity scale {value} is out of range: expected {least} to {most}"
            ));
        }
        values.push(value.to_string());
    }
    Ok(values)
}

/// The Rapier game for `c`: generated stages, one stage file or a split folder of them, each
/// lasting `time_limit`.
fn rapier_env(c: &MarioConfig) -> Result<platformer::rapier::RapierEnv> {
    use platformer::rapier::{RapierEnv, RapierStages, Stage};
    use std::sync::Arc;
    let stages = match &c.level {
        None if c.levels.is_some() => {
            let split = checked_split(c)?;
            let read = |files: &[PathBuf]| -> Result<Vec<Arc<Stage>>> {
                files
                    .iter()
                    .map(|path| Ok(Arc::new(Stage::load(path)?)))
                    .collect()
            };
            RapierStages::Files {
                train: read(&split.train)?,
                validation: read(&split.validation)?,
                test: read(&split.test)?,
            }
        }
        Some(path) => {
            let bytes = imitation::files::read_pinned(path, c.level_hash.as_deref())
                .map_err(anyhow::Error::msg)?;
            let text = String::from_utf8_lossy(&bytes);
            RapierStages::Fixed(Arc::new(Stage::parse(&text, &path.display().to_string())?))
        }
        None => RapierStages::Generated {
            difficulty: c.difficulty,
        },
    };
    Ok(RapierEnv {
        stages,
        physics: physics(c),
        start_power: rapier_power(c.start_power),
        time_limit: Some(c.time_limit),
    })
}

/// The framework's game for `c`: generated stages, one level file or a split folder of them.
fn framework_env(c: &MarioConfig) -> Result<FrameworkEnv> {
    use std::sync::Arc;
    let maps = match &c.level {
        None if c.levels.is_some() => {
            let split = checked_split(c)?;
            let read = |files: &[PathBuf]| -> Result<Vec<Arc<Map>>> {
                files
                    .iter()
                    .map(|path| Ok(Arc::new(Map::load(path, c.level_format.format())?)))
                    .collect()
            };
            Maps::Files {
                train: read(&split.train)?,
                validation: read(&split.validation)?,
                test: read(&split.test)?,
            }
        }
        Some(path) => {
            let bytes = imitation::files::read_pinned(path, c.level_hash.as_deref())
                .map_err(anyhow::Error::msg)?;
            let text = String::from_utf8_lossy(&bytes);
            let name = path.display().to_string();
            Maps::Fixed(Arc::new(Map::parse_as(
                &text,
                &name,
                c.level_format.format(),
            )?))
        }
        None => Maps::Generated {
            difficulty: c.difficulty,
            generator: c.generator.generator(),
        },
    };
    Ok(FrameworkEnv {
        maps,
        seconds: c.time_limit as i32,
        start_power: c.start_power.rank(),
    })
}

/// The fewest level files `--levels` splits: 2 to test, 1 to validate, 1 to train on.
pub const MIN_LEVEL_FILES: usize = 4;

/// Splits the level files of `c.levels` by a shuffle seeded by `c.seed` (the rule below), by
/// real paths, with the fingerprint of their contents.
fn split_levels(c: &MarioConfig) -> Result<LevelSplit> {
    use rand::seq::SliceRandom;
    let dir = c.levels.as_ref().expect("called for a folder of levels");
    let mut files: Vec<PathBuf> = super::stages::level_files_under(dir)?
        .into_iter()
        .map(|p| p.canonicalize().unwrap_or(p))
        .collect();
    // The rule (docs/marioai-levels.md): a fifth of the files are the test split, at least 2
    // (a 95% interval needs two episodes), a fifth the validation split, at least 1, the rest
    // training; each test file is played once, at most `eval_stages` of them.
    if files.len() < MIN_LEVEL_FILES {
        anyhow::bail!(
            "{}: {} level files, and a split needs {MIN_LEVEL_FILES} at least (2 test files for \
             a 95% interval, 1 validation file, 1 training file)",
            dir.display(),
            files.len()
        );
    }
    files.shuffle(&mut imitation::seed::rng(
        c.seed,
        &[imitation::seed::salt::LEVEL_SPLIT],
    ));
    let test = files.split_off(files.len() - (files.len() / 5).max(2));
    let validation = files.split_off(files.len() - (files.len() / 5).max(1));
    let mut split = LevelSplit {
        train: files,
        validation,
        test,
        hash: String::new(),
    };
    split.hash = files_hash(&split)?;
    Ok(split)
}

/// The split of `c`'s folder of level files: the one its configuration recorded, or a new
/// one; refused if a file has changed since it was recorded, or if one file (by real path)
/// is in two places of it.
fn checked_split(c: &MarioConfig) -> Result<LevelSplit> {
    // The folder's split now; a recorded one must be it, file for file and byte for byte.
    let derived = split_levels(c)?;
    let split = c.level_split.as_ref().unwrap_or(&derived);
    let mut seen = std::collections::HashMap::new();
    for (part, files) in [
        ("train", &split.train),
        ("validation", &split.validation),
        ("test", &split.test),
    ] {
        for path in files {
            let real = path.canonicalize().unwrap_or_else(|_| path.clone());
            if let Some(other) = seen.insert(real.clone(), part) {
                anyhow::bail!(
                    "level_split: {} is in {other} and in {part} (the splits must not share a \
                     file); start a new run",
                    real.display()
                );
            }
        }
    }
    if c.level_split.is_some()
        && (&derived.train, &derived.validation, &derived.test)
            != (&split.train, &split.validation, &split.test)
    {
        anyhow::bail!(
            "level_split: not the split of `levels` ({}) with `seed` {}: the folder, its \
                 files or the seed changed since the run started, or the split was edited; \
                 start a new run",
            c.levels
                .as_deref()
                .unwrap_or(std::path::Path::new(""))
                .display(),
            c.seed
        );
    }
    // Same files, so the derived fingerprint is theirs as they are now.
    if derived.hash != split.hash {
        anyhow::bail!(
            "a level file of the split recorded in the configuration has changed \
             since the run started (level_split.hash); start a new run"
        );
    }
    Ok(split.clone())
}

/// A fingerprint of the contents of a split's files, in order.
fn files_hash(split: &LevelSplit) -> Result<String> {
    let mut all = Vec::new();
    for path in split
        .train
        .iter()
        .chain(&split.validation)
        .chain(&split.test)
    {
        let bytes = imitation::files::read_bounded(path, platformer::level::MAX_LEVEL_BYTES)
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        all.extend_from_slice(imitation::files::content_hash(&bytes).as_bytes());
    }
    Ok(imitation::files::content_hash(&all))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Random folders of level files with links among them (to files, to folders, back up to
    /// an ancestor, to the root): every split lists each real file once, in one part only.
    #[test]
    fn no_split_of_a_linked_folder_ever_shares_a_real_file() {
        use rand::Rng as _;
        let base = std::env::temp_dir().join(format!("dagger-lab-split-{}", std::process::id()));
        let level = "dagger-lab level 1\nname = t\ntime = 30\n---\n........\n........\n\
                     ........\n........\n........\n........\n.S....|.\n########\n";
        for case in 0..60u64 {
            let mut rng = imitation::seed::rng(case, &[7]);
            let root = base.join(format!("case-{case}"));
            let _ = std::fs::remove_dir_all(&root);
            let mut folders = vec![root.clone()];
            for k in 0..rng.random_range(0..4) {
                let parent = folders[rng.random_range(0..folders.len())].clone();
                folders.push(parent.join(format!("d{k}")));
            }
            for f in &folders {
                std::fs::create_dir_all(f).unwrap();
            }
            let mut files = Vec::new();
            for k in 0..rng.random_range(4..12) {
                let path = folders[rng.random_range(0..folders.len())].join(format!("{k}.txt"));
                std::fs::write(&path, level).unwrap();
                files.push(path);
            }
            for k in 0..rng.random_range(0..5) {
                let at = folders[rng.random_range(0..folders.len())].clone();
                let target = if rng.random_bool(0.5) {
                    files[rng.random_range(0..files.len())].clone()
                } else {
                    folders[rng.random_range(0..folders.len())].clone()
                };
                let name = if target.is_dir() {
                    format!("link{k}")
                } else {
                    format!("link{k}.txt")
                };
                std::os::unix::fs::symlink(&target, at.join(name)).unwrap();
            }
            let config = MarioConfig {
                levels: Some(root.clone()),
                seed: case,
                ..MarioConfig::default()
            };
            let split = checked_split(&config).unwrap();
            let parts = [&split.train, &split.validation, &split.test];
            let mut seen = std::collections::HashSet::new();
            for path in parts.iter().flat_map(|p| p.iter()) {
                let real = path.canonicalize().unwrap();
                assert!(real.starts_with(root.canonicalize().unwrap()), "{path:?}");
                assert!(
                    seen.insert(real),
                    "case {case}: {path:?} twice in {parts:?}"
                );
            }
            assert_eq!(seen.len(), files.len(), "case {case}");
            assert!(
                split.test.len() >= 2 && !split.validation.is_empty() && !split.train.is_empty()
            );
        }
        let _ = std::fs::remove_dir_all(&base);
    }

    /// Parses `text` as a `mario` configuration file named `old.toml`, as `--config` and
    /// `--resume` read one.
    fn read(text: &str) -> Result<MarioConfig> {
        config::parse_requiring(text, "old.toml", MARIO_REQUIRED)
    }

    /// The settings `mario FLAGS` (and `--config FILE` with `file`'s text) choose.
    fn chosen(flags: &[&str], file: Option<&str>) -> MarioConfig {
        use crate::tasks::Flags as _;
        use clap::{Args as _, FromArgMatches as _};
        let command = MarioFlags::augment_args(clap::Command::new("mario"));
        let matches = command
            .try_get_matches_from(std::iter::once("mario").chain(flags.iter().copied()))
            .unwrap();
        let flags = MarioFlags::from_arg_matches(&matches).unwrap();
        let path = std::env::temp_dir().join(format!("dagger-lab-chosen-{}.toml", std::process::id()));
        if let Some(text) = file {
            std::fs::write(&path, text).unwrap();
        }
        let (config, _) = config::chosen(
            file.map(|_| path.as_path()),
            MARIO_REQUIRED,
            &Mario::other_defaults(),
            |c: &mut MarioConfig| flags.apply(c),
        )
        .unwrap();
        let _ = std::fs::remove_file(&path);
        config
    }

    #[test]
    fn the_rapier_game_has_defaults_of_its_own_under_what_a_file_or_flag_sets() {
        assert_eq!(chosen(&[], None), MarioConfig::default());
        let rapier = MarioConfig::rapier_default();
        assert_eq!(chosen(&["--game", "rapier"], None), rapier);
        assert_ne!((rapier.points, rapier.iterations), (5_000, 20));
        // A flag given wins over the game's default; the rest stay the game's.
        let fewer = chosen(&["--game", "rapier", "--points", "50"], None);
        assert_eq!(fewer, MarioConfig { points: 50, ..rapier.clone() });
        // A file choosing the game: what it sets, and the game's defaults for the rest.
        let file = "game = \"rapier\"\ngenerator = \"comp2009\"\niterations = 3\n";
        let from_file = chosen(&["--eval-stages", "7"], Some(file));
        assert_eq!(
            from_file,
            MarioConfig { iterations: 3, eval_stages: 7, ..rapier.clone() }
        );
        // A file of the framework game, then `--game rapier`: the file's fields stay.
        let file = "game = \"framework\"\ngenerator = \"comp2009\"\npoints = 123\n";
        let switched = chosen(&["--game", "rapier"], Some(file));
        assert_eq!(switched, MarioConfig { points: 123, ..rapier.clone() });
        // A file written in full (a run's config.toml) is read as it stands.
        let written = toml::to_string(&MarioConfig { game: Game::Rapier, ..MarioConfig::default() }).unwrap();
        assert_eq!(chosen(&[], Some(&written)).points, 5_000);
        // The help says both.
        let shown = crate::tasks::shown_defaults::<Mario>();
        let points = &shown.iter().find(|(f, _)| f == "points").unwrap().1;
        assert_eq!(points, &format!("5000; with --game rapier: {}", rapier.points));
        let game = &shown.iter().find(|(f, _)| f == "game").unwrap().1;
        assert_eq!(game, "framework");
    }

    #[test]
    fn a_configuration_without_game_or_generator_is_refused_naming_the_games() {
        // From before the framework's game: no `game`, which meant the old platformer.
        let err = format!("{:#}", read("iterations = 3\n").unwrap_err());
        assert!(
            err.starts_with("old.toml: field `game` is missing")
                && err.contains("old platformer, which was removed")
                && err.contains("`framework` (the Mario AI Framework's game)")
                && err.contains("`rapier` (the lab's physics platformer"),
            "{err}"
        );
        // From before the 2009 generator: no `generator`, which meant the old one.
        let err = format!("{:#}", read("game = \"framework\"\n").unwrap_err());
        assert!(
            err.starts_with("old.toml: field `generator` is missing")
                && err.contains("`comp2009`")
                && err.contains("`framework`")
                && err.contains("`rapier`"),
            "{err}"
        );
        let both = read("game = \"framework\"\ngenerator = \"comp2009\"\n").unwrap();
        assert_eq!(both, MarioConfig::default());
        let written = toml::to_string(&MarioConfig::default()).unwrap();
        assert_eq!(read(&written).unwrap(), MarioConfig::default());
    }

    #[test]
    fn the_old_game_s_names_in_a_configuration_are_refused_naming_file_line_and_field() {
        let err = format!(
            "{:#}",
            read("iterations = 3\ngame = \"ours\"\ngenerator = \"comp2009\"\n").unwrap_err()
        );
        assert!(
            err.starts_with("old.toml:2: field `game`: `ours`: the lab's old platformer was removed")
                && err.contains("`framework` (the Mario AI Framework's game)")
                && err.contains("`rapier` (the lab's physics platformer"),
            "{err}"
        );
        let err = format!(
            "{:#}",
            read("game = \"framework\"\ngenerator = \"ours\"\n").unwrap_err()
        );
        assert!(
            err.starts_with("old.toml:2: field `generator`: `ours`: the lab's old generator")
                && err.contains("old platformer")
                && err.contains("`framework`")
                && err.contains("`rapier`")
                && err.contains("`comp2009`"),
            "{err}"
        );
        let err = format!(
            "{:#}",
            read("game = \"nes\"\ngenerator = \"comp2009\"\n").unwrap_err()
        );
        assert!(
            err.contains("old.toml:1: field `game`: unknown variant `nes`, expected `framework`"),
            "{err}"
        );
        let err = format!(
            "{:#}",
            read("game = \"framework\"\ngenerator = \"comp2009\"\nlevel_format = \"ours\"\n")
                .unwrap_err()
        );
        assert!(
            err.contains("old.toml:3: field `level_format`: `ours`: the lab's own level format is called `lab`"),
            "{err}"
        );
        let lab: MarioConfig =
            read("game = \"framework\"\ngenerator = \"comp2009\"\nlevel_format = \"lab\"\n")
                .unwrap();
        assert_eq!(lab.level_format, LevelFormatChoice::Lab);
    }

    #[test]
    fn a_configuration_without_start_power_starts_in_fire_as_the_mario_ai_benchmark() {
        let plain: MarioConfig = toml::from_str("iterations = 3\n").unwrap();
        assert_eq!(plain.start_power, StartPower::Fire);
        assert_eq!(plain.iterations, 3);
        let small: MarioConfig = toml::from_str("start_power = \"small\"\n").unwrap();
        assert_eq!(small.start_power.rank(), 0);
        let written = toml::to_string(&MarioConfig::default()).unwrap();
        assert!(written.contains("start_power = \"fire\""), "{written}");
    }
}
