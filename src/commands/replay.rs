//! `dagger-lab replay mario`: a level file played under recorded buttons, with the player's
//! position after every tick or step: on the Mario AI Framework's game
//! (`platformer::framework`), to compare with the Java game's (`tools/marioai/traces.sh`); on
//! the Rapier game (`--game rapier`), with its floats written exactly, so that two replays, or
//! a replay and a recorded run, can be compared bit for bit.

use std::path::PathBuf;

use anyhow::Result;
use clap::{Args, Subcommand};
use platformer::framework::{parse_inputs, read_text, replay, trace_csv, Map};

use crate::tasks::mario::{rapier_power, Game, StartPower};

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
    /// Mario: writes `tick,x,y,mode,on_ground` after every tick of the framework's game, or
    /// `step,x,y,vx,vy,outcome` after every step of the Rapier game.
    Mario(ReplayArgs),
}

/// A level, the buttons and where the trace goes.
#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// The game: framework (the Mario AI Framework's) or rapier (the lab's physics
    /// platformer).
    #[arg(long, default_value = "framework", value_parser = Game::parser())]
    pub game: Game,
    /// The level file: in the lab's format or the Mario AI Framework's (told apart by the
    /// lab's header line) for the framework's game, a Rapier stage file for the Rapier game.
    #[arg(long)]
    pub level: PathBuf,
    /// The buttons: one line a tick (a step on the Rapier game), four characters 0/1 for left,
    /// right, jump, speed.
    #[arg(long)]
    pub inputs: PathBuf,
    /// The player's power at the start.
    #[arg(long, value_enum, default_value_t = StartPower::Small)]
    pub start_power: StartPower,
    /// Game seconds on the framework's timer (it loses 30 ms a tick; the Rapier game 1/30 s a
    /// step); 0: no limit.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(i32).range(0..=100_000))]
    pub seconds: i32,
    /// The trace file (CSV), written atomically.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace `--out` if it exists (never the level or the inputs).
    #[arg(long)]
    pub overwrite: bool,
}

/// The largest inputs file read (2 million ticks of 5 bytes).
const MAX_INPUTS_BYTES: u64 = 10 << 20;

/// Runs `replay`.
pub fn run(command: &ReplayCommand) -> Result<()> {
    let ReplayGame::Mario(args) = &command.game;
    super::claim_out_file(&args.out, &[&args.level, &args.inputs], args.overwrite)?;
    let name = args.inputs.display().to_string();
    let inputs = parse_inputs(&read_text(&args.inputs, &name, MAX_INPUTS_BYTES)?, &name)?;
    let (text, played, (x, y)) = match args.game {
        Game::Framework => {
            let map = Map::load(&args.level, None)?;
            let rows = replay(&map, args.start_power.rank(), args.seconds, &inputs);
            // With no inputs played the player is where the level starts it.
            let start =
                platformer::framework::World::new(&map, args.start_power.rank(), args.seconds);
            let last = rows
                .last()
                .map_or((start.mario.x, start.mario.y), |r| (r.x, r.y));
            (trace_csv(&rows), rows.len(), last)
        }
        Game::Rapier => rapier_trace(args, &inputs)?,
    };
    super::write_out_file(&args.out, &text)?;
    eprintln!(
        "{played} {} of {} played; the player ends at x {x:.2}, y {y:.2}",
        match args.game {
            Game::Framework => "ticks",
            Game::Rapier => "steps",
        },
        inputs.len(),
    );
    Ok(())
}

/// The Rapier game's trace of `inputs` on the stage file: `step,x,y,vx,vy,outcome` after every
/// step (tiles, y up; floats as Rust writes them, which read back to the same bits), up to the
/// step that ends the episode; with the steps played and where the player ended.
fn rapier_trace(
    args: &ReplayArgs,
    inputs: &[platformer::framework::Keys],
) -> Result<(String, usize, (f32, f32))> {
    use platformer::rapier::{RapierState, Stage, STEPS_PER_SECOND};
    let stage = std::sync::Arc::new(Stage::load(&args.level)?);
    let mut state = RapierState::start(stage, Default::default(), rapier_power(args.start_power));
    state.world.step_limit = match args.seconds {
        0 => u32::MAX,
        s => (s as u32).saturating_mul(STEPS_PER_SECOND),
    };
    let mut text = String::from("step,x,y,vx,vy,outcome\n");
    let mut played = 0;
    for keys in inputs {
        if state.world.is_over() {
            break;
        }
        state.world.step(platformer::Buttons {
            left: keys.left,
            right: keys.right,
            jump: keys.jump,
            speed: keys.speed,
        });
        played += 1;
        let (x, y) = state.world.player_xy();
        let (vx, vy) = state.world.player_velocity();
        let outcome = state.ending().unwrap_or("running");
        text.push_str(&format!(
            "{},{x:?},{y:?},{vx:?},{vy:?},{outcome}\n",
            state.world.steps
        ));
    }
    Ok((text, played, state.world.player_xy()))
}
