//! The observation's layout: 27,152 features, where a cell's, an action's and the player
//! state's bits land, sorted indices, and the history of frames.

use std::sync::Arc;

use imitation::{Action, Env, EpisodeSpec, Features, Split};
use platformer::env::PlatformerEnv;
use platformer::features::{self, CellFeature, History, ACTIONS_OFFSET, DIM, GRID, STATE_OFFSET};
use platformer::game::{Entity, EntityKind, Stage};
use platformer::{Buttons, Level, Tile, TILE};

fn flat() -> Stage {
    let mut level = Level::new("flat", 40, 15, 60);
    for c in 0..40 {
        for r in 12..15 {
            level.set(c, r, Tile::Ground);
        }
    }
    level.set(38, 11, Tile::Pole);
    level.set(6, 8, Tile::Brick);
    level.start = (2, 11);
    Stage::new(level).unwrap()
}

/// A still walker standing on the flat stage's ground, its left side at `x`.
fn walker(x: f32) -> Entity {
    Entity {
        kind: EntityKind::Walker,
        x,
        y: 12.0 * TILE - 14.0,
        width: 14.0,
        height: 14.0,
        vx: 0.0,
        vy: 0.0,
        timer: 0,
        on_ground: true,
    }
}

fn cell_index(frame: usize, row: usize, column: usize, f: CellFeature) -> u32 {
    (((frame * GRID + row) * GRID + column) * features::CELL_FEATURES + f as usize) as u32
}

#[test]
fn the_layout_has_the_papers_27152_features() {
    assert_eq!(DIM, 27_152);
    assert_eq!(ACTIONS_OFFSET, 22 * 22 * 14 * 4);
    assert_eq!(STATE_OFFSET, ACTIONS_OFFSET + 24);
    assert_eq!(features::STATE_NAMES.len(), 24);
}

#[test]
fn cells_actions_and_state_land_where_documented() {
    let stage = flat();
    let mut state = stage.start();
    for _ in 0..20 {
        state.step(&stage, Buttons::default());
    }
    // The player's centre is in cell (2, 11) of the stage: grid (11, 11).
    state.entities[0] = walker(5.0 * TILE + 1.0);
    let mut history = History::start(&stage, &state);
    history.push(&stage, &state, 0b1010);
    let mut out = Vec::new();
    features::write(&history, &state, &mut out);
    assert!(out.windows(2).all(|w| w[0] < w[1]), "sorted, no repeats");
    assert!(out.iter().all(|&i| (i as usize) < DIM));
    // Ground under the player: stage row 12 is grid row 12; the walker 3 columns right.
    assert!(out.contains(&cell_index(0, 12, 11, CellFeature::Terrain)));
    assert!(out.contains(&cell_index(0, 11, 14, CellFeature::Walker)));
    assert!(out.contains(&cell_index(0, 8, 15, CellFeature::Brick)));
    assert!(!out.contains(&cell_index(0, 11, 11, CellFeature::Terrain)));
    // Frames 1-3 were taken before the walker was there... all of them show the walker here,
    // since History::start copies the first grid; the newest action is right + speed.
    assert!(out.contains(&((ACTIONS_OFFSET + 1) as u32)));
    assert!(out.contains(&((ACTIONS_OFFSET + 3) as u32)));
    assert!(!out.contains(&((ACTIONS_OFFSET + 4 + 1) as u32)));
    // Small, on the ground, can jump, standing still (vx bin 4).
    for name in ["small", "on_ground", "can_jump", "vx4"] {
        let k = features::STATE_NAMES
            .iter()
            .position(|n| *n == name)
            .unwrap();
        assert!(out.contains(&((STATE_OFFSET + k) as u32)), "{name}");
    }
    let big = features::STATE_NAMES
        .iter()
        .position(|n| *n == "big")
        .unwrap();
    assert!(!out.contains(&((STATE_OFFSET + big) as u32)));
    // About 300 of 27,152 set, as the paper says.
    assert!(out.len() > 100 && out.len() < 1_000, "{} set", out.len());
}

#[test]
fn frames_age_through_the_history() {
    let stage = Arc::new(flat());
    let task = PlatformerEnv::fixed(stage.level.clone()).unwrap();
    let spec = EpisodeSpec {
        split: Split::Test,
        iteration: 0,
        index: 0,
        seed: 1,
    };
    let mut episode = task.reset(&spec);
    let right = Action::Buttons(Buttons::from_bits(0b1010).bits());
    for _ in 0..4 {
        task.step(&mut episode, right);
    }
    let mut features = task.feature_space().buffer();
    task.observe(&episode, &mut features);
    let Features::Sparse(set) = features else {
        panic!("sparse")
    };
    // The brick at stage (6, 8) moves left in the grid as the player runs right: in the newest
    // frame it is nearer the centre column than in the oldest.
    let brick_column = |frame: usize| {
        (0..GRID)
            .find(|&c| set.contains(&cell_index(frame, 8, c, CellFeature::Brick)))
            .or_else(|| {
                (0..GRID).find(|&c| {
                    (0..GRID).any(|r| set.contains(&cell_index(frame, r, c, CellFeature::Brick)))
                })
            })
    };
    let (newest, oldest) = (brick_column(0), brick_column(3));
    assert!(newest.is_some() && oldest.is_some());
    assert!(newest < oldest, "{newest:?} vs {oldest:?}");
    // Four actions so far: slots 0-3 hold right + speed, slots 4-5 nothing.
    for k in 0..6 {
        let set_here = set.contains(&((ACTIONS_OFFSET + 4 * k + 1) as u32));
        assert_eq!(set_here, k < 4, "action slot {k}");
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

#[test]
fn an_enemy_reads_by_its_offset_from_the_player_wherever_the_player_stands_in_its_cell() {
    let stage = flat();
    let mut state = stage.start();
    for _ in 0..20 {
        state.step(&stage, Buttons::default());
    }
    let mut columns = Vec::new();
    // The player at the left and the right of its cell, a walker 50 units ahead of it.
    for shift in [-5.0, 0.0, 5.0] {
        let mut s = state;
        s.player.x = 2.0 * TILE + 8.0 - s.player.width / 2.0 + shift;
        let centre = s.player.x + s.player.width / 2.0;
        s.entities[0] = walker(centre + 50.0 - 7.0);
        let grid = features::grid(&stage, &s);
        let column = (0..GRID)
            .find(|&c| grid[11 * GRID + c] & (1 << CellFeature::Walker as u8) != 0)
            .expect("the walker is in the player's row");
        columns.push(column);
    }
    // 50 units is 3.1 cells: three cells ahead of the player's, every time.
    assert_eq!(columns, [14, 14, 14]);
}

#[test]
fn the_mario_task_and_its_planner_pass_check_env() {
    // Generated stages at the paper's difficulty, one of each split, the planner playing.
    let task = PlatformerEnv::generated(1);
    let size = imitation::CheckSize {
        episodes: 1,
        max_steps: 10_000,
    };
    imitation::check_env(&task, &platformer::planner::Planner::default(), size)
        .unwrap_or_else(|e| panic!("{e}"));
}
