//! Drawing the Rapier game: 20 tiles of the stage around the player, 16 pixels a tile, every
//! body at its pose: the player (a cap, and taller when big), walkers, shelled walkers and
//! shells, crates with their boards, planks tilted as their bodies are (a seesaw's on its post,
//! a bridge's reddening once stood on), spring pads on their coils, boulders round, ramps as
//! wedges; a HUD with the distance, the time left and the coins.

use rapier2d::prelude::*;

use super::stage::{Object, Rising, Stage};
use super::world::{
    enemy_half_extents, player_half_extents, EnemyState, PlankKind, Power, World, STEPS_PER_SECOND,
};
use crate::draw::{
    Image, Rgb, BLACK, BRICK, COIN, FLAG, GROUND, GROUND_DARK, HARD, HUD_HEIGHT, PIPE, PIPE_LIGHT,
    POLE, QUESTION, SCREEN_COLUMNS, SKY, USED, WHITE,
};
use crate::tile::Tile;

/// Pixels a tile.
pub const TILE_PX: i64 = 16;
const WOOD: Rgb = [176, 118, 60];
const WOOD_DARK: Rgb = [110, 70, 30];
const PLANK: Rgb = [214, 170, 100];
const PLANK_FALLING: Rgb = [220, 90, 60];
const STONE: Rgb = [120, 120, 128];
const STONE_DARK: Rgb = [70, 70, 78];
const SPRING: Rgb = [230, 40, 160];
const WALKER: Rgb = [150, 75, 0];
const SHELLED: Rgb = [0, 150, 0];
const SHELL: Rgb = [0, 100, 0];
const PLAYER: Rgb = [200, 36, 0];
const PLAYER_BODY: Rgb = [40, 60, 200];

/// A view onto the world: the left edge in tiles, the stage's height.
struct View {
    left: f32,
    height: f32,
}

impl View {
    /// Pixel of a world point (y up in the world, down on screen).
    fn px(&self, x: f32, y: f32) -> (f32, f32) {
        (
            (x - self.left) * TILE_PX as f32,
            HUD_HEIGHT as f32 + (self.height - y) * TILE_PX as f32,
        )
    }
}

