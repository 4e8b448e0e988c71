//! The game's world: every moving thing a rapier2d body in one pipeline, stepped at a fixed
//! [`DT`] on one thread, with `enhanced-determinism`. Units are tiles and seconds, y up: cell
//! (column, row) of a stage of height `h` is the square from `(column, h - row - 1)` to
//! `(column + 1, h - row)`.
//!
//! What happens comes from Rapier: the player stands on whatever its contacts hold up (ground,
//! crates, planks, springs, enemies' backs); stomps and hurts are contact events between the
//! player and an enemy, told apart by where the player's feet are; coins, the goal and the pit
//! are sensors whose intersection events collect, win and kill; a head against a question
//! block's underside is a contact event too. A [`World`] is `Clone` (a fresh pipeline, the
//! sets copied), and a clone steps bit for bit as the original does, so the planner branches it.

use std::sync::Mutex;

use rapier2d::prelude::*;

use super::stage::{Object, Rising, Stage};
use crate::tile::{EnemyKind, Item, Tile};
use crate::Buttons;

/// Physics steps a game second.
pub const STEPS_PER_SECOND: u32 = 30;
/// Seconds a step.
pub const DT: f32 = 1.0 / STEPS_PER_SECOND as f32;
/// Steps a decision: 5 decisions a second, as the paper's.
pub const STEPS_PER_DECISION: u32 = 6;

/// Movement constants, in tiles and seconds.
pub mod tuning {
    /// Gravity, tiles a second squared (times [`super::Physics::gravity`]).
    pub const GRAVITY: f32 = 60.0;
    /// Top walking speed.
    pub const WALK_SPEED: f32 = 5.0;
    /// Top running speed (speed held).
    pub const RUN_SPEED: f32 = 8.0;
    /// Speed gained a second towards the held direction, on the ground.
    pub const GROUND_ACCELERATION: f32 = 45.0;
    /// The same in the air.
    pub const AIR_ACCELERATION: f32 = 28.0;
    /// Speed lost a second on the ground with no direction held.
    pub const BRAKING: f32 = 40.0;
    /// Upward speed at take-off.
    pub const JUMP_SPEED: f32 = 15.0;
    /// Take-off from a spring pad.
    pub const SPRING_JUMP_SPEED: f32 = 22.0;
    /// Bounce off a stomped enemy.
    pub const STOMP_SPEED: f32 = 10.0;
    /// Gravity's share while jump is held on the way up, for at most [`JUMP_HOLD_STEPS`].
    pub const HELD_GRAVITY: f32 = 0.3;
    /// Steps that holding jump keeps the lighter gravity for.
    pub const JUMP_HOLD_STEPS: u16 = 9;
    /// Walkers' speed.
    pub const WALKER_SPEED: f32 = 2.0;
    /// A kicked shell's speed.
    pub const SHELL_SPEED: f32 = 12.0;
    /// How far ahead of the player (tiles) enemies and objects wake.
    pub const WAKE_DISTANCE: f32 = 14.0;
    /// Steps of safety after a hit.
    pub const INVULNERABLE_STEPS: u16 = 45;
    /// Steps a bridge plank holds after the player first stands on it.
    pub const PLANK_HOLD_STEPS: u16 = 10;
    /// A boulder hurts when it meets the player this fast (tiles a second, relative).
    pub const BOULDER_HURT_SPEED: f32 = 2.5;
    /// Fastest speed anything may reach before the world counts as exploded.
    pub const SPEED_LIMIT: f32 = 400.0;
}

use tuning::*;

/// The physics a world runs under: scales of the defaults, 1 each; what `sweep` varies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Physics {
    /// Gravity's scale (0.25 to 4).
    pub gravity: f32,
    /// Friction's scale on objects and terrain (0 to 4).
    pub friction: f32,
    /// Objects' mass scale: crates, planks, boulders (0.1 to 10).
    pub mass: f32,
}

impl Default for Physics {
    fn default() -> Physics {
        Physics {
            gravity: 1.0,
            friction: 1.0,
            mass: 1.0,
        }
    }
}

impl Physics {
    /// The ranges each scale must keep to, as (name, value, least, most).
    pub fn ranges(&self) -> [(&'static str, f32, f32, f32); 3] {
        [
            ("gravity", self.gravity, 0.25, 4.0),
            ("friction", self.friction, 0.0, 4.0),
            ("mass", self.mass, 0.1, 10.0),
        ]
    }

    /// Refuses a scale out of its range, by name.
    pub fn check(&self) -> Result<(), String> {
        for (name, value, least, most) in self.ranges() {
            if !(least..=most).contains(&value) {
                return Err(format!(
                    "physics {name} scale {value} is out of range: expected {least} to {most}"
                ));
            }
        }
        Ok(())
    }
}

/// What a collider is, kept in its `user_data`: the kind in the top byte, an index below.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tag {
    /// Merged solid tiles, ramps and posts.
    Terrain,
    /// The player.
    Player,
    /// Enemy `i` (walker, shelled or shell).
    Enemy(usize),
    /// Coin `i`.
    Coin(usize),
    /// Question block `i`.
    Question(usize),
    /// The goal's sensor.
    Goal,
    /// The sensor below the stage.
    Pit,
    /// Crate `i`.
    Crate(usize),
    /// Plank `i` (seesaw or bridge).
    Plank(usize),
    /// Spring pad `i`.
    Spring(usize),
    /// Boulder `i`.
    Boulder(usize),
}

