//! `dagger-lab expert mario`: the planner plays generated stages, one level file or folders of
//! them (the lab's format or the Mario AI Framework's), and every stage's outcome, distance and
//! decision times go to `expert.csv`, with a table by difficulty or folder.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use clap::{Args, Subcommand};
use platformer::framework::{Map, Play, Status};
use platformer::planner::{Plannable, Planner};
use platformer::rapier::{self, Power as RapierPower, RapierState, Stage};

use crate::tasks::mario::{game_planner, generator_parser, rapier_power, read_format_parser, Game};
use platformer::generator::StageGenerator;
use platformer::level_file::ReadFormat;
use rayon::prelude::*;

use crate::results::{median, print_table};
use crate::run_folder::claim_out_dir;

#[derive(Args, Debug)]
pub struct ExpertArgs {
    #[command(subcommand)]
    pub game: ExpertGame,
}

#[derive(Subcommand, Debug)]
pub enum ExpertGame {
    /// The platformer's A* planner.
    Mario(MarioExpertArgs),
}

#[derive(Args, Debug)]
pub struct MarioExpertArgs {
    /// Difficulties of the generated stages: one (5), a list (0,5,10) or a range (0-10).
    #[arg(long, default_value = "1", value_parser = crate::tasks::stages::parse_difficulties)]
    pub difficulty: crate::tasks::stages::Difficulties,
    /// Stages per difficulty (seeds S, S+1, ...).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub stages: u64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Play this level file instead of generated stages.
    #[arg(long, conflicts_with_all = ["levels", "levels_glob"])]
    pub level: Option<PathBuf>,
    /// Play every `.txt` level file in this folder and its sub-folders (the table is by folder).
    #[arg(long, conflicts_with = "levels_glob")]
    pub levels: Option<PathBuf>,
    /// Play every level file matching this pattern (`levels/notch*/lvl-*.txt`).
    #[arg(long)]
    pub levels_glob: Option<String>,
    /// The level files' format: auto (from each file's content), lab or marioai.
    #[arg(long, default_value = "auto", value_parser = read_format_parser())]
    pub level_format: ReadFormat,
    /// Game seconds a level file's stage lasts (its own `time`, or 60 for the framework's).
    #[arg(long, value_parser = crate::tasks::mario::time_limit_parser())]
    pub time_limit: Option<u32>,
    /// The player's power state when a stage starts: small, big or fire.
    #[arg(long, value_enum, default_value_t = crate::tasks::mario::StartPower::default())]
    pub start_power: crate::tasks::mario::StartPower,
    /// Leave out level files that cannot be read (each named on stderr) instead of stopping.
    #[arg(long)]
    pub skip_unreadable: bool,
    /// Children the planner simulates per decision, at most (unset: the game's own).
    #[arg(
        long,
        help = crate::tasks::mario::planner_budget_help("Children the planner simulates per decision, at most"),
        value_parser = clap::value_parser!(u64).range(platformer::planner::BUDGET_RANGE)
    )]
    pub budget: Option<u64>,
    /// The game: framework (the Mario AI Framework's, `platformer::framework`, tick for tick;
    /// a decision is 7 of its ticks, and `--time-limit` is on its timer) or rapier (the lab's
    /// physics platformer, `platformer::rapier`; a decision is 6 steps of 1/30 s, its stage
    /// files are its own, and fire starts big; the lab's old platformer, `ours`, was removed).
    #[arg(long, default_value = "framework", value_parser = Game::parser())]
    pub game: Game,
    /// The generated stages' generator: comp2009 (the 2009 Mario AI competition's).
    #[arg(long, default_value = "comp2009", value_parser = generator_parser())]
    pub generator: StageGenerator,
    /// Output folder: writes expert.csv.
    #[arg(long)]
    pub out: PathBuf,
    /// Write into a folder that is not empty, replacing the files this command wrote there
    /// before (anything else is kept).
    #[arg(long)]
    pub overwrite: bool,
}

pub fn run(args: &ExpertArgs) -> Result<()> {
    match &args.game {
        ExpertGame::Mario(a) => mario(a),
    }
}

/// How a stage the planner played ended, in `expert.csv`'s words.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Outcome {
    /// Still playing (not reached: the planner plays every stage to its end).
    Playing,
    /// Reached the goal.
    Win,
    /// Died.
    Death,
    /// Ran out of time.
    Timeout,
}

impl Outcome {
    /// The outcome in a word (`win`).
    fn name(self) -> &'static str {
        match self {
            Outcome::Playing => "playing",
            Outcome::Win => "win",
            Outcome::Death => "death",
            Outcome::Timeout => "timeout",
        }
    }
}

