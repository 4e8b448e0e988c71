//! `dagger-lab frames`: PNG frames of an episode, drawn headless, one per decision (5 a second),
//! played by a saved policy (`--policy`) or by the game's expert; and a contact sheet of them.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use imitation::{Action, Env, EpisodeSpec, Expert, Features, LearnedPolicy, Progress, Split};
use kart::{render, KartTask, PurePursuit, Track};
use learners::{model_file, SavedModel};
use platformer::planner::Planner;
use platformer::task::MarioTask;
use platformer::{draw, Level};

use crate::results::create_out_dir;

#[derive(Args, Debug)]
pub struct FramesArgs {
    #[command(subcommand)]
    pub game: FramesGame,
}

#[derive(Subcommand, Debug)]
pub enum FramesGame {
    /// The platformer's screen with its HUD (320x256), one frame per decision.
    Mario(MarioFramesArgs),
    /// The kart's 800x600 chase view, one frame per steering decision.
    Kart(KartFramesArgs),
}

#[derive(Args, Debug)]
pub struct MarioFramesArgs {
    /// A policy file written by `dagger-lab mario` (default: the planner expert plays).
    #[arg(long)]
    pub policy: Option<PathBuf>,
    /// Seed of the generated stage (and of a mixture policy's draws).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(0..=platformer::generator::TOP_DIFFICULTY as i64))]
    pub difficulty: u32,
    /// Play this level file instead of a generated stage.
    #[arg(long)]
    pub level: Option<PathBuf>,
    /// Decisions to record at most (the episode may end sooner).
    #[arg(long, default_value_t = 400, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub decisions: u32,
    /// Output folder: frame-0000.png, ... and sheet.png.
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct KartFramesArgs {
    /// A policy file written by `dagger-lab kart` (default: the pure-pursuit expert drives).
    #[arg(long)]
    pub policy: Option<PathBuf>,
    /// A built-in track (oval, kidney, star) or a track file.
    #[arg(long, default_value = "star")]
    pub track: String,
    /// Seed of a mixture policy's draws.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Steering decisions to record (5 a second).
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub decisions: u32,
    /// Output folder: frame-0000.png, ... and sheet.png.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(args: &FramesArgs) -> Result<()> {
    match &args.game {
        FramesGame::Mario(a) => mario_frames(a),
        FramesGame::Kart(a) => kart_frames(a),
    }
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

    /// The episode a frames run plays.
    fn start(&self, seed: u64) -> E::State {
        self.env.reset(&EpisodeSpec {
            split: Split::Test,
            iteration: 0,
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
    let dim = env.feature_space().dim();
    for (_, model) in saved.to_policy().models() {
        let found = match model {
            SavedModel::Ridge(m) => m.weights.len(),
            SavedModel::LinearSvm(m) => m.outputs.first().map_or(0, |o| o.weights.len()),
            SavedModel::Multiclass(m) => m.dim,
        };
        if found != dim {
            anyhow::bail!(
                "{}: a model of {found} features, this game has {dim} (a policy of another game?)",
                path.display()
            );
        }
    }
    Ok((saved.algorithm.clone(), saved.to_policy()))
}

type Frame = (u32, u32, Vec<u8>);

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

fn mario_frames(args: &MarioFramesArgs) -> Result<()> {
    create_out_dir(&args.out)?;
    let task = match &args.level {
        Some(path) => MarioTask::fixed(Level::load(path)?)?,
        None => MarioTask::generated(args.difficulty),
    };
    let planner = Planner::default();
    let mut player = Player::new(&task, args.policy.as_deref(), &planner, args.seed)?;
    let mut episode = player.start(args.seed);
    let mut frames = FrameWriter::new(&args.out);
    let snapshot = |e: &platformer::task::MarioState| {
        let image = draw::draw(&e.stage, &e.game);
        (image.width as u32, image.height as u32, image.pixels)
    };
    for step in 0..args.decisions as usize {
        frames.push(snapshot(&episode))?;
        let action = player.act(&episode, step);
        if task.step(&mut episode, action) == Progress::Done {
            break;
        }
    }
    frames.push(snapshot(&episode))?;
    let written = frames.finish()?;
    let stage = &episode.stage;
    println!(
        "wrote {} frames of {} played by {} to {}: {} at distance {:.0} of {:.0}",
        written,
        stage.level.name,
        player.name("the planner"),
        args.out.display(),
        episode.game.outcome.name(),
        episode.game.distance(stage),
        stage.length()
    );
    Ok(())
}

fn kart_frames(args: &KartFramesArgs) -> Result<()> {
    create_out_dir(&args.out)?;
    let task = KartTask::new(Track::named_or_file(&args.track)?, 1)?;
    let expert = PurePursuit::default();
    let mut player = Player::new(&task, args.policy.as_deref(), &expert, args.seed)?;
    let mut drive = player.start(args.seed);
    let (w, h) = render::FRAME;
    let mut frames = FrameWriter::new(&args.out);
    for step in 0..args.decisions as usize {
        let pixels = task
            .renderer()
            .render(&task.track, &drive.kart, render::FRAME)?;
        frames.push((w, h, pixels))?;
        let action = player.act(&drive, step);
        task.step(&mut drive, action);
    }
    let written = frames.finish()?;
    println!(
        "wrote {} frames of {} driven by {} to {} ({}; {} falls)",
        written,
        task.track.name,
        player.name("the expert"),
        args.out.display(),
        task.renderer().adapter,
        drive.kart.falls
    );
    Ok(())
}
