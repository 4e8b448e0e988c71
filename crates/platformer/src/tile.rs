//! What a cell of a stage holds, and its character in the level format.

/// A cell of the stage grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Tile {
    /// Nothing.
    Empty,
    /// Ground (solid, the stage's floor and hills).
    Ground,
    /// A brick: solid; a big player breaks it from below.
    Brick,
    /// A brick with something in it (the Mario AI levels' coin, mushroom and 1-up bricks):
    /// looks like a brick, and gives its item when hit from below like a question block.
    BrickWith(Item),
    /// An invisible block: passable and unseen until the player's head hits it from below,
    /// when it appears (used, solid) and gives its item.
    Hidden(Item),
    /// A jump-through platform: solid from above only (the player and enemies stand on it,
    /// and pass through it from below and from the sides).
    Platform,
    /// A question block with what comes out when hit from below.
    Question(Item),
    /// A question block that has been emptied.
    Used,
    /// An unbreakable block (staircases).
    Hard,
    /// Pipe cells: the rim (left, right) and the body (left, right).
    PipeTopLeft,
    /// A pipe's top, right half.
    PipeTopRight,
    /// A pipe's body, left half.
    PipeLeft,
    /// A pipe's body, right half.
    PipeRight,
    /// A bullet cannon (solid, fires along the ground).
    Cannon,
    /// A coin floating in the air (not solid).
    Coin,
    /// The flag pole at the stage's end (not solid): reaching its column finishes the stage.
    Pole,
}

/// What a question block gives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Item {
    /// A coin.
    Coin,
    /// A mushroom (a small player becomes big).
    Mushroom,
    /// A fire flower (big becomes fire; a small player gets a mushroom instead).
    Flower,
    /// A 1-up mushroom (a game of one life counts it as a score, not a life).
    OneUp,
}

impl Tile {
    /// Whether the player and enemies collide with it from every side (a platform only
    /// stops what falls onto it; a hidden block, nothing until it has been hit).
    pub fn is_solid(self) -> bool {
        !matches!(
            self,
            Tile::Empty | Tile::Coin | Tile::Pole | Tile::Platform | Tile::Hidden(_)
        )
    }

    /// Whether a game changes it (broken, hit, taken: a bit of the game state each).
    pub fn has_state(self) -> bool {
        matches!(
            self,
            Tile::Brick | Tile::BrickWith(_) | Tile::Question(_) | Tile::Hidden(_) | Tile::Coin
        )
    }

    /// The tile's character in the level format.
    pub fn to_char(self) -> char {
        match self {
            Tile::Empty => '.',
            Tile::Ground => '#',
            Tile::Brick => 'B',
            Tile::BrickWith(Item::Coin) => 'c',
            Tile::BrickWith(Item::Mushroom) => 'm',
            Tile::BrickWith(Item::Flower) => 'f',
            Tile::BrickWith(Item::OneUp) => 'l',
            Tile::Hidden(Item::Coin) => 'h',
            Tile::Hidden(Item::Mushroom) => 'j',
            Tile::Hidden(Item::Flower) => 'q',
            Tile::Hidden(Item::OneUp) => 'H',
            Tile::Platform => '=',
            Tile::Question(Item::Coin) => '?',
            Tile::Question(Item::Mushroom) => 'M',
            Tile::Question(Item::Flower) => 'F',
            Tile::Question(Item::OneUp) => 'L',
            Tile::Used => 'U',
            Tile::Hard => 'X',
            Tile::PipeTopLeft => '[',
            Tile::PipeTopRight => ']',
            Tile::PipeLeft => '<',
            Tile::PipeRight => '>',
            Tile::Cannon => 'C',
            Tile::Coin => 'o',
            Tile::Pole => '|',
        }
    }

    /// The tile of a character in the level format.
    pub fn from_char(c: char) -> Option<Tile> {
        Some(match c {
            '.' => Tile::Empty,
            '#' => Tile::Ground,
            'B' => Tile::Brick,
            'c' => Tile::BrickWith(Item::Coin),
            'm' => Tile::BrickWith(Item::Mushroom),
            'f' => Tile::BrickWith(Item::Flower),
            'l' => Tile::BrickWith(Item::OneUp),
            'h' => Tile::Hidden(Item::Coin),
            'j' => Tile::Hidden(Item::Mushroom),
            'q' => Tile::Hidden(Item::Flower),
            'H' => Tile::Hidden(Item::OneUp),
            '=' => Tile::Platform,
            '?' => Tile::Question(Item::Coin),
            'M' => Tile::Question(Item::Mushroom),
            'F' => Tile::Question(Item::Flower),
            'L' => Tile::Question(Item::OneUp),
            'U' => Tile::Used,
            'X' => Tile::Hard,
            '[' => Tile::PipeTopLeft,
            ']' => Tile::PipeTopRight,
            '<' => Tile::PipeLeft,
            '>' => Tile::PipeRight,
            'C' => Tile::Cannon,
            'o' => Tile::Coin,
            '|' => Tile::Pole,
            _ => return None,
        })
    }
}

/// An enemy placed in the stage at load time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EnemyKind {
    /// Walks and turns at walls (goomba-like); stomped, it dies.
    Walker,
    /// Walks; stomped, it becomes a shell that can be kicked (koopa-like).
    Shelled,
    /// A shelled walker that hops (winged); stomped, it loses its wings.
    Winged,
    /// Rises out of the pipe below it and sinks back; cannot be stomped.
    Plant,
    /// Walks; cannot be stomped (spikes); fire and shells kill it (a spiny).
    Spiky,
    /// A shelled walker that turns at ledges rather than walk off them (a red koopa).
    RedShelled,
    /// A walker that hops (a winged goomba); stomped, it loses its wings.
    WingedWalker,
    /// A red shelled walker that hops (a winged red koopa); stomped, it loses its wings.
    WingedRed,
    /// A spiky that hops; cannot be stomped.
    WingedSpiky,
}

impl EnemyKind {
    /// The enemy's character in the level format.
    pub fn to_char(self) -> char {
        match self {
            EnemyKind::Walker => 'g',
            EnemyKind::Shelled => 'k',
            EnemyKind::Winged => 'w',
            EnemyKind::Plant => 'p',
            EnemyKind::Spiky => 'y',
            EnemyKind::RedShelled => 'r',
            EnemyKind::WingedWalker => 'G',
            EnemyKind::WingedRed => 'R',
            EnemyKind::WingedSpiky => 'Y',
        }
    }

    /// The enemy of a character in the level format.
    pub fn from_char(c: char) -> Option<EnemyKind> {
        Some(match c {
            'g' => EnemyKind::Walker,
            'k' => EnemyKind::Shelled,
            'w' => EnemyKind::Winged,
            'p' => EnemyKind::Plant,
            'y' => EnemyKind::Spiky,
            'r' => EnemyKind::RedShelled,
            'G' => EnemyKind::WingedWalker,
            'R' => EnemyKind::WingedRed,
            'Y' => EnemyKind::WingedSpiky,
            _ => return None,
        })
    }
}
