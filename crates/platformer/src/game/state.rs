//! Everything that changes in a game, and one step of it: the player, the entities, the
//! blocks, the clock and the outcome; the stage as one state sees it (broken bricks gone).

use parry2d::bounding_volume::Aabb;
use parry2d::math::Vector;

use super::entity::overlap;
use super::{
    Entity, EntityKind, Outcome, Power, Stage, BULLET_SPEED, CANNON_PERIOD, DROP_DISTANCE,
    FIREBALL_SPEED, INVULNERABLE_STEPS, ITEM_SPEED, MAX_BLOCKS, MAX_ENTITIES, PLANT_CYCLE,
    PLANT_HEIGHT, SHELL_SPEED, STEPS_PER_DECISION, STOMP_BOUNCE, STUCK_SECONDS, WAKE_DISTANCE,
};
use crate::level::TILE;
use crate::physics::{move_box, Body, Buttons, Contacts, Solidity, CONTACT_SLOP, STEPS_PER_SECOND};
use crate::tile::{Item, Tile};

impl Stage {
    /// The tile as the game shows it in `state`: broken bricks and taken coins are empty; hit
    /// question blocks, bricks with an item and hidden blocks are used.
    pub fn tile(&self, state: &GameState, column: i64, row: i64) -> Tile {
        let tile = self.level.tile(column, row);
        match self.block_id(column, row) {
            Some(id) if state.is_changed(id) => match tile {
                Tile::Question(_) | Tile::BrickWith(_) | Tile::Hidden(_) => Tile::Used,
                _ => Tile::Empty,
            },
            _ => tile,
        }
    }

    /// The state at the start of the stage, the player small.
    pub fn start(&self) -> GameState {
        self.start_as(Power::Small)
    }

    /// The state at the start of the stage, the player in `power` (big and fire stand as tall
    /// as a grown player, on the same cell).
    pub fn start_as(&self, power: Power) -> GameState {
        let (column, row) = self.level.start;
        let mut state = GameState {
            player: Body::small_at(column, row),
            power: Power::Small,
            invulnerable: 0,
            fire_cooldown: 0,
            speed_was_held: false,
            entities: [Entity::NONE; MAX_ENTITIES],
            next_spawn: 0,
            changed: [0; MAX_BLOCKS / 64],
            frame: 0,
            coins: 0,
            ones_up: 0,
            kills: 0,
            farthest: 0.0,
            progress_frame: 0,
            killer: EntityKind::None,
            outcome: Outcome::Playing,
        };
        if power != Power::Small {
            // Grown as a mushroom grows the player, then given the power asked for.
            state.grow();
            state.power = power;
        }
        state.farthest = state.player.distance();
        state
    }

    /// One step of a body moved alone (no enemies, nothing changes) over the stage's cells in
    /// `state`, as the player moves: what `bench platformer` times against other physics.
    pub fn step_body(&self, state: &GameState, body: &mut Body, buttons: Buttons) -> Contacts {
        let cells = Cells {
            stage: self,
            state,
            player: true,
        };
        body.step_in(&cells, self.level.height(), buttons)
    }
}

/// Solid cells as the game sees them in one state (broken bricks are gone), for the player
/// or for the other things that move (which pass through hidden blocks).
struct Cells<'a> {
    stage: &'a Stage,
    state: &'a GameState,
    player: bool,
}

impl Solidity for Cells<'_> {
    fn platform(&self, column: i64, row: i64) -> bool {
        self.stage.level.tile(column, row) == Tile::Platform
    }

    fn hidden(&self, column: i64, row: i64) -> bool {
        self.player && matches!(self.stage.tile(self.state, column, row), Tile::Hidden(_))
    }

    fn solid(&self, column: i64, row: i64) -> bool {
        column < 0 || self.stage.tile(self.state, column, row).is_solid()
    }

    fn overlaps(&self, x: f32, y: f32, w: f32, h: f32) -> bool {
        if x < 0.0 {
            return true;
        }
        let query = Aabb::new(
            Vector::new(x, y),
            Vector::new(x + w - CONTACT_SLOP, y + h - CONTACT_SLOP),
        );
        self.stage
            .terrain
            .voxels_intersecting_local_aabb(&query)
            .any(|voxel| {
                let (c, r) = (
                    i64::from(voxel.grid_coords.x),
                    i64::from(voxel.grid_coords.y),
                );
                // Broken bricks are gone; a hit question block is used, and still solid.
                self.stage.tile(self.state, c, r).is_solid()
            })
    }
}

