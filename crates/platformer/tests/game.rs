//! The game's mechanics: stomps, pits, power-ups, shells, fireballs, blocks, plants, cannons,
//! the time limit, the stage end; determinism and snapshot replay; the planner finishing stages.

use platformer::game::{EntityKind, Outcome, Power, Stage};
use platformer::planner::Planner;
use platformer::{generate, Buttons, GameState, Item, Tile, TILE};

mod common;
use common::{count, entity, run, settled, stage, walker, IDLE, RIGHT};

#[test]
fn landing_on_a_walker_kills_it_and_bounces() {
    let stage = stage(|_| {});
    let mut state = settled(&stage);
    let p = state.player;
    // A walker under the player, the player a little above it and falling.
    state.entities[0] = walker(p.x - 1.0, 0.0);
    state.player.y -= 30.0;
    state.player.vy = 2.0;
    state.player.on_ground = false;
    run(&stage, &mut state, IDLE, 10);
    assert_eq!(count(&state, EntityKind::Walker), 0);
    assert_eq!(state.kills, 1);
    assert_eq!(state.outcome, Outcome::Playing);
}

#[test]
fn walking_into_a_walker_kills_a_small_player_and_shrinks_a_big_one() {
    let stage = stage(|_| {});
    let mut state = settled(&stage);
    let p = state.player;
    state.entities[0] = walker(p.x + 30.0, -0.5);
    let mut big = state;
    run(&stage, &mut state, RIGHT, 40);
    assert_eq!(state.outcome, Outcome::Death);

    big.power = Power::Big;
    big.player.y -= 14.0;
    big.player.height = 28.0;
    run(&stage, &mut big, RIGHT, 40);
    assert_eq!(big.outcome, Outcome::Playing);
    assert_eq!(big.power, Power::Small);
    assert_eq!(big.player.height, 14.0);
    assert!(big.invulnerable > 0, "a hit player blinks for a while");
}

#[test]
fn a_fire_player_hit_steps_down_to_big() {
    let stage = stage(|_| {});
    let mut state = settled(&stage);
    state.power = Power::Fire;
    state.player.y -= 14.0;
    state.player.height = 28.0;
    let p = state.player;
    state.entities[0] = entity(EntityKind::Bullet, p.x + 20.0, p.y + 10.0, 16.0, 12.0, -1.5);
    run(&stage, &mut state, IDLE, 20);
    assert_eq!(state.power, Power::Big);
    assert_eq!(state.outcome, Outcome::Playing);
}

#[test]
fn a_stage_started_in_fire_takes_three_walkers_to_end() {
    let stage = stage(|_| {});
    let small = stage.start();
    let fire = stage.start_as(Power::Fire);
    assert_eq!(fire.power, Power::Fire);
    assert_eq!(fire.player.height, 28.0);
    // As tall as a grown player, standing where the small one stands.
    let feet = |s: &GameState| s.player.y + s.player.height;
    assert_eq!(feet(&fire), feet(&small));
    assert_eq!(stage.start_as(Power::Small), small);
    let mut state = fire;
    for _ in 0..20 {
        state.step(&stage, IDLE);
    }
    assert!(state.player.on_ground);
    let mut powers = Vec::new();
    for _ in 0..3 {
        // Wait out the blinking, then walk into a walker.
        while state.invulnerable > 0 {
            state.step(&stage, IDLE);
        }
        let p = state.player;
        state.entities[0] = walker(p.x + 30.0, -0.5);
        run(&stage, &mut state, RIGHT, 40);
        powers.push((state.power, state.outcome));
        // The walker that hit goes far behind, out of the way.
        state.entities[0] = walker(state.player.x - 300.0, 0.0);
    }
    assert_eq!(
        powers,
        [
            (Power::Big, Outcome::Playing),
            (Power::Small, Outcome::Playing),
            (Power::Small, Outcome::Death)
        ]
    );
}

