//! The mechanics the Mario AI Framework's levels need: jump-through platforms, hidden blocks,
//! bricks with items, 1-up blocks, spikies, red koopas that turn at ledges, winged goombas and
//! winged spikies; and the framework's five sample levels read and played by the planner.

use platformer::game::{Entity, EntityKind, Outcome, Power, Stage};
use platformer::level_file::{parse_level, LevelFormat};
use platformer::planner::Planner;
use platformer::{Buttons, GameState, Item, Tile, TILE};

mod common;
use common::{count, run, settled, stage, IDLE, RIGHT};

const JUMP: Buttons = Buttons { jump: true, ..IDLE };

fn enemy(kind: EntityKind, x: f32, height: f32, vx: f32) -> Entity {
    Entity {
        kind,
        x,
        y: 12.0 * TILE - height,
        width: 14.0,
        height,
        vx,
        vy: 0.0,
        timer: 0,
        on_ground: true,
    }
}

/// Drops the player from above onto the entity in slot 0 (placed under it).
fn stomp(stage: &Stage, kind: EntityKind, height: f32) -> GameState {
    let mut state = settled(stage);
    let p = state.player;
    state.entities[0] = enemy(kind, p.x - 1.0, height, 0.0);
    state.player.y = 12.0 * TILE - height - 40.0;
    state.player.vy = 1.0;
    state.player.on_ground = false;
    // Until the stomp's bounce (or the player's death), not the landing after it.
    for _ in 0..25 {
        state.step(stage, IDLE);
        if state.player.vy < 0.0 || state.is_over() {
            break;
        }
    }
    state
}

#[test]
fn a_platform_holds_from_above_and_lets_through_from_below_and_the_sides() {
    // A platform row 3 above the ground (row 9), over columns 1-5.
    let stage = stage(|level| (1..6).for_each(|c| level.set(c, 9, Tile::Platform)));
    let mut state = settled(&stage);
    // Jumping up passes through it, and the player comes down onto it.
    run(&stage, &mut state, JUMP, 40);
    run(&stage, &mut state, IDLE, 60);
    assert!(state.player.on_ground);
    assert_eq!(
        state.player.y + state.player.height,
        9.0 * TILE,
        "standing on its top"
    );
    // Walking off its end falls back to the ground.
    run(&stage, &mut state, RIGHT, 80);
    assert_eq!(state.player.y + state.player.height, 12.0 * TILE);
    // On the ground below, walking left under it is not stopped.
    let before = state.player.x;
    run(&stage, &mut state, Buttons { left: true, ..IDLE }, 120);
    assert!(
        state.player.x < 2.0 * TILE,
        "from {before} to {}",
        state.player.x
    );
}

#[test]
fn a_hidden_block_appears_when_hit_from_below_and_gives_its_item() {
    let stage = stage(|level| {
        level.set(2, 9, Tile::Hidden(Item::Coin));
        level.set(6, 9, Tile::Hidden(Item::OneUp));
    });
    let state = settled(&stage);
    // Unseen and passable from the side before it is hit.
    assert_eq!(stage.tile(&state, 2, 9), Tile::Hidden(Item::Coin));
    let mut hit = state;
    run(&stage, &mut hit, JUMP, 30);
    assert_eq!(stage.tile(&hit, 2, 9), Tile::Used);
    assert_eq!(hit.coins, 1);
    assert!(hit.player.y > 9.0 * TILE, "the head stopped under it");
    // Now solid: standing on it is possible (a second jump lands on it from the side is not
    // needed; its top holds a body dropped onto it).
    let mut on_top = hit;
    on_top.player.x = 2.0 * TILE + 2.0;
    on_top.player.y = 9.0 * TILE - 14.0 - 10.0;
    on_top.player.vy = 1.0;
    run(&stage, &mut on_top, IDLE, 20);
    assert_eq!(on_top.player.y + on_top.player.height, 9.0 * TILE);
    // The 1-up block gives a 1-up mushroom, which counts when taken.
    let mut one_up = state;
    one_up.player.x = 6.0 * TILE + 2.0;
    run(&stage, &mut one_up, JUMP, 30);
    assert_eq!(count(&one_up, EntityKind::OneUp), 1);
    for _ in 0..600 {
        if one_up.ones_up > 0 {
            break;
        }
        one_up.step(&stage, RIGHT);
    }
    assert_eq!(one_up.ones_up, 1);
    assert_eq!(one_up.outcome, Outcome::Playing);
}

#[test]
fn a_brick_with_a_coin_gives_it_and_is_used_even_for_a_small_player() {
    let stage = stage(|level| level.set(2, 9, Tile::BrickWith(Item::Coin)));
    let mut state = settled(&stage);
    run(&stage, &mut state, JUMP, 30);
    assert_eq!(state.power, Power::Small);
    assert_eq!(stage.tile(&state, 2, 9), Tile::Used);
    assert_eq!(state.coins, 1);
}

