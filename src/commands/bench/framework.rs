//! `bench framework`: the framework's Mario (our port) on one thread, beside the Java game
//! with `--java`, on the recorded games of the reference traces.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use crate::results::print_table;

use super::*;

#[derive(Args, Debug)]
pub struct FrameworkBenchArgs {
    /// The reference traces: their `*.astar.inputs` files are the games played.
    #[arg(long, default_value = "crates/platformer/tests/traces")]
    pub traces: PathBuf,
    /// Where the framework's sample levels are (the traces of `ge-lvl-1` etc. play them).
    #[arg(long, default_value = "../shared/data/marioai")]
    pub samples: PathBuf,
    /// A checkout of amidos2006/Mario-AI-Framework: build it with
    /// `tools/marioai/BenchGame.java` (needs a JDK) and time the Java game on the same games.
    #[arg(long)]
    pub java: Option<PathBuf>,
    /// Timed passes, 1 to 1000; the median is reported.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1_000))]
    pub repeats: u32,
}

/// The A* games of the reference traces, started small: each level file, its inputs.
pub(super) fn astar_games(args: &FrameworkBenchArgs) -> Result<Vec<(PathBuf, PathBuf)>> {
    let mut games = Vec::new();
    for entry in std::fs::read_dir(&args.traces)
        .with_context(|| format!("cannot read {}", args.traces.display()))?
    {
        let inputs = entry?.path();
        let name = inputs
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        if !name.ends_with(".small.astar.inputs") {
            continue;
        }
        let stem = name.split('.').next().unwrap_or_default().to_string();
        let ours = args.traces.join("levels").join(format!("{stem}.txt"));
        let level = if ours.exists() {
            ours
        } else {
            args.samples.join(format!("{stem}.txt"))
        };
        games.push((level, inputs));
    }
    games.sort();
    if games.is_empty() {
        anyhow::bail!("{}: no *.small.astar.inputs traces", args.traces.display());
    }
    Ok(games)
}

/// The port replaying the framework's A* games (`game ticks/s`), and from every state on the
/// way a copy advanced one tick (`clone+tick/s`, what a planner does at every node); with
/// `--java`, the Java game on the same games, side by side.
pub(super) fn framework_bench(args: &FrameworkBenchArgs) -> Result<()> {
    use ::platformer::framework::{parse_inputs, Keys, Map, Status, World};
    let files = astar_games(args)?;
    let mut games: Vec<(Map, Vec<Keys>)> = Vec::new();
    for (level, inputs) in &files {
        let map = Map::load(level, None)?;
        let name = inputs.display().to_string();
        let keys = parse_inputs(&std::fs::read_to_string(inputs)?, &name)?;
        games.push((map, keys));
    }
    let starts: Vec<World> = games
        .iter()
        .map(|(map, _)| World::new(map, 0, 200))
        .collect();
    let mut snapshots: Vec<(usize, World, Keys)> = Vec::new();
    for (g, ((map, keys), start)) in games.iter().zip(&starts).enumerate() {
        let mut world = *start;
        for &k in keys {
            if world.status != Status::Running {
                break;
            }
            snapshots.push((g, world, k));
            world.tick(map, k);
        }
    }
    let ticks = snapshots.len();
    let (loop_s, _) = time(args.repeats, || {
        for ((map, keys), start) in games.iter().zip(&starts) {
            let mut world = *start;
            for &k in keys {
                if world.status != Status::Running {
                    break;
                }
                world.tick(map, k);
            }
            std::hint::black_box(&world);
        }
    });
    let (forward_s, _) = time(args.repeats, || {
        for (g, snapshot, keys) in &snapshots {
            let mut branch = *std::hint::black_box(snapshot);
            branch.tick(&games[*g].0, *keys);
            std::hint::black_box(&branch);
        }
    });
    let (ours_loop, ours_forward) = (ticks as f64 / loop_s, ticks as f64 / forward_s);
    let java = match &args.java {
        Some(dir) => Some(java_bench(dir, args.repeats, &files)?),
        None => None,
    };
    let mut rows = vec![vec![
        "ours (Rust)".to_string(),
        ticks.to_string(),
        format!("{ours_loop:.0}"),
        format!("{ours_forward:.0}"),
        std::mem::size_of::<World>().to_string(),
    ]];
    if let Some((java_ticks, java_loop, java_forward)) = java {
        rows.push(vec![
            "the framework (Java)".to_string(),
            java_ticks.to_string(),
            format!("{java_loop:.0}"),
            format!("{java_forward:.0}"),
            String::new(),
        ]);
        rows.push(vec![
            "ratio".to_string(),
            String::new(),
            format!("{:.1}x", ours_loop / java_loop),
            format!("{:.1}x", ours_forward / java_forward),
            String::new(),
        ]);
    }
    print_table(
        &[
            "game",
            "ticks timed",
            "game ticks/s",
            "clone+tick/s",
            "state bytes",
        ],
        &rows,
    );
    Ok(())
}

/// Builds the framework with `tools/marioai/BenchGame.java` and times it on `games`: ticks a
/// pass, game ticks a second, clone-plus-tick a second.
pub(super) fn java_bench(
    framework: &std::path::Path,
    repeats: u32,
    games: &[(PathBuf, PathBuf)],
) -> Result<(usize, f64, f64)> {
    let bench = PathBuf::from("tools/marioai/BenchGame.java");
    check_java_side(framework, &bench)?;
    let build = TempDir::new("dagger-lab-benchgame")?;
    let mut sources = vec![bench.display().to_string()];
    // The engine's MarioGame imports the human agent.
    for folder in ["src/engine", "src/agents/human"] {
        for entry in glob::glob(&format!("{}/{folder}/**/*.java", framework.display()))? {
            sources.push(entry?.display().to_string());
        }
    }
    let javac = std::process::Command::new("javac")
        .arg("-nowarn")
        .arg("-d")
        .arg(build.path())
        .args(&sources)
        .output()
        .context("cannot run javac: install a JDK (apt-get install default-jdk-headless)")?;
    anyhow::ensure!(
        javac.status.success(),
        "javac failed: {}",
        String::from_utf8_lossy(&javac.stderr)
    );
    let mut java = std::process::Command::new("java");
    // A pass is short: 100 warm-up passes let the JIT settle first.
    java.arg("-Djava.awt.headless=true")
        .arg("-Dbench.warmup=100")
        .arg("-cp")
        .arg(build.path())
        .arg("BenchGame")
        .arg(repeats.to_string())
        .arg("200")
        .arg("0");
    for (level, inputs) in games {
        java.arg(level).arg(inputs);
    }
    let out = java.output().context("cannot run java")?;
    anyhow::ensure!(
        out.status.success(),
        "BenchGame failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line = String::from_utf8_lossy(&out.stdout);
    let v: serde_json::Value = serde_json::from_str(line.trim())
        .with_context(|| format!("BenchGame printed `{}`", line.trim()))?;
    let field = |k: &str| {
        v[k].as_f64()
            .ok_or_else(|| anyhow::anyhow!("BenchGame's output has no `{k}`: {line}"))
    };
    Ok((
        field("ticks")? as usize,
        field("game_ticks_per_sec")?,
        field("forward_per_sec")?,
    ))
}
