//! The player's movement: gravity and landing, jump height by hold time, the reach that makes the
//! generator's gaps and steps passable, pits, determinism.

use platformer::generator::{MAX_GAP, MAX_RISE};
use platformer::physics::{Body, Buttons};
use platformer::{Level, Tile, TILE};

/// A flat stage of `width` columns, ground from row 12 down, with `gaps` (start column, width)
/// and `steps` (start column, height) cut into it.
fn stage(width: usize, gaps: &[(usize, usize)], steps: &[(usize, usize)]) -> Level {
    let mut level = Level::new("test", width, 15, 60);
    for c in 0..width {
        for r in 12..15 {
            level.set(c, r, Tile::Ground);
        }
    }
    for &(start, w) in gaps {
        for c in start..start + w {
            for r in 12..15 {
                level.set(c, r, Tile::Empty);
            }
        }
    }
    for &(start, h) in steps {
        for c in start..width {
            for r in 12 - h..12 {
                level.set(c, r, Tile::Ground);
            }
        }
    }
    level
}

const RIGHT_RUN: Buttons = Buttons {
    left: false,
    right: true,
    jump: false,
    speed: true,
};

fn settle(level: &Level, body: &mut Body) {
    for _ in 0..30 {
        body.step(level, Buttons::default());
    }
}

#[test]
fn a_body_falls_lands_and_stays() {
    let level = stage(20, &[], &[]);
    let mut body = Body::small_at(3, 8);
    settle(&level, &mut body);
    assert!(body.on_ground);
    assert_eq!(
        body.y + body.height,
        12.0 * TILE,
        "feet on the ground's top"
    );
    let rest = body;
    for _ in 0..100 {
        body.step(&level, Buttons::default());
    }
    assert_eq!(body, rest, "no drift while standing");
}

/// Highest rise of the feet (units) over a jump with jump held for `hold` steps.
fn jump_height(hold: usize) -> f32 {
    let level = stage(20, &[], &[]);
    let mut body = Body::small_at(3, 11);
    settle(&level, &mut body);
    let ground = body.y;
    let mut best = 0.0f32;
    for k in 0..120 {
        body.step(
            &level,
            Buttons {
                jump: k < hold,
                ..Buttons::default()
            },
        );
        best = best.max(ground - body.y);
    }
    assert!(body.on_ground, "lands again");
    best
}

#[test]
fn jump_height_depends_on_how_long_jump_is_held() {
    let (tap, half, full) = (jump_height(1), jump_height(8), jump_height(40));
    assert!(tap < half && half < full, "{tap} < {half} < {full}");
    assert!(
        full >= (MAX_RISE as f32 + 0.3) * TILE,
        "a full jump clears the generator's highest step: {full}"
    );
    assert!(tap < 2.0 * TILE, "a tap is a hop: {tap}");
}

/// Runs right from column 2, holding jump from `jump_from_x` on, until it has landed past
/// column 24 or fallen.
fn run_and_jump(level: &Level, speed: bool, jump_from_x: f32) -> Body {
    let mut body = Body::small_at(2, 11);
    settle(level, &mut body);
    for _ in 0..600 {
        let jump = body.x >= jump_from_x && body.x < jump_from_x + 200.0;
        body.step(
            level,
            Buttons {
                right: true,
                speed,
                jump,
                left: false,
            },
        );
        if body.in_pit || (body.on_ground && body.x > 24.0 * TILE) {
            break;
        }
    }
    body
}

#[test]
fn a_running_jump_clears_the_widest_gap_and_a_walking_one_does_not() {
    let gap_start = 16;
    let level = stage(40, &[(gap_start, MAX_GAP)], &[]);
    let take_off = gap_start as f32 * TILE - 14.0;
    let ran = run_and_jump(&level, true, take_off);
    assert!(!ran.in_pit && ran.x > 24.0 * TILE, "running: {ran:?}");
    let walked = run_and_jump(&level, false, take_off);
    assert!(
        walked.in_pit,
        "walking, a {MAX_GAP}-tile gap is too wide: {walked:?}"
    );
}

#[test]
fn a_running_jump_climbs_the_highest_step() {
    let level = stage(40, &[], &[(16, MAX_RISE)]);
    let body = run_and_jump(&level, true, 16.0 * TILE - 40.0);
    assert!(body.x > 24.0 * TILE && body.on_ground, "{body:?}");
    assert_eq!(
        body.y + body.height,
        (12 - MAX_RISE) as f32 * TILE,
        "standing on top of the step"
    );
    // Without jumping the step is a wall.
    let mut blocked = Body::small_at(2, 11);
    for _ in 0..300 {
        blocked.step(&level, RIGHT_RUN);
    }
    assert!(
        blocked.x + blocked.width <= 16.0 * TILE && blocked.vx == 0.0,
        "{blocked:?}"
    );
}

#[test]
fn falling_out_of_the_bottom_is_a_pit() {
    let level = stage(20, &[(5, 6)], &[]);
    let mut body = Body::small_at(2, 11);
    for _ in 0..400 {
        body.step(
            &level,
            Buttons {
                right: true,
                ..Buttons::default()
            },
        );
    }
    assert!(body.in_pit);
    let frozen = body;
    body.step(&level, RIGHT_RUN);
    assert_eq!(body, frozen, "nothing moves after falling in");
}

#[test]
fn the_same_buttons_give_bit_identical_states_and_snapshots_replay() {
    let level = platformer::generate(5, 5);
    let script = |k: u32| Buttons::from_bits(((k / 7 * 5 + k / 13) % 16) | 2);
    let run = |from: Body, range: std::ops::Range<u32>| {
        let mut b = from;
        for k in range {
            b.step(&level, script(k));
        }
        b
    };
    let start = Body::small_at(level.start.0, level.start.1);
    let whole = run(start, 0..600);
    assert_eq!(whole, run(start, 0..600));
    // A snapshot is a copy: branching from it replays exactly.
    let half = run(start, 0..300);
    assert_eq!(run(half, 300..600), whole);
    assert_eq!(
        Buttons::from_bits(0b1011),
        Buttons {
            left: true,
            right: true,
            jump: false,
            speed: true
        }
    );
    assert_eq!(Buttons::from_bits(13).bits(), 13);
}

/// The figures docs/marioai-levels.md compares with the Mario AI Framework's movement (4.2 tiles up, about 9.7
/// along at a run): ours rises 55.5 units (3.5 tiles) and, at full running speed, carries
/// about 95 units (5.9 tiles) before landing at the height it left.
#[test]
fn a_full_jump_rises_three_and_a_half_tiles_and_a_running_one_carries_six() {
    assert!(
        (jump_height(40) - 55.53).abs() < 0.05,
        "{}",
        jump_height(40)
    );
    let level = stage(60, &[], &[]);
    let mut body = Body::small_at(2, 11);
    settle(&level, &mut body);
    for _ in 0..60 {
        body.step(&level, RIGHT_RUN);
    }
    let (take_off, ground) = (body.x, body.y);
    let mut airborne = false;
    for _ in 0..120 {
        body.step(
            &level,
            Buttons {
                jump: true,
                ..RIGHT_RUN
            },
        );
        airborne |= body.y < ground;
        if airborne && body.on_ground {
            break;
        }
    }
    let reach = body.x - take_off;
    assert!((90.0..=100.0).contains(&reach), "{reach}");
}
