//! The world's tick (`MarioWorld.update`): the timer, the camera, sprites leaving the screen,
//! enemies spawned by the camera, bullet bills, every sprite's update and collision checks, the
//! shells' and fireballs' checks, then the sprites added during the tick put first in the list.
//! And what sprites do to the level: bumps, broken bricks, taken coins.

use super::map::{feature, features, int, EnemyType, Map, ScanEvent, MAX_CHANGEABLE, TILE_PX};
use super::sprites::{Keys, Mario, Sprite, SpriteKind};

/// The framework's screen, in pixels (`MarioGame.width`, `height`): the camera's view.
pub const SCREEN_PX: i32 = 256;
/// Milliseconds of the framework's timer one tick takes (`currentTimer -= 30`).
pub const TICK_MS: i32 = 30;
/// Sprites (besides the player) the state holds. The framework's list is unbounded; enemies
/// live only near the camera, so a level needs far fewer. One added past this is dropped and
/// [`World::overflowed`] says so.
pub const MAX_SPRITES: usize = 40;
/// Shells and fireballs whose hits are checked at the end of a tick.
const MAX_CHECKS: usize = 16;

/// How the game stands (`GameStatus`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Status {
    /// Still playing.
    Running,
    /// The player passed the exit.
    Win,
    /// The player died (hurt while small, or fell out of the level).
    Lose,
    /// The timer ran out.
    TimeOut,
}

/// This tick's scan: its rows, and the previous tick's cells (x0, x1, y0, y1).
struct Scan {
    rows: (i32, i32),
    previous: [i32; 4],
}

/// A sprite a tick refers to: the player or a slot of the sprite list.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Who {
    Mario,
    Sprite(usize),
}

/// The whole moving state of a game: `Copy`, so that a planner branches it by assignment.
#[derive(Clone, Copy, Debug)]
pub struct World {
    /// The player.
    pub mario: Mario,
    /// The sprite list without the player, in the framework's order (the player is always
    /// last there: sprites added in a tick go to the front). During a tick, slots from
    /// `listed` on hold the sprites added in it (the framework's `addedSprites`).
    pub(crate) sprites: [Sprite; MAX_SPRITES],
    pub(crate) listed: u8,
    pub(crate) count: u8,
    /// Ticks played (`currentTick`); pauses do not count.
    pub tick: i32,
    /// Milliseconds left (`currentTimer`); 0 or less: no limit.
    pub timer: i32,
    /// Ticks the game stays frozen after a change of power (`pauseTimer`).
    pub pause: i32,
    /// The camera's left edge, in pixels.
    pub camera_x: f32,
    /// The camera's top edge, in pixels.
    pub camera_y: f32,
    /// Fireballs on the screen at the start of the tick (two at most may fly).
    pub(crate) fireballs_on_screen: i32,
    /// How the game stands.
    pub status: Status,
    /// Coins taken.
    pub coins: i32,
    /// Lives won (a 1-up, or 100 coins).
    pub lives: i32,
    changed: [u64; MAX_CHANGEABLE / 64],
    /// The cells the previous tick scanned for templates (x0, x1, y0, y1; x0 > x1: none), which
    /// is what the framework's `lastSpawnTime` comparison asks.
    previous_scan: [i32; 4],
    shells: [u8; MAX_CHECKS],
    shell_count: u8,
    fireballs: [u8; MAX_CHECKS],
    fireball_count: u8,
    /// What hurt the player to death, if something did (not the framework's: for the lab's
    /// outcome tables).
    pub killer: Option<SpriteKind>,
    /// Whether a sprite was ever dropped because the list was full (a game that no longer
    /// matches the framework's).
    pub overflowed: bool,
}

impl World {
    /// A game as the framework's `MarioGame` starts one: the player on the start tile,
    /// `power` 0 small, 1 big, 2 fire, `seconds` on the timer (0: no limit), and the one
    /// update with no buttons that the framework runs before the player's first tick.
    pub fn new(map: &Map, power: u8, seconds: i32) -> World {
        let (sx, sy) = map.start_tile;
        let mut mario = Mario::new((sx * TILE_PX) as f32, (sy * TILE_PX) as f32);
        mario.is_large = power > 0;
        mario.is_fire = power > 1;
        let mut world = World {
            mario,
            sprites: [Sprite::EMPTY; MAX_SPRITES],
            listed: 0,
            count: 0,
            tick: 0,
            timer: 1000 * seconds,
            pause: 0,
            camera_x: 0.0,
            camera_y: 0.0,
            fireballs_on_screen: 0,
            status: Status::Running,
            coins: 0,
            lives: 0,
            changed: [0; MAX_CHANGEABLE / 64],
            previous_scan: [1, 0, 1, 0],
            shells: [0; MAX_CHECKS],
            shell_count: 0,
            fireballs: [0; MAX_CHECKS],
            fireball_count: 0,
            killer: None,
            overflowed: false,
        };
        world.tick(map, Keys::default());
        world
    }

