//! `dagger-lab level mario`: a generated stage written as a level file, so that a person can
//! look at it, edit it, share it and play it back: on the framework's game in the lab's format
//! or the Mario AI Framework's (which the framework's Java game plays), on the Rapier game as
//! its own stage file (the grid and its objects).

use std::path::PathBuf;

use anyhow::Result;
use clap::{Args, Subcommand};
use platformer::framework::framework_text;
use platformer::generator::TOP_DIFFICULTY;

use crate::tasks::mario::{generator_parser, written_format_parser, Game};
use platformer::generator::StageGenerator;
use platformer::level_file::LevelFormat;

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
    #[arg(long, default_value = "comp2009", value_parser = generator_parser())]
    pub generator: StageGenerator,
    /// The game whose generator draws it: framework (the 2009 competition's stages) or
    /// rapier (the Rapier game's, with its objects; written as its own stage file).
    #[arg(long, default_value = "framework", value_parser = Game::parser())]
    pub game: Game,
    /// The file format: lab (the lab's own, `levels/README.md`) or marioai (the Mario AI
    /// Framework's text grid: rows top to bottom, `M` start, `F` exit, enemies as its letters);
    /// the Rapier game's stages are always its own format.
    #[arg(long, default_value = "lab", value_parser = written_format_parser())]
    pub format: LevelFormat,
    /// The level file, written atomically.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace `--out` if it exists.
    #[arg(long)]
    pub overwrite: bool,
}

/// Runs `level`.
pub fn run(command: &LevelCommand) -> Result<()> {
    let LevelGame::Mario(args) = &command.game;
    if args.game == Game::Rapier {
        if args.format == LevelFormat::MarioAi {
            anyhow::bail!(
                "--format marioai: a Rapier stage has objects the Mario AI Framework's format \
                 cannot hold; it is written in its own format (leave --format out)"
            );
        }
        super::claim_out_file(&args.out, &[], args.overwrite)?;
        let stage = platformer::rapier::generate::generate(args.seed, args.difficulty);
        super::write_out_file(&args.out, &stage.to_text())?;
        eprintln!(
            "wrote {} ({} x {} tiles, {} enemies, {} objects)",
            args.out.display(),
            stage.level.width(),
            stage.level.height(),
            stage.level.enemies.len(),
            stage.objects.len()
        );
        return Ok(());
    }
    super::claim_out_file(&args.out, &[], args.overwrite)?;
    let level = args.generator.generate(args.seed, args.difficulty);
    let text = match args.format {
        LevelFormat::Lab => level.to_text(),
        LevelFormat::MarioAi => framework_text(&level),
    };
    super::write_out_file(&args.out, &text)?;
    eprintln!(
        "wrote {} ({} x {} tiles, {} enemies)",
        args.out.display(),
        level.width(),
        level.height(),
        level.enemies.len()
    );
    Ok(())
}
