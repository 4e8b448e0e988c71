//! `dagger-lab level mario`: a generated stage written as a level file, in the lab's format or
//! the Mario AI Framework's, so that a person can look at it, edit it, share it, and the
//! framework's Java game can play it.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use platformer::framework::framework_text;
use platformer::generator::TOP_DIFFICULTY;

use crate::tasks::mario::{GeneratorChoice, WrittenFormat};

/// `dagger-lab level`: which game.
#[derive(Args, Debug)]
pub struct LevelCommand {
    /// The game.
    #[command(subcommand)]
    pub game: LevelGame,
}

/// The games whose stages `level` writes.
#[derive(Subcommand, Debug)]
pub enum LevelGame {
    /// A generated Mario stage.
    Mario(LevelArgs),
}

/// Which stage, and how to write it.
#[derive(Args, Debug)]
pub struct LevelArgs {
    /// The stage's difficulty.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(0..=TOP_DIFFICULTY as i64))]
    pub difficulty: u32,
    /// The stage's seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The generator: comp2009 (the 2009 Mario AI competition's, the paper's stages).
    #[arg(long, default_value = "comp2009", value_parser = GeneratorChoice::parser())]
    pub generator: GeneratorChoice,
    /// The file format: lab (the lab's own, `levels/README.md`) or marioai (the Mario AI
    /// Framework's text grid: rows top to bottom, `M` start, `F` exit, enemies as its letters).
    #[arg(long, default_value = "lab", value_parser = WrittenFormat::parser())]
    pub format: WrittenFormat,
    /// The level file, written atomically.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `level`.
pub fn run(command: &LevelCommand) -> Result<()> {
    let LevelGame::Mario(args) = &command.game;
    let level = args
        .generator
        .generator()
        .generate(args.seed, args.difficulty);
    let text = match args.format {
        WrittenFormat::Lab => level.to_text(),
        WrittenFormat::Marioai => framework_text(&level),
    };
    if let Some(parent) = args.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
    }
    imitation::files::write_atomically(&args.out, text.as_bytes())
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    eprintln!(
        "wrote {} ({} x {} tiles, {} enemies)",
        args.out.display(),
        level.width(),
        level.height(),
        level.enemies.len()
    );
    Ok(())
}
