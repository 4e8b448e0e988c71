//! The `kart` task: the paper's kart experiment. Every algorithm fits ridge regression
//! (lambda 1e-3) from the 1,425 LAB features of the rendered view to the pure-pursuit expert's
//! steering, one lap of data an iteration, and is scored by falls per lap on test laps that
//! start at seeded points of the track.

use anyhow::Result;
use kart::sim::MAX_HUMAN_DELAY;
use kart::{render, Demonstrator, HumanLike, KartEnv, KartState, PurePursuit, Track};
use learners::Ridge;
use serde::{Deserialize, Serialize};

use super::{Axis, Count, Drawing, Frame, FramesReport, Parts, Protocol, Task};
use crate::config;
use crate::person::{Person, Sitting, Teacher};

/// Who labels the kart's states.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum KartExpert {
    /// Pure pursuit of the centre line: noise-free, the same lap every time.
    Pursuit,
    /// Pure pursuit with a noisy hand and a reaction time, like the paper's person.
    Human,
    /// A person at a browser (`--listen`): the paper's own protocol. Pure pursuit answers
    /// beside them, for the report's comparison.
    Person,
}

/// The experiment's settings, as written to `config.toml`, and (but the recorded hash) its
/// flags: each declared once, with its default and the one sentence that is both its doc and
/// its help ([`settings_derive`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, settings_derive::Settings)]
#[settings(flags = KartFlags)]
#[serde(deny_unknown_fields, default)]
pub struct KartConfig {
    /// Algorithms, comma-separated.
    #[setting(default = ["sup", "smile:0.1", "dagger"].map(String::from).to_vec(), arg(value_delimiter = ','))]
    pub algos: Vec<String>,
    /// Training iterations.
    #[setting(default = 20)]
    pub iterations: u32,
    /// A built-in track (oval, kidney, star) or a track file.
    #[setting(default = "star".into(), clears(track_hash))]
    pub track: String,
    /// A track file's content hash, recorded when the run started (resuming refuses a track
    /// that has changed since).
    #[setting(default = None, no_flag)]
    pub track_hash: Option<String>,
    /// Laps of training data per iteration.
    #[setting(default = 1)]
    pub train_laps: u64,
    /// Test laps for every iteration's policy, each from a seeded start.
    #[setting(default = 6)]
    pub eval_laps: u64,
    /// Validation laps on which DAgger picks its best iteration.
    #[setting(default = 2)]
    pub validation_laps: u64,
    /// The run's seed.
    #[setting(default = 1)]
    pub seed: u64,
    /// The seed of the validation and test laps' starts, when not `seed` (`--seeds` runs
    /// share them).
    #[setting(default = None, optional)]
    pub eval_seed: Option<u64>,
    /// Ridge regularisation.
    #[setting(default = Ridge::DEFAULT_LAMBDA)]
    pub ridge_lambda: f64,
    /// Who labels the states: pursuit (noise-free), human (noisy, like a person) or person
    /// (you, at the page `--listen` serves).
    #[setting(default = KartExpert::Pursuit, arg(value_enum))]
    pub expert: KartExpert,
    /// The human-like driver's steering noise (standard deviation, steering in [-1, 1]).
    #[setting(default = 0.3)]
    pub human_noise: f64,
    /// The human-like driver's reaction time, in decisions of 0.2 s.
    #[setting(default = 0)]
    pub human_delay: u32,
    /// The seconds a person would spend on a label, where the human-like driver stands in for
    /// one: the report's person-minutes (0.2: a person drives at the 5 Hz the kart decides).
    #[setting(default = 0.2)]
    pub seconds_per_label: f64,
    /// How supervised learning and DAgger fit each iteration: refit (on all the data so far)
    /// or online (the last model updated with the new iteration's data alone).
    #[setting(default = imitation::Update::default(), arg(value_enum))]
    pub update: imitation::Update,
}

/// The paper's kart experiment.
#[derive(Debug)]
pub struct Kart;

impl Task for Kart {
    const NAME: &'static str = "kart";
    const ABOUT: &'static str = "The paper's kart experiment (learning curves, policies, config)";
    const SWEEP_ABOUT: &'static str =
        "The kart experiment on each track (every `kart` flag applies to each)";
    const FRAMES_ABOUT: &'static str =
        "The kart's 800x600 chase view, one frame per steering decision";
    const Y_LABEL: &'static str = "falls per lap";
    const TEST_EPISODES: &'static str = "test laps";
    type Config = KartConfig;
    type Flags = KartFlags;
    type Env = KartEnv;
    type Expert = Teacher<KartEnv, Demonstrator>;
    type Learner = Ridge;