/// One stage played by the planner.
pub(crate) struct Played {
    /// What the table groups it under: `difficulty 1`, or the file's folder.
    pub(crate) group: String,
    /// The level file, relative to the folder given (empty for generated stages).
    pub(crate) level: String,
    pub(crate) seed: u64,
    pub(crate) difficulty: u32,
    pub(crate) outcome: Outcome,
    pub(crate) distance: f32,
    pub(crate) length: f32,
    pub(crate) frames: u32,
    /// Game seconds played (the framework's game: 30 ms a tick).
    pub(crate) game_seconds: f64,
    pub(crate) decision_ms: Vec<f64>,
    pub(crate) nodes: usize,
    /// How it ended, as the outcome tables name it (`win`, `pit`, `walker`, ...).
    pub(crate) ending: &'static str,
}

/// The columns of [`summary_row`].
pub(crate) const SUMMARY_COLUMNS: [&str; 7] = [
    "stages",
    "wins",
    "mean distance",
    "median ms/decision",
    "max ms",
    "ms/game second",
    "nodes/decision",
];

/// A group of stages in a row of the summary: wins, mean distance, the median and largest
/// milliseconds a decision (the planner's search, on one thread), the milliseconds of search a
/// game second played, and the children simulated a decision.
pub(crate) fn summary_row(name: String, group: &[&Played]) -> Vec<String> {
    let wins = group.iter().filter(|p| p.outcome == Outcome::Win).count();
    let mut ms: Vec<f64> = group.iter().flat_map(|p| p.decision_ms.clone()).collect();
    let decisions = ms.len();
    let nodes: usize = group.iter().map(|p| p.nodes).sum();
    let mean_distance =
        group.iter().map(|p| f64::from(p.distance)).sum::<f64>() / group.len().max(1) as f64;
    let game_seconds: f64 = group.iter().map(|p| p.game_seconds).sum();
    let median_ms = if decisions == 0 {
        "-".to_string()
    } else {
        format!("{:.2}", median(&mut ms))
    };
    vec![
        name,
        format!("{wins}/{}", group.len()),
        format!("{:.0}", mean_distance),
        median_ms,
        format!("{:.2}", ms.iter().copied().fold(0.0, f64::max)),
        format!("{:.1}", ms.iter().sum::<f64>() / game_seconds.max(1e-9)),
        format!("{}", nodes / decisions.max(1)),
    ]
}

/// Plays `game` to its end with `planner`, any game: each decision's milliseconds of search,
/// and the children simulated in all.
fn plan_to_end<G: Plannable>(
    planner: &Planner,
    stage: &G::Stage,
    game: &mut G,
) -> (Vec<f64>, usize) {
    let (mut decision_ms, mut nodes) = (Vec::new(), 0);
    while !game.is_over() {
        let started = Instant::now();
        let decision = planner.decide(stage, game);
        decision_ms.push(started.elapsed().as_secs_f64() * 1e3);
        nodes += decision.nodes;
        game.decide(stage, decision.buttons);
    }
    (decision_ms, nodes)
}

/// A stage of the framework's game to play: the level, its seed and difficulty, its group and
/// file, its time limit.
pub(crate) type FrameworkJob = (Map, u64, u32, String, String, u32);

fn play_framework(
    planner: &Planner,
    power: u8,
    (map, seed, difficulty, group, level, seconds): FrameworkJob,
) -> Played {
    let mut game = Play::start(&map, power, seconds as i32);
    let (decision_ms, nodes) = plan_to_end(planner, &map, &mut game);
    let (outcome, ending) = match game.world.status {
        Status::Win => (Outcome::Win, "win"),
        Status::TimeOut => (Outcome::Timeout, "timeout"),
        Status::Lose if game.world.mario.y > map.height_px() as f32 => (Outcome::Death, "pit"),
        Status::Lose => (Outcome::Death, "hurt"),
        Status::Running => (Outcome::Playing, "playing"),
    };
    Played {
        group,
        level,
        ending,
        seed,
        difficulty,
        outcome,
        distance: game.distance(&map),
        length: map.length(),
        frames: game.ticks,
        game_seconds: f64::from(game.ticks) * f64::from(platformer::framework::TICK_MS) / 1e3,
        decision_ms,
        nodes,
    }
}

/// A stage of the Rapier game to play: the stage, its seed and difficulty, its group and file,
/// its time limit.
pub(crate) type RapierJob = (Stage, u64, u32, String, String, u32);

