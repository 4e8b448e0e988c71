//! The 2009 competition's generator as ours: every stage `tools/comp2009/stages.sh` printed of
//! the Java generator (tests/comp2009/stages.txt) is, tile for tile and enemy for enemy, the
//! stage `platformer::comp2009::stage` draws for its seed and difficulty.

use platformer::comp2009;

#[test]
fn every_printed_stage_of_the_java_generator_is_ours_tile_for_tile() {
    let text = include_str!("comp2009/stages.txt");
    let mut checked = 0;
    for printed in text.split("comp2009 seed ").filter(|s| !s.is_empty()) {
        let printed = format!("comp2009 seed {printed}");
        let header: Vec<&str> = printed.lines().next().unwrap().split(' ').collect();
        let (seed, difficulty): (i64, u32) =
            (header[2].parse().unwrap(), header[4].parse().unwrap());
        let ours = comp2009::stage(seed, difficulty).to_text();
        if ours != printed {
            let (line, (a, b)) = ours
                .lines()
                .zip(printed.lines())
                .enumerate()
                .find(|(_, (a, b))| a != b)
                .unwrap_or((0, ("(lengths differ)", "")));
            panic!(
                "seed {seed} difficulty {difficulty}: line {} differs\n ours: {a}\n java: {b}",
                line + 1
            );
        }
        checked += 1;
    }
    assert_eq!(checked, 12, "stages.txt holds 12 stages");
}

#[test]
fn every_stage_converts_and_the_framework_s_game_loads_it() {
    use platformer::framework::Map;
    for difficulty in [0, 1, 2, 3, 5, 8, 10, 20] {
        for seed in 0..40u64 {
            let seed = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15);
            let level = comp2009::generate(seed, difficulty);
            assert_eq!(level, comp2009::generate(seed, difficulty));
            let goal = level.goal_column().expect("a flag pole");
            assert!((256 + 8..comp2009::WIDTH).contains(&goal), "{goal}");
            Map::from_level(&level).unwrap_or_else(|e| panic!("{seed} d{difficulty}: {e}"));
        }
    }
}

/// What the issue said the 2009 stages are at difficulty 1: gaps of 2-3 tiles,
/// and goombas, green and red koopas in about equal numbers (no spikies, few wings).
#[test]
fn difficulty_one_draws_wide_gaps_and_three_kinds_of_walker_in_equal_shares() {
    use platformer::{EnemyKind, Tile};
    let (mut gaps, mut counts) = (Vec::new(), std::collections::BTreeMap::new());
    for seed in 0..200u64 {
        let level = comp2009::generate(seed, 1);
        let mut run = 0;
        for column in 0..level.width() {
            let floor =
                (0..level.height()).any(|r| level.tile(column as i64, r as i64) != Tile::Empty);
            if floor {
                if run > 0 {
                    gaps.push(run);
                }
                run = 0;
            } else {
                run += 1;
            }
        }
        for spawn in &level.enemies {
            *counts.entry(format!("{:?}", spawn.kind)).or_insert(0usize) += 1;
        }
        assert!(level.enemies.iter().all(|e| e.kind != EnemyKind::Spiky));
    }
    assert!(
        !gaps.is_empty() && gaps.iter().all(|g| (2..=3).contains(g)),
        "{gaps:?}"
    );
    let share = |kind: &str| counts.get(kind).copied().unwrap_or(0) as f64;
    let walkers = share("Walker") + share("Shelled") + share("RedShelled");
    for kind in ["Walker", "Shelled", "RedShelled"] {
        let s = share(kind) / walkers;
        assert!((0.28..0.39).contains(&s), "{kind}: {s:.2} of {counts:?}");
    }
}