    fn protocol(c: &KartConfig) -> Protocol<'_> {
        let count = |field, value, max| Count { field, value, max };
        Protocol {
            algos: &c.algos,
            iterations: c.iterations,
            budget: count("train_laps", c.train_laps, 1_000),
            budget_is_points: false,
            test: count("eval_laps", c.eval_laps, 10_000),
            validation: count("validation_laps", c.validation_laps, 10_000),
            diagnostics: None,
            seed: c.seed,
            eval_seed: c.eval_seed,
            mixture: imitation::MixtureRule::default(),
            update: c.update,
            seconds_per_label: (c.expert == KartExpert::Human).then_some(c.seconds_per_label),
        }
    }

    fn set_seeds(c: &mut KartConfig, seed: u64, eval_seed: Option<u64>) {
        (c.seed, c.eval_seed) = (seed, eval_seed);
    }

    fn check(c: &KartConfig, source: &str) -> Result<()> {
        let expected = format!(
            "a built-in track ({}) or a track file",
            kart::track::built_in_names()
        );
        if c.track.trim().is_empty() {
            return Err(config::out_of_range(source, "track", &expected, "nothing"));
        }
        // A name that is neither is refused here, naming the file or flag it came from.
        if !is_built_in(&c.track) {
            let path = std::path::Path::new(&c.track);
            if let Err(problem) = imitation::files::check_regular(path, imitation::files::MAX_INPUT_BYTES) {
                return Err(config::out_of_range(
                    source,
                    "track",
                    &expected,
                    format!("`{}` ({problem})", c.track),
                ));
            }
        }
        if !(c.ridge_lambda.is_finite() && c.ridge_lambda > 0.0) {
            return Err(config::out_of_range(
                source,
                "ridge_lambda",
                "a positive number",
                c.ridge_lambda,
            ));
        }
        if !(c.human_noise.is_finite() && (0.0..=1.0).contains(&c.human_noise)) {
            return Err(config::out_of_range(
                source,
                "human_noise",
                "0 to 1",
                c.human_noise,
            ));
        }
        if !(c.seconds_per_label.is_finite() && c.seconds_per_label > 0.0 && c.seconds_per_label <= 3600.0) {
            return Err(config::out_of_range(
                source,
                "seconds_per_label",
                "more than 0 and at most 3600 seconds",
                c.seconds_per_label,
            ));
        }
        if c.human_delay as usize > MAX_HUMAN_DELAY {
            return Err(config::out_of_range(
                source,
                "human_delay",
                &format!("0 to {MAX_HUMAN_DELAY} decisions"),
                c.human_delay,
            ));
        }
        Ok(())
    }

    fn build(c: &KartConfig) -> Result<Parts<Kart>> {
        if let Some(hash) = &c.track_hash {
            imitation::files::read_pinned(std::path::Path::new(&c.track), Some(hash))
                .map_err(anyhow::Error::msg)?;
        }
        let track = Track::named_or_file(&c.track)?;
        let mut env = KartEnv::new(track, 1)?;
        env.random_starts = true;
        let pursuit = Demonstrator::Pursuit(PurePursuit::default());
        Ok(Parts {
            env,
            expert: match c.expert {
                KartExpert::Pursuit => Teacher::Machine(pursuit),
                KartExpert::Human => Teacher::Machine(Demonstrator::Human(HumanLike {
                    expert: PurePursuit::default(),
                    noise: c.human_noise,
                    delay: c.human_delay as usize,
                })),
                KartExpert::Person => Teacher::Person(Box::new(Person::new(pursuit, Kart::picture))),
            },
            learner: Ridge {
                lambda: c.ridge_lambda,
            },
        })
    }

    fn pin_inputs(c: &mut KartConfig) -> Result<()> {
        // A file that is missing is left for `build`, which says what the built-in tracks are.
        if !is_built_in(&c.track) && std::path::Path::new(&c.track).is_file() {
            let (path, hash) = super::pin(std::path::Path::new(&c.track))?;
            c.track = path.display().to_string();
            c.track_hash = Some(hash);
        }
        Ok(())
    }

    fn person(expert: &Self::Expert) -> Option<&dyn Sitting> {
        expert.sitting()
    }

    fn title(c: &KartConfig) -> String {
        format!("Kart, {}", c.track)
    }

    fn axes() -> Vec<Axis<KartConfig>> {
        vec![Kart::track_axis()]
    }

    fn drawing() -> Option<Drawing<Self>> {
        Some(Drawing {
            // `frames kart` records 10 s of driving unless told.
            decisions: 50,
            ..Drawing::at_decisions(Kart::picture, Kart::frames_report)
        })
    }

}

