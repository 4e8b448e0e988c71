//! The `mario` task: the paper's Mario experiment on the platformer. Every algorithm trains
//! 4 independent linear SVMs (lambda 1e-4; solved exactly by dual coordinate descent, or by SGD
//! as in the paper) on the 27,152 features from the planner's labels, and is scored by the
//! distance its policy travels on test stages.
//!
//! `settings` holds what a run is told, `envs` the games built from it.

mod envs;
mod settings;
#[cfg(test)]
mod tests;

pub use settings::*;


use anyhow::{Context, Result};
use learners::{LinearSvm, Solver, SvmParams};
use platformer::draw;
use platformer::generator::{StageGenerator, TOP_DIFFICULTY};
use platformer::level_file::ReadFormat;
use platformer::planner::Planner;

use platformer::games::{MarioEnv, MarioEpisode};

use super::stages::parse_difficulties;
use super::{Axis, Count, Drawing, Frame, FramesReport, Parts, Protocol, Task};
use crate::config::{self, OtherDefaults, Required};
use crate::person::{Person, Sitting, Teacher};
use envs::{framework_env, rapier_env, split_levels};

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
                draw: c.mixture_draw,
                fit_on_aggregate: c.mixture_fit == MixtureFitChoice::Aggregate,
            },
            update: c.update,
            seconds_per_label: None,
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
        if !TIME_LIMIT_RANGE.contains(&c.time_limit) {
            let (low, high) = (TIME_LIMIT_RANGE.start(), TIME_LIMIT_RANGE.end());
            let expected = format!("{low} to {high} seconds");
            return bad("time_limit", &expected, c.time_limit.to_string());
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
        let range = platformer::planner::BUDGET_RANGE;
        if let Some(budget) = c.planner_budget.filter(|b| !range.contains(b)) {
            let expected = format!("{} to {}", range.start(), range.end());
            return bad("planner_budget", &expected, budget.to_string());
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
        if c.game == Game::Rapier && c.level_format == ReadFormat::MarioAi {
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
                    (Game::Framework, StageGenerator::Comp2009) => "2009",
                },
                c.difficulty
            ),
        }
    }

    const EXPERT_NAME: &'static str = "the planner";

    fn person(expert: &Self::Expert) -> Option<&dyn Sitting> {
        expert.sitting()
    }


    fn axes() -> Vec<Axis<MarioConfig>> {
        vec![Mario::difficulty_axis(), gravity_axis()]
    }

    fn drawing() -> Option<Drawing<Self>> {
        Some(Drawing {
            picture: Mario::picture,
            report: Mario::frames_report,
            decisions: 400,
            per_decision: FRAMES_PER_DECISION,
            between: Mario::pictures_between,
        })
    }
}

/// Pictures a decision shows with `frames --every-step`: the framework's game 6 of its 7 ticks a
/// decision, 28.6 frames a second; the Rapier game its 6 steps a decision, 30 a second.
const FRAMES_PER_DECISION: u32 = 6;

/// Mario's pictures and sweep axes, which its [`Task`] impl hands out.
impl Mario {
    fn picture(_: &MarioEnv, state: &MarioEpisode) -> Result<Frame> {
        let image = state.draw();
        super::frame(image.width as u32, image.height as u32, image.pixels)
    }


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
                debug_assert_eq!(TICKS_PER_DECISION - 1, FRAMES_PER_DECISION);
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
                debug_assert_eq!(STEPS_PER_DECISION, FRAMES_PER_DECISION);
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

    fn difficulty_axis() -> Axis<MarioConfig> {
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
