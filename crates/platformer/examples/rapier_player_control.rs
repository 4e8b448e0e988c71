//! The Rapier game's choice of player control, measured: the same player (the game's rounded
//! box) under the same scripted buttons (run right, jump twice a second) on the same course, a
//! flat floor as long as a stage, moved two ways: as a dynamic body whose velocity the
//! controls set and the solver resolves (what the game does), and as a kinematic body moved by
//! Rapier's `KinematicCharacterController` (shape casts, sliding, snapping to the ground). The
//! course is flat so that both players run the same path and meet the same contacts (a blind
//! script on a generated stage sticks at different walls); a generated stage's terrain
//! colliders are in the world too, 50 tiles below, so the broad phase holds as many as in the
//! game. Each run ends at the floor's end or after `STEPS` steps. Prints steps a second for
//! each, their ratio, and how far each got, as the median of `REPEATS` runs.
//!
//!     cargo run --release -p platformer --example rapier_player_control -- [SEED] [DIFFICULTY] [STEPS]

use std::time::Instant;

use platformer::rapier::generate::generate;
use platformer::rapier::world::{solid_rectangles, tuning, DT};
use rapier2d::control::KinematicCharacterController;
use rapier2d::prelude::*;

const REPEATS: usize = 7;
const HALF: (f32, f32) = (0.38, 0.9);
const ROUNDING: f32 = 0.06;

/// A pipeline and its sets, the terrain in, the player not yet.
struct Scene {
    pipeline: PhysicsPipeline,
    params: IntegrationParameters,
    islands: IslandManager,
    broad_phase: DefaultBroadPhase,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    gravity: Vector,
}

impl Scene {
    fn new(seed: u64, difficulty: u32, gravity: Vector) -> (Scene, Vector, f32) {
        let stage = generate(seed, difficulty);
        let goal = stage.level.width() as f32 - 1.0;
        let height = stage.level.height() as f32;
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let ground = bodies.insert(RigidBodyBuilder::fixed());
        for (c, r, w, h) in solid_rectangles(&stage) {
            let centre = Vector::new(
                c as f32 + w as f32 / 2.0,
                height - r as f32 - h as f32 / 2.0 - 50.0,
            );
            colliders.insert_with_parent(
                ColliderBuilder::cuboid(w as f32 / 2.0, h as f32 / 2.0)
                    .translation(centre)
                    .friction(0.7),
                ground,
                &mut bodies,
            );
        }
        let width = stage.level.width() as f32;
        colliders.insert_with_parent(
            ColliderBuilder::cuboid(width / 2.0, 0.5)
                .translation(Vector::new(width / 2.0, 60.0))
                .friction(0.7),
            ground,
            &mut bodies,
        );
        let start = Vector::new(2.5, 60.5 + HALF.1);
        let scene = Scene {
            pipeline: PhysicsPipeline::new(),
            params: IntegrationParameters {
                dt: DT,
                ..IntegrationParameters::default()
            },
            islands: IslandManager::new(),
            broad_phase: DefaultBroadPhase::default(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            gravity,
        };
        (scene, start, goal)
    }

    fn step(&mut self) {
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
            &(),
        );
    }
}

fn shape() -> SharedShape {
    SharedShape::round_cuboid(HALF.0 - ROUNDING, HALF.1 - ROUNDING, ROUNDING)
}

/// The scripted buttons: always right at a run; jump pressed twice a second.
fn jumps_at(step: usize) -> bool {
    step.is_multiple_of(15)
}

/// Take-off speed of a plain-gravity jump as high as the game's held jump (4.4 tiles).
fn jump_speed() -> f32 {
    (2.0 * tuning::GRAVITY * 4.4).sqrt()
}

/// Whether a run is over: at the floor's end, or fallen off it.
fn over(at: Vector, goal: f32) -> bool {
    at.x > goal || at.y < 59.0
}

