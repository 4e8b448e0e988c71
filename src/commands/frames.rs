//! `dagger-lab frames <task>`: PNG frames of an episode, drawn headless, one before each
//! decision (at the env's decision rate) and one where it ended, played by a saved policy (`--policy`) or by
//! the task's expert; a contact sheet of them, and `episode.gif`, the episode at real speed.
//! Every setting of the task's experiment is a flag here too (`--difficulty`, `--level`,
//! `--track`), or comes from a run's `config.toml`.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use crate::pictures::{play, FrameWriter, GifWriter, Player};
use crate::run_folder::claim_out_dir;
use crate::tasks::{decision_rate, drawing_of, Flags, Plan, Task};

/// The animation `frames` writes beside the PNG frames.
pub const GIF_FILE: &str = "episode.gif";

/// The frames of one episode of task `T`.
#[derive(Args, Debug)]
pub struct FramesArgs<T: Task> {
    /// A policy file written by the task's experiment (default: the expert plays).
    #[arg(long)]
    pub policy: Option<PathBuf>,
    /// Decisions to record at most (the episode may end sooner).
    // No clap default: derived defaults are shared by every instance of a generic struct, so
    // the task's default is applied in `run` and shown by `tasks::with_task_defaults`.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub decisions: Option<u32>,
    /// Output folder: frame-0000.png, ... and sheet.png.
    #[arg(long)]
    pub out: PathBuf,
    /// Write into a folder that is not empty, removing the frames written there before.
    #[arg(long)]
    pub overwrite: bool,
    /// Draw the game steps inside each decision too (the framework's Mario: 6 pictures a
    /// decision, a GIF at 28.6 frames a second).
    #[arg(long)]
    pub every_step: bool,
    /// Read the settings from this TOML file, a run's `config.toml` (flags given as well
    /// override it).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// The task's settings, as its experiment takes them (the seed picks the episode and a
    /// mixture policy's draws).
    #[command(
        flatten,
        next_help_heading = "The task's settings (as its experiment takes them)"
    )]
    pub settings: T::Flags,
}

/// Plays and draws the episode the flags ask for.
pub fn run<T: Task>(args: &FramesArgs<T>) -> Result<()> {
    let (config, source) = crate::config::chosen(
        args.config.as_deref(),
        T::REQUIRED_FIELDS,
        &T::other_defaults(),
        |c: &mut T::Config| args.settings.apply(c),
    )?;
    let plan = Plan::<T>::new(config, &source)?;
    let parts = plan.parts();
    if args.policy.is_none() && T::person(&parts.expert).is_some() {
        anyhow::bail!(
            "frames plays a saved policy (--policy) or a machine expert; a person labels in \
             `{} --expert person` runs",
            T::NAME
        );
    }
    let seed = plan.train().seed;
    let mut player = Player::new(&parts.env, args.policy.as_deref(), &parts.expert, seed)?;
    claim_out_dir(
        &args.out,
        &["frame-*.png", "sheet.png", GIF_FILE, "*.partial"],
        args.overwrite,
        "choose another folder",
    )?;
    let start = player.start(seed);
    let drawing = drawing_of::<T>()?;
    if args.every_step && drawing.per_decision == 1 {
        anyhow::bail!(
            "--every-step: the {} task draws only at its decisions",
            T::NAME
        );
    }
    let per_decision = decision_rate::<T>(&parts.env)?;
    let rate = if args.every_step {
        per_decision * f64::from(drawing.per_decision)
    } else {
        per_decision
    };
    let (mut frames, mut gif) = (FrameWriter::new(&args.out), GifWriter::at_rate(rate)?);
    let decisions = args.decisions.unwrap_or(drawing.decisions);
    let every = args.every_step;
    let state = play::<T>(
        &drawing,
        &parts.env,
        &mut player,
        start,
        decisions,
        every,
        &mut |frame| {
            gif.push(&frame)?;
            frames.push(frame)
        },
    )?;
    let written = frames.finish()?;
    gif.finish(&args.out.join(GIF_FILE))?;
    let report = (drawing.report)(&parts.env, &state);
    println!(
        "wrote {written} frames and {GIF_FILE} of {} {} by {} to {}{}",
        report.subject,
        report.verb,
        player.name(T::EXPERT_NAME),
        args.out.display(),
        report.ending
    );
    Ok(())
}