fn play_rapier(
    planner: &Planner,
    power: RapierPower,
    (stage, seed, difficulty, group, level, seconds): RapierJob,
) -> Played {
    let mut state = RapierState::start(std::sync::Arc::new(stage), Default::default(), power);
    state.world.step_limit = seconds.saturating_mul(rapier::STEPS_PER_SECOND);
    let (decision_ms, nodes) = plan_to_end(planner, state.stage.as_ref(), &mut state.world);
    let ending = state.ending().unwrap_or("playing");
    let outcome = match ending {
        "win" => Outcome::Win,
        "timeout" | "stuck" => Outcome::Timeout,
        "playing" => Outcome::Playing,
        _ => Outcome::Death,
    };
    Played {
        group,
        level,
        ending,
        seed,
        difficulty,
        outcome,
        distance: state.distance(),
        length: state.stage_length(),
        frames: state.world.steps,
        game_seconds: f64::from(state.world.steps) / f64::from(rapier::STEPS_PER_SECOND),
        decision_ms,
        nodes,
    }
}

fn mario(args: &MarioExpertArgs) -> Result<()> {
    if args.level.is_none() && args.levels.is_none() {
        crate::seeds::check_seeds_counted(args.seed, args.stages, "--stages")?;
    }
    let jobs = jobs(args)?;
    claim_expert_out(args)?;
    let played = jobs.play(args, false)?;
    report(args, &played)
}

/// The stages the flags name, ready to play on their game.
pub(crate) enum Jobs {
    /// On the framework's game.
    Framework(Vec<FrameworkJob>),
    /// On the Rapier game.
    Rapier(Vec<RapierJob>),
}

impl Jobs {
    /// Plays every stage with the planner, on the worker threads or (`one_thread`, for
    /// timings) one after another on a pool of one.
    pub(crate) fn play(self, args: &MarioExpertArgs, one_thread: bool) -> Result<Vec<Played>> {
        let planner = game_planner(args.game, args.budget);
        let play_all = || match self {
            Jobs::Framework(jobs) => {
                let power = args.start_power.rank();
                jobs.into_par_iter()
                    .map(|j| play_framework(&planner, power, j))
                    .collect()
            }
            Jobs::Rapier(jobs) => {
                let power = rapier_power(args.start_power);
                jobs.into_par_iter()
                    .map(|j| play_rapier(&planner, power, j))
                    .collect()
            }
        };
        Ok(if one_thread {
            rayon::ThreadPoolBuilder::new()
                .num_threads(1)
                .build()?
                .install(play_all)
        } else {
            play_all()
        })
    }
}

/// The stages `args` name: generated ones or level files, on the game it names.
pub(crate) fn jobs(args: &MarioExpertArgs) -> Result<Jobs> {
    match args.game {
        Game::Framework => framework_jobs(args).map(Jobs::Framework),
        Game::Rapier => rapier_jobs(args).map(Jobs::Rapier),
    }
}

/// The planner on the Rapier game: its own stage files (each with its own time limit unless
/// `--time-limit`), or its generator's stages.
fn rapier_jobs(args: &MarioExpertArgs) -> Result<Vec<RapierJob>> {
    if args.level_format == ReadFormat::MarioAi {
        anyhow::bail!(
            "--level-format marioai: the Rapier game plays its own stage files (`level mario \
             --game rapier` writes one), not the Mario AI Framework's"
        );
    }
    let mut jobs: Vec<RapierJob> = Vec::new();
    match load_files(args, Stage::load)? {
        Some(files) => {
            for (stage, group, level) in files {
                let seconds = args.time_limit.unwrap_or(stage.level.time_limit);
                jobs.push((stage, args.seed, 0, group, level, seconds));
            }
        }
        None => {
            for &d in &args.difficulty.0 {
                for k in 0..args.stages {
                    let seed = args.seed + k;
                    let stage = rapier::generate::generate(seed, d);
                    let seconds = args.time_limit.unwrap_or(stage.level.time_limit);
                    jobs.push((
                        stage,
                        seed,
                        d,
                        format!("difficulty {d}"),
                        String::new(),
                        seconds,
                    ));
                }
            }
        }
    }
    Ok(jobs)
}

/// The planner on the framework's game: level files read as the framework reads them (the
/// lab's converted to its format), generated stages likewise.
fn framework_jobs(args: &MarioExpertArgs) -> Result<Vec<FrameworkJob>> {
    let mut jobs: Vec<FrameworkJob> = Vec::new();
    match load_files(args, |path| Map::load(path, args.level_format.format()))? {
        Some(files) => {
            for (map, group, level) in files {
                let seconds = args.time_limit.unwrap_or(60);
                jobs.push((map, args.seed, 0, group, level, seconds));
            }
        }
        None => {
            for &d in &args.difficulty.0 {
                for k in 0..args.stages {
                    let seed = args.seed + k;
                    let level = args.generator.generate(seed, d);
                    let seconds = args.time_limit.unwrap_or(level.time_limit);
                    let map = Map::from_level(&level)?;
                    jobs.push((
                        map,
                        seed,
                        d,
                        format!("difficulty {d}"),
                        String::new(),
                        seconds,
                    ));
                }
            }
        }
    }
    Ok(jobs)
}