#[test]
fn a_pit_kills() {
    let stage = stage(|level| {
        for c in 10..14 {
            for r in 12..15 {
                level.set(c, r, Tile::Empty);
            }
        }
    });
    let mut state = settled(&stage);
    let mut steps = 0;
    while !state.is_over() && steps < 600 {
        state.step(&stage, RIGHT);
        steps += 1;
    }
    assert_eq!(state.outcome, Outcome::Death);
    assert!(state.player.in_pit);
    assert!(state.distance(&stage) < 14.0 * TILE);
}

#[test]
fn a_mushroom_block_hit_from_below_gives_a_mushroom_that_makes_the_player_big() {
    // The block two rows above a small player's head.
    let stage = stage(|level| level.set(2, 9, Tile::Question(Item::Mushroom)));
    let mut state = settled(&stage);
    let jump = Buttons { jump: true, ..IDLE };
    run(&stage, &mut state, jump, 20);
    assert_eq!(stage.tile(&state, 2, 9), Tile::Used);
    assert_eq!(count(&state, EntityKind::Mushroom), 1);
    // The mushroom slides right and falls; follow it.
    let mut steps = 0;
    while state.power == Power::Small && steps < 600 {
        state.step(&stage, RIGHT);
        steps += 1;
    }
    assert_eq!(state.power, Power::Big);
    assert_eq!(state.player.height, 28.0);
    assert_eq!(count(&state, EntityKind::Mushroom), 0);
}

#[test]
fn a_flower_makes_a_big_player_fire_and_fireballs_kill() {
    let stage = stage(|_| {});
    let mut state = settled(&stage);
    state.power = Power::Big;
    state.player.y -= 14.0;
    state.player.height = 28.0;
    let p = state.player;
    state.entities[0] = entity(EntityKind::Flower, p.x + 2.0, p.y + 14.0, 14.0, 14.0, 0.0);
    state.step(&stage, IDLE);
    assert_eq!(state.power, Power::Fire);
    state.entities[1] = walker(p.x + 80.0, 0.0);
    state.player.vx = 0.5;
    let fire = Buttons {
        speed: true,
        ..IDLE
    };
    state.step(&stage, fire);
    assert_eq!(count(&state, EntityKind::Fireball), 1);
    run(&stage, &mut state, IDLE, 60);
    assert_eq!(count(&state, EntityKind::Walker), 0);
    assert_eq!(state.kills, 1);
}

#[test]
fn a_question_block_for_a_flower_gives_a_small_player_a_mushroom() {
    let stage = stage(|level| level.set(2, 9, Tile::Question(Item::Flower)));
    let mut state = settled(&stage);
    run(&stage, &mut state, Buttons { jump: true, ..IDLE }, 20);
    assert_eq!(count(&state, EntityKind::Mushroom), 1);
    assert_eq!(count(&state, EntityKind::Flower), 0);
}

#[test]
fn a_big_player_breaks_bricks_and_a_small_one_does_not() {
    let stage = stage(|level| level.set(2, 8, Tile::Brick));
    let jump = Buttons { jump: true, ..IDLE };
    let mut small = settled(&stage);
    let mut big = small;
    big.power = Power::Big;
    big.player.y -= 14.0;
    big.player.height = 28.0;
    run(&stage, &mut small, jump, 30);
    run(&stage, &mut big, jump, 30);
    assert_eq!(stage.tile(&small, 2, 8), Tile::Brick);
    assert_eq!(stage.tile(&big, 2, 8), Tile::Empty);
    assert_eq!(
        stage.level.tile(2, 8),
        Tile::Brick,
        "the level itself is read-only"
    );
}

