//! `bench planner`: what the planner costs, on one thread: milliseconds a decision and a game
//! second, on generated stages and on a folder of level files (the Mario AI Framework's
//! corpus), and with `--java` the framework's own A* agent on the same files in the Java game.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;

use crate::commands::expert::{jobs, summary_row, MarioExpertArgs, Played, SUMMARY_COLUMNS};
use crate::results::{median, print_table};
use crate::tasks::mario::{game_planner, Game, StartPower};
use crate::tasks::stages::{parse_difficulties, Difficulties};
use platformer::generator::StageGenerator;
use platformer::level_file::ReadFormat;

#[derive(Args, Debug)]
pub struct PlannerBenchArgs {
    /// Difficulties of the generated stages: one (5), a list (0,5,10) or a range (0-10).
    #[arg(long, default_value = "0,5,10", value_parser = parse_difficulties)]
    pub difficulty: Difficulties,
    /// Generated stages per difficulty (seeds 1, 2, ...).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub stages: u64,
    /// A folder of level files (.txt, in it and its sub-folders) to play too: the framework's
    /// corpus (`../shared/data/marioai`, or its whole level set).
    #[arg(long)]
    pub levels: Option<PathBuf>,
    /// A checkout of amidos2006/Mario-AI-Framework: its A* agent plays the `--levels` files in
    /// the Java game (`tools/marioai/astar_corpus.sh`, needs a JDK), timed beside ours.
    #[arg(long, requires = "levels")]
    pub java: Option<PathBuf>,
    /// Game seconds a level file lasts (both players; the generated stages keep their own). Level
    /// files start the player small, as the framework's `PlayLevel` does.
    #[arg(long, default_value_t = 20, value_parser = crate::tasks::mario::time_limit_parser())]
    pub time_limit: u32,
    /// The game: framework (the Mario AI Framework's, tick for tick) or rapier (the lab's
    /// physics platformer; the lab's old platformer, `ours`, was removed).
    #[arg(long, default_value = "framework", value_parser = Game::parser())]
    pub game: Game,
    /// Children the planner simulates per decision, at most (unset: the game's own).
    #[arg(
        long,
        help = crate::tasks::mario::planner_budget_help("Children the planner simulates per decision, at most"),
        value_parser = clap::value_parser!(u64).range(platformer::planner::BUDGET_RANGE)
    )]
    pub budget: Option<u64>,
}

/// The `expert mario` settings of one part of the bench.
fn expert_args(args: &PlannerBenchArgs, levels: Option<PathBuf>) -> MarioExpertArgs {
    let files = levels.is_some();
    MarioExpertArgs {
        difficulty: args.difficulty.clone(),
        stages: args.stages,
        seed: 1,
        level: None,
        time_limit: files.then_some(args.time_limit),
        levels,
        levels_glob: None,
        level_format: ReadFormat::Auto,
        // Level files start small, as the framework's `PlayLevel` (and the A* beside) starts
        // them; generated stages as `mario` plays them.
        start_power: if files {
            StartPower::Small
        } else {
            StartPower::default()
        },
        skip_unreadable: false,
        budget: args.budget,
        game: args.game,
        generator: StageGenerator::default(),
        out: PathBuf::new(),
        overwrite: false,
    }
}

pub fn run(args: &PlannerBenchArgs) -> Result<()> {
    let script = Path::new("tools/marioai/astar_corpus.sh");
    if let Some(framework) = &args.java {
        if args.game != Game::Framework {
            anyhow::bail!("--java times the framework's A* on its own game: give --game framework");
        }
        super::check_java_side(framework, script)?;
    }
    let mut table = Vec::new();
    let game = args.game.describe();
    let stages = match args.game {
        Game::Framework => "2009 stages",
        Game::Rapier => "generated stages",
    };
    let part = expert_args(args, None);
    let generated = jobs(&part)?.play(&part, true)?;
    for &d in &args.difficulty.0 {
        let of: Vec<&Played> = generated.iter().filter(|p| p.difficulty == d).collect();
        table.push(summary_row(format!("ours, difficulty {d} ({stages})"), &of));
    }
    if let Some(dir) = &args.levels {
        let part = expert_args(args, Some(dir.clone()));
        let played = jobs(&part)?.play(&part, true)?;
        let all: Vec<&Played> = played.iter().collect();
        table.push(summary_row(format!("ours, {}", dir.display()), &all));
        if let Some(framework) = &args.java {
            let files: Vec<PathBuf> = played.iter().map(|p| dir.join(&p.level)).collect();
            table.push(java_row(script, framework, dir, &files, args.time_limit)?);
        }
    }
    println!(
        "the planner on {game}, one thread, budget {}:",
        game_planner(args.game, args.budget).budget
    );
    print_table(&SUMMARY_COLUMNS, &table);
    if args.java.is_some() {
        let ours = format!("{} ticks", platformer::framework::TICKS_PER_DECISION);
        println!(
            "(the A*'s decisions are ticks of {} ms, ours {ours}: compare ms a game second; its \
             median is the median of the files' medians)",
            platformer::framework::TICK_MS
        );
    }
    Ok(())
}

/// The framework's A* on `files` (under `dir`), in the Java game: the summary's columns, from
/// `tools/marioai/astar_corpus.sh`'s CSV (per file: status, ticks, median, largest and total
/// ms; no distance).
fn java_row(
    script: &Path,
    framework: &Path,
    dir: &Path,
    files: &[PathBuf],
    seconds: u32,
) -> Result<Vec<String>> {
    let out = std::process::Command::new("bash")
        .arg(script)
        .arg(framework)
        .arg(seconds.to_string())
        .args(files)
        .output()
        .with_context(|| format!("cannot run {}", script.display()))?;
    anyhow::ensure!(
        out.status.success(),
        "{} failed: {}",
        script.display(),
        String::from_utf8_lossy(&out.stderr).trim()
    );
    let mut reader = csv::Reader::from_reader(out.stdout.as_slice());
    let (mut wins, mut medians, mut max_ms, mut total_ms, mut ticks, mut n) =
        (0, Vec::new(), 0.0f64, 0.0, 0u64, 0);
    for record in reader.deserialize::<JavaRow>() {
        let record = record.context("astar_corpus.sh's CSV")?;
        wins += usize::from(record.status == "WIN");
        if record.ticks > 0 {
            medians.push(record.median_ms);
        }
        max_ms = max_ms.max(record.max_ms);
        total_ms += record.total_ms;
        ticks += record.ticks;
        n += 1;
    }
    anyhow::ensure!(n > 0, "astar_corpus.sh played no level file");
    let game_seconds = ticks as f64 * f64::from(platformer::framework::TICK_MS) / 1e3;
    Ok(vec![
        format!("the framework's A* (Java), {}", dir.display()),
        format!("{wins}/{n}"),
        "-".to_string(),
        format!("{:.2}", median(&mut medians)),
        format!("{max_ms:.2}"),
        format!("{:.1}", total_ms / game_seconds.max(1e-9)),
        "-".to_string(),
    ])
}

/// A row of `tools/marioai/AStarCorpus.java`'s CSV.
#[derive(serde::Deserialize)]
struct JavaRow {
    status: String,
    ticks: u64,
    median_ms: f64,
    max_ms: f64,
    total_ms: f64,
}
