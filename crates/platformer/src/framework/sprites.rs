//! The framework's sprites (`src/engine/sprites/`): the player (`Mario`) and, in one struct,
//! enemies, the piranha flower, shells, bullet bills, fireballs and power-ups, each kind with
//! what it is and where it stands; what each does in a tick is [`super::moves`].

use super::map::EnemyType;

/// A template index for sprites that no template spawned (the framework's empty
/// `initialCode`).
pub(crate) const NO_TEMPLATE: u16 = u16::MAX;

/// What a sprite is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SpriteKind {
    /// An enemy of a template (goombas, koopas, spikies, winged or not).
    Enemy(EnemyType),
    /// A stomped koopa's shell; `green` says which koopa it was.
    Shell {
        /// A green koopa's (`shellType` 1) or a red one's (0).
        green: bool,
    },
    /// A bullet bill.
    BulletBill,
    /// The player's fireball.
    Fireball,
    /// A mushroom.
    Mushroom,
    /// A 1-up mushroom.
    LifeMushroom,
    /// A fire flower.
    FireFlower,
}

impl SpriteKind {
    /// Red koopas turn at ledges (`avoidCliffs`).
    pub(crate) fn avoids_cliffs(self) -> bool {
        matches!(
            self,
            SpriteKind::Enemy(EnemyType::RedKoopa | EnemyType::RedKoopaWinged)
        )
    }
}

/// A sprite besides the player: the fields of the framework's sprite classes that play.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sprite {
    /// What it is.
    pub kind: SpriteKind,
    /// Its feet's middle, in pixels.
    pub x: f32,
    /// Its feet, in pixels (y grows downwards).
    pub y: f32,
    /// Horizontal speed, pixels a tick.
    pub xa: f32,
    /// Vertical speed, pixels a tick.
    pub ya: f32,
    /// Half its width.
    pub width: i32,
    /// Its height.
    pub height: i32,
    /// -1 left, 1 right, 0 (a shell at rest).
    pub facing: i32,
    /// Still in the game.
    pub alive: bool,
    /// Standing on something after its last move.
    pub on_ground: bool,
    /// An enemy that still has its wings.
    pub winged: bool,
    /// Ticks a power-up has been rising (`life`); a flower's wait at either end (`waitTime`).
    pub life: i32,
    /// A piranha flower's lowest y (`yStart`).
    pub y_start: f32,
    /// The template that spawned it (its `initialCode`; a shell keeps its koopa's).
    pub(crate) template: u16,
}

impl Sprite {
    pub(crate) const EMPTY: Sprite = Sprite {
        kind: SpriteKind::Fireball,
        x: 0.0,
        y: 0.0,
        xa: 0.0,
        ya: 0.0,
        width: 16,
        height: 16,
        facing: 1,
        alive: false,
        on_ground: false,
        winged: false,
        life: 0,
        y_start: 0.0,
        template: NO_TEMPLATE,
    };

    fn new(kind: SpriteKind, x: f32, y: f32, width: i32, height: i32) -> Sprite {
        Sprite {
            kind,
            x,
            y,
            width,
            height,
            alive: true,
            ..Sprite::EMPTY
        }
    }

    /// `new Enemy(x, y, dir, type)`.
    pub(crate) fn enemy(kind: EnemyType, x: f32, y: f32, dir: i32) -> Sprite {
        let koopa = matches!(
            kind,
            EnemyType::RedKoopa
                | EnemyType::GreenKoopa
                | EnemyType::RedKoopaWinged
                | EnemyType::GreenKoopaWinged
        );
        Sprite {
            winged: kind.value() % 2 == 1,
            facing: if dir == 0 { 1 } else { dir },
            ..Sprite::new(
                SpriteKind::Enemy(kind),
                x,
                y,
                4,
                if koopa { 24 } else { 12 },
            )
        }
    }

    /// `new FlowerEnemy(x, y)`.
    pub(crate) fn flower(x: f32, y: f32) -> Sprite {
        Sprite {
            y_start: y,
            ya: -1.0,
            ..Sprite::new(SpriteKind::Enemy(EnemyType::Flower), x, y, 2, 12)
        }
    }

