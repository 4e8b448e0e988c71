//! The framework's game played a decision at a time, as the lab's players act: the buttons held
//! for [`TICKS_PER_DECISION`] ticks, with how far the player got and when, for the planner.

use super::{Keys, Map, Status, World, TICK_MS};
use crate::action::Buttons;
use crate::planner::Plannable;

/// Ticks a decision lasts: 7 ticks of the framework's 30 ms timer are 210 ms, the whole number
/// of ticks nearest the paper's 5 decisions a second (200 ms is 6.7 ticks); they are also about
/// the 2009 competition's 5 frames at its 24 a second (208 ms).
pub const TICKS_PER_DECISION: u32 = 7;
/// Ticks of a second of the framework's timer, rounded down (1000 / 30).
pub const TICKS_PER_SECOND: u32 = (1000 / TICK_MS) as u32;
/// The player's top running speed, pixels a tick: speed held, `xa = (xa + 1.2) * 0.89` settles
/// at `1.2 * 0.89 / 0.11`.
pub const RUN_SPEED: f32 = 1.2 * 0.89 / 0.11;

/// The lab's four buttons as the framework's five (down stays up).
pub fn keys(buttons: Buttons) -> Keys {
    Keys {
        left: buttons.left,
        right: buttons.right,
        down: false,
        speed: buttons.speed,
        jump: buttons.jump,
    }
}

/// A game of the framework's Mario with the ticks it has run and its progress.
#[derive(Clone, Copy, Debug)]
pub struct Play {
    /// The game.
    pub world: World,
    /// Ticks run (pauses included: the player's buttons are read in them too).
    pub ticks: u32,
    /// The farthest x reached.
    pub farthest: f32,
    /// The tick it was reached.
    pub progress_tick: u32,
}

impl Play {
    /// A game started as the framework's `MarioGame` starts one (see [`World::new`]).
    pub fn start(map: &Map, power: u8, seconds: i32) -> Play {
        let world = World::new(map, power, seconds);
        Play {
            farthest: world.mario.x,
            world,
            ticks: 0,
            progress_tick: 0,
        }
    }

    /// Holds `buttons` for a decision (or until the game ends).
    pub fn decide(&mut self, map: &Map, buttons: Buttons) {
        let keys = keys(buttons);
        for _ in 0..TICKS_PER_DECISION {
            if self.world.status != Status::Running {
                break;
            }
            self.world.tick(map, keys);
            self.ticks += 1;
            if self.world.mario.x > self.farthest {
                self.farthest = self.world.mario.x;
                self.progress_tick = self.ticks;
            }
        }
    }

    /// Whether the game is over.
    pub fn is_over(&self) -> bool {
        self.world.status != Status::Running
    }

    /// How far the player got from the start, in pixels (the 2009 competition's distance is
    /// the final x).
    pub fn distance(&self, map: &Map) -> f32 {
        self.world.mario.x - (map.start_tile.0 * 16 + 8) as f32
    }
}

impl Plannable for Play {
    type Stage = Map;
    const STEPS_PER_SECOND: u32 = TICKS_PER_SECOND;
    const STEPS_PER_DECISION: u32 = TICKS_PER_DECISION;
    const RUN_SPEED: f32 = RUN_SPEED;
    fn decide(&mut self, map: &Map, buttons: Buttons) {
        Play::decide(self, map, buttons);
    }
    fn goal_x(map: &Map) -> f32 {
        (map.exit_tile.0 * 16) as f32
    }
    fn body(&self) -> (f32, f32, f32, f32, bool) {
        let m = &self.world.mario;
        (m.x, m.y, m.xa, m.ya, m.on_ground)
    }
    fn power_rank(&self) -> u8 {
        self.world.mode()
    }
    fn steps(&self) -> u32 {
        self.ticks
    }
    fn steps_since_progress(&self) -> u32 {
        self.ticks - self.progress_tick
    }
    fn won(&self) -> bool {
        self.world.status == Status::Win
    }
    fn failed(&self) -> bool {
        matches!(self.world.status, Status::Lose | Status::TimeOut)
    }
}
