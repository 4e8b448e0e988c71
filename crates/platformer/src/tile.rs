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
}

impl Tile {
    /// Whether the player and enemies collide with it.
    pub fn is_solid(self) -> bool {
        !matches!(self, Tile::Empty | Tile::Coin | Tile::Pole)
    }

    /// The tile's character in the level format.
    pub fn to_char(self) -> char {
        match self {
            Tile::Empty => '.',
            Tile::Ground => '#',
            Tile::Brick => 'B',
            Tile::Question(Item::Coin) => '?',
            Tile::Question(Item::Mushroom) => 'M',
            Tile::Question(Item::Flower) => 'F',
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
            '?' => Tile::Question(Item::Coin),
            'M' => Tile::Question(Item::Mushroom),
            'F' => Tile::Question(Item::Flower),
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
}

impl EnemyKind {
    /// The enemy's character in the level format.
    pub fn to_char(self) -> char {
        match self {
            EnemyKind::Walker => 'g',
            EnemyKind::Shelled => 'k',
            EnemyKind::Winged => 'w',
            EnemyKind::Plant => 'p',
        }
    }

    /// The enemy of a character in the level format.
    pub fn from_char(c: char) -> Option<EnemyKind> {
        Some(match c {
            'g' => EnemyKind::Walker,
            'k' => EnemyKind::Shelled,
            'w' => EnemyKind::Winged,
            'p' => EnemyKind::Plant,
            _ => return None,
        })
    }
}
