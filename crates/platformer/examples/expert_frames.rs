//! Plays a generated stage with the planner and writes every `every`-th decision's frame as PNG.
//! `cargo run --release -p platformer --example expert_frames -- DIFFICULTY SEED OUT_DIR`
use std::sync::Arc;

use platformer::draw::{draw, Image};
use platformer::planner::Planner;
use platformer::task::MarioTask;
use platformer::{generate, Stage};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let difficulty: u32 = args.get(1).map_or(5, |s| s.parse().expect("difficulty"));
    let seed: u64 = args.get(2).map_or(1, |s| s.parse().expect("seed"));
    let out = std::path::PathBuf::from(args.get(3).map_or("frames", |s| s.as_str()));
    std::fs::create_dir_all(&out).expect("output folder");
    let stage = Arc::new(Stage::new(generate(seed, difficulty)).expect("stage"));
    let mut episode = MarioTask::episode_on(Arc::clone(&stage));
    let planner = Planner::default();
    let mut frames = Vec::new();
    loop {
        frames.push(draw(&stage, &episode.game));
        let decision = planner.decide(&stage, &episode.game);
        if MarioTask::advance(&mut episode, decision.buttons) == imitation::Progress::Done {
            break;
        }
    }
    frames.push(draw(&stage, &episode.game));
    for (k, f) in frames.iter().enumerate() {
        f.write_png(&out.join(format!("frame-{k:04}.png")))
            .expect("write");
    }
    let sheet = Image::contact_sheet(
        &frames.iter().step_by(10).cloned().collect::<Vec<_>>(),
        4,
        1,
    );
    sheet.write_png(&out.join("sheet.png")).expect("write");
    println!(
        "{:?} at {:.0}",
        episode.game.outcome,
        episode.game.distance(&stage)
    );
}
