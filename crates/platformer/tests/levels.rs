//! The level format (round trips and errors) and the generator's guarantees over many seeds.

use std::path::Path;

use platformer::generator::{
    self, HEADROOM_REACH, HEIGHT, MAX_GAP, MAX_RISE, STAGE_COLUMNS, TOP_DIFFICULTY,
};
use platformer::{generate, EnemyKind, Level, Tile};

/// Top row of the solid run that stands on the bottom of `column` (its floor), if any.
fn floor(level: &Level, column: usize) -> Option<usize> {
    let bottom = level.height() - 1;
    if !level.tile(column as i64, bottom as i64).is_solid() {
        return None;
    }
    let mut top = bottom;
    while top > 0 && level.tile(column as i64, top as i64 - 1).is_solid() {
        top -= 1;
    }
    Some(top)
}

/// Checks what makes a stage finishable by a good player: gaps and rises within reach, a
/// start on solid ground, a pole, enemies on free cells.
fn check_playable(level: &Level) -> Result<(), String> {
    let goal = level.goal_column().ok_or("no pole")?;
    let (sc, sr) = level.start;
    if level.tile(sc as i64, sr as i64).is_solid()
        || !level.tile(sc as i64, sr as i64 + 1).is_solid()
    {
        return Err(format!("start {:?} is not standing on ground", level.start));
    }
    let mut last: Option<(usize, usize)> = None; // (column, floor row)
    for c in 0..=goal {
        match floor(level, c) {
            Some(top) => {
                if let Some((lc, ltop)) = last {
                    let gap = c - lc - 1;
                    if gap > MAX_GAP {
                        return Err(format!("a gap of {gap} before column {c}"));
                    }
                    if ltop > top && ltop - top > MAX_RISE {
                        return Err(format!("a rise of {} at column {c}", ltop - top));
                    }
                }
                last = Some((c, top));
            }
            None if c == goal => return Err("the pole stands over a pit".into()),
            None => {}
        }
    }
    for s in &level.enemies {
        if level.tile(s.column as i64, s.row as i64).is_solid() {
            return Err(format!("{:?} inside a solid cell", s));
        }
        if s.kind == EnemyKind::Plant
            && level.tile(s.column as i64, s.row as i64 + 1) != Tile::PipeTopLeft
        {
            return Err(format!("{:?} not on a pipe", s));
        }
    }
    Ok(())
}

/// Checks that a tall player fits under floating blocks: none stands where it must jump up or
/// across (the generator's promise; hand-made levels need not keep it).
fn check_headroom(level: &Level) -> Result<(), String> {
    let goal = level.goal_column().ok_or("no pole")?;
    for c in 0..=goal {
        let Some(own) = floor(level, c) else { continue };
        let Some(block) = (0..own).find(|&r| level.tile(c as i64, r as i64).is_solid()) else {
            continue;
        };
        for n in c.saturating_sub(HEADROOM_REACH)..=c + HEADROOM_REACH {
            if floor(level, n).is_none_or(|top| top < own) {
                return Err(format!(
                    "a block at column {c}, row {block} over a tall player's jump at column {n}"
                ));
            }
        }
    }
    Ok(())
}

#[test]
fn generated_stages_are_playable_for_thousands_of_seeds_and_every_difficulty() {
    for difficulty in 0..=TOP_DIFFICULTY + 2 {
        for seed in 0..400u64 {
            let level = generate(seed, difficulty);
            assert_eq!(
                (level.height(), level.goal_column()),
                (HEIGHT, Some(STAGE_COLUMNS))
            );
            assert_eq!(
                level.length(),
                4_256.0,
                "stages are ~4,250 long as in the paper"
            );
            if let Err(problem) = check_playable(&level).and_then(|()| check_headroom(&level)) {
                panic!(
                    "seed {seed}, difficulty {difficulty}: {problem}\n{}",
                    level.to_text()
                );
            }
        }
    }
    // Extreme seeds too.
    for seed in [u64::MAX, u64::MAX - 1, 1 << 63] {
        check_playable(&generate(seed, 10)).unwrap();
        check_playable(&generate(seed, u32::MAX)).unwrap();
    }
}

#[test]
fn the_same_seed_gives_the_same_stage_and_another_seed_another() {
    assert_eq!(generate(7, 5), generate(7, 5));
    assert_ne!(generate(7, 5), generate(8, 5));
    assert_ne!(generate(7, 5), generate(7, 6));
}

/// Mean over seeds of (pit columns, enemies, pipes, cannons, hard blocks) at a difficulty.
fn features(difficulty: u32) -> [f64; 5] {
    let seeds = 150;
    let mut sum = [0.0; 5];
    for seed in 0..seeds {
        let level = generate(seed, difficulty);
        let cells = |t: Tile| {
            (0..level.width())
                .flat_map(|c| (0..HEIGHT).map(move |r| (c, r)))
                .filter(|&(c, r)| level.tile(c as i64, r as i64) == t)
                .count() as f64
        };
        sum[0] += (0..level.width())
            .filter(|&c| floor(&level, c).is_none())
            .count() as f64;
        sum[1] += level.enemies.len() as f64;
        sum[2] += cells(Tile::PipeTopLeft);
        sum[3] += cells(Tile::Cannon);
        sum[4] += cells(Tile::Hard);
    }
    sum.map(|s| s / seeds as f64)
}

#[test]
fn difficulty_changes_the_mix_smoothly() {
    let by_difficulty: Vec<[f64; 5]> = (0..=TOP_DIFFICULTY).map(features).collect();
    let names = ["pit columns", "enemies", "pipes", "cannons", "hard blocks"];
    for (k, name) in names.iter().enumerate() {
        let series: Vec<f64> = by_difficulty.iter().map(|f| f[k]).collect();
        assert!(series[10] > series[0] * 1.5 + 0.5, "{name}: {series:?}");
        for d in 1..series.len() {
            // No step of one difficulty undoes more than a tenth of the range.
            let range = series[10] - series[0];
            assert!(
                series[d] > series[d - 1] - 0.1 * range,
                "{name} at difficulty {d}: {series:?}"
            );
        }
    }
    assert_eq!(by_difficulty[0][3], 0.0, "no cannons at difficulty 0");
    let wide_gaps = (0..200).any(|s| {
        let level = generate(s, 10);
        (0..level.width() - MAX_GAP).any(|c| (c..c + MAX_GAP).all(|k| floor(&level, k).is_none()))
    });
    assert!(wide_gaps, "difficulty 10 has gaps of the widest kind");
}

#[test]
fn saved_stages_load_back_equal() {
    for (seed, difficulty) in (0..60).map(|s| (s, (s % 11) as u32)) {
        let level = generate(seed, difficulty);
        let text = level.to_text();
        let back = Level::parse(&text, "round trip").unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(back, level);
    }
}

#[test]
fn shipped_levels_load_and_are_playable() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../levels");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "txt") {
            let level = Level::load(&path).unwrap_or_else(|e| panic!("{e}"));
            check_playable(&level).unwrap_or_else(|p| panic!("{}: {p}", path.display()));
            assert_eq!(Level::parse(&level.to_text(), "again").unwrap(), level);
            count += 1;
        }
    }
    assert!(count >= 2, "levels/ holds hand-made stages");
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

#[test]
fn generator_constants_fit_the_grid() {
    const { assert!(generator::STAGE_COLUMNS * 16 > 4_200 && generator::STAGE_COLUMNS * 16 < 4_300) };
}
