//! The lab's command line as a library: every experiment is a subcommand that writes its
//! results into an output folder and prints a table. The `dagger-lab` binary calls
//! [`run_from`] with the process's arguments; the Python package calls it too, so that a run
//! from Python writes what the same command line writes, byte for byte.

mod commands;
mod config;
mod diagnostics;
mod experiment;
mod person;
mod pictures;
mod plot;
mod report;
mod results;
mod run_folder;

/// A file-name-safe form of an algorithm's name, as a run's files use it (`smile:0.1` ->
/// `smile-0.1`: `policy-smile-0.1.json`).
pub use run_folder::file_stem;
/// Where a run folder keeps an algorithm's returned policy (`policy-ALGO.json`).
pub use run_folder::policy_path;
mod seeds;
mod tasks;

/// The `mario` task's settings and their choices, for front ends that take the same ones (the
/// Python envs' keywords default to [`MarioConfig::default`]'s and take its ranges and names).
pub use tasks::mario::{
    choice_name, choice_named, choice_names, rapier_power, Game, MarioConfig, StartPower,
    TIME_LIMIT_RANGE,
};

use anyhow::{Context, Result};
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

/// The most worker threads `--threads` may ask for, `--allow-many-threads` or not.
const MAX_THREADS: usize = 1024;

#[derive(Parser, Debug)]
#[command(
    name = "dagger-lab",
    version,
    about = "DAgger and its baselines on simulators written in Rust"
)]
struct Cli {
    /// Worker threads for roll-outs (0: one per core; at most 4 a core unless
    /// --allow-many-threads). Results do not depend on it.
    #[arg(long, global = true, default_value_t = 0)]
    threads: usize,
    /// Allow --threads above 4 a core.
    #[arg(long, global = true)]
    allow_many_threads: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// The paper's bounds on Kääriäinen's chain: supervised learning's mistakes grow as T^2, DAgger's as T.
    Theory(commands::theory::TheoryArgs),
    /// Every algorithm on Kääriäinen's chain, as learning curves (results.csv).
    Chain(commands::chain::ChainArgs),
    /// The paper's handwriting experiment on Taskar's OCR letters.
    Ocr(commands::ocr::OcrArgs),
    /// The experiments of the registered tasks (`mario`, `kart`).
    #[command(flatten)]
    Task(commands::registry::TaskCommand),
    /// The Mario experiment over difficulties, or the kart one over tracks.
    Sweep(commands::registry::SweepCommand),
    /// An expert playing on its own (`expert mario`: the planner on generated stages).
    Expert(commands::expert::ExpertArgs),
    /// PNG frames of an episode, rendered headless (`frames kart`).
    Frames(commands::registry::FramesCommand),
    /// A generated stage written as a level file (`level mario --format lab|marioai`, or
    /// `--game rapier`).
    Level(commands::level::LevelCommand),
    /// A level played under recorded buttons, the player's position after every tick
    /// (`replay mario`: the Mario AI Framework's game, or `--game rapier`).
    Replay(commands::replay::ReplayCommand),
    /// Speed benchmarks (`bench learners`, `bench kart`, `bench platformer`).
    Bench(commands::bench::BenchArgs),
}

/// Asks Mesa's llvmpipe to rasterise on the thread that submits (`LP_NUM_THREADS=0`), unless
/// the user set it: the kart's feature frames are 100 x 76, too small for llvmpipe's own
/// threads to pay for their hand-offs, and the lab's roll-outs already render on every core.
/// Measured (`bench kart`, medians of 5): 1,803 feature vectors a second against 1,402 on one
/// renderer, 2,801 against 2,163 side by side; the default `kart` run 65 s against 77 s, the
/// same files. Full 800x600 frames (`frames kart`, the person's page) are slower: 403 a second
/// against 527. Set first thing, before any thread starts or any adapter opens (llvmpipe reads
/// it when it opens).
pub fn rasterise_on_the_calling_thread() {
    if std::env::var_os("LP_NUM_THREADS").is_none() {
        std::env::set_var("LP_NUM_THREADS", "0");
    }
}

/// The command line, with the defaults of every task's settings in its help.
pub fn command() -> clap::Command {
    commands::registry::with_defaults(Cli::command())
}

/// Where a run's worker threads come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Workers {
    /// The process's global pool, started here (the binary: once per process).
    Global,
    /// A pool of the run's own (a library caller that runs several commands in one process).
    Own,
}

/// Runs the command line `args` (the program's name first, as `std::env::args_os` gives
/// it). `--help` and `--version` print and return `Ok`; a bad command line is the
/// `clap::Error` itself (its message; the binary prints it and exits with its status, 2).
pub fn run_from<I, T>(args: I, workers: Workers) -> Result<()>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let matches = match command().try_get_matches_from(args) {
        Ok(matches) => matches,
        Err(e) if !e.use_stderr() => {
            e.print().context("cannot print the help")?;
            return Ok(());
        }
        // The clap error itself, so that the binary exits as clap makes it (status 2).
        Err(e) => return Err(e.into()),
    };
    let cli = Cli::from_arg_matches(&matches)?;
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    if cli.threads > 4 * cores && !cli.allow_many_threads {
        anyhow::bail!(
            "--threads {} is more than 4 a core on this machine ({cores} cores): threads past \
             the cores only cost memory; give --allow-many-threads to insist",
            cli.threads
        );
    }
    // Even when insisted on: past this, starting the threads alone takes minutes.
    if cli.threads > MAX_THREADS {
        anyhow::bail!(
            "--threads {} is more than {MAX_THREADS}, the most the lab starts",
            cli.threads
        );
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(cli.threads);
    match workers {
        Workers::Global => {
            pool.build_global()
                .context("cannot start the worker threads")?;
            dispatch(&cli)
        }
        Workers::Own => pool
            .build()
            .context("cannot start the worker threads")?
            .install(|| dispatch(&cli)),
    }
}