#[test]
fn a_stomped_shelled_walker_leaves_a_shell_that_is_kicked_and_kills() {
    let stage = stage(|_| {});
    let mut state = settled(&stage);
    let p = state.player;
    let floor = 12.0 * TILE;
    state.entities[0] = entity(
        EntityKind::Shelled,
        p.x - 1.0,
        floor - 22.0,
        14.0,
        22.0,
        0.0,
    );
    state.player.y -= 40.0;
    state.player.vy = 2.0;
    state.player.on_ground = false;
    run(&stage, &mut state, IDLE, 40);
    assert_eq!(count(&state, EntityKind::Shelled), 0);
    assert_eq!(count(&state, EntityKind::Shell), 1);
    assert_eq!(state.outcome, Outcome::Playing);

    // A walker further right; walk into the still shell from its left to kick it.
    let shell = *state
        .entities
        .iter()
        .find(|e| e.kind == EntityKind::Shell)
        .unwrap();
    state.entities[1] = entity(
        EntityKind::Walker,
        shell.x + 120.0,
        floor - 14.0,
        14.0,
        14.0,
        0.0,
    );
    state.player.x = shell.x - 20.0;
    run(&stage, &mut state, RIGHT, 15);
    let kicked = state
        .entities
        .iter()
        .find(|e| e.kind == EntityKind::Shell)
        .unwrap();
    assert!(kicked.vx > 0.0, "the shell slides away from the kick");
    run(&stage, &mut state, IDLE, 60);
    assert_eq!(
        count(&state, EntityKind::Walker),
        0,
        "the shell killed the walker"
    );
    assert_eq!(state.kills, 1);
    assert_eq!(state.outcome, Outcome::Playing);
}

#[test]
fn a_winged_walker_stomped_loses_its_wings() {
    let stage = stage(|_| {});
    let mut state = settled(&stage);
    let p = state.player;
    state.entities[0] = entity(EntityKind::Winged, p.x - 1.0, p.y - 40.0, 14.0, 22.0, 0.0);
    state.player.vy = -3.0;
    state.entities[0].vy = 0.0;
    // Let it fall on the player's jump apex: easier, put the player above it.
    state.player.y = p.y - 70.0;
    state.entities[0].y = 12.0 * TILE - 22.0;
    state.player.vy = 1.0;
    state.player.on_ground = false;
    run(&stage, &mut state, IDLE, 25);
    assert_eq!(count(&state, EntityKind::Winged), 0);
    assert_eq!(count(&state, EntityKind::Shelled), 1);
}

#[test]
fn plants_rise_from_pipes_hurt_and_cannot_be_stomped() {
    let stage = stage(|level| {
        for c in [10, 11] {
            for r in 10..12 {
                level.set(
                    c,
                    r,
                    if r == 10 {
                        Tile::PipeTopLeft
                    } else {
                        Tile::PipeLeft
                    },
                );
            }
        }
        level.set(11, 10, Tile::PipeTopRight);
        level.set(11, 11, Tile::PipeRight);
        level.enemies.push(platformer::Spawn {
            kind: platformer::EnemyKind::Plant,
            column: 10,
            row: 9,
        });
    });
    let mut state = settled(&stage);
    run(&stage, &mut state, IDLE, 200);
    let plant = *state
        .entities
        .iter()
        .find(|e| e.kind == EntityKind::Plant)
        .expect("the plant wakes when the player is near");
    let mut highest = plant.height;
    for _ in 0..200 {
        state.step(&stage, IDLE);
        let h = state
            .entities
            .iter()
            .find(|e| e.kind == EntityKind::Plant)
            .unwrap()
            .height;
        highest = highest.max(h);
    }
    assert_eq!(highest, 24.0, "it comes fully out");
    // Standing on the pipe, the plant rising under the player: it hurts (and does not die).
    state.player.x = 10.0 * TILE + 2.0;
    state.player.y = 10.0 * TILE - 14.0;
    let mut hurt = false;
    for _ in 0..400 {
        state.step(&stage, IDLE);
        if state.is_over() {
            hurt = true;
            break;
        }
    }
    // Right above the pipe the plant stays in (as in Super Mario Bros.), so nothing happens...
    assert!(
        !hurt,
        "a plant does not come out under a player next to its pipe"
    );
    // ...but jumping into a plant that is out hurts.
    let mut state = settled(&stage);
    run(&stage, &mut state, IDLE, 1);
    let plant_slot = state
        .entities
        .iter()
        .position(|e| e.kind == EntityKind::Plant)
        .unwrap();
    state.entities[plant_slot].timer = 100;
    state.entities[plant_slot].height = 24.0;
    state.player.x = 10.0 * TILE + 2.0;
    state.player.y = 10.0 * TILE - 30.0;
    state.player.vy = 2.0;
    state.player.on_ground = false;
    run(&stage, &mut state, IDLE, 10);
    assert_eq!(state.outcome, Outcome::Death, "a plant cannot be stomped");
}

