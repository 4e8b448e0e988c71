//! Where the planner fails on generated Rapier stages: for each stage it does not win, how it
//! ended, where, the objects and enemies near, the stage's grid around the player, and the
//! player's path. What docs/platformer.md's planner section was tuned with.
//!
//!     cargo run --release -p platformer --example rapier_failures -- DIFFICULTY SEEDS [BUDGET] [HORIZON]
//!
//! SEEDS: comma-separated; BUDGET and HORIZON default to the game's planner settings.

use std::sync::Arc;

use platformer::rapier::env::{planner, RapierState};
use platformer::rapier::generate::generate;
use platformer::rapier::{Physics, Power};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: rapier_failures DIFFICULTY SEEDS [BUDGET] [HORIZON]";
    let number = |i: usize| -> Option<u64> {
        args.get(i).map(|s| {
            s.parse()
                .unwrap_or_else(|_| panic!("{usage}: `{s}` is not a number"))
        })
    };
    let difficulty = number(0).expect(usage) as u32;
    let seeds: Vec<u64> = args
        .get(1)
        .expect(usage)
        .split(',')
        .map(|s| s.parse().expect(usage))
        .collect();
    let defaults = planner();
    let search = platformer::planner::Planner {
        budget: number(2).map_or(defaults.budget, |b| b as usize),
        horizon: number(3).map_or(defaults.horizon, |h| h as u32),
        ..defaults
    };
    let mut wins = 0;
    for &seed in &seeds {
        let stage = Arc::new(generate(seed, difficulty));
        let mut state = RapierState::start(stage.clone(), Physics::default(), Power::Big);
        let mut path = Vec::new();
        while !state.world.is_over() {
            let decision = search.decide(state.stage.as_ref(), &state.world);
            state.decide(decision.buttons);
            path.push(state.world.player_xy());
        }
        if state.ending() == Some("win") {
            wins += 1;
            continue;
        }
        let (x, y) = state.world.player_xy();
        println!(
            "seed {seed}: {:?} at x {x:.1} y {y:.1}, {:.1} tiles from the start",
            state.ending(),
            state.world.distance()
        );
        let column = x.max(0.0) as usize;
        let (low, high) = (
            column.saturating_sub(8),
            (column + 8).min(stage.level.width()),
        );
        for object in &stage.objects {
            let line = object.to_line();
            let at: usize = line
                .split_whitespace()
                .nth(1)
                .and_then(|c| c.parse().ok())
                .unwrap_or(0);
            if at + 8 >= low && at <= high {
                println!("  {line}");
            }
        }
        for enemy in &stage.level.enemies {
            if enemy.column + 2 >= low && enemy.column <= high {
                println!("  {enemy:?}");
            }
        }
        let text = stage.to_text();
        for row in text.lines().skip_while(|l| *l != "---").skip(1).take(15) {
            let cells: Vec<char> = row.chars().collect();
            if cells.len() >= high {
                println!("  {}", cells[low..high].iter().collect::<String>());
            }
        }
        let every: Vec<String> = path
            .iter()
            .step_by(5)
            .map(|(x, y)| format!("({x:.0},{y:.0})"))
            .collect();
        println!("  every second: {}", every.join(" "));
    }
    println!(
        "difficulty {difficulty}: {wins} of {} won (budget {}, horizon {})",
        seeds.len(),
        search.budget,
        search.horizon
    );
}
