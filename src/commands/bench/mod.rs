//! `dagger-lab bench`: speed benchmarks that print a table or JSON lines.

mod planner;
mod platformer;

use std::time::Instant;

use std::path::PathBuf;

use anyhow::{anyhow, Context, Result};
use clap::{Args, Subcommand};
use imitation::{Action, Dataset};
use learners::{synthetic, LinearSvm, Multiclass, Reduction, Ridge, RidgeStats, Solver, SvmParams};
use serde_json::json;

use crate::results::{median, print_table};

#[derive(Args, Debug)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub what: BenchWhat,
}

#[derive(Subcommand, Debug)]
pub enum BenchWhat {
    /// Fit times of the base learners on synthetic data with a planted linear model.
    Learners(LearnerBenchArgs),
    /// Kart rendering: full 800x600 frames with readback, and complete feature vectors, per second.
    Kart(KartBenchArgs),
    /// The framework's Mario (our port) on one thread, beside the Java game with `--java`:
    /// ticks a second replaying recorded games, and clone-plus-tick a second.
    Framework(FrameworkBenchArgs),
    /// The planner's cost on one thread, ms a decision and a game second, on generated stages
    /// and level files, beside the framework's A* in the Java game with `--java`.
    Planner(planner::PlannerBenchArgs),
    /// The Mario games' speed on one thread, side by side: the Rapier game with and without
    /// its objects and the framework's, game frames a second and a state's copy (or restore)
    /// plus a step a second, on the planner's decisions.
    Platformer(platformer::PlatformerBenchArgs),
}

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
fn astar_games(args: &FrameworkBenchArgs) -> Result<Vec<(PathBuf, PathBuf)>> {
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
fn framework_bench(args: &FrameworkBenchArgs) -> Result<()> {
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

/// Checks, before anything is played, what `--java` needs: a checkout of the framework and the
/// lab's Java tool beside it (in `tools/marioai/`, found from the repository's root).
fn check_java_side(framework: &std::path::Path, tool: &std::path::Path) -> Result<()> {
    anyhow::ensure!(
        framework.join("src/engine").is_dir(),
        "{}/src/engine not found: --java takes a checkout of amidos2006/Mario-AI-Framework",
        framework.display()
    );
    anyhow::ensure!(
        tool.exists(),
        "{} not found: run from the repository's root",
        tool.display()
    );
    Ok(())
}

/// Builds the framework with `tools/marioai/BenchGame.java` and times it on `games`: ticks a
/// pass, game ticks a second, clone-plus-tick a second.
fn java_bench(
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

/// A scratch folder removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(prefix: &str) -> Result<TempDir> {
        let path = std::env::temp_dir().join(format!("{prefix}-{}", std::process::id()));
        std::fs::create_dir_all(&path)
            .with_context(|| format!("cannot create {}", path.display()))?;
        Ok(TempDir(path))
    }

    fn path(&self) -> &std::path::Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[derive(Args, Debug)]
pub struct KartBenchArgs {
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Frames rendered for each figure, 1 to 100000 (after 10 warm-up frames).
    #[arg(long, default_value_t = 300, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub frames: u32,
    /// A built-in track (oval, kidney, star) or a track file.
    #[arg(long, default_value = "star")]
    pub track: String,
    /// Feature vectors rendered side by side, each by its own renderer on its own thread, 1 to
    /// 64 (a run's roll-outs render on every worker thread at once).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub renderers: u32,
    /// Frames rendered in one submission for the batched figures, 1 to 256 (what sharing the
    /// round trip to the device would gain; runs render a frame at a time).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=256))]
    pub batch: u32,
}

fn kart_bench(args: &KartBenchArgs) -> Result<()> {
    use kart::{render, Dynamics, Kart, PurePursuit, Renderer, Track};
    let track = Track::named_or_file(&args.track)?;
    let (dynamics, expert) = (Dynamics::default(), PurePursuit::default());
    // The expert's states along a lap, so that every frame shows something new.
    let mut kart = Kart::at_start(&track);
    let mut states = Vec::new();
    for _ in 0..args.frames + 10 {
        let u = expert.steer(&track, &dynamics, &kart);
        kart.decide(&track, &dynamics, u);
        states.push(kart);
    }
    let warm_up = |renderer: &mut Renderer| -> Result<()> {
        for s in &states[..10] {
            renderer.render(&track, s, render::FRAME)?;
        }
        Ok(())
    };
    // Frames a second since `start`.
    let rate = |start: Instant| f64::from(args.frames) / start.elapsed().as_secs_f64();
    let mut renderer = Renderer::new(&track)?;
    warm_up(&mut renderer)?;
    let start = Instant::now();
    for s in &states[10..] {
        std::hint::black_box(renderer.render(&track, s, render::FRAME)?);
    }
    let frames = rate(start);
    let batch = args.batch as usize;
    let one_features = |renderer: &mut Renderer, share: &[Kart]| -> Result<()> {
        for s in share {
            std::hint::black_box(renderer.features(&track, s)?);
        }
        Ok(())
    };
    let batched_features = |renderer: &mut Renderer, share: &[Kart]| -> Result<()> {
        for karts in share.chunks(batch) {
            std::hint::black_box(renderer.features_many(&track, karts)?);
        }
        Ok(())
    };
    let start = Instant::now();
    one_features(&mut renderer, &states[10..])?;
    let features = rate(start);
    // Side by side: each renderer draws every n-th state, all at once.
    let n = args.renderers as usize;
    let mut renderers = vec![renderer];
    while renderers.len() < n {
        let mut r = Renderer::new(&track)?;
        warm_up(&mut r)?;
        renderers.push(r);
    }
    let shares: Vec<Vec<Kart>> = (0..n)
        .map(|k| states[10..].iter().skip(k).step_by(n).copied().collect())
        .collect();
    let side_by_side_rate = |renderers: &mut Vec<Renderer>,
                             each: &(dyn Fn(&mut Renderer, &[Kart]) -> Result<()> + Sync)|
     -> Result<f64> {
        let start = Instant::now();
        std::thread::scope(|scope| -> Result<()> {
            let handles: Vec<_> = renderers
                .iter_mut()
                .zip(&shares)
                .map(|(r, share)| scope.spawn(|| each(r, share)))
                .collect();
            for h in handles {
                h.join()
                    .map_err(|_| anyhow!("a renderer's thread panicked"))??;
            }
            Ok(())
        })?;
        Ok(rate(start))
    };
    let side_by_side = side_by_side_rate(&mut renderers, &one_features)?;
    let start = Instant::now();
    batched_features(&mut renderers[0], &states[10..])?;
    let batched = rate(start);
    let batched_side_by_side = side_by_side_rate(&mut renderers, &batched_features)?;
    let adapter = renderers[0].adapter.clone();
    if args.json {
        println!(
            "{}",
            json!({"render_800x600_fps": frames, "features_fps": features,
                   "renderers": n, "features_fps_side_by_side": side_by_side,
                   "batch": batch, "features_fps_batched": batched,
                   "features_fps_batched_side_by_side": batched_side_by_side,
                   "adapter": adapter})
        );
    } else {
        print_table(
            &[
                "adapter",
                "800x600 frames/s",
                "feature vectors/s",
                &format!("feature vectors/s, {n} renderers"),
                &format!("{batch} a submission"),
                &format!("{n} renderers, {batch} a submission"),
            ],
            &[vec![
                adapter,
                format!("{frames:.0}"),
                format!("{features:.0}"),
                format!("{side_by_side:.0}"),
                format!("{batched:.0}"),
                format!("{batched_side_by_side:.0}"),
            ]],
        );
    }
    Ok(())
}

#[derive(Args, Debug)]
pub struct LearnerBenchArgs {
    /// Print one JSON object a line instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Fits per shape, 1 to 1000; the median time is reported.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1_000))]
    pub repeats: u32,
    /// Divide every n by this, 1 to 100 (for a quick look; the quoted figures use 1).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=100))]
    pub shrink: u64,
    /// Only these shapes, comma-separated.
    #[arg(long, value_delimiter = ',', value_parser = clap::builder::PossibleValuesParser::new(SHAPES))]
    pub only: Vec<String>,
}

/// The shapes `bench learners` times.
const SHAPES: [&str; 4] = ["ridge", "ridge-refit", "svm-sparse-4", "ovo-26"];

pub fn run(args: &BenchArgs) -> Result<()> {
    match &args.what {
        BenchWhat::Learners(a) => learners_bench(a),
        BenchWhat::Kart(a) => kart_bench(a),
        BenchWhat::Framework(a) => framework_bench(a),
        BenchWhat::Planner(a) => planner::run(a),
        BenchWhat::Platformer(a) => platformer::run(a),
    }
}

struct Measured {
    name: &'static str,
    n: usize,
    d: usize,
    seconds: f64,
    quality_key: &'static str,
    quality: f64,
}

/// Times `fit` `repeats` times, returns the median seconds and the last model.
fn time<M>(repeats: u32, mut fit: impl FnMut() -> M) -> (f64, M) {
    let mut times = Vec::new();
    let mut model = None;
    for _ in 0..repeats {
        let start = Instant::now();
        model = Some(fit());
        times.push(start.elapsed().as_secs_f64());
    }
    (median(&mut times), model.expect("repeats >= 1"))
}

/// Splits generated rows into the first `n` for fitting and the rest for measuring.
fn split(data: Dataset, n: usize) -> (Dataset, Dataset) {
    let total = data.len();
    (data.select(0..n), data.select(n..total))
}

fn learners_bench(args: &LearnerBenchArgs) -> Result<()> {
    let wanted = |name: &str| args.only.is_empty() || args.only.iter().any(|o| o == name);
    let shrink = args.shrink as usize;
    let mut results = Vec::new();
    if wanted("ridge") {
        let (n, d) = (20_000 / shrink, 1_425);
        let (data, _, _) = synthetic::regression(n + 2_000, d, 1.0, 1);
        let (fit, test) = split(data, n);
        let (seconds, model) = time(args.repeats, || {
            Ridge { lambda: 1e-3 }.fit(&fit).expect("ridge fits")
        });
        let quality = synthetic::r2(&test, |x| model.predict(x));
        results.push(Measured {
            name: "ridge",
            n,
            d,
            seconds,
            quality_key: "r2",
            quality,
        });
    }
    if wanted("ridge-refit") {
        // DAgger's refit: 19,000 rows already in the statistics, 1,000 new ones (one kart lap).
        let (n, d) = (20_000 / shrink, 1_425);
        let (data, _, _) = synthetic::regression(n + 2_000, d, 1.0, 1);
        let (fit, test) = split(data, n);
        let ridge = Ridge { lambda: 1e-3 };
        let mut seen = RidgeStats::default();
        ridge
            .fit_incremental(&fit.select(0..n - n / 20), &mut seen)
            .expect("ridge fits");
        let (seconds, model) = time(args.repeats, || {
            let mut stats = seen.clone();
            ridge
                .fit_incremental(&fit, &mut stats)
                .expect("ridge refits")
        });
        let quality = synthetic::r2(&test, |x| model.predict(x));
        results.push(Measured {
            name: "ridge-refit",
            n,
            d,
            seconds,
            quality_key: "r2",
            quality,
        });
    }
    if wanted("svm-sparse-4") {
        let (n, d) = (100_000 / shrink, 27_152);
        let (fit, test) = split(synthetic::buttons(n + 10_000, d, 200, 4, 2), n);
        let learner = LinearSvm {
            params: SvmParams {
                lambda: 1e-4,
                ..SvmParams::default()
            },
            solver: learners::Solver::Sgd,
            ..LinearSvm::default()
        };
        let (seconds, model) = time(args.repeats, || {
            learner.fit_warm(&fit, &mut None, 1).expect("svm fits")
        });
        let quality = synthetic::bit_accuracy(&test, 4, |x| model.predict_bits(x));
        results.push(Measured {
            name: "svm-sparse-4",
            n,
            d,
            seconds,
            quality_key: "accuracy",
            quality,
        });
    }
    if wanted("ovo-26") {
        let (n, d) = (47_000 / shrink, 154);
        let (fit, test) = split(synthetic::classes(n + 5_000, d, 26, 0.3, 3), n);
        let learner = Multiclass {
            reduction: Reduction::OneVsOne,
            params: SvmParams {
                lambda: 1e-4,
                ..SvmParams::default()
            },
            solver: Solver::Sgd,
        };
        let (seconds, model) = time(args.repeats, || learner.fit(&fit, 1).expect("ovo fits"));
        let quality = synthetic::accuracy(&test, |x| Action::Class(model.predict(x)));
        results.push(Measured {
            name: "ovo-26",
            n,
            d,
            seconds,
            quality_key: "accuracy",
            quality,
        });
    }
    if args.json {
        for m in &results {
            let mut line = json!({"name": m.name, "n": m.n, "d": m.d, "seconds": m.seconds});
            line[m.quality_key] = json!(m.quality);
            println!("{line}");
        }
    } else {
        let rows: Vec<Vec<String>> = results
            .iter()
            .map(|m| {
                vec![
                    m.name.to_string(),
                    m.n.to_string(),
                    m.d.to_string(),
                    format!("{:.3}", m.seconds),
                    format!("{} {:.4}", m.quality_key, m.quality),
                ]
            })
            .collect();
        print_table(&["name", "n", "d", "median s", "held-out quality"], &rows);
    }
    Ok(())
}