impl Tag {
    fn encode(self) -> u128 {
        let (kind, index) = match self {
            Tag::Terrain => (0, 0),
            Tag::Player => (1, 0),
            Tag::Enemy(i) => (2, i),
            Tag::Coin(i) => (3, i),
            Tag::Question(i) => (4, i),
            Tag::Goal => (5, 0),
            Tag::Pit => (6, 0),
            Tag::Crate(i) => (7, i),
            Tag::Plank(i) => (8, i),
            Tag::Spring(i) => (9, i),
            Tag::Boulder(i) => (10, i),
        };
        (kind << 64) | index as u128
    }

    fn decode(data: u128) -> Tag {
        let index = (data & u128::from(u64::MAX)) as usize;
        match data >> 64 {
            1 => Tag::Player,
            2 => Tag::Enemy(index),
            3 => Tag::Coin(index),
            4 => Tag::Question(index),
            5 => Tag::Goal,
            6 => Tag::Pit,
            7 => Tag::Crate(index),
            8 => Tag::Plank(index),
            9 => Tag::Spring(index),
            10 => Tag::Boulder(index),
            _ => Tag::Terrain,
        }
    }
}

/// How an episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Still playing.
    Running,
    /// Reached the goal.
    Win,
    /// The time limit ran out.
    Timeout,
    /// Fell below the stage.
    Pit,
    /// Killed by a walker.
    Walker,
    /// Killed by a shelled walker.
    Shelled,
    /// Killed by a kicked shell.
    Shell,
    /// Killed by a boulder.
    Boulder,
    /// A body's state went non-finite or past [`SPEED_LIMIT`]: the world is no longer
    /// physics, so the episode ends here (never a panic).
    Unstable,
}

/// The player's power state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Power {
    /// One hit kills.
    Small,
    /// A hit makes small.
    Big,
}

/// What an enemy is now.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EnemyState {
    /// A walker, going left (-1) or right (1).
    Walker(f32),
    /// A shelled walker, going left or right.
    Shelled(f32),
    /// A shell at rest.
    Shell,
    /// A kicked shell, sliding left or right.
    Sliding(f32),
    /// Stomped, knocked out or fallen: out of the game.
    Gone,
}

/// An enemy and its body.
#[derive(Clone, Copy, Debug)]
pub struct Enemy {
    /// What it is now.
    pub state: EnemyState,
    /// Its body.
    pub body: RigidBodyHandle,
    /// Its collider.
    pub collider: ColliderHandle,
    /// Steps until a just-kicked shell can hurt the player.
    pub kick_grace: u16,
}

/// A plank's kind and state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlankKind {
    /// A seesaw's plank, free to tip about its post.
    Seesaw,
    /// A bridge plank: held until stood on, then falls after [`PLANK_HOLD_STEPS`].
    Bridge {
        /// Steps left before it falls, once stood on.
        falling_in: Option<u16>,
    },
}

/// A plank and its body.
#[derive(Clone, Copy, Debug)]
pub struct Plank {
    /// What it is.
    pub kind: PlankKind,
    /// Its body.
    pub body: RigidBodyHandle,
    /// Half its length, tiles.
    pub half_length: f32,
}

/// A body of a kind the world keeps a list of: crates, springs' pads, boulders.
#[derive(Clone, Copy, Debug)]
pub struct Thing {
    /// Its body.
    pub body: RigidBodyHandle,
    /// Whether it has been woken by the player's approach.
    pub awake: bool,
}

/// The collision events of one step, in the order Rapier reported them.
struct Events(Mutex<Vec<(ColliderHandle, ColliderHandle)>>);

impl EventHandler for Events {
    fn handle_collision_event(
        &self,
        _: &RigidBodySet,
        _: &ColliderSet,
        event: CollisionEvent,
        _: Option<&ContactPair>,
    ) {
        if let CollisionEvent::Started(a, b, _) = event {
            self.0
                .lock()
                .expect("the event list is never poisoned")
                .push((a, b));
        }
    }

    fn handle_contact_force_event(
        &self,
        _: Real,
        _: &RigidBodySet,
        _: &ColliderSet,
        _: &ContactPair,
        _: Real,
    ) {
    }

    fn handle_soft_body_tear_event(&self, _: &SoftBodySet, _: &SoftBodyTearEvent) {}
}

/// The whole game: Rapier's sets and the game's own state.
pub struct World {
    pipeline: PhysicsPipeline,
    params: IntegrationParameters,
    gravity: Vector,
    islands: IslandManager,
    broad_phase: DefaultBroadPhase,
    narrow_phase: NarrowPhase,
    /// Every body.
    pub bodies: RigidBodySet,
    /// Every collider.
    pub colliders: ColliderSet,
    joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    /// The physics it runs under.
    pub physics: Physics,
    /// The player's body and collider.
    pub player: (RigidBodyHandle, ColliderHandle),
    /// The player's power.
    pub power: Power,
    /// Steps of safety left after a hit.
    pub invulnerable: u16,
    /// Steps of the current jump's lighter gravity left.
    pub jump_hold: u16,
    /// Jump was held the step before (a jump needs a fresh press).
    pub jump_was_held: bool,
    /// Standing on something, as of the last step.
    pub on_ground: bool,
    /// Standing on a spring pad, as of the last step.
    pub on_spring: bool,
    /// The enemies, in the stage's order.
    pub enemies: Vec<Enemy>,
    /// The planks of seesaws and bridges.
    pub planks: Vec<Plank>,
    /// The crates.
    pub crates: Vec<Thing>,
    /// The springs' pads.
    pub springs: Vec<Thing>,
    /// The boulders.
    pub boulders: Vec<Thing>,
    /// Coins' colliders, and whether each is taken.
    pub coins: Vec<(ColliderHandle, bool)>,
    /// Question blocks: cell, collider, what it gives, and whether it was hit.
    pub questions: Vec<((usize, usize), ColliderHandle, Item, bool)>,
    /// Coins collected.
    pub coins_taken: u32,
    /// Steps played.
    pub steps: u32,
    /// Step limit from the stage's time limit.
    pub step_limit: u32,
    /// The farthest x reached, and the step it was reached at.
    pub best_x: f32,
    /// The step the player last got farther.
    pub progress_step: u32,
    /// How the episode ended.
    pub outcome: Outcome,
    /// The stage's height in tiles (to turn rows into y).
    pub height: f32,
    /// Where the goal is, x in tiles.
    pub goal_x: f32,
    /// Where the player started, x.
    pub start_x: f32,
}