#[test]
fn a_spiky_cannot_be_stomped_and_fire_kills_it() {
    let stage = stage(|_| {});
    let state = stomp(&stage, EntityKind::Spiky, 14.0);
    assert_eq!(state.outcome, Outcome::Death);
    assert_eq!(state.ending(), Some("spiky"));
    let state = stomp(&stage, EntityKind::WingedSpiky, 14.0);
    assert_eq!(state.ending(), Some("spiky"));

    let mut fire = settled(&stage);
    fire.power = Power::Fire;
    fire.player.y -= 14.0;
    fire.player.height = 28.0;
    let p = fire.player;
    fire.entities[1] = enemy(EntityKind::Spiky, p.x + 80.0, 14.0, 0.0);
    fire.player.vx = 0.5;
    fire.step(
        &stage,
        Buttons {
            speed: true,
            ..IDLE
        },
    );
    run(&stage, &mut fire, IDLE, 60);
    assert_eq!(count(&fire, EntityKind::Spiky), 0);
    assert_eq!(fire.kills, 1);
}

#[test]
fn stomped_winged_enemies_lose_their_wings_and_a_red_koopa_leaves_a_shell() {
    let stage = stage(|_| {});
    let state = stomp(&stage, EntityKind::WingedWalker, 14.0);
    assert_eq!(count(&state, EntityKind::WingedWalker), 0);
    assert_eq!(count(&state, EntityKind::Walker), 1);
    let state = stomp(&stage, EntityKind::WingedRed, 22.0);
    assert_eq!(count(&state, EntityKind::RedShelled), 1);
    let state = stomp(&stage, EntityKind::RedShelled, 22.0);
    assert_eq!(count(&state, EntityKind::Shell), 1);
    assert_eq!(state.outcome, Outcome::Playing);
}

#[test]
fn a_red_koopa_turns_at_a_ledge_and_a_green_one_walks_off() {
    // A raised block of ground, rows 10-11 over columns 8-12, with a koopa on it.
    let stage = stage(|level| {
        for c in 8..13 {
            for r in 10..12 {
                level.set(c, r, Tile::Hard);
            }
        }
    });
    let mut state = settled(&stage);
    let on_block = |kind| Entity {
        y: 10.0 * TILE - 22.0,
        ..enemy(kind, 10.0 * TILE, 22.0, 0.5)
    };
    state.entities[0] = on_block(EntityKind::RedShelled);
    state.entities[1] = Entity {
        x: 9.0 * TILE,
        ..on_block(EntityKind::Shelled)
    };
    run(&stage, &mut state, IDLE, 240);
    let red = state.entities[0];
    let green = state.entities[1];
    assert_eq!(red.kind, EntityKind::RedShelled);
    assert_eq!(
        red.y + red.height,
        10.0 * TILE,
        "the red koopa is still on the block"
    );
    assert!(red.x >= 8.0 * TILE - 1.0 && red.x + red.width <= 13.0 * TILE + 1.0);
    assert_eq!(
        green.y + green.height,
        12.0 * TILE,
        "the green one walked off"
    );
}

#[test]
fn a_winged_goomba_hops() {
    let stage = stage(|_| {});
    let mut state = settled(&stage);
    let p = state.player;
    state.entities[0] = enemy(EntityKind::WingedWalker, p.x + 100.0, 14.0, 0.0);
    let mut highest = f32::MAX;
    for _ in 0..60 {
        state.step(&stage, IDLE);
        highest = highest.min(state.entities[0].y);
    }
    assert!(highest < 12.0 * TILE - 14.0 - 8.0, "it left the ground");
}

/// The framework's sample levels, which the project reads from the shared data folder.
fn samples() -> Vec<std::path::PathBuf> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/marioai");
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
fn the_frameworks_sample_levels_load_and_the_planner_finishes_one() {
    let mut stages = Vec::new();
    for path in samples() {
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(LevelFormat::detect(&text), LevelFormat::MarioAi);
        let level =
            parse_level(&text, &path.display().to_string(), None).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(level.height(), 16);
        assert!(level.goal_column().is_some());
        stages.push(Stage::new(level).unwrap());
    }
    // The planner on notch-lvl-1: it gets to the flag. (Not every sample can be won here:
    // ge-lvl-1 has a pipe 4 tiles above a platform, higher than our jump, 3.5 tiles.)
    let stage = &stages[1];
    let planner = Planner::default();
    let mut state = stage.start();
    for _ in 0..2_000 {
        if state.is_over() {
            break;
        }
        let buttons = planner.decide(stage, &state).buttons;
        state.decide(stage, buttons);
    }
    assert_eq!(state.outcome, Outcome::Win, "{:?}", state.ending());
}
