//! Drawing the framework's game to an RGBA image: the framework's 256-pixel-wide view at its
//! camera (tiles by kind, sprites as their boxes, the player by power state) and a HUD with
//! distance, time left and coins, in the colours of [`crate::draw`].

use super::map::TILE_PX;
use super::{EnemyType, Map, SpriteKind, World, SCREEN_PX};
use crate::draw::{
    Image, Rgb, BLACK, BRICK, CANNON, COIN, FLAG, GROUND, HARD, HUD_HEIGHT, PIPE, POLE, QUESTION,
    SKY, USED, WHITE,
};

/// The colour of a tile id, `None` for the sky.
fn tile_colour(tile: u8) -> Option<Rgb> {
    Some(match tile {
        1 => GROUND,
        2 => HARD,
        14 => USED,
        43..=46 => HARD,
        18..=21 | 52..=55 => PIPE,
        3..=5 => CANNON,
        6 | 7 | 50 | 51 => BRICK,
        8 | 11 => QUESTION,
        15 => COIN,
        39 | 40 => POLE,
        _ => return None,
    })
}

/// The colour of a sprite.
fn sprite_colour(kind: SpriteKind) -> Rgb {
    match kind {
        SpriteKind::Enemy(EnemyType::Goomba | EnemyType::GoombaWinged) => [150, 75, 0],
        SpriteKind::Enemy(EnemyType::GreenKoopa | EnemyType::GreenKoopaWinged) => [0, 140, 0],
        SpriteKind::Enemy(EnemyType::RedKoopa | EnemyType::RedKoopaWinged) => [200, 0, 0],
        SpriteKind::Enemy(EnemyType::Spiky | EnemyType::SpikyWinged) => [230, 60, 60],
        SpriteKind::Enemy(EnemyType::Flower) => [0, 200, 90],
        SpriteKind::Shell { green: true } => [0, 100, 0],
        SpriteKind::Shell { green: false } => [140, 0, 0],
        SpriteKind::BulletBill => BLACK,
        SpriteKind::Fireball => [255, 120, 0],
        SpriteKind::Mushroom => [230, 30, 30],
        SpriteKind::LifeMushroom => [30, 200, 30],
        SpriteKind::FireFlower => FLAG,
    }
}

/// Draws `world` as the framework's camera sees it, with the HUD on top.
pub fn draw(map: &Map, world: &World) -> Image {
    let t = TILE_PX as i64;
    let width = SCREEN_PX as usize;
    let rows = map.height() as usize;
    let mut img = Image::new(width, HUD_HEIGHT + rows * TILE_PX as usize, SKY);
    let camera = world.camera_x as i64;
    let top = HUD_HEIGHT as i64;
    for column in camera / t..=(camera + width as i64) / t {
        for row in 0..rows as i64 {
            if let Some(colour) = tile_colour(world.block(map, column as i32, row as i32)) {
                img.rect(column * t - camera, top + row * t, t, t, colour);
            }
        }
    }
    for s in world.sprites() {
        let (w, h) = (i64::from(s.width) * 2, i64::from(s.height.max(4)));
        let (x, y) = (s.x as i64 - w / 2 - camera, top + s.y as i64 - h);
        img.rect(x, y, w.max(4), h, sprite_colour(s.kind));
        if s.winged {
            img.rect(x - 2, y, 2, 4, WHITE);
            img.rect(x + w.max(4), y, 2, 4, WHITE);
        }
    }
    let m = &world.mario;
    let colour = match world.mode() {
        0 => [200, 36, 0],
        1 => [160, 0, 0],
        _ => [255, 255, 255],
    };
    let (w, h) = (12, i64::from(m.height));
    img.rect(
        m.x as i64 - w / 2 - camera,
        top + m.y as i64 - h,
        w,
        h,
        colour,
    );
    img.rect(
        m.x as i64 - w / 2 - camera,
        top + m.y as i64 - h,
        w,
        3,
        [200, 36, 0],
    );
    img.rect(0, 0, width as i64, HUD_HEIGHT as i64, BLACK);
    let start = (map.start_tile.0 * TILE_PX + 8) as f32;
    img.text(
        4,
        4,
        1,
        &format!(
            "D {:.0}  T {}  C {}",
            world.mario.x - start,
            world.timer.max(0) / 1000,
            world.coins
        ),
        WHITE,
    );
    img
}