fn dispatch(cli: &Cli) -> Result<()> {
    let started = std::time::Instant::now();
    match &cli.command {
        Command::Theory(args) => commands::theory::run(args)?,
        Command::Chain(args) => commands::chain::run(args)?,
        Command::Ocr(args) => commands::ocr::run(args)?,
        Command::Task(task) => task.run()?,
        Command::Sweep(args) => args.run()?,
        Command::Expert(args) => commands::expert::run(args)?,
        Command::Frames(args) => args.task.run()?,
        Command::Level(args) => commands::level::run(args)?,
        Command::Replay(args) => commands::replay::run(args)?,
        Command::Bench(args) => commands::bench::run(args)?,
    }
    eprintln!("done in {:.1} s", started.elapsed().as_secs_f64());
    Ok(())
}

/// One algorithm's finished run on an env the command line does not know (Python's
/// `dagger_lab.train` on a Gymnasium env), for [`write_run`].
pub struct ForeignRun<'a> {
    /// The algorithm, as results files write it.
    pub algo: &'a str,
    /// Its iterations' records.
    pub records: &'a [imitation::IterationRecord],
    /// The iteration whose policy it returns.
    pub selected_iteration: u32,
    /// That policy.
    pub policy: &'a learners::SavedPolicy,
}

/// An animated GIF from RGB frames, written as the reports' animations are (frames wider than
/// the reports' are halved): a library caller's renders, a Gymnasium env's `render()`.
pub struct Animation(pictures::GifWriter);

impl Animation {
    /// An animation of `rate` frames a second.
    pub fn at_rate(rate: f64) -> Result<Animation> {
        Ok(Animation(pictures::GifWriter::at_rate(rate)?))
    }

    /// Adds a frame of `width` x `height` pixels, `rgb` its rows top to bottom, 3 bytes a pixel.
    pub fn push_rgb(&mut self, width: u32, height: u32, rgb: &[u8]) -> Result<()> {
        let frame = image::RgbImage::from_raw(width, height, rgb.to_vec()).with_context(|| {
            format!(
                "a frame of {width} x {height} pixels holds {} bytes, not {}",
                rgb.len(),
                width as usize * height as usize * 3
            )
        })?;
        self.0
            .push(&image::DynamicImage::ImageRgb8(frame).to_rgba8())
    }

    /// Writes the GIF to `path` (atomically): its number of frames.
    pub fn finish(self, path: &std::path::Path) -> Result<usize> {
        self.0.finish(path)
    }
}

/// The folder of a run's animations, inside its run folder (`gifs`).
pub const ANIMATION_FOLDER: &str = run_folder::GIF_FOLDER;

/// Claims `out` for a fresh run of a library caller, as the command line claims its run
/// folders: refused if it holds anything, unless `overwrite` (which removes only what a run
/// writes), the refusal naming `overwrite_flag` as the caller's way to insist.
pub fn claim_run_folder(
    out: &std::path::Path,
    overwrite: bool,
    overwrite_flag: &str,
) -> Result<()> {
    run_folder::claim_out_dir_with(
        out,
        &run_folder::RUN_FILES,
        overwrite,
        "choose another folder",
        overwrite_flag,
    )?;
    run_folder::create_out_dir(out)
}

/// Writes `runs` into the claimed folder `out` as the command line writes a run's results:
/// `config.toml` (`settings`, as given), each algorithm's `policy-ALGO.json`, `results.csv`,
/// the curves, the outcomes, the paired comparisons and `report.html` (`title`, with
/// `headline` under it, and `animations`: GIFs the caller wrote in `out`, each its path in
/// `out` and its caption, of at most `decisions` frames); every file atomically, all of them
/// again after each algorithm, so that a run stopped part-way keeps what it finished.
#[allow(clippy::too_many_arguments)]
pub fn write_run(
    out: &std::path::Path,
    settings: &str,
    title: &str,
    headline: &str,
    metric: &str,
    runs: &[ForeignRun<'_>],
    animations: &[(String, String)],
    decisions: u32,
) -> Result<()> {
    let config = out.join(run_folder::CONFIG_FILE);
    imitation::files::write_atomically(&config, settings.as_bytes())
        .with_context(|| format!("cannot write {}", config.display()))?;
    for run in runs {
        learners::model_file::save_policy(&run_folder::policy_path(out, run.algo), run.policy)?;
    }
    let finished: Vec<results::Finished> = runs
        .iter()
        .map(|r| results::Finished::of(r.algo, metric, r.records, r.selected_iteration))
        .collect();
    experiment::write_outputs(out, title, metric, &finished)?;
    let figures: String = animations
        .iter()
        .map(|(file, caption)| report::figure(file, caption))
        .collect();
    let page = report::ReportPage {
        title,
        headline,
        config_toml: settings,
        finished: &finished,
        seconds_per_label: None,
        animations: &figures,
        decisions,
        time: &[],
    };
    report::write_page(out, &page)?;
    Ok(())
}
