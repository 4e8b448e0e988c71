//! How learned Mario players die: replays a saved policy on the test stages of a run (the Mario
//! AI Framework's game on the 2009 stages, started in fire, as `dagger-lab mario` plays them)
//! and, for every death, prints the last decisions (the policy's buttons and the planner's in
//! the same state) and whether the planner could still have survived from each of them.
//!
//!     cargo run --release --example mario_deaths -- results/mario/policy-dagger.json [stages] [difficulty] [seed]

use imitation::{seed, Action, Env, Progress, Split};
use platformer::framework::FrameworkEnv;
use platformer::planner::Planner;
use platformer::Buttons;

fn show(b: Buttons) -> String {
    [(b.left, 'L'), (b.right, 'R'), (b.jump, 'J'), (b.speed, 'S')]
        .iter()
        .map(|&(on, c)| if on { c } else { '.' })
        .collect()
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(policy_path) = args.first() else {
        anyhow::bail!("usage: mario_deaths POLICY.json [stages] [difficulty] [seed]");
    };
    let stages: u64 = args.get(1).map_or(Ok(100), |s| s.parse())?;
    let difficulty: u32 = args.get(2).map_or(Ok(1), |s| s.parse())?;
    let run_seed: u64 = args.get(3).map_or(Ok(1), |s| s.parse())?;
    let policy = learners::model_file::load_policy(std::path::Path::new(policy_path))?.to_policy();
    let task = FrameworkEnv::generated(difficulty);
    let planner = Planner::default();
    const BACK: usize = 5;
    let (mut deaths, mut planner_disagreed, mut savable_at) = (0, 0, [0usize; BACK]);
    for index in 0..stages {
        let spec = imitation::EpisodeSpec::new(run_seed, Split::Test, 0, index);
        let mut state = task.reset(&spec);
        let mut features = task.feature_space().buffer();
        let mut rng = seed::rng(spec.seed, &[1]);
        let mut recent = Vec::new();
        loop {
            task.observe(&state, &mut features);
            let acted = policy.act(features.row(), 0, &mut rng);
            let Action::Buttons(bits) = acted else {
                anyhow::bail!("{policy_path}: not a policy of the platformer's buttons");
            };
            recent.push((state.clone(), Buttons::from_bits(bits)));
            if recent.len() > BACK {
                recent.remove(0);
            }
            if task.step(&mut state, acted) == Progress::Done {
                break;
            }
        }
        let ending = state.ending().unwrap_or("?");
        if matches!(ending, "win" | "timeout" | "stuck") {
            continue;
        }
        deaths += 1;
        println!(
            "stage {index}: {ending} at x {:.0} ({} decisions shown, oldest first)",
            state.play.world.mario.x,
            recent.len()
        );
        let mut disagreed = false;
        let offset = BACK - recent.len();
        for (k, (before, acted)) in recent.iter().enumerate() {
            let decision = planner.decide(before.map.as_ref(), &before.play);
            if decision.found {
                savable_at[k + offset] += 1;
            }
            disagreed |= decision.buttons != *acted;
            let p = &before.play.world.mario;
            let nearest = before
                .play
                .world
                .sprites()
                .iter()
                .map(|s| (s.x - p.x, s.y - p.y, s.kind))
                .min_by(|a, b| a.0.abs().total_cmp(&b.0.abs()));
            println!(
                "   policy {}  planner {} (survives: {:5})  vx {:5.2} vy {:5.2} ground {:5}  nearest {:?}",
                show(*acted),
                show(decision.buttons),
                decision.found,
                p.xa,
                p.ya,
                p.on_ground,
                nearest.map(|(dx, dy, kind)| format!("{kind:?} dx {dx:.0} dy {dy:.0}"))
            );
        }
        planner_disagreed += usize::from(disagreed);
    }
    println!(
        "{deaths} deaths in {stages} stages; the planner chose otherwise in one of the last {BACK} decisions of {planner_disagreed}"
    );
    println!("the planner could still survive from decision -k (k = {BACK}..1): {savable_at:?}");
    Ok(())
}