/// The kart's pictures and sweep axis, which its [`Task`] impl hands out.
impl Kart {
    fn picture(env: &KartEnv, state: &KartState) -> Result<Frame> {
        let (w, h) = render::FRAME;
        let pixels = env
            .renderer()
            .render(&env.track, &state.kart, render::FRAME)?;
        super::frame(w, h, pixels)
    }

    fn frames_report(env: &KartEnv, state: &KartState) -> FramesReport {
        FramesReport {
            subject: env.track.name.clone(),
            verb: "driven",
            ending: format!(" ({}; {} falls)", env.renderer().adapter, state.kart.falls),
        }
    }

    fn track_axis() -> Axis<KartConfig> {
        Axis {
            column: "track",
            field: "track",
            flag: "tracks",
            value_name: "TRACKS",
            help: "Tracks, comma-separated: built-in names or files [default: oval,kidney,star]",
            parse: |text| Ok(text.split(',').map(String::from).collect()),
            default: || {
                kart::track::BUILT_IN_TRACKS
                    .iter()
                    .map(|(name, _)| name.to_string())
                    .collect()
            },
            set: |c, value| {
                (c.track, c.track_hash) = (value.to_string(), None);
                Ok(())
            },
            x: |_| None,
            x_label: "track (1, 2, ...: the order given)",
            title: |y_label, tracks| format!("final {y_label} by track: {}", tracks.join(", ")),
            inert: |_| None,
        }
    }
}

/// Whether `track` names a built-in track rather than a file.
fn is_built_in(track: &str) -> bool {
    kart::track::BUILT_IN_TRACKS
        .iter()
        .any(|(name, _)| *name == track)
}

#[cfg(test)]
mod core_alone {
    use super::*;

    /// A task of the core alone: the kart's settings, game and learner under another name,
    /// every capability at its default.
    #[derive(Debug)]
    struct Bare;

    impl Task for Bare {
        const NAME: &'static str = "bare";
        const ABOUT: &'static str = "A task of the core alone";
        type Config = KartConfig;
        type Flags = KartFlags;
        type Env = <Kart as Task>::Env;
        type Expert = <Kart as Task>::Expert;
        type Learner = <Kart as Task>::Learner;

        fn protocol(c: &Self::Config) -> Protocol<'_> {
            Kart::protocol(c)
        }

        fn set_seeds(c: &mut Self::Config, seed: u64, eval_seed: Option<u64>) {
            Kart::set_seeds(c, seed, eval_seed)
        }

        fn build(c: &Self::Config) -> Result<Parts<Self>> {
            let parts = Kart::build(c)?;
            Ok(Parts {
                env: parts.env,
                expert: parts.expert,
                learner: parts.learner,
            })
        }
    }

    #[test]
    fn a_task_of_the_core_alone_takes_every_capability_s_default() {
        let config = KartConfig::default();
        assert_eq!(Bare::title(&config), "bare");
        assert_eq!(
            (Bare::Y_LABEL, Bare::TEST_EPISODES, Bare::EXPERT_NAME),
            ("score", "test episodes", "the expert")
        );
        assert!(Bare::check(&config, "config.toml").is_ok());
        assert!(Bare::axes().is_empty() && Bare::drawing().is_none());
        let refused = crate::tasks::drawing_of::<Bare>().err().expect("it draws nothing");
        assert_eq!(refused.to_string(), "the bare task draws no pictures");
        // `sweep bare` is refused, naming why (not a panic on an empty list of axes).
        type Sweep = crate::commands::sweep::SweepArgs<Bare>;
        let command = <Sweep as clap::Args>::augment_args(clap::Command::new("bare"));
        let matches = command
            .try_get_matches_from(["bare", "--out", "unused"])
            .unwrap();
        let error = <Sweep as clap::FromArgMatches>::from_arg_matches(&matches).unwrap_err();
        assert!(
            error.to_string().contains("the bare task has nothing to sweep"),
            "{error}"
        );
    }
}