impl Clone for World {
    fn clone(&self) -> World {
        World {
            // The pipeline only holds workspaces: a fresh one steps a clone bit for bit as
            // the original's own does (tested).
            pipeline: PhysicsPipeline::new(),
            params: self.params,
            gravity: self.gravity,
            islands: self.islands.clone(),
            broad_phase: self.broad_phase.clone(),
            narrow_phase: self.narrow_phase.clone(),
            bodies: self.bodies.clone(),
            colliders: self.colliders.clone(),
            joints: self.joints.clone(),
            multibody_joints: self.multibody_joints.clone(),
            soft_bodies: self.soft_bodies.clone(),
            ccd: CCDSolver::new(),
            physics: self.physics,
            player: self.player,
            power: self.power,
            invulnerable: self.invulnerable,
            jump_hold: self.jump_hold,
            jump_was_held: self.jump_was_held,
            on_ground: self.on_ground,
            on_spring: self.on_spring,
            enemies: self.enemies.clone(),
            planks: self.planks.clone(),
            crates: self.crates.clone(),
            springs: self.springs.clone(),
            boulders: self.boulders.clone(),
            coins: self.coins.clone(),
            questions: self.questions.clone(),
            coins_taken: self.coins_taken,
            steps: self.steps,
            step_limit: self.step_limit,
            best_x: self.best_x,
            progress_step: self.progress_step,
            outcome: self.outcome,
            height: self.height,
            goal_x: self.goal_x,
            start_x: self.start_x,
        }
    }
}

impl World {
    /// Puts `saved` back into this world, keeping this world's pipeline and solver workspaces
    /// (the planner's other way to branch: save a world, restore it into a scratch one). It
    /// then steps bit for bit as `saved` and its clones do (tested).
    pub fn restore(&mut self, saved: &World) {
        let pipeline = std::mem::replace(&mut self.pipeline, PhysicsPipeline::new());
        let ccd = std::mem::replace(&mut self.ccd, CCDSolver::new());
        *self = saved.clone();
        (self.pipeline, self.ccd) = (pipeline, ccd);
    }
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (x, y) = self.player_xy();
        f.debug_struct("World")
            .field("steps", &self.steps)
            .field("player", &(x, y))
            .field("power", &self.power)
            .field("outcome", &self.outcome)
            .finish_non_exhaustive()
    }
}

/// The player's half extents for a power.
pub fn player_half_extents(power: Power) -> (f32, f32) {
    match power {
        Power::Small => (0.38, 0.44),
        Power::Big => (0.38, 0.9),
    }
}

/// Corner rounding of the player's box (so it slides over seams instead of catching).
const PLAYER_ROUNDING: f32 = 0.06;

fn player_shape(power: Power) -> SharedShape {
    let (hx, hy) = player_half_extents(power);
    SharedShape::round_cuboid(hx - PLAYER_ROUNDING, hy - PLAYER_ROUNDING, PLAYER_ROUNDING)
}

/// The solid tiles as rectangles: maximal runs along each row, then equal runs of rows
/// below one another merged (fewer colliders, no seams to catch on along a floor).
pub fn solid_rectangles(stage: &Stage) -> Vec<(usize, usize, usize, usize)> {
    let level = &stage.level;
    // Question blocks are bodies of their own (a head hit is their contact event).
    let solid = |c: usize, r: usize| {
        let tile = level.tile(c as i64, r as i64);
        tile.is_solid() && !matches!(tile, Tile::Question(_))
    };
    // (column, row, width, height) of open rectangles, by their (column, width).
    let mut done = Vec::new();
    let mut open: Vec<(usize, usize, usize, usize)> = Vec::new();
    for r in 0..level.height() {
        let mut runs = Vec::new();
        let mut c = 0;
        while c < level.width() {
            if solid(c, r) {
                let start = c;
                while c < level.width() && solid(c, r) {
                    c += 1;
                }
                runs.push((start, c - start));
            } else {
                c += 1;
            }
        }
        let mut next = Vec::new();
        for rect in open.drain(..) {
            if let Some(i) = runs.iter().position(|&(c, w)| c == rect.0 && w == rect.2) {
                runs.remove(i);
                next.push((rect.0, rect.1, rect.2, rect.3 + 1));
            } else {
                done.push(rect);
            }
        }
        for (c, w) in runs {
            next.push((c, r, w, 1));
        }
        next.sort_unstable();
        open = next;
    }
    done.extend(open);
    done.sort_unstable();
    done
}