    /// The sprites besides the player, in the framework's list order.
    pub fn sprites(&self) -> &[Sprite] {
        &self.sprites[..self.count as usize]
    }

    /// The player's power: 0 small, 1 big, 2 fire.
    pub fn mode(&self) -> u8 {
        u8::from(self.mario.is_large) + u8::from(self.mario.is_fire)
    }

    /// The tile id at a cell now (`MarioLevel.getBlock`: x clamped to the level, rows outside
    /// it empty).
    #[inline]
    pub fn block(&self, map: &Map, x: i32, y: i32) -> u8 {
        map.block(&self.changed, x, y)
    }

    /// `MarioLevel.setBlock` for the only changes a game makes (a tile becomes what
    /// [`Map::changeable`] says); cells outside the level are left alone.
    fn change_block(&mut self, map: &Map, x: i32, y: i32) {
        if let Some((bit, _)) = map.changeable(x, y) {
            self.changed[bit / 64] |= 1 << (bit % 64);
        }
    }

    /// `MarioLevel.isBlocking`.
    #[inline(always)]
    pub(crate) fn level_blocks(&self, map: &Map, x: i32, y: i32, _xa: f32, ya: f32) -> bool {
        let f = features(self.block(map, x, y));
        f & feature::BLOCK_ALL != 0
            || (ya < 0.0 && f & feature::BLOCK_UPPER != 0)
            || (ya > 0.0 && f & feature::BLOCK_LOWER != 0)
    }

    /// One tick (`MarioWorld.update(actions)`) under `keys`.
    pub fn tick(&mut self, map: &Map, keys: Keys) {
        if self.status != Status::Running {
            return;
        }
        if self.pause > 0 {
            self.pause -= 1;
            return;
        }
        if self.timer > 0 {
            self.timer -= TICK_MS;
            if self.timer <= 0 {
                self.timer = 0;
                self.status = Status::TimeOut;
                self.mario.alive = false;
                return;
            }
        }
        self.tick += 1;
        let (screen, width_px, height_px) = (SCREEN_PX as f32, map.width_px(), map.height_px());
        self.camera_x = self.mario.x - (SCREEN_PX / 2) as f32;
        if self.camera_x + screen > width_px as f32 {
            self.camera_x = (width_px - SCREEN_PX) as f32;
        }
        if self.camera_x < 0.0 {
            self.camera_x = 0.0;
        }
        self.camera_y = self.mario.y - (SCREEN_PX / 2) as f32;
        if self.camera_y + screen > height_px as f32 {
            self.camera_y = (height_px - SCREEN_PX) as f32;
        }
        if self.camera_y < 0.0 {
            self.camera_y = 0.0;
        }

        self.listed = self.count;
        self.shell_count = 0;
        self.fireball_count = 0;
        // Sprites off the screen (or fallen out of the level) are removed; the player's leaving
        // loses the game.
        self.fireballs_on_screen = 0;
        let (left, right, bottom) = (
            self.camera_x - 64.0,
            self.camera_x + screen + 64.0,
            (height_px + 32) as f32,
        );
        for i in 0..self.listed as usize {
            let s = &mut self.sprites[i];
            if s.x < left || s.x > right || s.y > bottom {
                s.alive = false;
                continue;
            }
            if s.kind == SpriteKind::Fireball {
                self.fireballs_on_screen += 1;
            }
        }
        if self.mario.x < left || self.mario.x > right || self.mario.y > bottom {
            self.status = Status::Lose;
            self.mario.alive = false;
        }

        self.spawn(map);

        self.mario.keys = keys;
        for i in 0..self.listed as usize {
            if self.sprites[i].alive {
                self.update_sprite(map, i);
            }
        }
        if self.mario.alive {
            self.update_mario(map);
        }
        for i in 0..self.listed as usize {
            if self.sprites[i].alive {
                self.collide_check(map, i);
            }
        }

        for k in 0..self.shell_count as usize {
            let shell = self.shells[k] as usize;
            for i in 0..self.listed as usize {
                if i != shell
                    && self.sprites[shell].alive
                    && self.sprites[i].alive
                    && self.shell_collide_check(i, shell)
                {
                    self.sprites[i].alive = false;
                }
            }
        }
        for k in 0..self.fireball_count as usize {
            let fireball = self.fireballs[k] as usize;
            for i in 0..self.listed as usize {
                if i != fireball
                    && self.sprites[fireball].alive
                    && self.sprites[i].alive
                    && self.fireball_collide_check(i, fireball)
                {
                    self.sprites[fireball].alive = false;
                }
            }
        }

        // The added sprites go to the front of the list; the removed leave it.
        let (listed, count) = (self.listed as usize, self.count as usize);
        let mut kept = 0;
        for i in 0..listed {
            if self.sprites[i].alive {
                self.sprites[kept] = self.sprites[i];
                kept += 1;
            }
        }
        let mut end = kept;
        for i in listed..count {
            if self.sprites[i].alive {
                self.sprites[end] = self.sprites[i];
                end += 1;
            }
        }
        self.sprites[..end].rotate_right(end - kept);
        self.count = end as u8;
        self.listed = self.count;
    }

