//! The observation's layout, the same for every game: 27,152 features, where a cell's, an
//! action's and the player state's bits land, sorted indices, and the history of frames.

use platformer::features::{
    self, bin, write_history, write_state, CellFeature, Grid, History, ACTIONS_OFFSET, DIM, GRID,
    STATE_NAMES, STATE_OFFSET,
};
use platformer::Buttons;

fn cell_index(frame: usize, row: usize, column: usize, f: CellFeature) -> u32 {
    (((frame * GRID + row) * GRID + column) * features::CELL_FEATURES + f as usize) as u32
}

/// A grid with `f` in the cell at (`row`, `column`) and nothing else.
fn grid_with(row: usize, column: usize, f: CellFeature) -> Grid {
    let mut grid = [0u16; GRID * GRID];
    grid[row * GRID + column] |= 1 << f as u8;
    grid
}

fn state_index(name: &str) -> u32 {
    let k = STATE_NAMES.iter().position(|n| *n == name).unwrap();
    (STATE_OFFSET + k) as u32
}

#[test]
fn the_layout_has_the_papers_27152_features() {
    assert_eq!(DIM, 27_152);
    assert_eq!(ACTIONS_OFFSET, 22 * 22 * 14 * 4);
    assert_eq!(STATE_OFFSET, ACTIONS_OFFSET + 24);
    assert_eq!(STATE_NAMES.len(), 24);
}

#[test]
fn cells_actions_and_state_land_where_documented() {
    let mut ground = grid_with(12, 11, CellFeature::Terrain);
    ground[11 * GRID + 14] |= 1 << CellFeature::Walker as u8;
    let mut history = History::starting_with(ground);
    history.push_grid(ground, Buttons::from_bits(0b1010).bits());
    let mut out = Vec::new();
    write_history(&history, &mut out);
    write_state(
        [
            (0, true),
            (1, false),
            (2, false),
            (3, true),
            (4, true),
            (5, false),
            (6 + bin(0.0, 2.5), true),
            (14 + bin(0.0, 4.5), true),
            (22, false),
            (23, false),
        ],
        &mut out,
    );
    assert!(out.windows(2).all(|w| w[0] < w[1]), "sorted, no repeats");
    assert!(out.iter().all(|&i| (i as usize) < DIM));
    for frame in 0..features::FRAMES {
        assert!(out.contains(&cell_index(frame, 12, 11, CellFeature::Terrain)));
        assert!(out.contains(&cell_index(frame, 11, 14, CellFeature::Walker)));
    }
    // The newest action is right + speed; the older slots are empty.
    assert!(out.contains(&((ACTIONS_OFFSET + 1) as u32)));
    assert!(out.contains(&((ACTIONS_OFFSET + 3) as u32)));
    assert!(!out.contains(&((ACTIONS_OFFSET + 4 + 1) as u32)));
    // Small, on the ground, can jump, standing still (vx bin 4, vy bin 4).
    for name in ["small", "on_ground", "can_jump", "vx4", "vy4"] {
        assert!(out.contains(&state_index(name)), "{name}");
    }
    assert!(!out.contains(&state_index("big")));
    assert_eq!(out.len(), 2 * features::FRAMES + 2 + 5);
}

#[test]
fn frames_age_through_the_history() {
    // A brick that moves a column left each decision, as the player runs right.
    let mut history = History::starting_with(grid_with(8, 15, CellFeature::Brick));
    for k in 1..=4 {
        history.push_grid(grid_with(8, 15 - k, CellFeature::Brick), 0b1010);
    }
    let mut set = Vec::new();
    write_history(&history, &mut set);
    let brick_column = |frame: usize| {
        (0..GRID).find(|&c| set.contains(&cell_index(frame, 8, c, CellFeature::Brick)))
    };
    assert_eq!(
        (0..features::FRAMES).map(brick_column).collect::<Vec<_>>(),
        [Some(11), Some(12), Some(13), Some(14)],
        "frame 0 the newest"
    );
    // Four actions so far: slots 0-3 hold right + speed, slots 4-5 nothing.
    for k in 0..6 {
        let set_here = set.contains(&((ACTIONS_OFFSET + 4 * k + 1) as u32));
        assert_eq!(set_here, k < 4, "action slot {k}");
    }
    // Only the button bits are kept.
    history.push_grid(grid_with(0, 0, CellFeature::Coin), 0xff);
    assert_eq!(history.actions[0], 0xf);
}

#[test]
fn speeds_fall_in_eight_bins_clamped_at_the_ends() {
    assert_eq!(bin(-100.0, 2.5), 0);
    assert_eq!(bin(-2.5, 2.5), 0);
    assert_eq!(bin(-0.01, 2.5), 3);
    assert_eq!(bin(0.0, 2.5), 4);
    assert_eq!(bin(2.4, 2.5), 7);
    assert_eq!(bin(100.0, 2.5), 7);
}
