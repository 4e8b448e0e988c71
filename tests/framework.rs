//! `replay mario` and `level mario` end to end: a reference trace replayed by the binary comes
//! out byte for byte as the Java game wrote it; a generated stage written in either format and
//! read back plays identically; bad inputs name their file and line; a sweep runs on the
//! framework's game.

use std::path::Path;

use platformer::framework::{framework_text, replay, Keys, Map};
use platformer::generator::StageGenerator;
use platformer::Level;

mod common;
use common::{dagger_lab, ok, out_dir, refused};

fn traces() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/platformer/tests/traces")
}

#[test]
fn replay_writes_the_java_game_s_trace_byte_for_byte() {
    let dir = out_dir("replay-trace");
    for (level, start) in [("trace-shells", "fire"), ("trace-cannon", "small")] {
        let out = dir.join(format!("{level}.csv"));
        let level_file = traces().join("levels").join(format!("{level}.txt"));
        let stem = format!("{level}.{start}.astar");
        ok(&dagger_lab(&[
            "replay",
            "mario",
            "--level",
            level_file.to_str().unwrap(),
            "--inputs",
            traces().join(format!("{stem}.inputs")).to_str().unwrap(),
            "--start-power",
            start,
            "--out",
            out.to_str().unwrap(),
        ]));
        let ours = std::fs::read(&out).unwrap();
        let java = std::fs::read(traces().join(format!("{stem}.csv"))).unwrap();
        assert!(
            ours == java,
            "{stem}: the replay differs from the Java game's trace"
        );
    }
}

#[test]
fn replay_names_the_line_and_field_of_bad_inputs() {
    let dir = out_dir("replay-bad");
    std::fs::create_dir_all(&dir).unwrap();
    let level = traces().join("levels/trace-shells.txt");
    // A level whose exit is not right of its start is refused, in either format, by name.
    let lab = ["."; 5]
        .iter()
        .map(|_| ".".repeat(10))
        .chain(["|.....S...".into(), "#".repeat(10), "#".repeat(10)])
        .collect::<Vec<_>>()
        .join("\n");
    for (name, text, expected) in [
        (
            "backwards.lab.txt",
            format!("dagger-lab level 1\nname = b\ntime = 60\n---\n{lab}\n"),
            "backwards.lab.txt:10:1: the flag pole `|` (column 1) is not right of the start `S` (column 7)",
        ),
        (
            "backwards.marioai.txt",
            "-----\n-F-M-\nXXXXX\n".to_string(),
            "backwards.marioai.txt:2:2: the exit `F` (column 2) is not right of the start `M` (column 4)",
        ),
    ] {
        let file = dir.join(name);
        std::fs::write(&file, text).unwrap();
        let err = refused(&[
            "expert",
            "mario",
            "--level",
            file.to_str().unwrap(),
            "--out",
            dir.join("backwards").to_str().unwrap(),
        ]);
        assert!(err.contains(expected), "{err}");
    }
    // No inputs: nothing played, and the player is where the level starts it (not at 0).
    let empty = dir.join("empty.inputs");
    std::fs::write(&empty, "").unwrap();
    let played = dagger_lab(&[
        "replay",
        "mario",
        "--level",
        concat!(env!("CARGO_MANIFEST_DIR"), "/levels/gaps-and-pipes.txt"),
        "--inputs",
        empty.to_str().unwrap(),
        "--out",
        dir.join("empty.csv").to_str().unwrap(),
    ]);
    ok(&played);
    let said = String::from_utf8_lossy(&played.stderr);
    assert!(
        said.contains("0 ticks of 0 played; the player ends at x 40.00, y 175.00"),
        "{said}"
    );
    for (text, expected) in [
        ("0100\n0102\n", ":2:4: `2` for speed"),
        ("0100\n01\n", ":2:3: a tick is four characters"),
    ] {
        let inputs = dir.join("bad.inputs");
        std::fs::write(&inputs, text).unwrap();
        let err = refused(&[
            "replay",
            "mario",
            "--level",
            level.to_str().unwrap(),
            "--inputs",
            inputs.to_str().unwrap(),
            "--out",
            dir.join("t.csv").to_str().unwrap(),
        ]);
        assert!(err.contains(expected), "{err}");
        assert!(err.contains("bad.inputs"), "{err}");
    }
    let ragged = dir.join("ragged.txt");
    std::fs::write(&ragged, "----\n---\nXXXX\n").unwrap();
    let err = refused(&[
        "replay",
        "mario",
        "--level",
        ragged.to_str().unwrap(),
        "--inputs",
        traces()
            .join("trace-shells.small.astar.inputs")
            .to_str()
            .unwrap(),
        "--out",
        dir.join("t.csv").to_str().unwrap(),
    ]);
    assert!(err.contains("ragged.txt:2:4"), "{err}");
    assert!(
        !dir.join("t.csv").exists(),
        "no trace is written for a bad level"
    );
}

/// Buttons that make progress and meet things: right, with runs and jumps of several lengths.
fn script(ticks: usize) -> Vec<Keys> {
    (0..ticks)
        .map(|t| Keys {
            right: t % 97 < 80,
            left: t % 97 >= 90,
            speed: t % 50 < 35,
            jump: t % 23 < 9 + t % 5,
            down: false,
        })
        .collect()
}

#[test]
fn a_written_stage_read_back_plays_identically() {
    let dir = out_dir("level-written");
    let keys = script(900);
    for (generator, name, difficulty, seed) in [
        (StageGenerator::Comp2009, "comp2009", 1, 3),
        (StageGenerator::Comp2009, "comp2009", 6, 5),
        (StageGenerator::Comp2009, "comp2009", 10, 2),
    ] {
        let generated = generator.generate(seed, difficulty);
        let direct = Map::from_level(&generated).unwrap();
        let played = replay(&direct, 2, 200, &keys);
        for format in ["lab", "marioai"] {
            let file = dir.join(format!("{name}-d{difficulty}-s{seed}.{format}.txt"));
            ok(&dagger_lab(&[
                "level",
                "mario",
                "--generator",
                name,
                "--difficulty",
                &difficulty.to_string(),
                "--seed",
                &seed.to_string(),
                "--format",
                format,
                "--out",
                file.to_str().unwrap(),
            ]));
            let text = std::fs::read_to_string(&file).unwrap();
            if format == "lab" {
                assert_eq!(Level::parse(&text, "written").unwrap(), generated);
            } else {
                assert_eq!(text, framework_text(&generated));
            }
            let read = Map::load(&file, None).unwrap();
            assert_eq!(
                replay(&read, 2, 200, &keys),
                played,
                "{name} difficulty {difficulty}, seed {seed}, {format}"
            );
        }
    }
}

#[test]
fn a_sweep_runs_on_the_framework_s_game() {
    let dir = out_dir("sweep-framework");
    let mut args = vec![
        "sweep",
        "mario",
        "--game",
        "framework",
        "--difficulties",
        "0,1",
    ];
    args.extend(common::SMALL_MARIO);
    args.extend(["--out", dir.to_str().unwrap()]);
    ok(&dagger_lab(&args));
    let results = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    assert!(results.lines().count() > 2, "{results}");
    for cell in ["difficulty-00-0", "difficulty-01-1"] {
        let config = std::fs::read_to_string(dir.join(cell).join("config.toml")).unwrap();
        assert!(config.contains("game = \"framework\""), "{cell}: {config}");
    }
}