    /// Enemies of templates the camera reaches, unless theirs is alive or the camera already
    /// reached them last tick; bullet bills from cannons every 100 ticks.
    fn spawn(&mut self, map: &Map) {
        let x0 = int(self.camera_x) / TILE_PX - 1;
        let x1 = int(self.camera_x + SCREEN_PX as f32) / TILE_PX + 1;
        let y0 = int(self.camera_y) / TILE_PX - 1;
        let y1 = int(self.camera_y + SCREEN_PX as f32) / TILE_PX + 1;
        // Only templates and cannons do anything, so only their cells are visited, in the
        // framework's order (column by column, top to bottom). Columns outside the level read
        // the nearest edge's cannons, as `getBlock` clamps x, and spawn no templates.
        let scan = Scan {
            rows: (y0, y1),
            previous: self.previous_scan,
        };
        let last = map.width() - 1;
        for x in x0..=x1.min(-1) {
            for event in map.scan_events(0, 0) {
                self.scan_cell(map, x, event, false, &scan);
            }
        }
        let (from, to) = (x0.max(0), x1.min(last));
        if from <= to {
            for event in map.scan_events(from, to) {
                self.scan_cell(map, event.x, event, true, &scan);
            }
        }
        for x in x0.max(last + 1)..=x1 {
            for event in map.scan_events(last, last) {
                self.scan_cell(map, x, event, false, &scan);
            }
        }
        self.previous_scan = [x0, x1, y0, y1];
    }

    /// What the scan does at a template or cannon found at column `x` (`inside` the level: a
    /// template may spawn there).
    #[inline(always)]
    fn scan_cell(&mut self, map: &Map, x: i32, event: &ScanEvent, inside: bool, scan: &Scan) {
        let y = event.y;
        if y < scan.rows.0 || y > scan.rows.1 {
            return;
        }
        let centre = (x * TILE_PX + 8) as f32;
        let mut dir = 0;
        if centre > self.mario.x + 16.0 {
            dir = -1;
        }
        if centre < self.mario.x - 16.0 {
            dir = 1;
        }
        if let (Some((template, kind)), true) = (event.template, inside) {
            let found = self.sprites[..self.listed as usize]
                .iter()
                .any(|s| s.template == template);
            let [px0, px1, py0, py1] = scan.previous;
            let scanned_last_tick = (px0..=px1).contains(&x) && (py0..=py1).contains(&y);
            if !found && !scanned_last_tick {
                let sprite = match kind {
                    EnemyType::Flower => {
                        Sprite::flower((x * TILE_PX + 17) as f32, (y * TILE_PX + 18) as f32)
                    }
                    _ => Sprite::enemy(
                        kind,
                        (x * TILE_PX + 8) as f32,
                        (y * TILE_PX + 15) as f32,
                        dir,
                    ),
                };
                self.add_sprite(map, Sprite { template, ..sprite });
            }
        }
        if dir != 0 && event.cannon && self.tick % 100 == 0 {
            let bill = Sprite::bullet_bill(
                (x * TILE_PX + 8 + dir * 8) as f32,
                (y * TILE_PX + 15) as f32,
                dir,
            );
            self.add_sprite(map, bill);
        }
    }

    /// `MarioWorld.addSprite`: the sprite joins the added ones and takes its first update now.
    pub(crate) fn add_sprite(&mut self, map: &Map, sprite: Sprite) {
        let i = self.count as usize;
        if i == MAX_SPRITES {
            self.overflowed = true;
            return;
        }
        self.sprites[i] = sprite;
        self.count += 1;
        self.update_sprite(map, i);
    }

