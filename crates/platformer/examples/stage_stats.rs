//! What a generator draws at a difficulty, over many seeds: the widths of the gaps in the
//! ground, the enemies by kind, the cannons, pipes and stage lengths, for each generator (the
//! 2009 competition's, the one there is now).
//!
//!     cargo run --release -p platformer --example stage_stats -- [DIFFICULTY] [SEEDS]

use std::collections::BTreeMap;

use platformer::generator::StageGenerator;
use platformer::{Level, Tile};

fn main() {
    let mut args = std::env::args().skip(1);
    let difficulty: u32 = args.next().map_or(1, |a| a.parse().expect("a difficulty"));
    let seeds: u64 = args
        .next()
        .map_or(1000, |a| a.parse().expect("a number of seeds"));
    println!("difficulty {difficulty}, seeds 1 to {seeds}");
    for (name, generator) in [("comp2009", StageGenerator::Comp2009)] {
        let mut gaps: BTreeMap<usize, usize> = BTreeMap::new();
        let mut enemies: BTreeMap<String, usize> = BTreeMap::new();
        let (mut cannons, mut pipes, mut length) = (0usize, 0usize, 0.0f64);
        for seed in 1..=seeds {
            let level = generator.generate(seed, difficulty);
            for gap in gap_widths(&level) {
                *gaps.entry(gap).or_default() += 1;
            }
            for spawn in &level.enemies {
                *enemies.entry(format!("{:?}", spawn.kind)).or_default() += 1;
            }
            for column in 0..level.width() {
                let cells = (0..level.height()).map(|r| level.tile(column as i64, r as i64));
                let cells: Vec<Tile> = cells.collect();
                cannons += usize::from(cells.contains(&Tile::Cannon));
                pipes += usize::from(cells.contains(&Tile::PipeTopLeft));
            }
            length += f64::from(level.length());
        }
        let per = |n: usize| n as f64 / seeds as f64;
        let gap_total: usize = gaps.values().sum();
        let enemy_total: usize = enemies.values().sum();
        println!("\n{name}: mean length {:.0}", length / seeds as f64);
        println!(
            "  gaps per stage {:.2}; by width (tiles): {}",
            per(gap_total),
            gaps.iter()
                .map(|(w, n)| format!("{w}: {:.0}%", 100.0 * *n as f64 / gap_total.max(1) as f64))
                .collect::<Vec<_>>()
                .join(", ")
        );
        println!(
            "  enemies per stage {:.2}; by kind: {}",
            per(enemy_total),
            enemies
                .iter()
                .map(|(k, n)| format!("{k} {:.0}%", 100.0 * *n as f64 / enemy_total.max(1) as f64))
                .collect::<Vec<_>>()
                .join(", ")
        );
        println!(
            "  cannon columns per stage {:.2}, pipes per stage {:.2}",
            per(cannons),
            per(pipes)
        );
    }
}

/// The widths of the runs of columns with nothing in them (pits) before the goal.
fn gap_widths(level: &Level) -> Vec<usize> {
    let end = level.goal_column().unwrap_or(level.width());
    let mut widths = Vec::new();
    let mut run = 0;
    for column in 0..end {
        let empty = (0..level.height()).all(|r| {
            matches!(
                level.tile(column as i64, r as i64),
                Tile::Empty | Tile::Coin | Tile::Pole
            )
        });
        if empty {
            run += 1;
        } else {
            if run > 0 {
                widths.push(run);
            }
            run = 0;
        }
    }
    widths
}
