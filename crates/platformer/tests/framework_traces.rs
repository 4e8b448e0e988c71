//! Our port of the Mario AI Framework's game against the Java game itself: every reference
//! trace in `tests/traces/` (made by `tools/marioai/traces.sh` from the framework's game under
//! recorded buttons, see its README) is replayed, and every tick must match: the player's
//! position within 0.01 px, its power, whether it stands, and the tick the game ends.

use std::path::{Path, PathBuf};

use platformer::framework::{parse_inputs, parse_trace, replay, Map, TraceRow};

/// The seconds on the timer the traces were made with.
const SECONDS: i32 = 200;

fn traces_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/traces")
}

/// The level of a trace named `<level>.<start>.<agent>`: one of ours in `traces/levels/`, or
/// one of the framework's samples in the shared data folder.
fn level_of(stem: &str) -> PathBuf {
    let ours = traces_dir().join("levels").join(format!("{stem}.txt"));
    if ours.exists() {
        return ours;
    }
    let sample = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/marioai")
        .join(format!("{stem}.txt"));
    assert!(
        sample.exists(),
        "{}: the Mario AI Framework's sample levels are needed (../shared/data/marioai)",
        sample.display()
    );
    sample
}

/// The first tick where `ours` and `theirs` part, described.
fn first_difference(ours: &[TraceRow], theirs: &[TraceRow]) -> Option<String> {
    for (a, b) in ours.iter().zip(theirs) {
        if a.tick != b.tick
            || (a.x - b.x).abs() > 0.01
            || (a.y - b.y).abs() > 0.01
            || a.mode != b.mode
            || a.on_ground != b.on_ground
        {
            return Some(format!(
                "tick {}: ours {a:?}, the framework's {b:?}",
                b.tick
            ));
        }
    }
    (ours.len() != theirs.len()).then(|| {
        format!(
            "ours ends after {} ticks, the framework's after {}",
            ours.len(),
            theirs.len()
        )
    })
}

#[test]
fn every_reference_trace_matches_tick_for_tick() {
    let mut inputs: Vec<PathBuf> = std::fs::read_dir(traces_dir())
        .expect("tests/traces")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "inputs"))
        .collect();
    inputs.sort();
    assert!(
        inputs.len() >= 40,
        "only {} traces in tests/traces",
        inputs.len()
    );
    let (mut failures, mut ticks) = (Vec::new(), 0);
    for path in &inputs {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let parts: Vec<&str> = name.split('.').collect();
        let power = match parts[1] {
            "small" => 0,
            "big" => 1,
            "fire" => 2,
            other => panic!("{name}: unknown start `{other}`"),
        };
        let map = Map::load(&level_of(parts[0]), None).expect("level");
        let keys = parse_inputs(&std::fs::read_to_string(path).unwrap(), &name).expect("inputs");
        let csv = path.with_extension("csv");
        let theirs = parse_trace(&std::fs::read_to_string(&csv).unwrap(), &name).expect("trace");
        let ours = replay(&map, power, SECONDS, &keys);
        ticks += theirs.len();
        if let Some(d) = first_difference(&ours, &theirs) {
            failures.push(format!("{name}: {d}"));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} traces differ ({ticks} ticks):\n{}",
        failures.len(),
        inputs.len(),
        failures.join("\n")
    );
}