    /// `MarioWorld.checkShellCollide`.
    pub(crate) fn check_shell(&mut self, i: usize) {
        if (self.shell_count as usize) < MAX_CHECKS {
            self.shells[self.shell_count as usize] = i as u8;
            self.shell_count += 1;
        } else {
            self.overflowed = true;
        }
    }

    /// `MarioWorld.checkFireballCollide`.
    pub(crate) fn check_fireball(&mut self, i: usize) {
        if (self.fireball_count as usize) < MAX_CHECKS {
            self.fireballs[self.fireball_count as usize] = i as u8;
            self.fireball_count += 1;
        } else {
            self.overflowed = true;
        }
    }

    /// `MarioWorld.bump`: a block hit from below (by the player's head or a shell's side).
    pub(crate) fn bump(&mut self, map: &Map, x: i32, y: i32, can_break_bricks: bool) {
        let f = features(self.block(map, x, y));
        if f & feature::BUMPABLE != 0 {
            self.bump_into(map, x, y - 1);
            self.change_block(map, x, y);
            let (px, py) = ((x * TILE_PX + 9) as f32, (y * TILE_PX + 8) as f32);
            if f & feature::SPECIAL != 0 {
                let item = if self.mario.is_large {
                    Sprite::fire_flower(px, py)
                } else {
                    Sprite::mushroom(SpriteKind::Mushroom, px, py)
                };
                self.add_sprite(map, item);
            } else if f & feature::LIFE != 0 {
                self.add_sprite(map, Sprite::mushroom(SpriteKind::LifeMushroom, px, py));
            } else {
                self.collect_coin();
            }
        }
        if f & feature::BREAKABLE != 0 {
            self.bump_into(map, x, y - 1);
            if can_break_bricks {
                self.change_block(map, x, y);
            }
        }
    }

    /// `MarioWorld.bumpInto`: what stands on a bumped block: a coin is taken, sprites are hit.
    fn bump_into(&mut self, map: &Map, x: i32, y: i32) {
        if features(self.block(map, x, y)) & feature::PICKABLE != 0 {
            self.collect_coin();
            self.change_block(map, x, y);
        }
        for i in 0..self.listed as usize {
            self.bump_check(i, x, y);
        }
    }

