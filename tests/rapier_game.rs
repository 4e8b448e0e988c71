//! The Rapier game from the command line: a written stage plays back as the generated one, a
//! replay reproduces a recorded trace bit for bit, a run is the same at 1 and 2 threads, a
//! sweep over gravity, and `bench platformer`'s JSON.

mod common;
use common::{dagger_lab, ok, out_dir, refused, SMALL_MARIO};

use std::path::Path;
use std::sync::Arc;

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The (outcome, distance, frames) cells of each row of an expert.csv.
fn played(csv: &str) -> Vec<Vec<String>> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let columns = [at("outcome"), at("distance"), at("frames")];
    lines
        .map(|line| {
            let cells: Vec<&str> = line.split(',').collect();
            columns.iter().map(|&c| cells[c].to_string()).collect()
        })
        .collect()
}

#[test]
fn a_written_stage_plays_back_as_the_generated_one() {
    let dir = out_dir("rapier-level-round-trip");
    let stage = dir.join("stage.txt");
    let s = stage.to_str().unwrap();
    ok(&dagger_lab(&[
        "level",
        "mario",
        "--game",
        "rapier",
        "--difficulty",
        "5",
        "--seed",
        "11",
        "--out",
        s,
    ]));
    let text = read(&stage);
    assert!(text.starts_with("dagger-lab rapier stage 1\n"), "{text}");
    // Written again: refused without --overwrite, the file kept.
    let again = [
        "level", "mario", "--game", "rapier", "--seed", "12", "--out", s,
    ];
    let err = refused(&again);
    assert!(err.contains("stage.txt exists: give --overwrite"), "{err}");
    assert_eq!(read(&stage), text);
    ok(&dagger_lab(&[&again[..], &["--overwrite"]].concat()));
    assert_ne!(read(&stage), text);
    ok(&dagger_lab(&[
        "level",
        "mario",
        "--game",
        "rapier",
        "--difficulty",
        "5",
        "--seed",
        "11",
        "--overwrite",
        "--out",
        s,
    ]));
    assert_eq!(read(&stage), text);
    assert!(text.contains("\nobjects\n"), "{text}");
    let generated = dir.join("generated");
    ok(&dagger_lab(&[
        "expert",
        "mario",
        "--game",
        "rapier",
        "--difficulty",
        "5",
        "--stages",
        "1",
        "--seed",
        "11",
        "--out",
        generated.to_str().unwrap(),
    ]));
    let from_file = dir.join("from-file");
    ok(&dagger_lab(&[
        "expert",
        "mario",
        "--game",
        "rapier",
        "--level",
        s,
        "--out",
        from_file.to_str().unwrap(),
    ]));
    let a = played(&read(&generated.join("expert.csv")));
    let b = played(&read(&from_file.join("expert.csv")));
    assert_eq!(a.len(), 1);
    assert_eq!(a, b);
    // The framework's format cannot hold the objects, and a framework level is not a stage.
    let err = refused(&[
        "level", "mario", "--game", "rapier", "--format", "marioai", "--out", s,
    ]);
    assert!(err.contains("objects"), "{err}");
    let framework_level = format!("{}/levels/gaps-and-pipes.txt", env!("CARGO_MANIFEST_DIR"));
    let err = refused(&[
        "expert",
        "mario",
        "--game",
        "rapier",
        "--level",
        &framework_level,
        "--out",
        dir.join("no").to_str().unwrap(),
    ]);
    assert!(
        err.contains("gaps-and-pipes.txt:1:1") && err.contains("not a Rapier stage"),
        "{err}"
    );
}

