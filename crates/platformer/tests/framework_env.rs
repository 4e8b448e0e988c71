//! The framework's game as an imitation-learning env: it passes the lab's conformance check
//! with the planner as its expert, its features keep the paper's layout, and the planner wins
//! generated stages on it.

use std::sync::Arc;

use imitation::{check_env, Action, CheckSize, Env, Expert, Features, Progress, Split};
use platformer::features::{BUTTONS, DIM, STATE_OFFSET};
use platformer::framework::{FrameworkEnv, FrameworkState, Map};
use platformer::planner::Planner;

fn planner() -> Planner {
    Planner {
        budget: 1500,
        ..Planner::default()
    }
}

#[test]
fn the_env_passes_the_conformance_check() {
    let env = FrameworkEnv::generated(3);
    check_env(
        &env,
        &planner(),
        CheckSize {
            episodes: 2,
            max_steps: 10_000,
        },
    )
    .unwrap();
}

#[test]
fn features_are_the_paper_s_layout_and_see_the_level() {
    let env = FrameworkEnv::generated(5);
    let spec = imitation::EpisodeSpec::new(7, Split::Test, 0, 0);
    let mut state = env.reset(&spec);
    let mut features = env.feature_space().buffer();
    let mut rng = imitation::seed::rng(7, &[]);
    for _ in 0..40 {
        env.observe(&state, &mut features);
        let Features::Sparse(indices) = &features else {
            panic!("sparse features")
        };
        assert!(
            indices.windows(2).all(|w| w[0] < w[1]),
            "ascending, no repeats"
        );
        assert!(indices.iter().all(|&i| (i as usize) < DIM));
        // Ground under the player in every remembered frame, and exactly one power state.
        assert!(indices.len() > 100, "{} features set", indices.len());
        let powers = indices
            .iter()
            .filter(|&&i| (STATE_OFFSET..STATE_OFFSET + 3).contains(&(i as usize)))
            .count();
        assert_eq!(powers, 1);
        let action = planner().act(&env, &state, &mut rng);
        let Action::Buttons(bits) = action else {
            panic!("buttons")
        };
        assert!(bits < 1 << BUTTONS);
        if env.step(&mut state, action) == Progress::Done {
            break;
        }
    }
}

#[test]
fn the_planner_wins_generated_stages_started_small_and_in_fire() {
    for (difficulty, power) in [(0, 0), (5, 2), (10, 2), (10, 0)] {
        let level = platformer::comp2009::generate(difficulty as u64 + 11, difficulty);
        let map = Arc::new(Map::from_level(&level).unwrap());
        let mut state = FrameworkState::start(map, power, 60);
        let planner = Planner::default();
        while state.decide(planner.decide(state.map.as_ref(), &state.play).buttons)
            == Progress::Running
        {}
        assert_eq!(
            state.ending(),
            Some("win"),
            "difficulty {difficulty}, power {power}: x {}",
            state.play.world.mario.x
        );
    }
}