/// Claims `--out` for `expert.csv`: a folder with other files in it (a run's, whose
/// `expert.csv` is its own) is refused unless `--overwrite`.
fn claim_expert_out(args: &MarioExpertArgs) -> Result<()> {
    claim_out_dir(
        &args.out,
        &["expert.csv", "*.partial"],
        args.overwrite,
        "choose another --out",
    )
}

/// `expert.csv` and the table by group.
fn report(args: &MarioExpertArgs, played: &[Played]) -> Result<()> {
    let path = args.out.join("expert.csv");
    crate::results::write_csv_with(&path, csv::WriterBuilder::new(), |csv| {
        csv.write_record([
            "seed",
            "difficulty",
            "outcome",
            "distance",
            "stage_length",
            "frames",
            "ms_per_decision",
            "nodes",
            "level",
            "ending",
            "total_ms",
        ])?;
        for p in played {
            let decisions = p.decision_ms.len().max(1);
            csv.write_record([
                p.seed.to_string(),
                p.difficulty.to_string(),
                p.outcome.name().to_string(),
                format!("{:.1}", p.distance),
                format!("{:.0}", p.length),
                p.frames.to_string(),
                format!("{:.3}", median(&mut p.decision_ms.clone())),
                (p.nodes / decisions).to_string(),
                p.level.clone(),
                p.ending.to_string(),
                format!("{:.1}", p.decision_ms.iter().sum::<f64>()),
            ])?;
        }
        Ok(())
    })?;
    let mut table = Vec::new();
    let mut groups: Vec<&str> = played.iter().map(|p| p.group.as_str()).collect();
    groups.dedup();
    for name in groups {
        let group: Vec<&Played> = played.iter().filter(|p| p.group == name).collect();
        table.push(summary_row(name.to_string(), &group));
    }
    print_table(&SUMMARY_COLUMNS, &table);
    let wins = played.iter().filter(|p| p.outcome == Outcome::Win).count();
    let mut all_ms: Vec<f64> = played.iter().flat_map(|p| p.decision_ms.clone()).collect();
    println!(
        "win rate {:.1}% ({wins}/{}), median {:.2} ms a decision; wrote {}",
        100.0 * wins as f64 / played.len() as f64,
        played.len(),
        median(&mut all_ms),
        path.display()
    );
    Ok(())
}

/// The level files the flags name, each read by `load`, with its group (its folder) and its
/// name relative to the folder given; `None` for generated stages. Unreadable files are named
/// on stderr and refused, unless `--skip-unreadable` leaves them out.
fn load_files<J>(
    args: &MarioExpertArgs,
    load: impl Fn(&std::path::Path) -> Result<J, platformer::LevelError>,
) -> Result<Option<Vec<(J, String, String)>>> {
    let Some((root, files)) = level_files(args)? else {
        return Ok(None);
    };
    let (mut loaded, mut unreadable) = (Vec::new(), Vec::new());
    for path in files {
        let relative = path.strip_prefix(&root).unwrap_or(&path).to_path_buf();
        let group = relative
            .parent()
            .map(|p| p.display().to_string())
            .filter(|p| !p.is_empty())
            .unwrap_or_else(|| ".".into());
        match load(&path) {
            Ok(job) => loaded.push((job, group, relative.display().to_string())),
            Err(e) => unreadable.push(e.to_string()),
        }
    }
    if !unreadable.is_empty() {
        for e in unreadable.iter().take(20) {
            eprintln!("{e}");
        }
        if !args.skip_unreadable {
            anyhow::bail!(
                "{} level files cannot be read (the first above); give \
                 --skip-unreadable to play the others",
                unreadable.len()
            );
        }
        eprintln!("left out {} unreadable level files", unreadable.len());
    }
    if loaded.is_empty() {
        anyhow::bail!("no level files to play");
    }
    Ok(Some(loaded))
}

/// The level files the flags name, sorted, with the folder their names are relative to;
/// `None` for generated stages.
fn level_files(args: &MarioExpertArgs) -> Result<Option<(PathBuf, Vec<PathBuf>)>> {
    if let Some(path) = &args.level {
        let root = path.parent().map(PathBuf::from).unwrap_or_default();
        return Ok(Some((root, vec![path.clone()])));
    }
    if let Some(dir) = &args.levels {
        return Ok(Some((
            dir.clone(),
            crate::tasks::stages::level_files_under(dir)?,
        )));
    }
    let Some(pattern) = &args.levels_glob else {
        return Ok(None);
    };
    let files = super::matching(pattern, &format!("--levels-glob {pattern:?}"))?;
    if files.is_empty() {
        anyhow::bail!("--levels-glob {pattern:?}: no files match");
    }
    Ok(Some((PathBuf::new(), files)))
}
