//! The Rapier game: its generator seed for seed and by difficulty, its stage files (round trip
//! and malformed ones), its world's determinism (clones, restores, threads), a world gone
//! non-finite, its physics scales, its env and the planner on it.

use std::sync::Arc;

use imitation::{Env, EpisodeSpec, Expert, Progress, Split};
use platformer::rapier::env::planner;
use platformer::rapier::generate::{generate, unlocked};
use platformer::rapier::{Outcome, Physics, Power, RapierEnv, RapierState, Stage, World};
use platformer::Buttons;

/// Buttons that change every few steps, from a small counter: a trajectory that runs, jumps,
/// stops and turns, without a planner.
fn wobbly(step: u32) -> Buttons {
    Buttons::from_bits([2, 10, 6, 14, 2, 0, 1, 6][(step / 7 % 8) as usize])
}

/// The player's position and velocity after every step of `steps` under [`wobbly`], as bits.
fn trajectory(world: &mut World, steps: u32) -> Vec<[u32; 4]> {
    let mut out = Vec::new();
    for k in 0..steps {
        if world.is_over() {
            break;
        }
        world.step(wobbly(k));
        let ((x, y), (vx, vy)) = (world.player_xy(), world.player_velocity());
        out.push([x.to_bits(), y.to_bits(), vx.to_bits(), vy.to_bits()]);
    }
    out
}

#[test]
fn the_generator_is_seed_for_seed_deterministic_and_difficulty_brings_objects() {
    assert_eq!(generate(3, 5), generate(3, 5));
    assert_ne!(generate(3, 5), generate(4, 5));
    let kinds = |d: u32| {
        let mut names: Vec<&str> = (0..20)
            .flat_map(|seed| generate(seed, d).objects)
            .map(|o| o.name())
            .collect();
        names.sort();
        names.dedup();
        names
    };
    assert_eq!(kinds(0), ["crate"]);
    assert_eq!(unlocked(0), ["crate"]);
    assert_eq!(
        kinds(10),
        ["boulder", "bridge", "crate", "ramp", "seesaw", "spring"]
    );
    let objects = |d: u32| -> usize { (0..20).map(|seed| generate(seed, d).objects.len()).sum() };
    let (easy, middle, hard) = (objects(0), objects(5), objects(10));
    assert!(easy < middle && middle < hard, "{easy} {middle} {hard}");
}

#[test]
fn a_stage_file_reads_back_as_the_stage_written() {
    for (seed, d) in [(1, 0), (11, 5), (7, 10)] {
        let stage = generate(seed, d);
        let text = stage.to_text();
        assert!(Stage::is_stage_text(&text));
        assert_eq!(Stage::parse(&text, "s.txt").unwrap(), stage, "seed {seed}");
    }
}

#[test]
fn a_malformed_stage_file_names_its_file_line_and_column() {
    let text = generate(11, 5).to_text();
    let lines: Vec<&str> = text.lines().collect();
    let objects_at = lines.iter().position(|l| *l == "objects").unwrap();
    let with = |at: usize, line: &str| {
        let mut changed: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        changed.insert(at, line.to_string());
        changed.join("\n")
    };
    let err = |text: &str| Stage::parse(text, "bad.txt").unwrap_err().to_string();
    let e = err(&with(objects_at + 1, "catapult 3 4"));
    assert!(
        e.starts_with(&format!("bad.txt:{}:", objects_at + 2)) && e.contains("catapult"),
        "{e}"
    );
    let e = err(&with(objects_at + 1, "crate 3"));
    assert!(
        e.starts_with(&format!("bad.txt:{}:", objects_at + 2)),
        "{e}"
    );
    let e = err(&with(objects_at + 1, "crate 100000 2"));
    assert!(
        e.starts_with(&format!("bad.txt:{}:", objects_at + 2)),
        "{e}"
    );
    let e = err(&text.replacen("dagger-lab rapier stage 1", "dagger-lab level 1", 1));
    assert!(
        e.starts_with("bad.txt:1:1") && e.contains("dagger-lab rapier stage 1"),
        "{e}"
    );
    let e = err("");
    assert!(e.starts_with("bad.txt:1:1"), "{e}");
    // Every byte changed somewhere in the file: an error or a stage, never a panic.
    let bytes = text.as_bytes();
    for at in (0..bytes.len()).step_by(7) {
        for replacement in [b'#', b'x', b'9', b'\n', b' ', b'-', 0xff] {
            let mut changed = bytes.to_vec();
            changed[at] = replacement;
            let changed = String::from_utf8_lossy(&changed);
            if let Err(e) = Stage::parse(&changed, "fuzz.txt") {
                assert!(e.to_string().starts_with("fuzz.txt:"), "{e}");
            }
        }
    }
}

#[test]
fn a_clone_and_a_restored_world_step_bit_for_bit_as_the_original() {
    let stage = generate(2, 10);
    let mut original = World::new(&stage, Physics::default(), Power::Big);
    trajectory(&mut original, 90);
    let mut copy = original.clone();
    let mut scratch = World::new(&generate(9, 3), Physics::default(), Power::Small);
    trajectory(&mut scratch, 30);
    scratch.restore(&original);
    let ahead = trajectory(&mut original, 240);
    assert!(ahead.len() > 100, "the player lasts a while");
    assert_eq!(trajectory(&mut copy, 240), ahead);
    assert_eq!(trajectory(&mut scratch, 240), ahead);
}