    /// A probe of a moving sprite (`isBlocking` of each sprite class): its own cell never
    /// blocks; the player takes coins it touches and bumps what blocks its head; a sliding
    /// shell bumps what blocks its side.
    /// `own` is the cell of the sprite's position, which no probe changes.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn probe(
        &mut self,
        map: &Map,
        who: Who,
        own: (i32, i32),
        px: f32,
        py: f32,
        xa: f32,
        ya: f32,
    ) -> bool {
        let (xt, yt) = (int(px / 16.0), int(py / 16.0));
        if (xt, yt) == own {
            return false;
        }
        let f = features(self.block(map, xt, yt));
        let blocking = f & feature::BLOCK_ALL != 0
            || (ya < 0.0 && f & feature::BLOCK_UPPER != 0)
            || (ya > 0.0 && f & feature::BLOCK_LOWER != 0);
        match who {
            Who::Mario => {
                if f & feature::PICKABLE != 0 {
                    self.collect_coin();
                    self.change_block(map, xt, yt);
                }
                if blocking && ya < 0.0 {
                    let large = self.mario.is_large;
                    self.bump(map, xt, yt, large);
                }
            }
            Who::Sprite(i) => {
                if matches!(self.sprites[i].kind, SpriteKind::Shell { .. })
                    && blocking
                    && ya == 0.0
                    && xa != 0.0
                {
                    self.bump(map, xt, yt, true);
                }
            }
        }
        blocking
    }

    fn position(&self, who: Who) -> (f32, f32) {
        match who {
            Who::Mario => (self.mario.x, self.mario.y),
            Who::Sprite(i) => (self.sprites[i].x, self.sprites[i].y),
        }
    }

    /// `move(xa, ya)` of every sprite class that collides with the level (all but the bullet
    /// bill): steps of at most 8 pixels, probes at the box's corners and middle, snapped to the
    /// tile edge on a hit.
    pub(crate) fn move_by(&mut self, map: &Map, who: Who, mut xa: f32, mut ya: f32) -> bool {
        while xa > 8.0 {
            if !self.move_by(map, who, 8.0, 0.0) {
                return false;
            }
            xa -= 8.0;
        }
        while xa < -8.0 {
            if !self.move_by(map, who, -8.0, 0.0) {
                return false;
            }
            xa += 8.0;
        }
        while ya > 8.0 {
            if !self.move_by(map, who, 0.0, 8.0) {
                return false;
            }
            ya -= 8.0;
        }
        while ya < -8.0 {
            if !self.move_by(map, who, 0.0, -8.0) {
                return false;
            }
            ya += 8.0;
        }
        let (x, y) = self.position(who);
        let own = (int(x / 16.0), int(y / 16.0));
        let (width, height, avoid_cliffs, on_ground) = match who {
            Who::Mario => (self.mario.width, self.mario.height, false, false),
            Who::Sprite(i) => {
                let s = &self.sprites[i];
                (s.width, s.height, s.kind.avoids_cliffs(), s.on_ground)
            }
        };
        let (w, h, half) = (width as f32, height as f32, (height / 2) as f32);
        let mut collide = false;
        if ya > 0.0 {
            collide = self.probe(map, who, own, x + xa - w, y + ya, xa, 0.0)
                || self.probe(map, who, own, x + xa + w, y + ya, xa, 0.0)
                || self.probe(map, who, own, x + xa - w, y + ya + 1.0, xa, ya)
                || self.probe(map, who, own, x + xa + w, y + ya + 1.0, xa, ya);
        }
        if ya < 0.0 {
            collide = self.probe(map, who, own, x + xa, y + ya - h, xa, ya)
                || self.probe(map, who, own, x + xa - w, y + ya - h, xa, ya)
                || self.probe(map, who, own, x + xa + w, y + ya - h, xa, ya);
        }
        if xa > 0.0 {
            collide |= self.probe(map, who, own, x + xa + w, y + ya - h, xa, ya);
            collide |= self.probe(map, who, own, x + xa + w, y + ya - half, xa, ya);
            collide |= self.probe(map, who, own, x + xa + w, y + ya, xa, ya);
            if avoid_cliffs
                && on_ground
                && !self.level_blocks(map, int((x + xa + w) / 16.0), int(y / 16.0 + 1.0), xa, 1.0)
            {
                collide = true;
            }
        }
        if xa < 0.0 {
            collide |= self.probe(map, who, own, x + xa - w, y + ya - h, xa, ya);
            collide |= self.probe(map, who, own, x + xa - w, y + ya - half, xa, ya);
            collide |= self.probe(map, who, own, x + xa - w, y + ya, xa, ya);
            if avoid_cliffs
                && on_ground
                && !self.level_blocks(map, int((x + xa - w) / 16.0), int(y / 16.0 + 1.0), xa, 1.0)
            {
                collide = true;
            }
        }
        let (mut x, mut y) = self.position(who);
        if !collide {
            x += xa;
            y += ya;
            self.set_position(who, x, y);
            return true;
        }
        if xa < 0.0 {
            x = (int((x - w) / 16.0) * 16 + width) as f32;
            self.set_xa(who, 0.0);
        }
        if xa > 0.0 {
            x = (int((x + w) / 16.0 + 1.0) * 16 - width - 1) as f32;
            self.set_xa(who, 0.0);
        }
        if ya < 0.0 {
            y = (int((y - h) / 16.0) * 16 + height) as f32;
            match who {
                Who::Mario => {
                    self.mario.jump_time = 0;
                    self.mario.ya = 0.0;
                }
                Who::Sprite(i) => self.sprites[i].ya = 0.0,
            }
        }
        if ya > 0.0 {
            match who {
                Who::Mario => {
                    y = (int((y - 1.0) / 16.0 + 1.0) * 16 - 1) as f32;
                    self.mario.on_ground = true;
                }
                Who::Sprite(i) => {
                    y = (int(y / 16.0 + 1.0) * 16 - 1) as f32;
                    self.sprites[i].on_ground = true;
                }
            }
        }
        self.set_position(who, x, y);
        false
    }

    fn set_position(&mut self, who: Who, x: f32, y: f32) {
        match who {
            Who::Mario => (self.mario.x, self.mario.y) = (x, y),
            Who::Sprite(i) => (self.sprites[i].x, self.sprites[i].y) = (x, y),
        }
    }

    fn set_xa(&mut self, who: Who, xa: f32) {
        match who {
            Who::Mario => self.mario.xa = xa,
            Who::Sprite(i) => self.sprites[i].xa = xa,
        }
    }

    /// `Mario.collectCoin`: a life every 100 coins.
    pub(crate) fn collect_coin(&mut self) {
        if !self.mario.alive {
            return;
        }
        self.coins += 1;
        if self.coins % 100 == 0 {
            self.lives += 1;
        }
    }
}