    /// `new BulletBill(x, y, dir)`.
    pub(crate) fn bullet_bill(x: f32, y: f32, dir: i32) -> Sprite {
        Sprite {
            ya: -5.0,
            facing: dir,
            ..Sprite::new(SpriteKind::BulletBill, x, y, 4, 12)
        }
    }

    /// `new Shell(x, y, shellType, code)`.
    pub(super) fn shell(green: bool, x: f32, y: f32, template: u16) -> Sprite {
        Sprite {
            facing: 0,
            ya: -5.0,
            template,
            ..Sprite::new(SpriteKind::Shell { green }, x, y, 4, 12)
        }
    }

    /// `new Fireball(x, y, facing)`.
    pub(super) fn fireball(x: f32, y: f32, facing: i32) -> Sprite {
        Sprite {
            facing,
            ya: 4.0,
            ..Sprite::new(SpriteKind::Fireball, x, y, 4, 8)
        }
    }

    /// `new Mushroom(x, y)` or `new LifeMushroom(x, y)`.
    pub(crate) fn mushroom(kind: SpriteKind, x: f32, y: f32) -> Sprite {
        Sprite::new(kind, x, y, 4, 12)
    }

    /// `new FireFlower(x, y)`.
    pub(crate) fn fire_flower(x: f32, y: f32) -> Sprite {
        Sprite::new(SpriteKind::FireFlower, x, y, 4, 12)
    }

    /// Whether the box of a sprite at `(x, y)` of `height` overlaps this one as the framework's
    /// shell and fireball checks ask.
    pub(super) fn hit_by(&self, x: f32, y: f32, height: i32) -> bool {
        let (xd, yd) = (x - self.x, y - self.y);
        xd > -16.0 && xd < 16.0 && yd > -self.height as f32 && yd < height as f32
    }
}

/// The buttons of one tick (the framework's five; the lab's players leave `down` up).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Keys {
    /// Move left.
    pub left: bool,
    /// Move right.
    pub right: bool,
    /// Duck (a big player).
    pub down: bool,
    /// Run; a fire player shoots when it is pressed.
    pub speed: bool,
    /// Jump (held for a higher jump).
    pub jump: bool,
}

/// The player: the fields of the framework's `Mario` that play.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mario {
    /// Its feet's middle, in pixels (`Mario.x`).
    pub x: f32,
    /// Its feet, in pixels (`Mario.y`; y grows downwards).
    pub y: f32,
    /// Horizontal speed, pixels a tick.
    pub xa: f32,
    /// Vertical speed, pixels a tick.
    pub ya: f32,
    /// Half its width (4).
    pub width: i32,
    /// Its height: 12 small or ducking, 24 big.
    pub height: i32,
    /// -1 left, 1 right.
    pub facing: i32,
    /// Not dead.
    pub alive: bool,
    /// Big.
    pub is_large: bool,
    /// Fire (and big).
    pub is_fire: bool,
    /// Standing after this tick's move.
    pub on_ground: bool,
    /// Standing after the previous tick's move.
    pub was_on_ground: bool,
    /// Ducking (big, down held on the ground).
    pub is_ducking: bool,
    /// Speed was up last tick, so pressing it shoots.
    pub can_shoot: bool,
    /// On the ground with jump up last tick, so pressing it jumps.
    pub may_jump: bool,
    /// Ticks of jump impulse left (`jumpTime`).
    pub jump_time: i32,
    pub(super) x_jump_speed: f32,
    pub(super) y_jump_speed: f32,
    /// Ticks the player cannot be hurt.
    pub invulnerable: i32,
    /// This tick's buttons.
    pub keys: Keys,
}

impl Mario {
    /// `new Mario(x, y)` for the start tile's corner.
    pub(crate) fn new(x: f32, y: f32) -> Mario {
        Mario {
            x: x + 8.0,
            y: y + 15.0,
            xa: 0.0,
            ya: 0.0,
            width: 4,
            height: 24,
            facing: 1,
            alive: true,
            is_large: false,
            is_fire: false,
            on_ground: false,
            was_on_ground: false,
            is_ducking: false,
            can_shoot: false,
            may_jump: false,
            jump_time: 0,
            x_jump_speed: 0.0,
            y_jump_speed: 0.0,
            invulnerable: 0,
            keys: Keys::default(),
        }
    }
}
