//! Where a saved Mario policy disagrees with the planner on the planner's own trajectories:
//! the planner plays the first test stages of a run (as `dagger-lab mario` numbers them, on the
//! Mario AI Framework's game and the 2009 stages at difficulty 1, started in fire), and
//! every decision is tallied by the player's state (on the ground, jump held, rising) and the
//! planner's jump label, with how often the policy's jump button differs; then the errors per
//! button, in the air and on the ground.
//!
//!     cargo run --release --example mario_mistakes -- results/mario/policy-sup.json [stages] [seed]

use std::collections::BTreeMap;

use imitation::{seed, Action, Env, Expert, Progress, Split};
use platformer::framework::FrameworkEnv;
use platformer::planner::Planner;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        anyhow::bail!("usage: mario_mistakes POLICY.json [stages] [seed]");
    };
    let policy = learners::model_file::load_policy(std::path::Path::new(path))?.to_policy();
    let stages: u64 = args.get(1).map_or(Ok(60), |s| s.parse())?;
    let run_seed: u64 = args.get(2).map_or(Ok(1), |s| s.parse())?;
    let task = FrameworkEnv::generated(1);
    let planner = Planner::default();
    let mut rng = seed::rng(run_seed, &[]);
    let mut table: BTreeMap<String, [usize; 2]> = BTreeMap::new();
    // Errors per button [left, right, jump, speed], in the air and on the ground.
    let mut per_button = [[0usize; 4]; 2];
    for index in 0..stages {
        let spec = imitation::EpisodeSpec::new(run_seed, Split::Test, 0, index);
        let mut state = task.reset(&spec);
        let mut features = task.feature_space().buffer();
        loop {
            task.observe(&state, &mut features);
            let (Action::Buttons(expert), Action::Buttons(learned)) = (
                planner.act(&task, &state, &mut rng),
                policy.act(features.row(), 0, &mut rng),
            ) else {
                anyhow::bail!("{path}: not a policy of the platformer's buttons");
            };
            let p = &state.play.world.mario;
            let key = format!(
                "on ground {:5}  jump held {:5}  rising {:5}  planner jumps {}",
                p.on_ground,
                p.keys.jump,
                p.ya < 0.0,
                expert >> 2 & 1
            );
            let slot = table.entry(key).or_default();
            slot[0] += 1;
            slot[1] += usize::from((expert ^ learned) >> 2 & 1 == 1);
            for (k, count) in per_button[usize::from(p.on_ground)].iter_mut().enumerate() {
                *count += usize::from((expert ^ learned) >> k & 1 == 1);
            }
            if task.step(&mut state, Action::Buttons(expert)) == Progress::Done {
                break;
            }
        }
    }
    for (key, [states, wrong]) in &table {
        println!(
            "{key}: {states:6} states, jump differs in {wrong:5} ({:.1}%)",
            100.0 * *wrong as f64 / *states as f64
        );
    }
    println!(
        "buttons that differ [left, right, jump, speed]: in the air {:?}, on the ground {:?}",
        per_button[0], per_button[1]
    );
    Ok(())
}
