//! The expert: an A* search over button combinations, run with the game's own step function on
//! copies of the state, replanning at every decision.
//!
//! A node is a game state at a decision (about 5 Hz: every [`Plannable::STEPS_PER_DECISION`] game steps); its children
//! hold one of [`ACTIONS`] for the next decision. A node's cost is the game time it took plus a
//! penalty for each power state lost and a small one for each decision that holds jump; the heuristic is the time left to reach the search horizon
//! ahead at full running speed, weighted to make the search greedy. Deaths are dropped, and
//! states that round to one already seen are not expanded again. The search ends when a node
//! reaches the horizon (or wins), or when the budget of simulated children is spent; it answers
//! the first buttons on the path to the best node. The budget is a node count, never a clock,
//! so a run is reproducible on any machine. When the path found jumps at the next decision,
//! a second search checks whether jumping now is as good, and if so the planner jumps now
//! ([`Planner::early_jumps`]).

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashSet};

use crate::action::Buttons;

/// A game the planner searches: a state that goes one decision at a time over a read-only
/// stage, and that the search clones to branch (the framework's
/// [`Play`](crate::framework::Play), a `Copy` value, implements it beside its game).
pub trait Plannable: Clone {
    /// What the state is played on.
    type Stage: ?Sized;
    /// Game steps a second.
    const STEPS_PER_SECOND: u32;
    /// Game steps a decision.
    const STEPS_PER_DECISION: u32;
    /// The player's top running speed, units a step.
    const RUN_SPEED: f32;
    /// Holds `buttons` for one decision.
    fn decide(&mut self, stage: &Self::Stage, buttons: Buttons);
    /// Where the stage is won.
    fn goal_x(stage: &Self::Stage) -> f32;
    /// The player: x, y, horizontal and vertical speed, standing.
    fn body(&self) -> (f32, f32, f32, f32, bool);
    /// 0 small, 1 big, 2 fire.
    fn power_rank(&self) -> u8;
    /// Game steps played.
    fn steps(&self) -> u32;
    /// Game steps since the player last got farther.
    fn steps_since_progress(&self) -> u32;
    /// Won.
    fn won(&self) -> bool;
    /// Died or ran out of time.
    fn failed(&self) -> bool;
    /// Won or failed.
    fn is_over(&self) -> bool {
        self.won() || self.failed()
    }
}

const fn buttons(left: bool, right: bool, jump: bool, speed: bool) -> Buttons {
    Buttons {
        left,
        right,
        jump,
        speed,
    }
}

/// The button combinations the planner tries, in order of preference on ties.
pub const ACTIONS: [Buttons; 10] = [
    buttons(false, true, false, true),
    buttons(false, true, true, true),
    buttons(false, true, false, false),
    buttons(false, true, true, false),
    buttons(false, false, true, false),
    buttons(false, false, false, false),
    buttons(true, false, false, false),
    buttons(true, false, true, false),
    buttons(true, false, false, true),
    buttons(true, false, true, true),
];

/// The planner's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Planner {
    /// Children simulated (each [`Plannable::STEPS_PER_DECISION`] game steps) per search, at most; a decision runs
    /// one search, or two when it checks an early jump.
    pub budget: usize,
    /// Decisions looked ahead before a path counts as safe.
    pub horizon: u32,
    /// Weight of the heuristic (1 is plain A*; more is greedier and faster).
    pub greed: f32,
    /// Cost, in game steps, of losing a power state.
    pub hit_penalty: f32,
    /// Cost, in game steps, of a decision that holds jump: among equally fast paths the
    /// planner takes the one with the fewest jumps, so it jumps when something is in the way
    /// and a learner sees one reason for each jump.
    pub jump_cost: f32,
    /// Jump a decision early: when the best path jumps at the next decision, and jumping now
    /// is as good (a second search from the jump finds a path as cheap, give or take two
    /// jumps' cost, that ends as far, to 2 units), jump now. The search alone jumps at the last decision that works, so a
    /// learner a decision late dies; a teacher that jumps early leaves it that decision.
    pub early_jumps: bool,
    /// Units of height worth a unit of distance when a search runs out of budget before any
    /// path reaches the horizon, and the deepest path found is taken: 0 ranks them by
    /// distance less cost alone. Above 0, a path that climbs (up a wall from a spring pad)
    /// beats one that stands still at the wall, which would otherwise win the tie, decision
    /// after decision.
    pub climb: f32,
}

