//! `dagger-lab frames <task>`: PNG frames of an episode, drawn headless, one before each
//! decision (5 a second) and one where it ended, played by a saved policy (`--policy`) or by
//! the task's expert; and a contact sheet of them. Every setting of the task's experiment is a
//! flag here too (`--difficulty`, `--level`, `--track`), or comes from a run's `config.toml`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use imitation::{Action, Env, EpisodeSpec, Expert, Features, LearnedPolicy, Progress, Split};
use kart::render;
use learners::{model_file, SavedModel};

use crate::config::COMMAND_LINE;
use crate::results::claim_out_dir;
use crate::tasks::{Flags, Frame, Plan, Task};

/// `dagger-lab frames`: which task to play.
#[derive(clap::Args, Debug)]
pub struct FramesCommand {
    /// The task.
    #[command(subcommand)]
    pub task: crate::tasks::registry::FramesTask,
}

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
    let (mut config, source) = match &args.config {
        Some(path) => (
            crate::config::read::<T::Config>(path)?,
            path.display().to_string(),
        ),
        None => (T::Config::default(), COMMAND_LINE.to_string()),
    };
    args.settings.apply(&mut config);
    let plan = Plan::<T>::new(config, &source)?;
    let parts = plan.parts();
    let seed = plan.train().seed;
    let mut player = Player::new(&parts.env, args.policy.as_deref(), &parts.expert, seed)?;
    claim_out_dir(
        &args.out,
        &["frame-*.png", "sheet.png", "*.partial"],
        args.overwrite,
        "choose another folder",
    )?;
    let mut state = player.start(seed);
    let mut frames = FrameWriter::new(&args.out);
    for step in 0..args.decisions.unwrap_or(T::FRAMES_DECISIONS) as usize {
        frames.push(T::picture(&parts.env, &state)?)?;
        let action = player.act(&state, step);
        if parts.env.step(&mut state, action) == Progress::Done {
            break;
        }
    }
    frames.push(T::picture(&parts.env, &state)?)?;
    let written = frames.finish()?;
    let report = T::frames_report(&parts.env, &state);
    println!(
        "wrote {written} frames of {} {} by {} to {}{}",
        report.subject,
        report.verb,
        player.name(T::EXPERT_NAME),
        args.out.display(),
        report.ending
    );
    Ok(())
}

/// Who plays a frames episode: a saved policy (on the features it sees) or the game's expert.
struct Player<'a, E: Env> {
    env: &'a E,
    policy: Option<(String, LearnedPolicy<SavedModel>)>,
    expert: &'a dyn Expert<E>,
    features: Features,
    rng: imitation::seed::Rng,
}

impl<'a, E: Env> Player<'a, E> {
    /// The policy at `policy` if given (checked against `env`), else `expert`; `seed` seeds a
    /// mixture policy's draws.
    fn new(
        env: &'a E,
        policy: Option<&Path>,
        expert: &'a dyn Expert<E>,
        seed: u64,
    ) -> Result<Self> {
        Ok(Player {
            env,
            policy: policy.map(|p| load_policy(p, env)).transpose()?,
            expert,
            features: env.feature_space().buffer(),
            rng: imitation::seed::rng(seed, &[imitation::seed::salt::FRAMES]),
        })
    }

    /// The episode a frames run plays: the first training episode of `seed` (a stage
    /// generated from it; the kart at the start line).
    fn start(&self, seed: u64) -> E::State {
        self.env.reset(&EpisodeSpec {
            split: Split::Train,
            iteration: 1,
            index: 0,
            seed,
        })
    }

    fn act(&mut self, state: &E::State, step: usize) -> Action {
        match &self.policy {
            Some((_, p)) => {
                self.env.observe(state, &mut self.features);
                p.act(self.features.row(), step, &mut self.rng)
            }
            None => self.expert.act(self.env, state, &mut self.rng),
        }
    }

    /// Who played, for the report.
    fn name(&self, expert: &'a str) -> &str {
        self.policy.as_ref().map_or(expert, |(a, _)| a.as_str())
    }
}

/// A saved policy, checked to fit the game's features and actions.
fn load_policy(path: &Path, env: &impl Env) -> Result<(String, LearnedPolicy<SavedModel>)> {
    let saved = model_file::load_policy(path)?;
    let (dim, actions) = (env.feature_space().dim(), env.action_space());
    for (_, model) in saved.to_policy().models() {
        let found = model.features();
        if found != dim {
            anyhow::bail!(
                "{}: a model of {found} features, this game has {dim} (a policy of another game?)",
                path.display()
            );
        }
        if model.action_space() != actions {
            anyhow::bail!(
                "{}: a model that chooses {:?}, this game takes {actions:?}",
                path.display(),
                model.action_space()
            );
        }
    }
    Ok((saved.algorithm.clone(), saved.to_policy()))
}

/// Writes frames as they come (`frame-0000.png`, ...) and keeps a thinning sample of them for
/// the contact sheet, so a long episode never sits in memory.
struct FrameWriter<'a> {
    out: &'a Path,
    written: usize,
    /// Every `stride`-th frame so far, with its number.
    kept: Vec<(usize, Frame)>,
    stride: usize,
}

/// Frames kept for the sheet at most (it shows up to 16 of them).
const KEPT: usize = 32;

impl FrameWriter<'_> {
    fn new(out: &Path) -> FrameWriter<'_> {
        FrameWriter {
            out,
            written: 0,
            kept: Vec::new(),
            stride: 1,
        }
    }

    fn push(&mut self, frame: Frame) -> Result<()> {
        let path = self.out.join(format!("frame-{:04}.png", self.written));
        render::write_png(&path, &frame.2, frame.0, frame.1)
            .with_context(|| format!("cannot write {}", path.display()))?;
        if self.written.is_multiple_of(self.stride) {
            self.kept.push((self.written, frame));
            if self.kept.len() > KEPT {
                self.stride *= 2;
                let stride = self.stride;
                self.kept.retain(|(k, _)| k % stride == 0);
            }
        }
        self.written += 1;
        Ok(())
    }

    /// Writes `sheet.png`: up to 16 of the frames, evenly spaced, 4 a row, quartered when large.
    fn finish(self) -> Result<usize> {
        let path = self.out.join("sheet.png");
        let Some((_, (w, h, _))) = self.kept.first() else {
            return Ok(0);
        };
        let (w, h) = (*w, *h);
        let shrink = if w > 400 { 4 } else { 1 };
        let picked: Vec<&Frame> = self
            .kept
            .iter()
            .step_by(self.kept.len().div_ceil(16).max(1))
            .map(|(_, f)| f)
            .collect();
        let (fw, fh) = ((w / shrink) as usize, (h / shrink) as usize);
        let columns = 4.min(picked.len());
        let rows = picked.len().div_ceil(columns);
        let (sw, sh) = (columns * (fw + 2), rows * (fh + 2));
        let mut sheet: Vec<u8> = [0, 0, 0, 255].repeat(sw * sh);
        for (k, (_, _, pixels)) in picked.iter().enumerate() {
            let (x0, y0) = ((k % columns) * (fw + 2) + 1, (k / columns) * (fh + 2) + 1);
            for y in 0..fh {
                for x in 0..fw {
                    let src = ((y * shrink as usize) * w as usize + x * shrink as usize) * 4;
                    let dst = ((y0 + y) * sw + x0 + x) * 4;
                    sheet[dst..dst + 4].copy_from_slice(&pixels[src..src + 4]);
                }
            }
        }
        render::write_png(&path, &sheet, sw as u32, sh as u32)
            .with_context(|| format!("cannot write {}", path.display()))?;
        Ok(self.written)
    }
}