/// Everything in a game that changes: `Copy`, so a snapshot is an assignment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GameState {
    /// The player's body.
    pub player: Body,
    /// The player's power state.
    pub power: Power,
    /// Steps left of invulnerability after a hit.
    pub invulnerable: u16,
    /// Steps until the next fireball.
    pub fire_cooldown: u8,
    /// Whether speed was held last step (a fireball is thrown on its press).
    pub speed_was_held: bool,
    /// The awake enemies, items and projectiles (`EntityKind::None`: a free slot).
    pub entities: [Entity; MAX_ENTITIES],
    /// The next of the stage's enemies (by column) to wake.
    pub next_spawn: u16,
    /// One bit per brick, question block and coin: broken, hit, taken.
    pub changed: [u64; MAX_BLOCKS / 64],
    /// Steps played.
    pub frame: u32,
    /// Coins taken.
    pub coins: u16,
    /// 1-up mushrooms taken (a score: the game has one life).
    pub ones_up: u16,
    /// Enemies killed.
    pub kills: u16,
    /// The farthest the player's centre has been (the paper's distance).
    pub farthest: f32,
    /// The step at which `farthest` last grew.
    pub progress_frame: u32,
    /// What killed the player, when an enemy or projectile did (`None` otherwise).
    pub killer: EntityKind,
    /// How the game stands.
    pub outcome: Outcome,
}

impl GameState {
    fn is_changed(&self, id: usize) -> bool {
        self.changed[id / 64] & (1 << (id % 64)) != 0
    }

    fn mark_changed(&mut self, id: usize) {
        self.changed[id / 64] |= 1 << (id % 64);
    }

    /// Whether the game has ended.
    pub fn is_over(&self) -> bool {
        self.outcome != Outcome::Playing
    }