/// The children a decision may search: the one range of `--planner-budget`, `--budget` and
/// Python's `planner_budget`.
pub const BUDGET_RANGE: std::ops::RangeInclusive<u64> = 10..=10_000_000;

/// The planner's children a decision on the framework's game (its default, [`Planner::default`]).
pub const FRAMEWORK_BUDGET: usize = 6000;

impl Default for Planner {
    fn default() -> Planner {
        Planner {
            budget: FRAMEWORK_BUDGET,
            horizon: 8,
            greed: 1.5,
            hit_penalty: 600.0,
            jump_cost: 2.0,
            early_jumps: true,
            climb: 0.0,
        }
    }
}

/// What one decision cost.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Decision {
    /// The buttons to hold.
    pub buttons: Buttons,
    /// Children simulated.
    pub nodes: usize,
    /// Whether a path reached the horizon alive.
    pub found: bool,
}

/// What one search found: the first two decisions of its path and the path's cost.
struct Found {
    first: u8,
    second: Option<u8>,
    cost: f32,
    /// Where the path ends.
    x: f32,
    nodes: usize,
    found: bool,
}

struct Node<G> {
    state: G,
    depth: u32,
    cost: f32,
    first: u8,
    /// The second decision on the path to this node (`u8::MAX` at depth 1 and the root).
    second: u8,
}

#[derive(PartialEq)]
struct Open {
    f: f32,
    id: usize,
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        // Smallest f first; among equals the earlier node (deterministic).
        other
            .f
            .total_cmp(&self.f)
            .then_with(|| other.id.cmp(&self.id))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// A coarse fingerprint of where a state is, to skip expanding near-duplicates: each quantity
/// rounded and kept in a field of its own, so no two fields share a bit (a negative number is
/// cut to its field's width, not sign-extended into the next).
pub fn fingerprint<G: Plannable>(state: &G, depth: u32) -> u64 {
    let (x, y, vx, vy, on_ground) = state.body();
    let field =
        |v: f32, scale: f32, bits: u32| (v * scale).round() as i64 as u64 & ((1 << bits) - 1);
    field(x, 0.5, 16)
        | field(y, 0.5, 12) << 16
        | field(vx, 4.0, 8) << 28
        | field(vy, 2.0, 8) << 36
        | u64::from(depth & 0xff) << 44
        | u64::from(state.power_rank()) << 52
        | u64::from(on_ground) << 54
}

/// Power states lost from `before` to `after`.
fn power_lost<G: Plannable>(before: &G, after: &G) -> f32 {
    f32::from(before.power_rank().saturating_sub(after.power_rank()))
}

/// The same buttons with jump held.
fn with_jump(k: u8) -> Option<u8> {
    let wanted = Buttons {
        jump: true,
        ..ACTIONS[usize::from(k)]
    };
    ACTIONS.iter().position(|&b| b == wanted).map(|i| i as u8)
}

impl Planner {
    /// Which buttons to hold for the next decision from `state`.
    pub fn decide<G: Plannable>(&self, stage: &G::Stage, state: &G) -> Decision {
        let best = self.search(stage, state, self.horizon);
        let mut decision = Decision {
            buttons: ACTIONS[usize::from(best.first)],
            nodes: best.nodes,
            found: best.found,
        };
        let jumps_next = best.second.is_some_and(|k| ACTIONS[usize::from(k)].jump);
        // Not while stuck (a second without getting farther): jumping early at a wall can be
        // a loop of short jumps, where the last moment's jump gets over.
        let stuck = state.steps_since_progress() > G::STEPS_PER_SECOND;
        if !(self.early_jumps && best.found && jumps_next && !decision.buttons.jump) || stuck {
            return decision;
        }
        let Some(early) = with_jump(best.first) else {
            return decision;
        };
        let mut jumped = state.clone();
        jumped.decide(stage, ACTIONS[usize::from(early)]);
        if jumped.is_over() {
            return decision;
        }
        let after = self.search(stage, &jumped, self.horizon - 1);
        decision.nodes += after.nodes + 1;
        let lost = power_lost(state, &jumped);
        let steps = (jumped.steps() - state.steps()) as f32;
        let cost = steps + lost * self.hit_penalty + self.jump_cost + after.cost;
        // As safe and as far: no power lost, and the path ends where the other does.
        if after.found && cost <= best.cost + 2.0 * self.jump_cost && after.x >= best.x - 2.0 {
            decision.buttons = ACTIONS[usize::from(early)];
        }
        decision
    }