/// Fills the convex polygon `points` (pixels, in order).
fn polygon(img: &mut Image, points: &[(f32, f32)], colour: Rgb) {
    let (y0, y1) = points
        .iter()
        .fold((f32::MAX, f32::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
    for py in y0.floor().max(0.0) as i64..=y1.ceil().min(img.height as f32) as i64 {
        let y = py as f32 + 0.5;
        let (mut lo, mut hi) = (f32::MAX, f32::MIN);
        for k in 0..points.len() {
            let (a, b) = (points[k], points[(k + 1) % points.len()]);
            if (a.1 <= y) != (b.1 <= y) {
                let x = a.0 + (y - a.1) / (b.1 - a.1) * (b.0 - a.0);
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
        if lo <= hi {
            let x0 = lo.round() as i64;
            img.rect(x0, py, hi.round() as i64 - x0, 1, colour);
        }
    }
}

/// A box of half extents `hx`, `hy` at a body's pose, in world units.
fn posed_box(img: &mut Image, view: &View, body: &RigidBody, hx: f32, hy: f32, colour: Rgb) {
    let t = body.translation();
    let (c, s) = (body.rotation().cos(), body.rotation().sin());
    let corners: Vec<(f32, f32)> = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
        .iter()
        .map(|&(u, v)| view.px(t.x + u * c - v * s, t.y + u * s + v * c))
        .collect();
    polygon(img, &corners, colour);
}

fn disc(img: &mut Image, cx: f32, cy: f32, radius: f32, colour: Rgb) {
    let r = radius.ceil() as i64;
    for dy in -r..=r {
        let half = (radius * radius - (dy as f32) * (dy as f32))
            .max(0.0)
            .sqrt();
        if half > 0.0 {
            let x0 = (cx - half).round() as i64;
            img.rect(
                x0,
                (cy + dy as f32) as i64,
                (cx + half).round() as i64 - x0,
                1,
                colour,
            );
        }
    }
}

fn tile(img: &mut Image, x: i64, y: i64, tile: Tile, pole_top: bool) {
    let t = TILE_PX;
    match tile {
        Tile::Ground => {
            img.rect(x, y, t, t, GROUND);
            img.rect(x, y + t - 2, t, 2, GROUND_DARK);
            img.rect(x + t - 2, y, 2, t, GROUND_DARK);
        }
        Tile::Brick => {
            img.rect(x, y, t, t, BRICK);
            img.rect(x, y + 7, t, 1, BLACK);
            img.rect(x + 7, y, 1, 7, BLACK);
            img.rect(x + 3, y + 8, 1, 8, BLACK);
        }
        Tile::Question(_) => {
            img.rect(x, y, t, t, QUESTION);
            img.rect(x + 6, y + 4, 4, 2, GROUND_DARK);
            img.rect(x + 8, y + 6, 2, 3, GROUND_DARK);
            img.rect(x + 7, y + 11, 2, 2, GROUND_DARK);
        }
        Tile::Used => img.rect(x, y, t, t, USED),
        Tile::Hard => {
            img.rect(x, y, t, t, HARD);
            img.rect(x + 3, y + 3, t - 6, t - 6, GROUND_DARK);
        }
        Tile::PipeTopLeft | Tile::PipeLeft => {
            img.rect(x, y, t, t, PIPE);
            img.rect(x + 3, y, 3, t, PIPE_LIGHT);
        }
        Tile::PipeTopRight | Tile::PipeRight => img.rect(x, y, t, t, PIPE),
        Tile::Coin => img.rect(x + 4, y + 2, 8, 12, COIN),
        Tile::Pole => {
            img.rect(x + 7, y, 2, t, POLE);
            if pole_top {
                img.rect(x - 8, y + 2, 15, 10, FLAG);
            }
        }
        _ => {}
    }
}

/// Draws the world as the player sees it, with the HUD on top.
pub fn draw(stage: &Stage, world: &World) -> Image {
    let level = &stage.level;
    let columns = SCREEN_COLUMNS as f32;
    let rows = level.height();
    let width = SCREEN_COLUMNS * TILE_PX as usize;
    let mut img = Image::new(width, HUD_HEIGHT + rows * TILE_PX as usize, SKY);
    let (px, _) = world.player_xy();
    let left = (px - columns / 3.0).clamp(0.0, (level.width() as f32 - columns).max(0.0));
    let view = View {
        left,
        height: world.height,
    };
    let first = left.floor() as i64;
    for r in 0..rows as i64 {
        for c in first..=first + SCREEN_COLUMNS as i64 {
            let mut t = level.tile(c, r);
            if let Tile::Question(_) = t {
                if world
                    .questions
                    .iter()
                    .any(|q| q.0 == (c as usize, r as usize) && q.3)
                {
                    t = Tile::Used;
                }
            }
            if t == Tile::Coin
                && world.coins.iter().any(|&(h, taken)| {
                    let p = world.colliders[h].translation();
                    taken && p.x.floor() as i64 == c && (world.height - p.y).floor() as i64 == r
                })
            {
                continue;
            }
            let (x, y) = view.px(c as f32, world.height - r as f32);
            let pole_top = t == Tile::Pole && level.tile(c, r - 1) != Tile::Pole;
            tile(&mut img, x.round() as i64, y.round() as i64, t, pole_top);
        }
    }
    for object in &stage.objects {
        match *object {
            Object::Ramp {
                column,
                row,
                width,
                height,
                rising,
            } => {
                let (l, r) = (column as f32, (column + width) as f32);
                let bottom = world.height - (row + height) as f32;
                let top = world.height - row as f32;
                let high = match rising {
                    Rising::Left => (l, top),
                    Rising::Right => (r, top),
                };
                let points = [
                    view.px(l, bottom),
                    view.px(r, bottom),
                    view.px(high.0, high.1),
                ];
                polygon(&mut img, &points, STONE);
            }
            Object::Seesaw { column, row, .. } => {
                // The post under the pivot.
                let pivot_y = world.height - row as f32 - 1.0;
                let (x, y) = view.px(column as f32 + 0.5, pivot_y);
                let points = [(x, y), (x - 6.0, y + 14.0), (x + 6.0, y + 14.0)];
                polygon(&mut img, &points, STONE_DARK);
                img.rect(x as i64 - 2, y as i64 + 14, 4, 200, STONE_DARK);
            }
            _ => {}
        }
    }
    for thing in &world.springs {
        let body = &world.bodies[thing.body];
        let t = body.translation();
        let (x, y) = view.px(t.x, t.y);
        // The coil down to the cell's floor.
        let floor = view.px(t.x, t.y.floor()).1;
        let mut yy = y;
        let mut k = 0;
        while yy < floor {
            let dx = if k % 2 == 0 { -5 } else { 3 };
            img.rect(x as i64 + dx, yy as i64, 3, 2, BLACK);
            yy += 2.0;
            k += 1;
        }
        posed_box(&mut img, &view, body, 0.48, 0.12, SPRING);
    }
    for thing in &world.crates {
        let body = &world.bodies[thing.body];
        if !body.is_enabled() && thing.awake {
            continue;
        }
        posed_box(&mut img, &view, body, 0.49, 0.49, WOOD_DARK);
        posed_box(&mut img, &view, body, 0.4, 0.4, WOOD);
        posed_box(&mut img, &view, body, 0.4, 0.06, WOOD_DARK);
    }
    for plank in &world.planks {
        let body = &world.bodies[plank.body];
        if !body.is_enabled() {
            continue;
        }
        let colour = match plank.kind {
            PlankKind::Bridge {
                falling_in: Some(_),
            } => PLANK_FALLING,
            _ => PLANK,
        };
        posed_box(&mut img, &view, body, plank.half_length, 0.15, WOOD_DARK);
        posed_box(&mut img, &view, body, plank.half_length - 0.05, 0.1, colour);
    }
    for thing in &world.boulders {
        let body = &world.bodies[thing.body];
        if !body.is_enabled() && thing.awake {
            continue;
        }
        let t = body.translation();
        let (x, y) = view.px(t.x, t.y);
        disc(&mut img, x, y, 0.48 * TILE_PX as f32, STONE_DARK);
        disc(&mut img, x - 2.0, y - 2.0, 0.3 * TILE_PX as f32, STONE);
        // A mark that turns with it, so rolling shows.
        let a = body.rotation().angle();
        disc(&mut img, x + 4.0 * a.cos(), y - 4.0 * a.sin(), 2.0, BLACK);
    }
    for enemy in &world.enemies {
        let body = &world.bodies[enemy.body];
        if enemy.state == EnemyState::Gone
            || !body.is_enabled() && body.translation().x > left + columns + 1.0
        {
            continue;
        }
        let (hx, hy) = enemy_half_extents(enemy.state);
        match enemy.state {
            EnemyState::Walker(_) => {
                posed_box(&mut img, &view, body, hx, hy, WALKER);
                let t = body.translation();
                let (x, y) = view.px(t.x, t.y);
                img.rect(x as i64 - 4, y as i64 - 3, 2, 3, WHITE);
                img.rect(x as i64 + 2, y as i64 - 3, 2, 3, WHITE);
            }
            EnemyState::Shelled(_) => {
                posed_box(&mut img, &view, body, hx, hy, [240, 200, 120]);
                posed_box(&mut img, &view, body, hx, hy * 0.6, SHELLED);
            }
            EnemyState::Shell | EnemyState::Sliding(_) => {
                posed_box(&mut img, &view, body, hx, hy, SHELL);
                posed_box(&mut img, &view, body, hx * 0.6, hy * 0.3, WHITE);
            }
            EnemyState::Gone => {}
        }
    }
    let body = &world.bodies[world.player.0];
    let (hx, hy) = player_half_extents(world.power);
    let blink = world.invulnerable > 0 && world.invulnerable % 4 < 2;
    if !blink {
        posed_box(&mut img, &view, body, hx, hy, PLAYER_BODY);
        let t = body.translation();
        let (x, y) = view.px(t.x - hx, t.y + hy);
        let cap = if world.power == Power::Big { 8 } else { 5 };
        img.rect(
            x as i64,
            y as i64,
            (2.0 * hx * TILE_PX as f32) as i64,
            cap,
            PLAYER,
        );
    }
    img.rect(0, 0, width as i64, HUD_HEIGHT as i64, BLACK);
    let left_s = world.step_limit.saturating_sub(world.steps) / STEPS_PER_SECOND;
    img.text(
        4,
        4,
        1,
        &format!(
            "D {:.0}  T {}  C {}",
            world.distance() * super::env::UNITS_PER_TILE,
            left_s,
            world.coins_taken
        ),
        WHITE,
    );
    img
}