#[test]
fn cannons_fire_bullets_at_a_player_in_range() {
    let stage = stage(|level| {
        level.set(14, 11, Tile::Cannon);
        level.set(14, 10, Tile::Cannon);
    });
    let mut state = settled(&stage);
    let mut fired = false;
    for _ in 0..200 {
        state.step(&stage, IDLE);
        if let Some(b) = state.entities.iter().find(|e| e.kind == EntityKind::Bullet) {
            assert!(b.vx < 0.0, "towards the player");
            fired = true;
        }
    }
    assert!(fired);
}

#[test]
fn time_runs_out() {
    let stage = stage(|level| level.time_limit = 2);
    let mut state = stage.start();
    run(&stage, &mut state, IDLE, 119);
    assert_eq!(state.outcome, Outcome::Playing);
    state.step(&stage, IDLE);
    assert_eq!(state.outcome, Outcome::Timeout);
    let frozen = state;
    state.step(&stage, RIGHT);
    assert_eq!(state, frozen, "a finished game does not move");
}

#[test]
fn reaching_the_pole_wins_and_scores_the_whole_stage() {
    let stage = stage(|_| {});
    let mut state = stage.start();
    let run_right = Buttons {
        speed: true,
        ..RIGHT
    };
    while !state.is_over() {
        state.step(&stage, run_right);
    }
    assert_eq!(state.outcome, Outcome::Win);
    assert_eq!(state.distance(&stage), 38.0 * TILE);
    assert!(state.frame < 400);
}

/// A fixed, busy button pattern.
fn pattern(k: u32) -> Buttons {
    Buttons::from_bits([10, 14, 2, 6, 0, 11, 15, 2][(k / 7 % 8) as usize])
}

#[test]
fn the_same_buttons_give_bit_identical_games_and_snapshots_replay() {
    let stage = Stage::new(generate(7, 10)).unwrap();
    let play = |from: GameState, steps: std::ops::Range<u32>| {
        let mut s = from;
        for k in steps {
            s.step(&stage, pattern(k));
        }
        s
    };
    let a = play(stage.start(), 0..1500);
    let b = play(stage.start(), 0..1500);
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    let snapshot = play(stage.start(), 0..700);
    let resumed = play(snapshot, 700..1500);
    assert_eq!(format!("{a:?}"), format!("{resumed:?}"));
    assert!(a.frame > 0);
}

#[test]
fn enemies_wake_near_the_player_and_the_state_stays_bounded() {
    let stage = Stage::new(generate(3, 10)).unwrap();
    assert!(stage.level.enemies.len() > platformer::game::MAX_ENTITIES);
    let mut state = stage.start();
    let mut most = 0;
    for k in 0..3000 {
        state.step(&stage, pattern(k));
        let live = state
            .entities
            .iter()
            .filter(|e| e.kind != EntityKind::None)
            .count();
        most = most.max(live);
        for e in state.entities.iter().filter(|e| e.kind != EntityKind::None) {
            assert!((e.x - state.player.x).abs() < 40.0 * TILE);
        }
    }
    assert!(most > 0);
    assert!(std::mem::size_of::<GameState>() < 2048);
}

#[test]
fn the_planner_finishes_generated_stages_across_difficulties() {
    let planner = Planner::default();
    for difficulty in [0, 5, 10] {
        let stage = Stage::new(generate(11, difficulty)).unwrap();
        let mut state = stage.start();
        while !state.is_over() {
            let decision = planner.decide(&stage, &state);
            // One search, or two where an early jump is checked (and the jump itself).
            assert!(decision.nodes <= 2 * planner.budget + 1);
            state.decide(&stage, decision.buttons);
        }
        assert_eq!(state.outcome, Outcome::Win, "difficulty {difficulty}");
    }
}