    /// A* from `state` to `horizon` decisions ahead (see the module's doc).
    fn search<G: Plannable>(&self, stage: &G::Stage, state: &G, horizon: u32) -> Found {
        let speed_per_step = G::RUN_SPEED;
        let x_of = |s: &G| s.body().0;
        let target = (x_of(state) + speed_per_step * (horizon * G::STEPS_PER_DECISION) as f32)
            .min(G::goal_x(stage));
        let heuristic = |s: &G| ((target - x_of(s)).max(0.0)) / speed_per_step;
        let mut nodes: Vec<Node<G>> = vec![Node {
            state: state.clone(),
            depth: 0,
            cost: 0.0,
            first: 0,
            second: u8::MAX,
        }];
        let mut open = BinaryHeap::new();
        open.push(Open {
            f: self.greed * heuristic(state),
            id: 0,
        });
        let mut seen = HashSet::new();
        let mut simulated = 0usize;
        // The best fallback: deepest, then farthest (and highest, by `climb`) less its cost.
        let mut best: Option<usize> = None;
        let start_y = state.body().1;
        let score =
            |n: &Node<G>| x_of(&n.state) - n.cost + self.climb * (start_y - n.state.body().1);
        let better = |a: &Node<G>, b: &Node<G>| (a.depth, score(a)) > (b.depth, score(b));
        let found = |node: &Node<G>, nodes: usize, found: bool| Found {
            first: node.first,
            second: (node.second != u8::MAX).then_some(node.second),
            cost: node.cost,
            x: x_of(&node.state),
            nodes,
            found,
        };
        while let Some(Open { id, .. }) = open.pop() {
            let depth = nodes[id].depth;
            if id != 0 && (depth >= horizon || nodes[id].state.won()) {
                return found(&nodes[id], simulated, true);
            }
            if simulated + ACTIONS.len() > self.budget {
                break;
            }
            if !seen.insert(fingerprint(&nodes[id].state, depth)) {
                continue;
            }
            let (parent, cost, first, second) = (
                nodes[id].state.clone(),
                nodes[id].cost,
                nodes[id].first,
                nodes[id].second,
            );
            for (k, &buttons) in ACTIONS.iter().enumerate() {
                let mut child = parent.clone();
                child.decide(stage, buttons);
                simulated += 1;
                if child.failed() {
                    continue;
                }
                let lost = power_lost(&parent, &child);
                let steps = (child.steps() - parent.steps()) as f32;
                let jumped = if buttons.jump { self.jump_cost } else { 0.0 };
                let child_cost = cost + steps + lost * self.hit_penalty + jumped;
                let f = child_cost + self.greed * heuristic(&child);
                let node = Node {
                    state: child,
                    depth: depth + 1,
                    cost: child_cost,
                    first: if id == 0 { k as u8 } else { first },
                    second: if depth == 1 { k as u8 } else { second },
                };
                if best.is_none_or(|b| better(&node, &nodes[b])) {
                    best = Some(nodes.len());
                }
                open.push(Open { f, id: nodes.len() });
                nodes.push(node);
            }
        }
        match best {
            Some(b) => found(&nodes[b], simulated, false),
            None => Found {
                first: 0,
                second: None,
                cost: f32::INFINITY,
                x: f32::NEG_INFINITY,
                nodes: simulated,
                found: false,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A toy game that is `Clone` and not `Copy` (its trail of buttons is a `Vec`), as a
    /// physics world is: a corridor with a pit to jump, run at 2 units a step.
    #[derive(Clone, Debug)]
    struct Toy {
        x: f32,
        y: f32,
        vx: f32,
        vy: f32,
        steps: u32,
        farthest: f32,
        progress: u32,
        fell: bool,
        trail: Vec<u8>,
    }

    /// Where the pit is, and the goal.
    struct Corridor {
        pit: (f32, f32),
        goal: f32,
    }

    impl Toy {
        fn on_ground(&self) -> bool {
            self.y >= 0.0
        }
    }

    impl Plannable for Toy {
        type Stage = Corridor;
        const STEPS_PER_SECOND: u32 = 10;
        const STEPS_PER_DECISION: u32 = 2;
        const RUN_SPEED: f32 = 2.0;
        fn decide(&mut self, stage: &Corridor, buttons: Buttons) {
            self.trail.push(buttons.bits() as u8);
            for _ in 0..Self::STEPS_PER_DECISION {
                let top = if buttons.speed { 2.0 } else { 1.0 };
                self.vx = f32::from(u8::from(buttons.right)) * top
                    - f32::from(u8::from(buttons.left)) * top;
                if buttons.jump && self.on_ground() {
                    self.vy = -3.0;
                }
                self.x += self.vx;
                self.y = (self.y + self.vy).min(0.0);
                self.vy = if self.on_ground() { 0.0 } else { self.vy + 1.0 };
                self.steps += 1;
                if self.on_ground() && (stage.pit.0..stage.pit.1).contains(&self.x) {
                    self.fell = true;
                }
                if self.x > self.farthest {
                    (self.farthest, self.progress) = (self.x, self.steps);
                }
            }
        }
        fn goal_x(stage: &Corridor) -> f32 {
            stage.goal
        }
        fn body(&self) -> (f32, f32, f32, f32, bool) {
            (self.x, self.y, self.vx, self.vy, self.on_ground())
        }
        fn power_rank(&self) -> u8 {
            0
        }
        fn steps(&self) -> u32 {
            self.steps
        }
        fn steps_since_progress(&self) -> u32 {
            self.steps - self.progress
        }
        fn won(&self) -> bool {
            self.x >= 60.0 && !self.fell
        }
        fn failed(&self) -> bool {
            self.fell || self.steps > 200
        }
    }

    #[test]
    fn the_planner_plays_a_game_it_can_only_clone_over_the_pit_to_the_goal() {
        let corridor = Corridor {
            pit: (20.0, 26.0),
            goal: 60.0,
        };
        let mut game = Toy {
            x: 0.0,
            y: 0.0,
            vx: 0.0,
            vy: 0.0,
            steps: 0,
            farthest: 0.0,
            progress: 0,
            fell: false,
            trail: Vec::new(),
        };
        let planner = Planner {
            budget: 400,
            horizon: 4,
            ..Planner::default()
        };
        while !game.is_over() {
            let decision = planner.decide(&corridor, &game);
            assert!(decision.nodes <= 2 * planner.budget + 1);
            game.decide(&corridor, decision.buttons);
        }
        assert!(game.won(), "{game:?}");
        assert!(game.trail.iter().any(|&b| b & 4 != 0), "it jumped the pit");
    }

    #[test]
    fn the_fingerprint_keeps_each_quantity_in_its_own_bits() {
        let a = Toy {
            x: 10.0,
            y: -4.0,
            vx: -0.5,
            vy: 1.0,
            steps: 0,
            farthest: 0.0,
            progress: 0,
            fell: false,
            trail: Vec::new(),
        };
        let b = Toy {
            vy: 3.0,
            ..a.clone()
        };
        assert_ne!(
            fingerprint(&a, 1),
            fingerprint(&b, 1),
            "a negative vx must not fill vy's bits"
        );
        let c = Toy {
            vx: 0.5,
            ..a.clone()
        };
        assert_ne!(fingerprint(&a, 1), fingerprint(&c, 1));
        assert_ne!(fingerprint(&a, 1), fingerprint(&a, 2));
        assert_eq!(fingerprint(&a, 1), fingerprint(&a.clone(), 1));
    }
}
