//! `bench platformer`: the games' own speed on one thread, side by side in one run: the Rapier
//! game on generated stages with their objects and with the objects taken out, and the
//! framework's game on the 2009 stages of the same difficulty. Each replays the decisions the
//! planner took on its stages (`game frames/s`: steps of the game a second), and branches from
//! the state at every decision as the planner does (`clone+step/s`: a copy of the state
//! advanced one step; for the Rapier game also `restore+step/s`, the saved world put back into
//! a scratch world that keeps its pipeline's workspaces).

use std::sync::Arc;

use anyhow::Result;
use clap::Args;
use serde_json::json;

use crate::results::print_table;
use crate::tasks::mario::{game_planner, Game};

#[derive(Args, Debug)]
pub struct PlatformerBenchArgs {
    /// The game whose figures are the JSON's top keys (every row is printed, and is under
    /// `rows`): framework or rapier.
    #[arg(long, default_value = "rapier", value_parser = Game::parser())]
    pub game: Game,
    /// Difficulty of the generated stages (both games' generators).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(0..=10))]
    pub difficulty: u32,
    /// Stages a row (seeds 1, 2, ...), each played by the planner to its end first.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=1000))]
    pub stages: u64,
    /// Timed passes, 1 to 1000; the median is reported.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1_000))]
    pub repeats: u32,
    /// One JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// A row: what was played, the steps a pass, the medians.
struct Row {
    name: String,
    game: Game,
    steps: usize,
    objects: usize,
    frames_per_sec: f64,
    forward_per_sec: f64,
    restore_per_sec: Option<f64>,
}

/// The planner's decisions on a game: every decision's state and buttons, stage by stage.
type Decisions<S> = Vec<Vec<(S, platformer::Buttons)>>;

pub fn run(args: &PlatformerBenchArgs) -> Result<()> {
    let rows = [
        rapier_row(args, true),
        rapier_row(args, false),
        framework_row(args)?,
    ];
    let top = rows
        .iter()
        .find(|r| r.game == args.game)
        .expect("a row for each game");
    if args.json {
        let all: Vec<serde_json::Value> = rows
            .iter()
            .map(|r| {
                json!({"name": r.name, "game": r.game, "steps": r.steps, "objects": r.objects,
                       "game_frames_per_sec": r.frames_per_sec,
                       "forward_steps_per_sec": r.forward_per_sec,
                       "restore_steps_per_sec": r.restore_per_sec})
            })
            .collect();
        let line = json!({
            "game": args.game,
            "difficulty": args.difficulty,
            "stages": args.stages,
            "repeats": args.repeats,
            "game_frames_per_sec": top.frames_per_sec,
            "forward_steps_per_sec": top.forward_per_sec,
            "restore_steps_per_sec": top.restore_per_sec,
            "rows": all,
        });
        println!("{line}");
        return Ok(());
    }
    let table: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.name.clone(),
                r.objects.to_string(),
                r.steps.to_string(),
                format!("{:.0}", r.frames_per_sec),
                format!("{:.0}", r.forward_per_sec),
                r.restore_per_sec
                    .map_or_else(|| "-".to_string(), |v| format!("{v:.0}")),
            ]
        })
        .collect();
    println!(
        "one thread, difficulty {}, {} stages a row, median of {} passes:",
        args.difficulty, args.stages, args.repeats
    );
    print_table(
        &[
            "game",
            "objects",
            "steps a pass",
            "game frames/s",
            "clone+step/s",
            "restore+step/s",
        ],
        &table,
    );
    Ok(())
}

