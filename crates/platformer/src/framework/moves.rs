//! What the framework's sprites do in a tick, as methods of the [`World`] they act on: the
//! player's `Mario.update`, each sprite class's update, collision with the player, bump, shell
//! and fireball checks (`src/engine/sprites/`).

use super::map::{int, EnemyType, Map};
use super::sprites::{Sprite, SpriteKind};
use super::world::{Status, Who, World};

/// Both inertias of every framework sprite (`GROUND_INERTIA`, `AIR_INERTIA`).
const INERTIA: f32 = 0.89;
/// Ticks of the pause a change of power freezes the game for (`3 * POWERUP_TIME`).
const POWER_PAUSE: i32 = 9;

impl World {
    /// `Mario.update`.
    pub(crate) fn update_mario(&mut self, map: &Map) {
        let keys = self.mario.keys;
        let m = &mut self.mario;
        if m.invulnerable > 0 {
            m.invulnerable -= 1;
        }
        m.was_on_ground = m.on_ground;
        let sideways = if keys.speed { 1.2 } else { 0.6 };
        if m.on_ground {
            m.is_ducking = keys.down && m.is_large;
        }
        m.height = if m.is_large && !m.is_ducking { 24 } else { 12 };
        if m.xa > 2.0 {
            m.facing = 1;
        }
        if m.xa < -2.0 {
            m.facing = -1;
        }
        if keys.jump || (m.jump_time < 0 && !m.on_ground) {
            if m.jump_time < 0 {
                m.xa = m.x_jump_speed;
                m.ya = (-m.jump_time) as f32 * m.y_jump_speed;
                m.jump_time += 1;
            } else if m.on_ground && m.may_jump {
                m.x_jump_speed = 0.0;
                m.y_jump_speed = -1.9;
                m.jump_time = 7;
                m.ya = m.jump_time as f32 * m.y_jump_speed;
                m.on_ground = false;
                // The framework probes the head's cells here for its jump event; a probe that
                // blocks bumps the block.
                let (x, y, w, h) = (m.x, m.y, m.width as f32, m.height as f32);
                let own = (int(x / 16.0), int(y / 16.0));
                let _ = self.probe(map, Who::Mario, own, x, y - 4.0 - h, 0.0, -4.0)
                    || self.probe(map, Who::Mario, own, x - w, y - 4.0 - h, 0.0, -4.0)
                    || self.probe(map, Who::Mario, own, x + w, y - 4.0 - h, 0.0, -4.0);
            } else if m.jump_time > 0 {
                m.xa += m.x_jump_speed;
                m.ya = m.jump_time as f32 * m.y_jump_speed;
                m.jump_time -= 1;
            }
        } else {
            m.jump_time = 0;
        }
        let m = &mut self.mario;
        if keys.left && !m.is_ducking {
            m.xa -= sideways;
            if m.jump_time >= 0 {
                m.facing = -1;
            }
        }
        if keys.right && !m.is_ducking {
            m.xa += sideways;
            if m.jump_time >= 0 {
                m.facing = 1;
            }
        }
        if keys.speed && m.can_shoot && m.is_fire && self.fireballs_on_screen < 2 {
            let fireball = Sprite::fireball(m.x + (m.facing * 6) as f32, m.y - 20.0, m.facing);
            self.add_sprite(map, fireball);
        }
        let m = &mut self.mario;
        m.can_shoot = !keys.speed;
        m.may_jump = m.on_ground && !keys.jump;
        if m.xa.abs() < 0.5 {
            m.xa = 0.0;
        }
        m.on_ground = false;
        let xa = m.xa;
        self.move_by(map, Who::Mario, xa, 0.0);
        let ya = self.mario.ya;
        self.move_by(map, Who::Mario, 0.0, ya);
        let m = &mut self.mario;
        if m.x < 0.0 {
            m.x = 0.0;
            m.xa = 0.0;
        }
        if m.x > (map.exit_tile.0 * 16) as f32 {
            m.x = (map.exit_tile.0 * 16) as f32;
            m.xa = 0.0;
            self.status = Status::Win;
        }
        let m = &mut self.mario;
        m.ya *= 0.85;
        m.xa *= INERTIA;
        if !m.on_ground {
            m.ya += 3.0;
        }
    }

