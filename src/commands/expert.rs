//! `dagger-lab expert mario`: the planner plays generated stages (or one level file) and every
//! stage's outcome, distance and decision times go to `expert.csv`.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Result;
use clap::{Args, Subcommand};
use platformer::planner::Planner;
use platformer::task::MarioState;
use platformer::{generate, Level, Outcome, Stage};
use rayon::prelude::*;

use crate::results::{create_out_dir, median, print_table};

#[derive(Args, Debug)]
pub struct ExpertArgs {
    #[command(subcommand)]
    pub game: ExpertGame,
}

#[derive(Subcommand, Debug)]
pub enum ExpertGame {
    /// The platformer's A* planner.
    Mario(MarioExpertArgs),
}

#[derive(Args, Debug)]
pub struct MarioExpertArgs {
    /// Difficulties of the generated stages: one (5), a list (0,5,10) or a range (0-10).
    #[arg(long, default_value = "1", value_parser = super::parse_difficulties)]
    pub difficulty: super::Difficulties,
    /// Stages per difficulty (seeds S, S+1, ...).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub stages: u64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Play this level file instead of generated stages.
    #[arg(long)]
    pub level: Option<PathBuf>,
    /// Children the planner simulates per decision, at most.
    #[arg(long, default_value_t = Planner::default().budget as u64, value_parser = clap::value_parser!(u64).range(10..=10_000_000))]
    pub budget: u64,
    /// Output folder: writes expert.csv.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(args: &ExpertArgs) -> Result<()> {
    match &args.game {
        ExpertGame::Mario(a) => mario(a),
    }
}

/// One stage played by the planner.
struct Played {
    seed: u64,
    difficulty: u32,
    outcome: Outcome,
    distance: f32,
    length: f32,
    frames: u32,
    decision_ms: Vec<f64>,
    nodes: usize,
}

fn play(planner: &Planner, stage: Stage, seed: u64, difficulty: u32) -> Played {
    let stage = Arc::new(stage);
    let mut episode = MarioState::start(Arc::clone(&stage));
    let (mut decision_ms, mut nodes) = (Vec::new(), 0);
    while !episode.game.is_over() {
        let started = Instant::now();
        let decision = planner.decide(&stage, &episode.game);
        decision_ms.push(started.elapsed().as_secs_f64() * 1e3);
        nodes += decision.nodes;
        episode.decide(decision.buttons);
    }
    Played {
        seed,
        difficulty,
        outcome: episode.game.outcome,
        distance: episode.game.distance(&stage),
        length: stage.length(),
        frames: episode.game.frame,
        decision_ms,
        nodes,
    }
}

fn mario(args: &MarioExpertArgs) -> Result<()> {
    let planner = Planner {
        budget: args.budget as usize,
        ..Planner::default()
    };
    let jobs: Vec<(Stage, u64, u32)> = if let Some(path) = &args.level {
        let level = Level::load(path)?;
        vec![(Stage::new(level)?, args.seed, 0)]
    } else {
        let mut jobs = Vec::new();
        for &d in &args.difficulty.0 {
            for k in 0..args.stages {
                let seed = args.seed + k;
                jobs.push((Stage::new(generate(seed, d))?, seed, d));
            }
        }
        jobs
    };
    create_out_dir(&args.out)?;
    let played: Vec<Played> = jobs
        .into_par_iter()
        .map(|(stage, seed, d)| play(&planner, stage, seed, d))
        .collect();
    let path = args.out.join("expert.csv");
    crate::results::write_csv_with(&path, csv::WriterBuilder::new(), |csv| {
        csv.write_record([
            "seed",
            "difficulty",
            "outcome",
            "distance",
            "stage_length",
            "frames",
            "ms_per_decision",
            "nodes",
        ])?;
        for p in &played {
            let decisions = p.decision_ms.len().max(1);
            csv.write_record([
                p.seed.to_string(),
                p.difficulty.to_string(),
                p.outcome.name().to_string(),
                format!("{:.1}", p.distance),
                format!("{:.0}", p.length),
                p.frames.to_string(),
                format!("{:.3}", median(&mut p.decision_ms.clone())),
                (p.nodes / decisions).to_string(),
            ])?;
        }
        Ok(())
    })?;
    let mut table = Vec::new();
    let mut difficulties: Vec<u32> = played.iter().map(|p| p.difficulty).collect();
    difficulties.dedup();
    for d in difficulties {
        let group: Vec<&Played> = played.iter().filter(|p| p.difficulty == d).collect();
        let wins = group.iter().filter(|p| p.outcome == Outcome::Win).count();
        let mut ms: Vec<f64> = group.iter().flat_map(|p| p.decision_ms.clone()).collect();
        let decisions = ms.len();
        let nodes: usize = group.iter().map(|p| p.nodes).sum();
        let mean_distance =
            group.iter().map(|p| f64::from(p.distance)).sum::<f64>() / group.len() as f64;
        table.push(vec![
            d.to_string(),
            format!("{wins}/{}", group.len()),
            format!("{:.0}", mean_distance),
            format!("{:.2}", median(&mut ms)),
            format!("{:.2}", ms.iter().copied().fold(0.0, f64::max)),
            format!("{}", nodes / decisions.max(1)),
        ]);
    }
    print_table(
        &[
            "difficulty",
            "wins",
            "mean distance",
            "median ms/decision",
            "max ms",
            "nodes/decision",
        ],
        &table,
    );
    let wins = played.iter().filter(|p| p.outcome == Outcome::Win).count();
    let mut all_ms: Vec<f64> = played.iter().flat_map(|p| p.decision_ms.clone()).collect();
    println!(
        "win rate {:.1}% ({wins}/{}), median {:.2} ms a decision; wrote {}",
        100.0 * wins as f64 / played.len() as f64,
        played.len(),
        median(&mut all_ms),
        path.display()
    );
    Ok(())
}