#[test]
fn the_same_seed_gives_the_same_trajectory_on_any_thread() {
    let run = || {
        let stage = generate(5, 7);
        let mut world = World::new(&stage, Physics::default(), Power::Big);
        trajectory(&mut world, 600)
    };
    let here = run();
    let threads: Vec<_> = (0..3).map(|_| std::thread::spawn(run)).collect();
    for t in threads {
        assert_eq!(t.join().unwrap(), here);
    }
}

#[test]
fn a_non_finite_or_exploding_body_ends_the_episode_as_unstable() {
    for bad in [f32::NAN, 1e9, f32::INFINITY] {
        let stage = generate(1, 10);
        let mut state = RapierState::start(Arc::new(stage), Physics::default(), Power::Big);
        state.decide(Buttons::from_bits(2));
        let player = state.world.player.0;
        state
            .world
            .bodies
            .get_mut(player)
            .unwrap()
            .set_linvel(rapier2d::prelude::Vector::new(bad, 0.0), true);
        assert_eq!(state.decide(Buttons::from_bits(2)), Progress::Done, "{bad}");
        assert_eq!(state.world.outcome, Outcome::Unstable, "{bad}");
        assert_eq!(state.ending(), Some("unstable"));
        // A decision after the end does nothing.
        state.decide(Buttons::from_bits(2));
        assert_eq!(state.world.outcome, Outcome::Unstable);
    }
}

#[test]
fn physics_scales_are_checked_and_gravity_changes_the_game() {
    assert!(Physics::default().check().is_ok());
    let e = Physics {
        gravity: 9.0,
        ..Physics::default()
    }
    .check()
    .unwrap_err();
    assert!(e.contains("gravity") && e.contains("0.25 to 4"), "{e}");
    let nan = Physics {
        mass: f32::NAN,
        ..Physics::default()
    };
    assert!(nan.check().unwrap_err().contains("mass"));
    let stage = generate(4, 0);
    // The height of a held jump from standing, tiles.
    let jump = |gravity: f32| {
        let physics = Physics {
            gravity,
            ..Physics::default()
        };
        let mut world = World::new(&stage, physics, Power::Big);
        for _ in 0..30 {
            world.step(Buttons::from_bits(0));
        }
        let standing = world.player_xy().1;
        let mut highest = standing;
        for _ in 0..60 {
            world.step(Buttons::from_bits(4));
            highest = highest.max(world.player_xy().1);
        }
        highest - standing
    };
    let (low, normal, high) = (jump(0.5), jump(1.0), jump(2.0));
    assert!(low > normal && normal > high, "{low} {normal} {high}");
    assert!(normal > 2.0 && normal < 6.0, "a jump of {normal} tiles");
}

#[test]
fn the_env_replays_an_episode_from_its_spec() {
    let env = RapierEnv::generated(6);
    let spec = EpisodeSpec {
        split: Split::Test,
        iteration: 0,
        index: 2,
        seed: 17,
    };
    let play = || {
        let mut state = env.reset(&spec);
        let mut features = env.feature_space().buffer();
        let mut seen = Vec::new();
        for k in 0..80 {
            env.observe(&state, &mut features);
            seen.push(format!("{features:?}"));
            if env.step(&mut state, imitation::Action::Buttons(wobbly(k * 6).bits()))
                == Progress::Done
            {
                break;
            }
        }
        (
            seen,
            env.metric(&state).value.to_bits(),
            env.outcome(&state),
        )
    };
    assert_eq!(play(), play());
    let timed = RapierEnv {
        time_limit: Some(4),
        ..RapierEnv::generated(0)
    };
    let mut state = timed.reset(&spec);
    let mut decisions = 0;
    while timed.step(&mut state, imitation::Action::Buttons(0)) == Progress::Running {
        decisions += 1;
    }
    assert_eq!(decisions + 1, 20, "4 seconds of 5 decisions");
    assert_eq!(
        timed.outcome(&state),
        Some("stuck"),
        "standing still past 3 s"
    );
    let short = RapierEnv {
        time_limit: Some(2),
        ..RapierEnv::generated(0)
    };
    let mut state = short.reset(&spec);
    while short.step(&mut state, imitation::Action::Buttons(0)) == Progress::Running {}
    assert_eq!(
        short.outcome(&state),
        Some("timeout"),
        "2 s is short of stuck"
    );
}

#[test]
fn the_planner_wins_generated_stages_at_every_difficulty() {
    let expert = planner();
    for (seed, difficulty) in [(1, 0), (2, 5), (3, 10)] {
        let env = RapierEnv::generated(difficulty);
        let spec = EpisodeSpec {
            split: Split::Train,
            iteration: 0,
            index: 0,
            seed,
        };
        let mut state = env.reset(&spec);
        let mut rng = imitation::seed::rng(0, &[]);
        loop {
            let action = expert.act(&env, &state, &mut rng);
            if env.step(&mut state, action) != Progress::Running {
                break;
            }
        }
        assert_eq!(
            env.outcome(&state),
            Some("win"),
            "seed {seed}, difficulty {difficulty}: {:?}",
            state.world
        );
        assert_eq!(env.metric(&state).value, f64::from(state.stage_length()));
    }
}