#[test]
fn the_planner_rescues_bad_states() {
    // Stuck against a wall, with a gap ahead: it must back off, jump and go on.
    let stage = stage(|level| {
        for r in 9..12 {
            level.set(8, r, Tile::Hard);
        }
        for c in 14..17 {
            for r in 12..15 {
                level.set(c, r, Tile::Empty);
            }
        }
    });
    let mut state = settled(&stage);
    state.player.x = 8.0 * TILE - state.player.width - 0.01;
    let planner = Planner::default();
    while !state.is_over() {
        let decision = planner.decide(&stage, &state);
        state.decide(&stage, decision.buttons);
    }
    assert_eq!(state.outcome, Outcome::Win);
}

#[test]
fn the_planner_saves_a_jump_over_a_gap_and_plays_on_small_after_a_hit() {
    // Mid-air over a 4-tile gap, rising and moving right: holding right saves it; letting go
    // or turning back does not.
    let stage = stage(|level| {
        for c in 10..14 {
            for r in 12..15 {
                level.set(c, r, Tile::Empty);
            }
        }
        level.enemies.push(platformer::Spawn {
            kind: platformer::EnemyKind::Walker,
            column: 20,
            row: 11,
        });
    });
    let mut state = settled(&stage);
    state.player.x = 11.0 * TILE;
    state.player.y = 9.0 * TILE;
    state.player.vx = 2.5;
    state.player.vy = -2.0;
    state.player.on_ground = false;
    // ...and just hit: small and blinking.
    state.invulnerable = 60;
    let mut let_go = state;
    for _ in 0..6 {
        let_go.decide(&stage, Buttons::default());
    }
    assert_eq!(
        let_go.outcome,
        Outcome::Death,
        "the test's state needs saving"
    );
    let planner = Planner::default();
    while !state.is_over() {
        let decision = planner.decide(&stage, &state);
        state.decide(&stage, decision.buttons);
    }
    assert_eq!(state.outcome, Outcome::Win, "{:?}", state.player);
}

#[test]
fn every_generated_stage_indexes_and_plays_without_panicking() {
    for difficulty in 0..=platformer::generator::TOP_DIFFICULTY {
        for seed in 0..300 {
            let stage = Stage::new(generate(seed, difficulty))
                .unwrap_or_else(|e| panic!("seed {seed} difficulty {difficulty}: {e}"));
            assert_eq!(stage.length(), 4_256.0);
            let mut state = stage.start();
            for k in 0..240 {
                state.step(&stage, pattern(k + seed as u32));
            }
            assert!(state.farthest >= stage.start().farthest);
        }
    }
}

#[test]
fn a_hit_question_block_stays_solid_and_only_broken_bricks_vanish() {
    let stage = stage(|level| level.set(2, 9, Tile::Question(Item::Mushroom)));
    let mut state = settled(&stage);
    let jump = Buttons { jump: true, ..IDLE };
    let mut steps = 0;
    while stage.tile(&state, 2, 9) != Tile::Used && steps < 20 {
        state.step(&stage, jump);
        steps += 1;
    }
    assert_eq!(stage.tile(&state, 2, 9), Tile::Used);
    // The mushroom comes out on top of the used block and stays there while it is over it.
    run(&stage, &mut state, IDLE, 3);
    let mushroom = state
        .entities
        .iter()
        .find(|e| e.kind == EntityKind::Mushroom)
        .expect("a mushroom");
    assert!(mushroom.on_ground, "{mushroom:?}");
    assert_eq!(mushroom.y + mushroom.height, 9.0 * TILE, "{mushroom:?}");
    // Jumping into the used block again, the player's head stops under it.
    let mut again = settled(&stage);
    again.changed = state.changed;
    let mut top = f32::INFINITY;
    for _ in 0..40 {
        again.step(&stage, jump);
        top = top.min(again.player.y);
    }
    assert!(
        top >= 10.0 * TILE - 0.01,
        "the head went into the block: {top}"
    );
}