/// The Rapier game's row, its stages with their objects or without.
fn rapier_row(args: &PlatformerBenchArgs, with_objects: bool) -> Row {
    use platformer::rapier::{generate, Physics, RapierState, World};
    let planner = game_planner(Game::Rapier, None);
    let mut objects = 0;
    let decisions: Decisions<World> = (1..=args.stages)
        .map(|seed| {
            let mut stage = generate::generate(seed, args.difficulty);
            if !with_objects {
                stage.objects.clear();
            }
            objects += stage.objects.len();
            let mut state = RapierState::start(
                Arc::new(stage),
                Physics::default(),
                platformer::rapier::Power::Big,
            );
            let mut played = Vec::new();
            while !state.world.is_over() {
                let buttons = planner.decide(state.stage.as_ref(), &state.world).buttons;
                played.push((state.world.clone(), buttons));
                state.world.decide(buttons);
            }
            played
        })
        .collect();
    let starts: Vec<&World> = decisions.iter().map(|d| &d[0].0).collect();
    let (game_s, steps) = super::time(args.repeats, || {
        let mut steps = 0;
        for (start, played) in starts.iter().zip(&decisions) {
            let mut world = (*start).clone();
            for (_, buttons) in played {
                world.decide(*buttons);
            }
            steps += world.steps - start.steps;
            std::hint::black_box(&world);
        }
        steps as usize
    });
    let branches: usize = decisions.iter().map(Vec::len).sum();
    let (forward_s, _) = super::time(args.repeats, || {
        for (saved, buttons) in decisions.iter().flatten() {
            let mut branch = std::hint::black_box(saved).clone();
            branch.step(*buttons);
            std::hint::black_box(&branch);
        }
    });
    let mut scratch = decisions[0][0].0.clone();
    let (restore_s, _) = super::time(args.repeats, || {
        for (saved, buttons) in decisions.iter().flatten() {
            scratch.restore(std::hint::black_box(saved));
            scratch.step(*buttons);
            std::hint::black_box(&scratch);
        }
    });
    Row {
        name: format!(
            "rapier, {}",
            if with_objects {
                "with its objects"
            } else {
                "objects taken out"
            }
        ),
        game: Game::Rapier,
        steps,
        objects,
        frames_per_sec: steps as f64 / game_s,
        forward_per_sec: branches as f64 / forward_s,
        restore_per_sec: Some(branches as f64 / restore_s),
    }
}

/// The framework's game's row, on the 2009 stages.
fn framework_row(args: &PlatformerBenchArgs) -> Result<Row> {
    use platformer::framework::{keys, Map, Play};
    use platformer::generator::StageGenerator;
    let planner = game_planner(Game::Framework, None);
    let power = crate::tasks::mario::StartPower::default().rank();
    let mut decisions: Vec<(Map, Vec<(Play, platformer::Buttons)>)> = Vec::new();
    for seed in 1..=args.stages {
        let level = StageGenerator::Comp2009.generate(seed, args.difficulty);
        let map = Map::from_level(&level)?;
        let mut game = Play::start(&map, power, level.time_limit as i32);
        let mut played = Vec::new();
        while !game.is_over() {
            let buttons = planner.decide(&map, &game).buttons;
            played.push((game, buttons));
            game.decide(&map, buttons);
        }
        decisions.push((map, played));
    }
    let (game_s, steps) = super::time(args.repeats, || {
        let mut steps = 0;
        for (map, played) in &decisions {
            let mut game = played[0].0;
            for (_, buttons) in played {
                game.decide(map, *buttons);
            }
            steps += game.ticks - played[0].0.ticks;
            std::hint::black_box(&game);
        }
        steps as usize
    });
    let branches: usize = decisions.iter().map(|(_, d)| d.len()).sum();
    let (forward_s, _) = super::time(args.repeats, || {
        for (map, played) in &decisions {
            for (saved, buttons) in played {
                let mut branch = *std::hint::black_box(saved);
                branch.world.tick(map, keys(*buttons));
                std::hint::black_box(&branch);
            }
        }
    });
    Ok(Row {
        name: "framework, the 2009 stages".into(),
        game: Game::Framework,
        steps,
        objects: 0,
        frames_per_sec: steps as f64 / game_s,
        forward_per_sec: branches as f64 / forward_s,
        restore_per_sec: None,
    })
}