#[test]
fn a_replay_reproduces_a_recorded_trace_bit_for_bit() {
    use platformer::rapier::{generate::generate, Physics, Power, RapierState};
    let dir = out_dir("rapier-replay");
    std::fs::create_dir_all(&dir).unwrap();
    let stage = generate(3, 6);
    let level = dir.join("stage.txt");
    std::fs::write(&level, stage.to_text()).unwrap();
    // Record: the planner plays, the buttons of every step and the player after it.
    let planner = platformer::rapier::env::planner();
    let mut state = RapierState::start(Arc::new(stage), Physics::default(), Power::Small);
    state.world.step_limit = 200 * platformer::rapier::STEPS_PER_SECOND;
    let (mut inputs, mut trace) = (String::new(), String::from("step,x,y,vx,vy,outcome\n"));
    while !state.world.is_over() && state.world.steps < 240 {
        let buttons = planner.decide(state.stage.as_ref(), &state.world).buttons;
        for _ in 0..platformer::rapier::STEPS_PER_DECISION {
            if state.world.is_over() {
                break;
            }
            state.world.step(buttons);
            let bit = |b: bool| if b { '1' } else { '0' };
            inputs.extend([
                bit(buttons.left),
                bit(buttons.right),
                bit(buttons.jump),
                bit(buttons.speed),
                '\n',
            ]);
            let (x, y) = state.world.player_xy();
            let (vx, vy) = state.world.player_velocity();
            let outcome = state.ending().unwrap_or("running");
            trace.push_str(&format!(
                "{},{x:?},{y:?},{vx:?},{vy:?},{outcome}\n",
                state.world.steps
            ));
        }
    }
    let inputs_file = dir.join("inputs.txt");
    std::fs::write(&inputs_file, inputs).unwrap();
    let replay = |name: &str| {
        let out = dir.join(name);
        ok(&dagger_lab(&[
            "replay",
            "mario",
            "--game",
            "rapier",
            "--level",
            level.to_str().unwrap(),
            "--inputs",
            inputs_file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]));
        read(&out)
    };
    let first = replay("first.csv");
    assert_eq!(first.lines().count(), 241, "240 steps and the header");
    assert_eq!(
        first, trace,
        "the replay is the recorded game, float for float"
    );
    assert_eq!(replay("second.csv"), first);
    // A trace is not written over an existing file without --overwrite, nor ever over the
    // level or the inputs it reads.
    let replay_to = |out: &Path, extra: &[&str]| {
        let mut args = vec![
            "replay",
            "mario",
            "--game",
            "rapier",
            "--level",
            level.to_str().unwrap(),
            "--inputs",
            inputs_file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(extra);
        dagger_lab(&args)
    };
    let second = dir.join("second.csv");
    std::fs::write(&second, "kept\n").unwrap();
    let err = String::from_utf8_lossy(&replay_to(&second, &[]).stderr).into_owned();
    assert!(err.contains("second.csv exists: give --overwrite"), "{err}");
    assert_eq!(read(&second), "kept\n");
    ok(&replay_to(&second, &["--overwrite"]));
    assert_eq!(read(&second), first);
    let stage_text = read(&level);
    for input in [&level, &inputs_file] {
        let err = String::from_utf8_lossy(&replay_to(input, &["--overwrite"]).stderr).into_owned();
        assert!(err.contains("is a file it reads"), "{err}");
    }
    assert_eq!(read(&level), stage_text);
}

#[test]
fn a_rapier_run_is_the_same_at_1_and_2_threads_and_names_its_game() {
    let run = |threads: &str| {
        let dir = out_dir(&format!("rapier-mario-threads-{threads}"));
        let mut args = vec!["mario", "--game", "rapier", "--threads", threads];
        args.extend(SMALL_MARIO);
        args.extend(["--out", dir.to_str().unwrap()]);
        let stdout = ok(&dagger_lab(&args));
        assert!(stdout.contains("rapier"), "{stdout}");
        let config = read(&dir.join("config.toml"));
        assert!(config.contains("game = \"rapier\""), "{config}");
        (
            read(&dir.join("results.csv")),
            read(&dir.join("outcomes.csv")),
        )
    };
    let one = run("1");
    assert_eq!(one, run("2"));
    for line in one.1.lines().skip(1) {
        let ending = line.split(',').nth(2).unwrap();
        assert!(platformer::rapier::env::ENDINGS.contains(&ending), "{line}");
    }
    // Physics the framework's game does not have are refused on it, and out of range on this.
    let dir = out_dir("rapier-mario-bad-physics");
    let err = refused(&["mario", "--gravity", "2", "--out", dir.to_str().unwrap()]);
    assert!(err.contains("gravity") && err.contains("rapier"), "{err}");
    let err = refused(&[
        "mario",
        "--game",
        "rapier",
        "--gravity",
        "9",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        err.contains("gravity") && err.contains("0.25 to 4"),
        "{err}"
    );
}

#[test]
fn a_sweep_over_gravity_adds_its_column() {
    let dir = out_dir("rapier-sweep-gravity");
    let mut args = vec![
        "sweep",
        "mario",
        "--game",
        "rapier",
        "--gravities",
        "0.75,1.5",
    ];
    args.extend(SMALL_MARIO);
    args.extend(["--out", dir.to_str().unwrap()]);
    let stdout = ok(&dagger_lab(&args));
    assert!(stdout.contains("gravity"), "{stdout}");
    let results = read(&dir.join("results.csv"));
    let lines: Vec<&str> = results.lines().collect();
    assert_eq!(
        lines[0],
        "gravity,algo,iteration,data_points,expert_labels,metric,mean,ci_low,ci_high,n"
    );
    assert_eq!(lines.len(), 1 + 2 * 2 * 2);
    assert!(lines[1].starts_with("0.75,sup,1,"), "{}", lines[1]);
    assert!(lines.last().unwrap().starts_with("1.5,dagger,2,"));
    // Gravity is the Rapier game's: on the framework's game the axis does nothing.
    let err = refused(&[
        "sweep",
        "mario",
        "--gravities",
        "0.75,1.5",
        "--out",
        out_dir("framework-sweep-gravity").to_str().unwrap(),
    ]);
    assert!(err.contains("gravit") && err.contains("rapier"), "{err}");
}

#[test]
fn bench_platformer_prints_the_games_side_by_side_as_json() {
    let stdout = ok(&dagger_lab(&[
        "bench",
        "platformer",
        "--game",
        "rapier",
        "--difficulty",
        "5",
        "--stages",
        "1",
        "--repeats",
        "1",
        "--json",
    ]));
    let line: serde_json::Value = serde_json::from_str(stdout.trim()).expect("one JSON object");
    for key in ["game_frames_per_sec", "forward_steps_per_sec"] {
        assert!(line[key].as_f64().unwrap() > 0.0, "{key}: {line}");
    }
    assert_eq!(line["game"], "rapier");
    let rows = line["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3, "{line}");
    assert!(rows[0]["objects"].as_u64().unwrap() > 0, "{line}");
    assert_eq!(rows[1]["objects"], 0);
    assert_eq!(rows[2]["game"], "framework");
}
