//! The buttons a player holds for a decision, as every Mario game of the crate takes them and
//! the learners' 4-bit actions name them.

/// The buttons of one step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Buttons {
    /// Left is held.
    pub left: bool,
    /// Right is held.
    pub right: bool,
    /// Jump is held.
    pub jump: bool,
    /// Speed (run, fire) is held.
    pub speed: bool,
}

impl Buttons {
    /// The jump button's bit in [`Buttons::bits`].
    pub const JUMP_BIT: usize = 2;

    /// From the 4-bit action of the learners: bit 0 left, 1 right, 2 jump, 3 speed.
    pub fn from_bits(bits: u32) -> Buttons {
        Buttons {
            left: bits & 1 != 0,
            right: bits & 2 != 0,
            jump: bits & 4 != 0,
            speed: bits & 8 != 0,
        }
    }

    /// The buttons as bits: left 1, right 2, jump 4, speed 8.
    pub fn bits(&self) -> u32 {
        u32::from(self.left)
            | u32::from(self.right) << 1
            | u32::from(self.jump) << 2
            | u32::from(self.speed) << 3
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_action_goes_to_buttons_and_back() {
        for bits in 0..16 {
            assert_eq!(Buttons::from_bits(bits).bits(), bits);
        }
        assert!(Buttons::from_bits(1 << Buttons::JUMP_BIT).jump);
    }
}
