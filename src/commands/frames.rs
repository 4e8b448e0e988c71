//! `dagger-lab frames`: PNG frames of an episode, rendered headless.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use kart::{render, Dynamics, Kart, PurePursuit, Renderer, Track};

use crate::results::create_out_dir;

#[derive(Args, Debug)]
pub struct FramesArgs {
    #[command(subcommand)]
    pub game: FramesGame,
}

#[derive(Subcommand, Debug)]
pub enum FramesGame {
    /// The kart's 800x600 chase view, one frame per steering decision (5 a second), driven by
    /// the pure-pursuit expert.
    Kart(KartFramesArgs),
}

#[derive(Args, Debug)]
pub struct KartFramesArgs {
    /// Track file.
    #[arg(long, default_value = "tracks/star.txt")]
    pub track: PathBuf,
    /// Steering decisions to record (5 a second).
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub decisions: u32,
    /// Output folder: frame-0000.png, frame-0001.png, ...
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(args: &FramesArgs) -> Result<()> {
    match &args.game {
        FramesGame::Kart(a) => kart_frames(a),
    }
}

fn kart_frames(args: &KartFramesArgs) -> Result<()> {
    create_out_dir(&args.out)?;
    let track = Track::load(&args.track)?;
    let mut renderer = Renderer::new(&track)?;
    let (dynamics, expert) = (Dynamics::default(), PurePursuit::default());
    let mut kart = Kart::at_start(&track);
    let (w, h) = render::FRAME;
    for k in 0..args.decisions {
        let pixels = renderer.render(&track, &kart, render::FRAME)?;
        let path = args.out.join(format!("frame-{k:04}.png"));
        render::write_png(&path, &pixels, w, h)
            .with_context(|| format!("cannot write {}", path.display()))?;
        let u = expert.steer(&track, &dynamics, &kart);
        kart.decide(&track, &dynamics, u);
    }
    println!(
        "wrote {} frames of {} to {} ({}; {} falls)",
        args.decisions,
        track.name,
        args.out.display(),
        renderer.adapter,
        kart.falls
    );
    Ok(())
}
