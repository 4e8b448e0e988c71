//! `dagger-lab replay mario`: a level file played under recorded buttons on the Mario AI
//! Framework's game (`platformer::framework`), with the player's position after every tick, so
//! that it can be compared with the Java game's (`tools/marioai/traces.sh`).

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use platformer::framework::{parse_inputs, read_text, replay, trace_csv, Map};

use crate::tasks::mario::StartPower;

/// `dagger-lab replay`: which game.
#[derive(Args, Debug)]
pub struct ReplayCommand {
    /// The game.
    #[command(subcommand)]
    pub game: ReplayGame,
}

/// The games `replay` plays.
#[derive(Subcommand, Debug)]
pub enum ReplayGame {
    /// The framework's Mario: writes `tick,x,y,mode,on_ground` after every tick.
    Mario(ReplayArgs),
}

/// A level, the buttons and where the trace goes.
#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// The level file, in the lab's format or the Mario AI Framework's (told apart by the
    /// lab's header line).
    #[arg(long)]
    pub level: PathBuf,
    /// The buttons: one line a tick, four characters 0/1 for left, right, jump, speed.
    #[arg(long)]
    pub inputs: PathBuf,
    /// The player's power at the start.
    #[arg(long, value_enum, default_value_t = StartPower::Small)]
    pub start_power: StartPower,
    /// Game seconds on the framework's timer (it loses 30 ms a tick); 0: no limit.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(i32).range(0..=100_000))]
    pub seconds: i32,
    /// The trace file (CSV), written atomically.
    #[arg(long)]
    pub out: PathBuf,
}

/// The largest inputs file read (2 million ticks of 5 bytes).
const MAX_INPUTS_BYTES: u64 = 10 << 20;

/// Runs `replay`.
pub fn run(command: &ReplayCommand) -> Result<()> {
    let ReplayGame::Mario(args) = &command.game;
    let map = Map::load(&args.level, None)?;
    let name = args.inputs.display().to_string();
    let inputs = parse_inputs(&read_text(&args.inputs, &name, MAX_INPUTS_BYTES)?, &name)?;
    let rows = replay(&map, args.start_power.rank(), args.seconds, &inputs);
    if let Some(parent) = args.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
    }
    imitation::files::write_atomically(&args.out, trace_csv(&rows).as_bytes())
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    let last = rows.last();
    eprintln!(
        "{} ticks of {} played; the player ends at x {:.2}, y {:.2}",
        rows.len(),
        inputs.len(),
        last.map_or(0.0, |r| r.x),
        last.map_or(0.0, |r| r.y),
    );
    Ok(())
}
