//! The level format (round trips and errors), the levels shipped in `levels/`, and the Mario
//! AI Framework's sample levels.

use std::path::Path;

use platformer::framework::Map;
use platformer::level_file::{parse_level, LevelFormat};
use platformer::{comp2009, Level};

#[test]
fn saved_stages_load_back_equal() {
    for (seed, difficulty) in (0..60).map(|s| (s, (s % 11) as u32)) {
        let level = comp2009::generate(seed, difficulty);
        let text = level.to_text();
        let back = Level::parse(&text, "round trip").unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(back, level);
    }
}

#[test]
fn shipped_levels_load_and_the_framework_s_game_reads_them() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../levels");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "txt") {
            let level = Level::load(&path).unwrap_or_else(|e| panic!("{e}"));
            let (sc, sr) = level.start;
            assert!(
                !level.tile(sc as i64, sr as i64).is_solid()
                    && level.tile(sc as i64, sr as i64 + 1).is_solid(),
                "{}: the start stands on ground",
                path.display()
            );
            assert!(level.goal_column().is_some(), "{}", path.display());
            assert_eq!(Level::parse(&level.to_text(), "again").unwrap(), level);
            Map::load(&path, None).unwrap_or_else(|e| panic!("{e}"));
            count += 1;
        }
    }
    assert!(count >= 2, "levels/ holds hand-made stages");
}

/// The framework's sample levels, which the project reads from the shared data folder.
fn samples() -> Vec<std::path::PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/marioai");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| {
            panic!(
                "{}: {e} (the Mario AI Framework's sample levels must be there)",
                dir.display()
            )
        })
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "txt"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 5, "five sample levels in {}", dir.display());
    files
}

#[test]
fn the_frameworks_sample_levels_load_in_either_reader() {
    for path in samples() {
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(LevelFormat::detect(&text), LevelFormat::MarioAi);
        let level =
            parse_level(&text, &path.display().to_string(), None).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(level.height(), 16);
        assert!(level.goal_column().is_some());
        let map = Map::load(&path, None).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(map.height(), 16);
    }
}

#[test]
fn a_stage_with_too_many_blocks_is_refused_naming_the_cell() {
    let mut text = String::from("dagger-lab level 1\n---\n");
    let wide = 600;
    for r in 0..15 {
        let row: String = (0..wide)
            .map(|c| match (r, c) {
                (5, _) => 'B',
                (11, 0) => 'S',
                (11, 599) => '|',
                (12..=14, _) => '#',
                _ => '.',
            })
            .collect();
        text.push_str(&row);
        text.push('\n');
    }
    let err = Level::parse(&text, "many.txt").unwrap_err().to_string();
    assert!(err.starts_with("many.txt:8:513:"), "{err}");
    assert!(err.contains("512"), "{err}");
}

const GOOD: &str = "dagger-lab level 1\nname = t\ntime = 30\n---\n........\n........\n........\n........\n........\n........\n.S....|.\n########\n";

fn error(text: &str) -> String {
    Level::parse(text, "bad.txt").unwrap_err().to_string()
}

#[test]
fn level_errors_name_line_and_column() {
    let good = Level::parse(GOOD, "good.txt").unwrap();
    assert_eq!(
        (good.width(), good.height(), good.time_limit, good.start),
        (8, 8, 30, (1, 6))
    );
    assert!(
        error("level 1\n").starts_with("bad.txt:1:1: the first line must be `dagger-lab level 1`")
    );
    assert_eq!(
        error(&GOOD.replace("time = 30", "time = 0")),
        "bad.txt:3:8: field `time` must be whole seconds in 1..=999, found `0`"
    );
    assert!(error(&GOOD.replace("time = 30", "speed = 3"))
        .starts_with("bad.txt:3:1: unknown field `speed`"));
    assert_eq!(
        error(&GOOD.replace("time = 30", "time = 30\ntime = 40")),
        "bad.txt:4:1: field `time` is given twice (each header field once)"
    );
    assert!(
        error(&GOOD.replace("time = 30", "nonsense")).contains("expected `key = value` or `---`")
    );
    assert!(error("dagger-lab level 1\nname = x\n").contains("missing the `---` line"));
    assert_eq!(
        error(&GOOD.replace(".S....|.", ".S....|")),
        "bad.txt:11:8: row 7 is 7 columns wide, the first row 8"
    );
    assert_eq!(
        error(&GOOD.replace(".S....|.", ".S..z.|.")),
        "bad.txt:11:5: unknown cell `z` (see levels/README.md for the characters)"
    );
    assert_eq!(
        error(&GOOD.replace(".S....|.", ".S..S.|.")),
        "bad.txt:11:5: a second start `S` (there must be exactly one)"
    );
    assert!(error(&GOOD.replace(".S....|.", "......|.")).contains("no start `S`"));
    assert!(error(&GOOD.replace(".S....|.", ".S......")).contains("no flag pole"));
    assert_eq!(
        error(&GOOD.replace(".S....|.", ".S.p..|.")),
        "bad.txt:11:4: a plant `p` must sit on the left rim `[` of a pipe"
    );
    assert!(
        error("dagger-lab level 1\n---\n....\n").contains("the grid has 1 rows, expected 8 to 32")
    );
    assert!(error(&format!("{GOOD}\nextra\n")).contains("text after the grid"));
    let missing = Level::load(Path::new("/nonexistent/level.txt"))
        .unwrap_err()
        .to_string();
    assert!(
        missing.contains("/nonexistent/level.txt") && missing.contains("cannot read"),
        "{missing}"
    );
}