impl World {
    /// A world at the start of `stage`, under `physics`, the player starting in `power`.
    pub fn new(stage: &Stage, physics: Physics, power: Power) -> World {
        let level = &stage.level;
        let height = level.height() as f32;
        let cell_centre = |c: usize, r: usize| Vector::new(c as f32 + 0.5, height - r as f32 - 0.5);
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut joints = ImpulseJointSet::new();
        let ground = bodies.insert(RigidBodyBuilder::fixed());
        let friction = 0.7 * physics.friction;
        for (c, r, w, h) in solid_rectangles(stage) {
            let centre = Vector::new(
                c as f32 + w as f32 / 2.0,
                height - r as f32 - h as f32 / 2.0,
            );
            colliders.insert_with_parent(
                ColliderBuilder::cuboid(w as f32 / 2.0, h as f32 / 2.0)
                    .translation(centre)
                    .friction(friction)
                    .user_data(Tag::Terrain.encode()),
                ground,
                &mut bodies,
            );
        }
        let mut coins = Vec::new();
        let mut questions = Vec::new();
        for r in 0..level.height() {
            for c in 0..level.width() {
                match level.tile(c as i64, r as i64) {
                    Tile::Coin => {
                        let handle = colliders.insert_with_parent(
                            ColliderBuilder::ball(0.3)
                                .translation(cell_centre(c, r))
                                .sensor(true)
                                .active_events(ActiveEvents::COLLISION_EVENTS)
                                .user_data(Tag::Coin(coins.len()).encode()),
                            ground,
                            &mut bodies,
                        );
                        coins.push((handle, false));
                    }
                    Tile::Question(item) => {
                        let handle = colliders.insert_with_parent(
                            ColliderBuilder::cuboid(0.5, 0.5)
                                .translation(cell_centre(c, r))
                                .friction(friction)
                                .active_events(ActiveEvents::COLLISION_EVENTS)
                                .user_data(Tag::Question(questions.len()).encode()),
                            ground,
                            &mut bodies,
                        );
                        questions.push(((c, r), handle, item, false));
                    }
                    _ => {}
                }
            }
        }
        let goal_x = stage.goal_x();
        colliders.insert_with_parent(
            ColliderBuilder::cuboid(0.25, height)
                .translation(Vector::new(goal_x + 0.25, height / 2.0))
                .sensor(true)
                .active_events(ActiveEvents::COLLISION_EVENTS)
                .user_data(Tag::Goal.encode()),
            ground,
            &mut bodies,
        );
        let width = level.width() as f32;
        colliders.insert_with_parent(
            ColliderBuilder::cuboid(width / 2.0 + 20.0, 1.0)
                .translation(Vector::new(width / 2.0, -2.5))
                .sensor(true)
                .active_events(ActiveEvents::COLLISION_EVENTS)
                .user_data(Tag::Pit.encode()),
            ground,
            &mut bodies,
        );
        // Walls at both ends keep everything on the stage.
        for x in [-0.5, width + 0.5] {
            colliders.insert_with_parent(
                ColliderBuilder::cuboid(0.5, height * 2.0)
                    .translation(Vector::new(x, height))
                    .user_data(Tag::Terrain.encode()),
                ground,
                &mut bodies,
            );
        }

        let mut enemies = Vec::new();
        for spawn in &level.enemies {
            let state = match spawn.kind {
                EnemyKind::Shelled => EnemyState::Shelled(-1.0),
                _ => EnemyState::Walker(-1.0),
            };
            let (hx, hy) = enemy_half_extents(state);
            let centre = Vector::new(
                spawn.column as f32 + 0.5,
                height - spawn.row as f32 - 1.0 + hy,
            );
            let body = bodies.insert(
                RigidBodyBuilder::dynamic()
                    .translation(centre)
                    .lock_rotations()
                    .enabled(false),
            );
            let collider = colliders.insert_with_parent(
                ColliderBuilder::round_cuboid(hx - 0.05, hy - 0.05, 0.05)
                    .friction(0.0)
                    .density(2.0)
                    .active_events(ActiveEvents::COLLISION_EVENTS)
                    .user_data(Tag::Enemy(enemies.len()).encode()),
                body,
                &mut bodies,
            );
            enemies.push(Enemy {
                state,
                body,
                collider,
                kick_grace: 0,
            });
        }

        let mut planks = Vec::new();
        let mut crates = Vec::new();
        let mut springs = Vec::new();
        let mut boulders = Vec::new();
        for object in &stage.objects {
            match *object {
                Object::Crate { column, row } => {
                    let body = bodies.insert(
                        RigidBodyBuilder::dynamic()
                            .translation(cell_centre(column, row))
                            .enabled(false),
                    );
                    colliders.insert_with_parent(
                        ColliderBuilder::cuboid(0.49, 0.49)
                            .density(physics.mass)
                            .friction(0.6 * physics.friction)
                            .user_data(Tag::Crate(crates.len()).encode()),
                        body,
                        &mut bodies,
                    );
                    crates.push(Thing { body, awake: false });
                }
                Object::Seesaw {
                    column,
                    row,
                    length,
                } => {
                    let pivot = Vector::new(column as f32 + 0.5, height - row as f32 - 1.0);
                    // The post, from the pivot down to below the stage.
                    colliders.insert_with_parent(
                        ColliderBuilder::cuboid(0.12, (pivot.y + 1.0) / 2.0)
                            .translation(Vector::new(pivot.x, (pivot.y - 1.0) / 2.0 - 0.1))
                            .user_data(Tag::Terrain.encode()),
                        ground,
                        &mut bodies,
                    );
                    let half = length as f32 / 2.0;
                    let body = bodies.insert(
                        RigidBodyBuilder::dynamic()
                            .translation(pivot + Vector::new(0.0, 0.15))
                            .angular_damping(1.0),
                    );
                    colliders.insert_with_parent(
                        ColliderBuilder::cuboid(half, 0.15)
                            .density(physics.mass)
                            .friction(0.8 * physics.friction)
                            .user_data(Tag::Plank(planks.len()).encode()),
                        body,
                        &mut bodies,
                    );
                    let joint = RevoluteJointBuilder::new()
                        .local_anchor1(pivot)
                        .local_anchor2(Vector::new(0.0, -0.15))
                        .limits([-0.45, 0.45])
                        .contacts_enabled(false);
                    joints.insert(ground, body, joint, true);
                    planks.push(Plank {
                        kind: PlankKind::Seesaw,
                        body,
                        half_length: half,
                    });
                }
                Object::Bridge {
                    column,
                    row,
                    planks: count,
                } => {
                    for k in 0..count {
                        let centre = cell_centre(column + k, row) + Vector::new(0.0, 0.35);
                        let body = bodies.insert(
                            RigidBodyBuilder::kinematic_position_based().translation(centre),
                        );
                        colliders.insert_with_parent(
                            ColliderBuilder::cuboid(0.48, 0.15)
                                .density(physics.mass)
                                .friction(0.8 * physics.friction)
                                .user_data(Tag::Plank(planks.len()).encode()),
                            body,
                            &mut bodies,
                        );
                        planks.push(Plank {
                            kind: PlankKind::Bridge { falling_in: None },
                            body,
                            half_length: 0.48,
                        });
                    }
                }
                Object::Spring { column, row } => {
                    // At rest the pad's top is level with its cell's top (a fortieth above, so
                    // that a player crossing it stands on it): the generator sets it in a
                    // notch of the ground. A stiff spring: it gives a little under the player.
                    let rest = cell_centre(column, row) + Vector::new(0.0, 0.42);
                    let body = bodies.insert(
                        RigidBodyBuilder::dynamic()
                            .translation(rest)
                            .lock_rotations(),
                    );
                    colliders.insert_with_parent(
                        ColliderBuilder::cuboid(0.48, 0.12)
                            .density(physics.mass)
                            .friction(0.8 * physics.friction)
                            .user_data(Tag::Spring(springs.len()).encode()),
                        body,
                        &mut bodies,
                    );
                    let joint = PrismaticJointBuilder::new(Vector::Y)
                        .local_anchor1(rest)
                        .local_anchor2(Vector::ZERO)
                        .limits([-0.35, 0.1])
                        .motor_position(0.0, 4000.0, 100.0)
                        .contacts_enabled(false);
                    joints.insert(ground, body, joint, true);
                    springs.push(Thing { body, awake: true });
                }
                Object::Ramp {
                    column,
                    row,
                    width,
                    height: h,
                    rising,
                } => {
                    let left = column as f32;
                    let right = (column + width) as f32;
                    let bottom = height - (row + h) as f32;
                    let top = height - row as f32;
                    let high = match rising {
                        Rising::Left => Vector::new(left, top),
                        Rising::Right => Vector::new(right, top),
                    };
                    colliders.insert_with_parent(
                        ColliderBuilder::triangle(
                            Vector::new(left, bottom),
                            Vector::new(right, bottom),
                            high,
                        )
                        .friction(friction)
                        .user_data(Tag::Terrain.encode()),
                        ground,
                        &mut bodies,
                    );
                }
                Object::Boulder { column, row } => {
                    let body = bodies.insert(
                        RigidBodyBuilder::dynamic()
                            .translation(cell_centre(column, row))
                            .enabled(false),
                    );
                    colliders.insert_with_parent(
                        ColliderBuilder::ball(0.48)
                            .density(2.0 * physics.mass)
                            .friction(0.9 * physics.friction)
                            .active_events(ActiveEvents::COLLISION_EVENTS)
                            .user_data(Tag::Boulder(boulders.len()).encode()),
                        body,
                        &mut bodies,
                    );
                    boulders.push(Thing { body, awake: false });
                }
            }
        }

        let (_, hy) = player_half_extents(power);
        let (sc, sr) = level.start;
        let start = Vector::new(sc as f32 + 0.5, height - sr as f32 - 1.0 + hy);
        let player_body = bodies.insert(
            RigidBodyBuilder::dynamic()
                .translation(start)
                .lock_rotations()
                .can_sleep(false)
                .ccd_enabled(false),
        );
        let player_collider = colliders.insert_with_parent(
            ColliderBuilder::new(player_shape(power))
                .friction(0.0)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .density(1.0)
                .user_data(Tag::Player.encode()),
            player_body,
            &mut bodies,
        );
        let params = IntegrationParameters {
            dt: DT,
            ..IntegrationParameters::default()
        };
        let step_limit = level.time_limit.saturating_mul(STEPS_PER_SECOND);
        World {
            pipeline: PhysicsPipeline::new(),
            params,
            gravity: Vector::new(0.0, -GRAVITY * physics.gravity),
            islands: IslandManager::new(),
            broad_phase: DefaultBroadPhase::default(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            joints,
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            physics,
            player: (player_body, player_collider),
            power,
            invulnerable: 0,
            jump_hold: 0,
            jump_was_held: false,
            on_ground: false,
            on_spring: false,
            enemies,
            planks,
            crates,
            springs,
            boulders,
            coins,
            questions,
            coins_taken: 0,
            steps: 0,
            step_limit,
            best_x: start.x,
            progress_step: 0,
            outcome: Outcome::Running,
            height,
            goal_x,
            start_x: start.x,
        }
    }

    /// The player's centre, tiles.
    pub fn player_xy(&self) -> (f32, f32) {
        let t = self.bodies[self.player.0].translation();
        (t.x, t.y)
    }

    /// The player's velocity, tiles a second.
    pub fn player_velocity(&self) -> (f32, f32) {
        let v = self.bodies[self.player.0].linvel();
        (v.x, v.y)
    }

    /// Whether the episode is over.
    pub fn is_over(&self) -> bool {
        self.outcome != Outcome::Running
    }

    /// Holds `buttons` for one decision ([`STEPS_PER_DECISION`] steps, fewer if it ends).
    pub fn decide(&mut self, buttons: Buttons) {
        for _ in 0..STEPS_PER_DECISION {
            if self.is_over() {
                return;
            }
            self.step(buttons);
        }
    }

    /// One physics step under `buttons`.
    pub fn step(&mut self, buttons: Buttons) {
        if self.is_over() {
            return;
        }
        // A step leaves every body finite, so only a state changed from outside fails here; the
        // controls would wash a NaN speed out, and Rapier must never be stepped on one.
        if !self.finite() {
            self.outcome = Outcome::Unstable;
            return;
        }
        self.control(buttons);
        self.drive_enemies();
        self.wake_near();
        let events = Events(Mutex::new(Vec::new()));
        self.pipeline.step(
            self.gravity,
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &events,
        );
        self.steps += 1;
        self.invulnerable = self.invulnerable.saturating_sub(1);
        for enemy in &mut self.enemies {
            enemy.kick_grace = enemy.kick_grace.saturating_sub(1);
        }
        if !self.pipeline.quarantine().is_empty() || !self.finite() {
            self.outcome = Outcome::Unstable;
            return;
        }
        let events = events.0.into_inner().expect("never poisoned");
        for (a, b) in events {
            if self.is_over() {
                break;
            }
            self.handle(a, b);
        }
        if self.is_over() {
            return;
        }
        self.sense_ground();
        self.settle_planks();
        self.retire_fallen();
        let (x, _) = self.player_xy();
        if x > self.best_x + 0.01 {
            self.best_x = x;
            self.progress_step = self.steps;
        }
        if self.outcome == Outcome::Running && self.steps >= self.step_limit {
            self.outcome = Outcome::Timeout;
        }
    }

    /// Every awake body's state is finite and within [`SPEED_LIMIT`].
    fn finite(&self) -> bool {
        self.bodies.iter().all(|(_, b)| {
            let t = b.translation();
            let v = b.linvel();
            t.is_finite() && v.is_finite() && v.length() < SPEED_LIMIT && b.angvel().is_finite()
        })
    }

    /// The player's velocity from the buttons: running with momentum, a jump from whatever
    /// holds the player up, lighter gravity while jump is held on the way up.
    fn control(&mut self, buttons: Buttons) {
        let body = &mut self.bodies[self.player.0];
        let mut v = body.linvel();
        let top = if buttons.speed { RUN_SPEED } else { WALK_SPEED };
        let target = match (buttons.left, buttons.right) {
            (true, false) => -top,
            (false, true) => top,
            _ => 0.0,
        };
        let rate = if target == 0.0 && self.on_ground {
            BRAKING
        } else if self.on_ground {
            GROUND_ACCELERATION
        } else {
            AIR_ACCELERATION
        };
        let change = rate * DT;
        if target != 0.0 || self.on_ground {
            v.x = if v.x < target {
                (v.x + change).min(target)
            } else {
                (v.x - change).max(target)
            };
        }
        let pressed = buttons.jump && !self.jump_was_held;
        if pressed && self.on_ground {
            v.y = if self.on_spring {
                SPRING_JUMP_SPEED
            } else {
                JUMP_SPEED
            };
            self.jump_hold = JUMP_HOLD_STEPS;
            self.on_ground = false;
        }
        if !buttons.jump || v.y <= 0.0 {
            self.jump_hold = 0;
        }
        let scale = if self.jump_hold > 0 {
            self.jump_hold -= 1;
            HELD_GRAVITY
        } else {
            1.0
        };
        body.set_gravity_scale(scale, true);
        body.set_linvel(v, true);
        self.jump_was_held = buttons.jump;
    }

    /// Walkers and shells keep their speed, and turn back at what stops them.
    fn drive_enemies(&mut self) {
        for enemy in &mut self.enemies {
            let body = &mut self.bodies[enemy.body];
            if !body.is_enabled() {
                continue;
            }
            let mut v = body.linvel();
            let (dir, speed) = match enemy.state {
                EnemyState::Walker(d) | EnemyState::Shelled(d) => (d, WALKER_SPEED),
                EnemyState::Sliding(d) => (d, SHELL_SPEED),
                EnemyState::Shell => {
                    v.x = 0.0;
                    body.set_linvel(v, true);
                    continue;
                }
                EnemyState::Gone => continue,
            };
            // Blocked last step (it moved at less than half its speed): turn back.
            let dir = if self.steps > 0 && v.x * dir < 0.5 * speed && body.is_moving() {
                -dir
            } else {
                dir
            };
            enemy.state = match enemy.state {
                EnemyState::Walker(_) => EnemyState::Walker(dir),
                EnemyState::Shelled(_) => EnemyState::Shelled(dir),
                other => match other {
                    EnemyState::Sliding(_) => EnemyState::Sliding(dir),
                    o => o,
                },
            };
            v.x = dir * speed;
            body.set_linvel(v, true);
        }
    }

    /// Enemies, crates and boulders sleep until the player comes within [`WAKE_DISTANCE`]
    /// (as the original game's enemies start when the screen reaches them), which also keeps
    /// a step's cost to what is near.
    fn wake_near(&mut self) {
        let (x, _) = self.player_xy();
        let reach = x + WAKE_DISTANCE;
        for enemy in &self.enemies {
            let body = &mut self.bodies[enemy.body];
            if !body.is_enabled() && enemy.state != EnemyState::Gone && body.translation().x < reach
            {
                body.set_enabled(true);
            }
        }
        for thing in self.crates.iter_mut().chain(self.boulders.iter_mut()) {
            if !thing.awake && self.bodies[thing.body].translation().x < reach {
                self.bodies[thing.body].set_enabled(true);
                thing.awake = true;
            }
        }
    }

    fn tag(&self, collider: ColliderHandle) -> Tag {
        Tag::decode(self.colliders[collider].user_data)
    }

    /// What a contact or intersection that started this step means.
    fn handle(&mut self, a: ColliderHandle, b: ColliderHandle) {
        let (ta, tb) = (self.tag(a), self.tag(b));
        let tag = match (ta, tb) {
            (Tag::Player, t) | (t, Tag::Player) => t,
            (Tag::Enemy(i), Tag::Enemy(j)) => return self.enemies_meet(i, j),
            (Tag::Enemy(i), Tag::Boulder(_)) | (Tag::Boulder(_), Tag::Enemy(i)) => {
                return self.knock_out(i)
            }
            (Tag::Enemy(i), Tag::Pit) | (Tag::Pit, Tag::Enemy(i)) => return self.knock_out(i),
            _ => return,
        };
        match tag {
            Tag::Coin(i) if !self.coins[i].1 => {
                self.coins[i].1 = true;
                self.coins_taken += 1;
                self.colliders[self.coins[i].0].set_enabled(false);
            }
            Tag::Goal => self.outcome = Outcome::Win,
            Tag::Pit => self.outcome = Outcome::Pit,
            Tag::Question(i) => self.head_hit(i),
            Tag::Enemy(i) => self.meet_enemy(i),
            Tag::Boulder(i) => {
                let body = &self.bodies[self.boulders[i].body];
                let relative = body.linvel() - self.bodies[self.player.0].linvel();
                if relative.length() > BOULDER_HURT_SPEED && !self.feet_above(body, 0.4) {
                    self.hurt(Outcome::Boulder);
                }
            }
            _ => {}
        }
    }

    /// Whether the player's feet are above `body`'s top, give or take `slack` tiles.
    fn feet_above(&self, body: &RigidBody, slack: f32) -> bool {
        let (_, y) = self.player_xy();
        let (_, hy) = player_half_extents(self.power);
        let top = self.colliders[body.colliders()[0]].compute_aabb().maxs.y;
        y - hy >= top - slack
    }

    fn meet_enemy(&mut self, i: usize) {
        let enemy = self.enemies[i];
        let body = &self.bodies[enemy.body];
        let stomp = self.feet_above(body, 0.3) && self.player_velocity().1 <= 2.0;
        let (px, _) = self.player_xy();
        let ex = body.translation().x;
        match (enemy.state, stomp) {
            (EnemyState::Gone, _) => {}
            (EnemyState::Walker(_), true) => {
                self.knock_out(i);
                self.bounce();
            }
            (EnemyState::Shelled(_), true) | (EnemyState::Sliding(_), true) => {
                self.become_shell(i);
                self.bounce();
            }
            (EnemyState::Shell, _) => {
                // A touch kicks a resting shell away from the player.
                let dir = if px < ex { 1.0 } else { -1.0 };
                self.enemies[i].state = EnemyState::Sliding(dir);
                self.enemies[i].kick_grace = 8;
                if stomp {
                    self.bounce();
                }
            }
            (EnemyState::Sliding(_), false) if enemy.kick_grace > 0 => {}
            (EnemyState::Walker(_), false) => self.hurt(Outcome::Walker),
            (EnemyState::Shelled(_), false) => self.hurt(Outcome::Shelled),
            (EnemyState::Sliding(_), false) => self.hurt(Outcome::Shell),
        }
    }

    fn enemies_meet(&mut self, i: usize, j: usize) {
        match (self.enemies[i].state, self.enemies[j].state) {
            (EnemyState::Sliding(_), EnemyState::Sliding(_)) => {
                self.knock_out(i);
                self.knock_out(j);
            }
            (EnemyState::Sliding(_), s) if s != EnemyState::Gone => self.knock_out(j),
            (s, EnemyState::Sliding(_)) if s != EnemyState::Gone => self.knock_out(i),
            _ => {}
        }
    }

    fn bounce(&mut self) {
        let body = &mut self.bodies[self.player.0];
        let mut v = body.linvel();
        v.y = STOMP_SPEED;
        body.set_linvel(v, true);
    }

    fn become_shell(&mut self, i: usize) {
        self.enemies[i].state = EnemyState::Shell;
        let (hx, hy) = enemy_half_extents(EnemyState::Shell);
        let collider = &mut self.colliders[self.enemies[i].collider];
        collider.set_shape(SharedShape::round_cuboid(hx - 0.05, hy - 0.05, 0.05));
        let body = &mut self.bodies[self.enemies[i].body];
        let mut t = body.translation();
        t.y -= enemy_half_extents(EnemyState::Shelled(1.0)).1 - hy;
        body.set_translation(t, true);
        body.set_linvel(Vector::ZERO, true);
    }

    /// Takes enemy `i` out of the game.
    fn knock_out(&mut self, i: usize) {
        self.enemies[i].state = EnemyState::Gone;
        let body = &mut self.bodies[self.enemies[i].body];
        body.set_enabled(false);
    }

    fn hurt(&mut self, by: Outcome) {
        if self.invulnerable > 0 {
            return;
        }
        match self.power {
            Power::Big => {
                self.set_power(Power::Small);
                self.invulnerable = INVULNERABLE_STEPS;
            }
            Power::Small => self.outcome = by,
        }
    }

    fn set_power(&mut self, power: Power) {
        if self.power == power {
            return;
        }
        let (_, old) = player_half_extents(self.power);
        let (_, new) = player_half_extents(power);
        self.power = power;
        self.colliders[self.player.1].set_shape(player_shape(power));
        let body = &mut self.bodies[self.player.0];
        let mut t = body.translation();
        // Keep the feet where they were.
        t.y += new - old;
        body.set_translation(t, true);
    }

    /// The player's head met question block `i`: from below, it gives its item.
    fn head_hit(&mut self, i: usize) {
        let ((c, r), _, item, used) = self.questions[i];
        if used {
            return;
        }
        let (x, y) = self.player_xy();
        let (_, hy) = player_half_extents(self.power);
        let bottom = self.height - r as f32 - 1.0;
        let below = y + hy <= bottom + 0.2 && (x - (c as f32 + 0.5)).abs() < 0.9;
        if !below {
            return;
        }
        self.questions[i].3 = true;
        match item {
            Item::Mushroom | Item::Flower => self.set_power(Power::Big),
            _ => self.coins_taken += 1,
        }
    }

    /// Whether the player stands on something, and on what: from the contacts' normals.
    fn sense_ground(&mut self) {
        let player = self.player.1;
        let mut ground = false;
        let mut spring = false;
        let mut planks_stood = Vec::new();
        for pair in self.narrow_phase.contact_pairs_with(player) {
            if !pair.has_any_active_contact() {
                continue;
            }
            let other = if pair.collider1 == player {
                pair.collider2
            } else {
                pair.collider1
            };
            let sign = if pair.collider1 == player { -1.0 } else { 1.0 };
            let holds = pair
                .manifolds()
                .iter()
                .any(|m| sign * m.data.normal.y > 0.6 && m.points.iter().any(|p| p.dist < 0.05));
            if !holds {
                continue;
            }
            ground = true;
            match Tag::decode(self.colliders[other].user_data) {
                Tag::Spring(_) => spring = true,
                Tag::Plank(i) => planks_stood.push(i),
                _ => {}
            }
        }
        self.on_ground = ground;
        self.on_spring = spring;
        for i in planks_stood {
            if let PlankKind::Bridge { falling_in: None } = self.planks[i].kind {
                self.planks[i].kind = PlankKind::Bridge {
                    falling_in: Some(PLANK_HOLD_STEPS),
                };
            }
        }
    }

    /// Bridge planks count down once stood on, then fall as dynamic bodies.
    fn settle_planks(&mut self) {
        for plank in &mut self.planks {
            if let PlankKind::Bridge {
                falling_in: Some(n),
            } = plank.kind
            {
                if n == 0 {
                    continue;
                }
                plank.kind = PlankKind::Bridge {
                    falling_in: Some(n - 1),
                };
                if n == 1 {
                    self.bodies[plank.body].set_body_type(RigidBodyType::Dynamic, true);
                }
            }
        }
    }

    /// Enemies that fell off the stage leave the game; so do falling planks.
    fn retire_fallen(&mut self) {
        for i in 0..self.enemies.len() {
            if self.enemies[i].state != EnemyState::Gone
                && self.bodies[self.enemies[i].body].translation().y < -1.5
            {
                self.knock_out(i);
            }
        }
        for plank in &self.planks {
            let body = &mut self.bodies[plank.body];
            if body.is_enabled() && body.translation().y < -3.0 {
                body.set_enabled(false);
            }
        }
        for thing in self.crates.iter().chain(self.boulders.iter()) {
            let body = &mut self.bodies[thing.body];
            if body.is_enabled() && body.translation().y < -3.0 {
                body.set_enabled(false);
            }
        }
    }

    /// Distance travelled, in tiles from the start (never below 0); a win's is the whole way
    /// to the goal (the goal's sensor is met before the player's centre reaches its x).
    pub fn distance(&self) -> f32 {
        let reached = if self.outcome == Outcome::Win {
            self.goal_x
        } else {
            self.best_x.min(self.goal_x)
        };
        (reached - self.start_x).max(0.0)
    }
}

/// An enemy's half extents in a state.
pub fn enemy_half_extents(state: EnemyState) -> (f32, f32) {
    match state {
        EnemyState::Shelled(_) => (0.4, 0.7),
        EnemyState::Shell | EnemyState::Sliding(_) => (0.4, 0.4),
        _ => (0.42, 0.42),
    }
}