    /// How the game ended, one of [`ENDINGS`](super::ENDINGS); `None` while it is still playing.
    pub fn ending(&self) -> Option<&'static str> {
        Some(match self.outcome {
            Outcome::Playing => return None,
            Outcome::Win => "win",
            Outcome::Timeout
                if self.frame - self.progress_frame >= STUCK_SECONDS * STEPS_PER_SECOND =>
            {
                "stuck"
            }
            Outcome::Timeout => "timeout",
            Outcome::Death if self.player.in_pit => "pit",
            Outcome::Death => match self.killer {
                EntityKind::Walker => "walker",
                EntityKind::Shelled => "shelled",
                EntityKind::Winged => "winged",
                EntityKind::Shell => "shell",
                EntityKind::Plant => "plant",
                EntityKind::Bullet => "bullet",
                EntityKind::Spiky | EntityKind::WingedSpiky => "spiky",
                EntityKind::RedShelled => "shelled",
                EntityKind::WingedWalker | EntityKind::WingedRed => "winged",
                // Only enemies hurt; a death is a pit or one of them.
                _ => unreachable!("a death without a pit or a killer"),
            },
        })
    }

    /// Game seconds left.
    pub fn seconds_left(&self, stage: &Stage) -> f32 {
        stage.step_limit().saturating_sub(self.frame) as f32 / STEPS_PER_SECOND as f32
    }

    /// Distance travelled, as scored: the farthest point, the whole stage on a win.
    pub fn distance(&self, stage: &Stage) -> f32 {
        if self.outcome == Outcome::Win {
            stage.length()
        } else {
            self.farthest.min(stage.length())
        }
    }

    fn free_slot(&mut self) -> Option<&mut Entity> {
        self.entities
            .iter_mut()
            .find(|e| e.kind == EntityKind::None)
    }

    fn add(&mut self, entity: Entity) {
        if let Some(slot) = self.free_slot() {
            *slot = entity;
        }
    }

    /// One decision of game time ([`STEPS_PER_DECISION`] steps, 1/5 s) with `buttons` held;
    /// the agent, the planner and the frames all decide at this rate.
    pub fn decide(&mut self, stage: &Stage, buttons: Buttons) {
        for _ in 0..STEPS_PER_DECISION {
            self.step(stage, buttons);
            if self.is_over() {
                return;
            }
        }
    }

    /// One step of game time (1/60 s) with `buttons` held.
    pub fn step(&mut self, stage: &Stage, buttons: Buttons) {
        if self.is_over() {
            return;
        }
        self.frame += 1;
        self.invulnerable = self.invulnerable.saturating_sub(1);
        self.fire_cooldown = self.fire_cooldown.saturating_sub(1);
        let bottom_before = self.player.y + self.player.height;
        let mut body = self.player;
        let cells = Cells {
            stage,
            state: self,
            player: true,
        };
        let contacts = body.step_in(&cells, stage.level.height(), buttons);
        self.player = body;
        if let Some((column, row)) = contacts.head {
            self.bump(stage, column, row);
        }
        if self.power == Power::Fire
            && buttons.speed
            && !self.speed_was_held
            && self.fire_cooldown == 0
        {
            self.throw_fireball();
        }
        self.speed_was_held = buttons.speed;
        self.wake_enemies(stage);
        self.fire_cannons(stage);
        self.move_entities(stage);
        self.touch_entities(bottom_before);
        self.take_coins(stage);
        if self.player.distance() > self.farthest {
            self.farthest = self.player.distance();
            self.progress_frame = self.frame;
        }
        if self.player.in_pit {
            self.outcome = Outcome::Death;
        } else if self.player.x + self.player.width >= stage.goal_x {
            self.outcome = Outcome::Win;
        } else if self.frame >= stage.step_limit() {
            self.outcome = Outcome::Timeout;
        }
    }

    /// The player's head hit cell `(column, row)` from below.
    fn bump(&mut self, stage: &Stage, column: i64, row: i64) {
        let Some(id) = stage.block_id(column, row) else {
            return;
        };
        if self.is_changed(id) {
            return;
        }
        match stage.level.tile(column, row) {
            Tile::Brick if self.power != Power::Small => self.mark_changed(id),
            Tile::Question(item) | Tile::BrickWith(item) | Tile::Hidden(item) => {
                self.mark_changed(id);
                let (x, y) = (column as f32 * TILE, (row - 1) as f32 * TILE);
                match (item, self.power) {
                    (Item::Coin, _) => self.coins += 1,
                    (Item::Mushroom, _) | (Item::Flower, Power::Small) => self.add(Entity::new(
                        EntityKind::Mushroom,
                        x + 1.0,
                        y + 2.0,
                        14.0,
                        14.0,
                        ITEM_SPEED,
                    )),
                    (Item::Flower, _) => self.add(Entity::new(
                        EntityKind::Flower,
                        x + 1.0,
                        y + 2.0,
                        14.0,
                        14.0,
                        0.0,
                    )),
                    (Item::OneUp, _) => self.add(Entity::new(
                        EntityKind::OneUp,
                        x + 1.0,
                        y + 2.0,
                        14.0,
                        14.0,
                        ITEM_SPEED,
                    )),
                }
            }
            _ => {}
        }
    }

    fn throw_fireball(&mut self) {
        let live = self
            .entities
            .iter()
            .filter(|e| e.kind == EntityKind::Fireball)
            .count();
        if live >= 2 {
            return;
        }
        let facing = if self.player.vx < 0.0 { -1.0 } else { 1.0 };
        let p = self.player;
        let x = if facing > 0.0 {
            p.x + p.width
        } else {
            p.x - 8.0
        };
        let mut ball = Entity::new(
            EntityKind::Fireball,
            x,
            p.y + 4.0,
            8.0,
            8.0,
            facing * FIREBALL_SPEED,
        );
        ball.vy = 1.0;
        ball.timer = 90;
        self.add(ball);
        self.fire_cooldown = 10;
    }

    fn wake_enemies(&mut self, stage: &Stage) {
        while let Some(spawn) = stage.spawns.get(usize::from(self.next_spawn)) {
            if spawn.column as f32 * TILE > self.player.x + WAKE_DISTANCE {
                break;
            }
            self.next_spawn += 1;
            // Enemies already behind the player when it gets there stay asleep.
            if (spawn.column as f32 + 1.0) * TILE >= self.player.x - DROP_DISTANCE {
                self.add(Entity::spawn(spawn.kind, spawn.column, spawn.row));
            }
        }
    }

    fn fire_cannons(&mut self, stage: &Stage) {
        for (k, &(column, row)) in stage.cannons.iter().enumerate() {
            let x = column as f32 * TILE;
            let dx = x + TILE / 2.0 - self.player.distance();
            if dx.abs() > WAKE_DISTANCE || dx.abs() < 2.0 * TILE {
                continue;
            }
            if (self.frame + 37 * k as u32).is_multiple_of(CANNON_PERIOD) {
                let dir = if dx > 0.0 { -1.0 } else { 1.0 };
                let bx = if dir < 0.0 { x - 16.0 } else { x + TILE };
                self.add(Entity::new(
                    EntityKind::Bullet,
                    bx,
                    row as f32 * TILE + 2.0,
                    16.0,
                    12.0,
                    dir * BULLET_SPEED,
                ));
            }
        }
    }

    fn move_entities(&mut self, stage: &Stage) {
        let rows = stage.level.height() as f32 * TILE;
        for k in 0..MAX_ENTITIES {
            let mut e = self.entities[k];
            match e.kind {
                EntityKind::None => continue,
                EntityKind::Plant => self.move_plant(&mut e),
                EntityKind::Bullet => e.x += e.vx,
                EntityKind::Flower => {}
                EntityKind::Fireball => {
                    e.vy = (e.vy + 0.35).min(4.0);
                    let contacts = self.walk(stage, &mut e);
                    if contacts.ground {
                        e.vy = -2.5;
                    }
                    e.timer = e.timer.saturating_sub(1);
                    if contacts.wall || e.timer == 0 {
                        e.kind = EntityKind::None;
                    }
                }
                EntityKind::Walker
                | EntityKind::Shelled
                | EntityKind::Winged
                | EntityKind::Shell
                | EntityKind::Mushroom
                | EntityKind::Spiky
                | EntityKind::RedShelled
                | EntityKind::WingedWalker
                | EntityKind::WingedRed
                | EntityKind::WingedSpiky
                | EntityKind::OneUp => {
                    let speed = e.vx;
                    e.vy = (e.vy + crate::physics::tuning::GRAVITY)
                        .min(crate::physics::tuning::MAX_FALL_SPEED);
                    let contacts = self.walk(stage, &mut e);
                    if contacts.wall {
                        e.vx = -speed;
                    } else if e.kind == EntityKind::RedShelled
                        && contacts.ground
                        && self.ledge_ahead(stage, &e)
                    {
                        e.vx = -e.vx;
                    }
                    if e.kind.hops() && contacts.ground {
                        e.vy = -3.0;
                    }
                    e.timer = e.timer.saturating_sub(1);
                }
            }
            let behind = e.x + e.width < self.player.x - DROP_DISTANCE;
            let ahead = e.x > self.player.x + WAKE_DISTANCE + 4.0 * TILE;
            if e.y > rows || behind || ahead {
                e.kind = EntityKind::None;
            }
            self.entities[k] = e;
        }
        self.shells_and_fireballs_hit_enemies();
    }

    /// Whether the ground ends just ahead of a walking entity's feet (where a red koopa
    /// turns).
    fn ledge_ahead(&self, stage: &Stage, e: &Entity) -> bool {
        let front = if e.vx > 0.0 {
            e.x + e.width + 1.0
        } else {
            e.x - 1.0
        };
        let (c, r) = (
            (front / TILE).floor() as i64,
            ((e.y + e.height + 1.0) / TILE).floor() as i64,
        );
        let cells = Cells {
            stage,
            state: self,
            player: false,
        };
        !(cells.solid(c, r) || cells.platform(c, r))
    }

    fn walk(&self, stage: &Stage, e: &mut Entity) -> Contacts {
        let contacts = move_box(
            &Cells {
                stage,
                state: self,
                player: false,
            },
            (&mut e.x, &mut e.y),
            (e.width, e.height),
            (&mut e.vx, &mut e.vy),
        );
        e.on_ground = contacts.ground;
        contacts
    }

    fn move_plant(&self, e: &mut Entity) {
        let [hidden, rising, out, sinking] = PLANT_CYCLE;
        let cycle = hidden + rising + out + sinking;
        // A plant does not come out while the player stands next to its pipe.
        let near = (self.player.distance() - e.centre_x()).abs() < 1.5 * TILE + 8.0;
        if !(e.timer + 1 == hidden && near) {
            e.timer = (e.timer + 1) % cycle;
        }
        let t = e.timer;
        let shown = if t < hidden {
            0.0
        } else if t < hidden + rising {
            f32::from(t - hidden + 1) / f32::from(rising)
        } else if t < hidden + rising + out {
            1.0
        } else {
            1.0 - f32::from(t - hidden - rising - out + 1) / f32::from(sinking)
        };
        e.height = (shown * PLANT_HEIGHT).round();
    }

    /// Sliding shells and fireballs kill the enemies they touch (a fireball is spent doing so;
    /// bullets and other shells are not stopped by fireballs).
    fn shells_and_fireballs_hit_enemies(&mut self) {
        for a in 0..MAX_ENTITIES {
            let hitter = self.entities[a];
            let sliding_shell = hitter.kind == EntityKind::Shell && hitter.vx != 0.0;
            if !sliding_shell && hitter.kind != EntityKind::Fireball {
                continue;
            }
            for b in 0..MAX_ENTITIES {
                let target = self.entities[b];
                if a == b || !target.kind.is_enemy() || target.height == 0.0 {
                    continue;
                }
                if hitter.kind == EntityKind::Fireball && target.kind == EntityKind::Bullet {
                    continue;
                }
                if overlap(hitter.hit_box(), target.hit_box()) {
                    self.entities[b].kind = EntityKind::None;
                    self.kills += 1;
                    if hitter.kind == EntityKind::Fireball {
                        self.entities[a].kind = EntityKind::None;
                        break;
                    }
                }
            }
        }
    }

    /// The player meets enemies and items: stomps, kicks, hits, power-ups.
    fn touch_entities(&mut self, bottom_before: f32) {
        let p = self.player;
        let player_box = (p.x, p.y, p.width, p.height);
        for k in 0..MAX_ENTITIES {
            let e = self.entities[k];
            if e.kind == EntityKind::None || e.kind == EntityKind::Fireball {
                continue;
            }
            if e.kind == EntityKind::Plant && e.height == 0.0 {
                continue;
            }
            if !overlap(player_box, e.hit_box()) {
                continue;
            }
            let falling_onto = self.player.vy > 0.0 && bottom_before <= e.y + 6.0;
            match e.kind {
                EntityKind::Mushroom => {
                    self.entities[k].kind = EntityKind::None;
                    self.grow();
                }
                EntityKind::OneUp => {
                    self.entities[k].kind = EntityKind::None;
                    self.ones_up += 1;
                }
                EntityKind::Flower => {
                    self.entities[k].kind = EntityKind::None;
                    if self.power == Power::Small {
                        self.grow();
                    } else {
                        self.power = Power::Fire;
                    }
                }
                EntityKind::Shell if e.vx == 0.0 || falling_onto => {
                    let slot = &mut self.entities[k];
                    if e.vx != 0.0 {
                        slot.vx = 0.0;
                    } else {
                        let kick = if p.distance() < e.centre_x() {
                            1.0
                        } else {
                            -1.0
                        };
                        slot.vx = kick * SHELL_SPEED;
                        slot.x += kick * 4.0;
                    }
                    // A kicked shell does not hurt the player who kicked it for a moment.
                    slot.timer = 12;
                    if falling_onto {
                        self.player.vy = -STOMP_BOUNCE;
                    }
                }
                EntityKind::Shell if e.timer > 0 => {}
                _ if falling_onto && e.kind.stomped().is_some() => {
                    let slot = &mut self.entities[k];
                    match e.kind.stomped() {
                        Some(EntityKind::Shell) => {
                            *slot = Entity::new(
                                EntityKind::Shell,
                                e.x,
                                e.y + e.height - 14.0,
                                14.0,
                                14.0,
                                0.0,
                            );
                            slot.timer = 12;
                        }
                        Some(EntityKind::None) | None => {
                            slot.kind = EntityKind::None;
                            self.kills += 1;
                        }
                        Some(wingless) => slot.kind = wingless,
                    }
                    self.player.vy = -STOMP_BOUNCE;
                    self.player.on_ground = false;
                }
                _ => self.hurt(e.kind),
            }
            if self.is_over() {
                return;
            }
        }
    }

    fn grow(&mut self) {
        if self.power != Power::Small {
            return;
        }
        self.power = Power::Big;
        let p = &mut self.player;
        p.y -= Body::BIG_HEIGHT - p.height;
        p.height = Body::BIG_HEIGHT;
    }

    fn hurt(&mut self, by: EntityKind) {
        if self.invulnerable > 0 {
            return;
        }
        self.invulnerable = INVULNERABLE_STEPS;
        match self.power {
            Power::Fire => self.power = Power::Big,
            Power::Big => {
                self.power = Power::Small;
                let p = &mut self.player;
                p.y += p.height - Body::SMALL_HEIGHT;
                p.height = Body::SMALL_HEIGHT;
            }
            Power::Small => {
                self.outcome = Outcome::Death;
                self.killer = by;
            }
        }
    }

    fn take_coins(&mut self, stage: &Stage) {
        let p = self.player;
        let (c0, c1) = ((p.x / TILE) as i64, ((p.x + p.width) / TILE) as i64);
        let (r0, r1) = (
            (p.y / TILE).floor() as i64,
            ((p.y + p.height) / TILE) as i64,
        );
        for r in r0..=r1 {
            for c in c0..=c1 {
                if stage.level.tile(c, r) == Tile::Coin {
                    if let Some(id) = stage.block_id(c, r) {
                        if !self.is_changed(id) {
                            self.mark_changed(id);
                            self.coins += 1;
                        }
                    }
                }
            }
        }
    }
}