    /// `Mario.stomp` (of an enemy, a shell or a bullet bill at `target_y`): the player is put on
    /// it and bounces.
    fn stomp(&mut self, map: &Map, target_y: f32) {
        if !self.mario.alive {
            return;
        }
        let dy = target_y - self.mario.y;
        self.move_by(map, Who::Mario, 0.0, dy);
        let m = &mut self.mario;
        m.x_jump_speed = 0.0;
        m.y_jump_speed = -1.9;
        m.jump_time = 8;
        m.ya = m.jump_time as f32 * m.y_jump_speed;
        m.on_ground = false;
        m.invulnerable = 1;
    }

    /// `Mario.getHurt` by a sprite of `kind`: a big player shrinks (fire to big, big to small),
    /// a small one dies.
    fn hurt(&mut self, kind: SpriteKind) {
        let m = &mut self.mario;
        if m.invulnerable > 0 || !m.alive {
            return;
        }
        if m.is_large {
            self.pause = POWER_PAUSE;
            if m.is_fire {
                m.is_fire = false;
            } else {
                m.is_large = false;
            }
            m.invulnerable = 32;
        } else {
            self.status = Status::Lose;
            m.alive = false;
            self.killer = Some(kind);
        }
    }

    /// `Mario.getMushroom` / `getFlower` / `collect1Up`.
    fn power_up(&mut self, kind: SpriteKind) {
        if !self.mario.alive {
            return;
        }
        match kind {
            SpriteKind::Mushroom if !self.mario.is_large => {
                self.pause = POWER_PAUSE;
                self.mario.is_large = true;
            }
            SpriteKind::FireFlower if !self.mario.is_fire => {
                self.pause = POWER_PAUSE;
                self.mario.is_fire = true;
                self.mario.is_large = true;
            }
            SpriteKind::LifeMushroom => self.lives += 1,
            _ => self.collect_coin(),
        }
    }

    /// The player's box against a sprite's: the framework's `xMarioD`, `yMarioD` test with the
    /// sprite's horizontal reach.
    fn touches_mario(&self, i: usize, reach: f32) -> bool {
        let (s, m) = (&self.sprites[i], &self.mario);
        let (xd, yd) = (m.x - s.x, m.y - s.y);
        xd > -reach && xd < reach && yd > -s.height as f32 && yd < m.height as f32
    }

    /// Whether the player is coming down on sprite `i` (a stomp, not a hurt).
    fn stomps(&self, i: usize) -> bool {
        let (s, m) = (&self.sprites[i], &self.mario);
        m.ya > 0.0 && m.y - s.y <= 0.0 && (!m.on_ground || !m.was_on_ground)
    }

    /// `update()` of sprite `i`'s class.
    pub(crate) fn update_sprite(&mut self, map: &Map, i: usize) {
        let s = &mut self.sprites[i];
        match s.kind {
            SpriteKind::Enemy(EnemyType::Flower) => {
                if s.ya > 0.0 {
                    if s.y >= s.y_start {
                        s.y = s.y_start;
                        let xd = int((self.mario.x - s.x).abs());
                        s.life += 1;
                        if s.life > 40 && xd > 24 {
                            s.life = 0;
                            s.ya = -1.0;
                        }
                    }
                } else if s.ya < 0.0 && s.y_start - s.y > 20.0 {
                    s.y = s.y_start - 20.0;
                    s.life += 1;
                    if s.life > 40 {
                        s.life = 0;
                        s.ya = 1.0;
                    }
                }
                s.y += s.ya;
            }
            SpriteKind::Enemy(_) => {
                self.walk(map, i, 1.75);
                let s = &mut self.sprites[i];
                s.ya *= if s.winged { 0.95 } else { 0.85 };
                s.xa *= INERTIA;
                if !s.on_ground {
                    s.ya += if s.winged { 0.6 } else { 2.0 };
                } else if s.winged {
                    s.ya = -10.0;
                }
            }
            SpriteKind::Shell { .. } => {
                if s.xa > 2.0 {
                    s.facing = 1;
                }
                if s.xa < -2.0 {
                    s.facing = -1;
                }
                s.xa = s.facing as f32 * 11.0;
                if s.facing != 0 {
                    self.check_shell(i);
                }
                let xa = self.sprites[i].xa;
                if !self.move_by(map, Who::Sprite(i), xa, 0.0) {
                    self.sprites[i].facing = -self.sprites[i].facing;
                }
                self.fall(map, i, 0.85, 2.0);
            }
            SpriteKind::BulletBill => {
                s.xa = s.facing as f32 * 4.0;
                s.x += s.xa;
            }
            SpriteKind::Fireball => {
                if s.xa > 2.0 {
                    s.facing = 1;
                }
                if s.xa < -2.0 {
                    s.facing = -1;
                }
                s.xa = s.facing as f32 * 8.0;
                self.check_fireball(i);
                let xa = self.sprites[i].xa;
                if !self.move_by(map, Who::Sprite(i), xa, 0.0) {
                    self.sprites[i].alive = false;
                    return;
                }
                self.sprites[i].on_ground = false;
                let ya = self.sprites[i].ya;
                self.move_by(map, Who::Sprite(i), 0.0, ya);
                let s = &mut self.sprites[i];
                if s.on_ground {
                    s.ya = -10.0;
                }
                s.ya *= 0.95;
                s.xa *= INERTIA;
                if !s.on_ground {
                    s.ya += 1.5;
                }
            }
            SpriteKind::Mushroom | SpriteKind::LifeMushroom => {
                if s.life < 9 {
                    s.y -= 1.0;
                    s.life += 1;
                    return;
                }
                self.walk(map, i, 1.75);
                self.finish_fall(i, 0.85, 2.0);
            }
            SpriteKind::FireFlower => {
                s.life += 1;
                if s.life < 9 {
                    s.y -= 1.0;
                }
            }
        }
    }