#[test]
fn how_a_game_ended_is_recorded() {
    let flat = stage(|level| level.time_limit = 5);
    let mut idle = flat.start();
    run(&flat, &mut idle, IDLE, 5 * 60);
    assert_eq!(
        (idle.outcome, idle.ending()),
        (Outcome::Timeout, Some("stuck"))
    );
    let mut walking = stage(|level| level.time_limit = 2).start();
    let short = stage(|level| level.time_limit = 2);
    run(&short, &mut walking, RIGHT, 2 * 60);
    assert_eq!(walking.ending(), Some("timeout"), "still getting farther");

    let mut state = settled(&flat);
    let p = state.player;
    state.entities[0] = walker(p.x + 30.0, -0.5);
    run(&flat, &mut state, RIGHT, 40);
    assert_eq!(state.ending(), Some("walker"));
    let mut shot = settled(&flat);
    let p = shot.player;
    shot.entities[0] = entity(EntityKind::Bullet, p.x + 20.0, p.y, 16.0, 12.0, -1.5);
    run(&flat, &mut shot, IDLE, 20);
    assert_eq!(shot.ending(), Some("bullet"));

    let pit = stage(|level| {
        for c in 10..14 {
            for r in 12..15 {
                level.set(c, r, Tile::Empty);
            }
        }
    });
    let mut falling = settled(&pit);
    run(&pit, &mut falling, RIGHT, 600);
    assert_eq!(falling.ending(), Some("pit"));
    assert_eq!(settled(&pit).ending(), None, "still playing");

    let mut winner = settled(&flat);
    let run_right = Buttons {
        speed: true,
        ..RIGHT
    };
    while !winner.is_over() {
        winner.step(&flat, run_right);
    }
    assert_eq!(winner.ending(), Some("win"));
    for ending in [idle, walking, state, shot, falling, winner].map(|s| s.ending().unwrap()) {
        assert!(platformer::game::ENDINGS.contains(&ending));
    }
}

#[test]
fn the_planner_tells_apart_states_that_differ_only_in_vertical_speed() {
    let stage = stage(|_| {});
    let mut a = settled(&stage);
    a.player.vx = -0.5;
    a.player.vy = 1.0;
    let mut b = a;
    b.player.vy = 3.0;
    assert_ne!(
        platformer::planner::fingerprint(&a, 1),
        platformer::planner::fingerprint(&b, 1),
        "a negative vx must not fill vy's bits"
    );
    let mut c = a;
    c.player.vx = 0.5;
    assert_ne!(
        platformer::planner::fingerprint(&a, 1),
        platformer::planner::fingerprint(&c, 1)
    );
    assert_eq!(
        platformer::planner::fingerprint(&a, 1),
        platformer::planner::fingerprint(&a, 1)
    );
}

#[test]
fn the_planner_jumps_a_decision_early_when_that_is_as_good() {
    // A walker coming on flat ground: the search alone jumps at the last decision that clears
    // it; with early jumps the planner takes off a decision (about 36 units) sooner, and both
    // get past it alive.
    let stage = stage(|level| {
        level.enemies.push(platformer::Spawn {
            kind: platformer::EnemyKind::Walker,
            column: 16,
            row: 11,
        })
    });
    let take_off = |planner: Planner| {
        let mut state = stage.start();
        let mut first_jump = None;
        while !state.is_over() {
            let buttons = planner.decide(&stage, &state).buttons;
            if buttons.jump && first_jump.is_none() && state.player.on_ground {
                let walker = state
                    .entities
                    .iter()
                    .find(|e| e.kind == EntityKind::Walker)
                    .expect("the walker is awake");
                first_jump = Some(walker.x - state.player.x);
            }
            state.decide(&stage, buttons);
        }
        assert_eq!(state.outcome, Outcome::Win);
        first_jump.expect("a jump over the walker")
    };
    let last_moment = take_off(Planner {
        early_jumps: false,
        ..Planner::default()
    });
    let early = take_off(Planner::default());
    assert!(
        early > last_moment + 30.0,
        "early {early}, last moment {last_moment}"
    );
}
