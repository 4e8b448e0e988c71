//! Where the planner takes off for a walker coming on the ground: for every decision on the
//! ground with jump released and a goomba ahead in the player's row, the distance to it (in
//! bins of 8 pixels) and whether the planner jumps, with and without early jumps. The planner
//! plays the first test stages of a run at difficulty 1 (the Mario AI Framework's game on the
//! 2009 stages, started in fire).
//!
//!     cargo run --release --example planner_jumps -- [stages]

use imitation::{seed, Action, Env, Expert, Progress, Split};
use platformer::framework::{EnemyType, FrameworkEnv, SpriteKind};
use platformer::planner::Planner;

const BINS: usize = 20;

fn main() -> anyhow::Result<()> {
    let stages: u64 = std::env::args().nth(1).map_or(Ok(60), |s| s.parse())?;
    let task = FrameworkEnv::generated(1);
    let mut rng = seed::rng(1, &[]);
    for early_jumps in [false, true] {
        let planner = Planner {
            early_jumps,
            ..Planner::default()
        };
        // Per bin: decisions without a jump, with one.
        let mut bins = [[0usize; 2]; BINS];
        for index in 0..stages {
            let spec = imitation::EpisodeSpec::new(1, Split::Test, 0, index);
            let mut state = task.reset(&spec);
            loop {
                let action = planner.act(&task, &state, &mut rng);
                let Action::Buttons(bits) = action else {
                    unreachable!("the planner presses buttons")
                };
                let p = state.play.world.mario;
                if p.on_ground && !p.keys.jump {
                    // Sprites' and the player's y is their feet's.
                    let nearest = state
                        .play
                        .world
                        .sprites()
                        .iter()
                        .filter(|s| s.kind == SpriteKind::Enemy(EnemyType::Goomba))
                        .filter(|s| (s.y - p.y).abs() < 2.0)
                        .map(|s| s.x - p.x)
                        .filter(|&dx| dx > 0.0)
                        .fold(f32::INFINITY, f32::min);
                    let bin = (nearest / 8.0) as usize;
                    if bin < BINS {
                        bins[bin][usize::from(bits >> 2 & 1 == 1)] += 1;
                    }
                }
                if task.step(&mut state, action) == Progress::Done {
                    break;
                }
            }
        }
        println!("early jumps {early_jumps}: goomba ahead at (pixels)  no jump  jump");
        for (k, [no, yes]) in bins.iter().enumerate() {
            println!("    {:3}-{:3}  {no:7}  {yes:5}", k * 8, k * 8 + 8);
        }
    }
    Ok(())
}