    /// The walk of enemies and mushrooms: face the way it moves, move at `speed`, turn at a
    /// wall, then fall.
    fn walk(&mut self, map: &Map, i: usize, speed: f32) {
        let s = &mut self.sprites[i];
        if s.xa > 2.0 {
            s.facing = 1;
        }
        if s.xa < -2.0 {
            s.facing = -1;
        }
        s.xa = s.facing as f32 * speed;
        let xa = s.xa;
        if !self.move_by(map, Who::Sprite(i), xa, 0.0) {
            self.sprites[i].facing = -self.sprites[i].facing;
        }
        self.sprites[i].on_ground = false;
        let ya = self.sprites[i].ya;
        self.move_by(map, Who::Sprite(i), 0.0, ya);
    }

    /// A shell's vertical move and its slowing and gravity.
    fn fall(&mut self, map: &Map, i: usize, drag: f32, gravity: f32) {
        self.sprites[i].on_ground = false;
        let ya = self.sprites[i].ya;
        self.move_by(map, Who::Sprite(i), 0.0, ya);
        self.finish_fall(i, drag, gravity);
    }

    /// Drag, inertia and gravity after a sprite's moves.
    fn finish_fall(&mut self, i: usize, drag: f32, gravity: f32) {
        let s = &mut self.sprites[i];
        s.ya *= drag;
        s.xa *= INERTIA;
        if !s.on_ground {
            s.ya += gravity;
        }
    }

