//! The things that move besides the player: enemies, items, fireballs, bullets, and how
//! each moves and touches others.

use super::WALKER_SPEED;
use crate::level::TILE;
use crate::tile::EnemyKind;

/// What a moving thing is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EntityKind {
    /// An empty slot.
    None,
    /// Walks and turns at walls (a goomba).
    Walker,
    /// Walks; stomped, it leaves a shell (a koopa).
    Shelled,
    /// Hops (a winged koopa).
    Winged,
    /// A shelled walker's shell: still until kicked, then it slides and kills what it hits.
    Shell,
    /// Rises from a pipe.
    Plant,
    /// Flies straight from a cannon.
    Bullet,
    /// Makes the player big.
    Mushroom,
    /// Gives fire.
    Flower,
    /// The player's fireball.
    Fireball,
    /// Walks; cannot be stomped (a spiny).
    Spiky,
    /// A shelled walker that turns at ledges (a red koopa).
    RedShelled,
    /// A hopping walker (a winged goomba).
    WingedWalker,
    /// A hopping red shelled walker (a winged red koopa).
    WingedRed,
    /// A hopping spiky.
    WingedSpiky,
    /// A 1-up mushroom: moves as a mushroom; taking it counts a 1-up.
    OneUp,
}

impl EntityKind {
    /// Whether touching it hurts the player (a still shell does not: it is kicked).
    pub(super) fn is_enemy(self) -> bool {
        matches!(
            self,
            EntityKind::Walker
                | EntityKind::Shelled
                | EntityKind::Winged
                | EntityKind::Shell
                | EntityKind::Plant
                | EntityKind::Bullet
                | EntityKind::Spiky
                | EntityKind::RedShelled
                | EntityKind::WingedWalker
                | EntityKind::WingedRed
                | EntityKind::WingedSpiky
        )
    }

    /// Whether it hops on landing (the winged kinds).
    pub(super) fn hops(self) -> bool {
        matches!(
            self,
            EntityKind::Winged
                | EntityKind::WingedWalker
                | EntityKind::WingedRed
                | EntityKind::WingedSpiky
        )
    }

    /// What a stomp leaves of it, if it can be stomped: a winged enemy loses its wings, a
    /// shelled one leaves its shell (`Shell`), a walker dies (`None`).
    pub(super) fn stomped(self) -> Option<EntityKind> {
        Some(match self {
            EntityKind::Winged => EntityKind::Shelled,
            EntityKind::WingedWalker => EntityKind::Walker,
            EntityKind::WingedRed => EntityKind::RedShelled,
            EntityKind::Shelled | EntityKind::RedShelled => EntityKind::Shell,
            EntityKind::Walker | EntityKind::Bullet => EntityKind::None,
            _ => return None,
        })
    }
}

/// A moving thing: its box (top-left corner and size), velocity and a timer whose meaning
/// depends on the kind (a plant's phase, a fireball's life, a kicked shell's grace time).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Entity {
    /// What it is.
    pub kind: EntityKind,
    /// Left edge, pixels.
    pub x: f32,
    /// Top edge, pixels.
    pub y: f32,
    /// Width, pixels.
    pub width: f32,
    /// Height, pixels.
    pub height: f32,
    /// Horizontal speed, pixels a step.
    pub vx: f32,
    /// Vertical speed, pixels a step (down is positive).
    pub vy: f32,
    /// A per-kind timer (a plant's cycle, a shell's rest).
    pub timer: u16,
    /// Whether it stands on something.
    pub on_ground: bool,
}

impl Entity {
    pub(super) const NONE: Entity = Entity {
        kind: EntityKind::None,
        x: 0.0,
        y: 0.0,
        width: 0.0,
        height: 0.0,
        vx: 0.0,
        vy: 0.0,
        timer: 0,
        on_ground: false,
    };

    pub(super) fn new(
        kind: EntityKind,
        x: f32,
        y: f32,
        width: f32,
        height: f32,
        vx: f32,
    ) -> Entity {
        Entity {
            kind,
            x,
            y,
            width,
            height,
            vx,
            vy: 0.0,
            timer: 0,
            on_ground: false,
        }
    }

    /// An enemy of the level, standing in cell `(column, row)`.
    pub(super) fn spawn(kind: EnemyKind, column: usize, row: usize) -> Entity {
        let (x, bottom) = (column as f32 * TILE, (row + 1) as f32 * TILE);
        match kind {
            EnemyKind::Walker => Entity::new(
                EntityKind::Walker,
                x + 1.0,
                bottom - 14.0,
                14.0,
                14.0,
                -WALKER_SPEED,
            ),
            EnemyKind::Shelled => Entity::new(
                EntityKind::Shelled,
                x + 1.0,
                bottom - 22.0,
                14.0,
                22.0,
                -WALKER_SPEED,
            ),
            EnemyKind::Winged => Entity::new(
                EntityKind::Winged,
                x + 1.0,
                bottom - 22.0,
                14.0,
                22.0,
                -WALKER_SPEED,
            ),
            EnemyKind::Spiky => Entity::new(
                EntityKind::Spiky,
                x + 1.0,
                bottom - 14.0,
                14.0,
                14.0,
                -WALKER_SPEED,
            ),
            EnemyKind::WingedWalker => Entity::new(
                EntityKind::WingedWalker,
                x + 1.0,
                bottom - 14.0,
                14.0,
                14.0,
                -WALKER_SPEED,
            ),
            EnemyKind::WingedSpiky => Entity::new(
                EntityKind::WingedSpiky,
                x + 1.0,
                bottom - 14.0,
                14.0,
                14.0,
                -WALKER_SPEED,
            ),
            EnemyKind::RedShelled | EnemyKind::WingedRed => Entity::new(
                if kind == EnemyKind::RedShelled {
                    EntityKind::RedShelled
                } else {
                    EntityKind::WingedRed
                },
                x + 1.0,
                bottom - 22.0,
                14.0,
                22.0,
                -WALKER_SPEED,
            ),
            // A plant sits between the pipe's two columns, hidden in the pipe at first; `y` is
            // the pipe's top and the visible part is above it.
            EnemyKind::Plant => Entity::new(EntityKind::Plant, x + 8.0, bottom, 16.0, 0.0, 0.0),
        }
    }

    /// The box that touches things (a plant's visible part only).
    pub(super) fn hit_box(&self) -> (f32, f32, f32, f32) {
        if self.kind == EntityKind::Plant {
            (
                self.x + 2.0,
                self.y - self.height,
                self.width - 4.0,
                self.height,
            )
        } else {
            (self.x, self.y, self.width, self.height)
        }
    }

    /// The horizontal centre, pixels.
    pub fn centre_x(&self) -> f32 {
        self.x + self.width / 2.0
    }
}

/// Whether two boxes (x, y, width, height) overlap.
pub(super) fn overlap(a: (f32, f32, f32, f32), b: (f32, f32, f32, f32)) -> bool {
    a.0 < b.0 + b.2 && b.0 < a.0 + a.2 && a.1 < b.1 + b.3 && b.1 < a.1 + a.3
}