/// The game's way: a dynamic body, its horizontal speed and take-off set each step.
fn dynamic(seed: u64, difficulty: u32, steps: usize) -> Run {
    let gravity = Vector::new(0.0, -tuning::GRAVITY);
    let (mut scene, start, goal) = Scene::new(seed, difficulty, gravity);
    let body = scene.bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(start)
            .lock_rotations()
            .can_sleep(false),
    );
    let collider = scene.colliders.insert_with_parent(
        ColliderBuilder::new(shape()).friction(0.0),
        body,
        &mut scene.bodies,
    );
    let clock = Instant::now();
    let mut k = 0;
    while k < steps && !over(scene.bodies[body].translation(), goal) {
        // On the ground: a contact below the player.
        let grounded = scene.narrow_phase.contact_pairs_with(collider).any(|pair| {
            let sign = if pair.collider1 == collider {
                -1.0
            } else {
                1.0
            };
            pair.manifolds()
                .iter()
                .any(|m| sign * m.data.normal.y > 0.6)
        });
        let player = &mut scene.bodies[body];
        let mut v = player.linvel();
        v.x = tuning::RUN_SPEED;
        if grounded && jumps_at(k) {
            v.y = jump_speed();
        }
        player.set_linvel(v, true);
        scene.step();
        k += 1;
    }
    Run::new(k, clock, scene.bodies[body].translation().x - start.x)
}

/// Rapier's character controller: a kinematic body moved by shape casts each step, with the
/// game's gravity integrated by hand.
fn kinematic(seed: u64, difficulty: u32, steps: usize) -> Run {
    let (mut scene, start, goal) = Scene::new(seed, difficulty, Vector::ZERO);
    let body = scene
        .bodies
        .insert(RigidBodyBuilder::kinematic_position_based().translation(start));
    let shape = shape();
    scene.colliders.insert_with_parent(
        ColliderBuilder::new(shape.clone()),
        body,
        &mut scene.bodies,
    );
    let controller = KinematicCharacterController::default();
    let mut vy = 0.0f32;
    let mut grounded = false;
    let clock = Instant::now();
    let mut k = 0;
    while k < steps && !over(scene.bodies[body].translation(), goal) {
        if grounded {
            vy = if jumps_at(k) { jump_speed() } else { 0.0 };
        }
        vy -= tuning::GRAVITY * DT;
        let desired = Vector::new(tuning::RUN_SPEED * DT, vy * DT);
        let position = *scene.bodies[body].position();
        let queries = scene.broad_phase.as_query_pipeline(
            scene.narrow_phase.query_dispatcher(),
            &scene.bodies,
            &scene.colliders,
            QueryFilter::default().exclude_rigid_body(body),
        );
        let moved = controller.move_shape(DT, &queries, &*shape, &position, desired, |_| {});
        grounded = moved.grounded;
        let to = position.translation + moved.translation;
        scene.bodies[body].set_next_kinematic_translation(to);
        scene.step();
        k += 1;
    }
    Run::new(k, clock, scene.bodies[body].translation().x - start.x)
}

/// A run: steps a second, steps, tiles travelled.
#[derive(Clone, Copy)]
struct Run {
    per_second: f64,
    steps: usize,
    travelled: f32,
}

impl Run {
    fn new(steps: usize, clock: Instant, travelled: f32) -> Run {
        Run {
            per_second: steps as f64 / clock.elapsed().as_secs_f64(),
            steps,
            travelled,
        }
    }
}

fn median(mut runs: Vec<Run>) -> Run {
    runs.sort_by(|a, b| a.per_second.total_cmp(&b.per_second));
    runs[runs.len() / 2]
}

fn main() {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .map(|a| {
            a.parse()
                .unwrap_or_else(|_| panic!("usage: [SEED] [DIFFICULTY] [STEPS]: `{a}`"))
        })
        .collect();
    let seed = args.first().copied().unwrap_or(1);
    let difficulty = args.get(1).copied().unwrap_or(5) as u32;
    let steps = args.get(2).copied().unwrap_or(3000) as usize;
    let body = median(
        (0..REPEATS)
            .map(|_| dynamic(seed, difficulty, steps))
            .collect(),
    );
    let controller = median(
        (0..REPEATS)
            .map(|_| kinematic(seed, difficulty, steps))
            .collect(),
    );
    println!(
        "a flat course, the terrain of stage {seed} at difficulty {difficulty} below, at most {steps} steps, median of {REPEATS} runs, one thread:"
    );
    for (name, run) in [
        ("dynamic body (the game's)", body),
        ("kinematic character controller", controller),
    ] {
        println!(
            "  {name:<32} {:>9.0} steps/s over {} steps, {:.1} tiles travelled",
            run.per_second, run.steps, run.travelled
        );
    }
    println!(
        "  ratio (dynamic / controller)     {:>9.2}",
        body.per_second / controller.per_second
    );
}