    /// `collideCheck()` of sprite `i`'s class: what touching the player does.
    pub(crate) fn collide_check(&mut self, map: &Map, i: usize) {
        let kind = self.sprites[i].kind;
        match kind {
            SpriteKind::Enemy(enemy) => {
                let reach = (self.sprites[i].width * 2 + 4) as f32;
                if !self.touches_mario(i, reach) {
                    return;
                }
                let stompable = !matches!(
                    enemy,
                    EnemyType::Spiky | EnemyType::SpikyWinged | EnemyType::Flower
                );
                if stompable && self.stomps(i) {
                    let s = self.sprites[i];
                    self.stomp(map, s.y - (s.height / 2) as f32);
                    let s = self.sprites[i];
                    if s.winged {
                        self.sprites[i].winged = false;
                        self.sprites[i].ya = 0.0;
                    } else {
                        let green = match enemy {
                            EnemyType::GreenKoopa | EnemyType::GreenKoopaWinged => Some(true),
                            EnemyType::RedKoopa | EnemyType::RedKoopaWinged => Some(false),
                            _ => None,
                        };
                        if let Some(green) = green {
                            self.add_sprite(map, Sprite::shell(green, s.x, s.y, s.template));
                        }
                        self.sprites[i].alive = false;
                    }
                } else {
                    self.hurt(kind);
                }
            }
            SpriteKind::Shell { .. } => {
                if !self.touches_mario(i, 16.0) {
                    return;
                }
                if self.stomps(i) {
                    let s = self.sprites[i];
                    self.stomp(map, s.y - (s.height / 2) as f32);
                    let facing = self.mario.facing;
                    let s = &mut self.sprites[i];
                    if s.facing != 0 {
                        s.xa = 0.0;
                        s.facing = 0;
                    } else {
                        s.facing = facing;
                    }
                } else if self.sprites[i].facing != 0 {
                    self.hurt(kind);
                } else {
                    // A kick.
                    if self.mario.alive {
                        self.mario.invulnerable = 1;
                    }
                    self.sprites[i].facing = self.mario.facing;
                }
            }
            SpriteKind::BulletBill => {
                if !self.touches_mario(i, 16.0) {
                    return;
                }
                if self.stomps(i) {
                    let s = self.sprites[i];
                    self.stomp(map, s.y - (s.height / 2) as f32);
                    self.sprites[i].alive = false;
                } else {
                    self.hurt(kind);
                }
            }
            SpriteKind::Mushroom | SpriteKind::LifeMushroom | SpriteKind::FireFlower => {
                if self.touches_mario(i, 16.0) {
                    self.power_up(kind);
                    self.sprites[i].alive = false;
                }
            }
            SpriteKind::Fireball => {}
        }
    }

    /// `bumpCheck(xTile, yTile)`: a sprite standing on a bumped block is knocked off it
    /// (enemies die; shells and mushrooms jump).
    pub(crate) fn bump_check(&mut self, i: usize, x_tile: i32, y_tile: i32) {
        let facing = self.mario.facing;
        let s = &mut self.sprites[i];
        if !s.alive {
            return;
        }
        let on_it = s.x + s.width as f32 > (x_tile * 16) as f32
            && s.x - (s.width as f32) < (x_tile * 16 + 16) as f32
            && y_tile == int((s.y - 1.0) / 16.0);
        if !on_it {
            return;
        }
        match s.kind {
            SpriteKind::Enemy(_) => {
                s.xa = (-facing * 2) as f32;
                s.ya = -5.0;
                s.alive = false;
            }
            SpriteKind::Shell { .. } | SpriteKind::Mushroom | SpriteKind::LifeMushroom => {
                s.facing = -facing;
                s.ya = -10.0;
            }
            _ => {}
        }
    }

    /// `shellCollideCheck(shell)` of sprite `i`: whether the moving shell killed it.
    pub(crate) fn shell_collide_check(&mut self, i: usize, shell: usize) -> bool {
        let sh = self.sprites[shell];
        let s = &mut self.sprites[i];
        if !s.alive || !s.hit_by(sh.x, sh.y, sh.height) {
            return false;
        }
        match s.kind {
            SpriteKind::Enemy(_) => {
                s.xa = (sh.facing * 2) as f32;
                s.ya = -5.0;
                s.alive = false;
                true
            }
            SpriteKind::Shell { .. } => {
                s.alive = false;
                self.sprites[shell].alive = false;
                true
            }
            SpriteKind::BulletBill => {
                s.alive = false;
                true
            }
            _ => false,
        }
    }

    /// `fireballCollideCheck(fireball)` of sprite `i`: whether the fireball hit it (and is
    /// spent); what it kills dies.
    pub(crate) fn fireball_collide_check(&mut self, i: usize, fireball: usize) -> bool {
        let fb = self.sprites[fireball];
        let s = &mut self.sprites[i];
        if !s.alive || !s.hit_by(fb.x, fb.y, fb.height) {
            return false;
        }
        match s.kind {
            SpriteKind::Enemy(EnemyType::Spiky | EnemyType::SpikyWinged) => true,
            SpriteKind::Enemy(_) => {
                s.xa = (fb.facing * 2) as f32;
                s.ya = -5.0;
                s.alive = false;
                true
            }
            SpriteKind::Shell { .. } => {
                if s.facing == 0 {
                    s.xa = (fb.facing * 2) as f32;
                    s.ya = -5.0;
                    s.alive = false;
                }
                true
            }
            SpriteKind::BulletBill => true,
            _ => false,
        }
    }
}
