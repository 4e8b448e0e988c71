//! What every Mario game's env shares about its episodes: how an episode can end, as the
//! outcome tables name it ([`ENDINGS`], with [`STUCK_SECONDS`] telling a stuck player from one
//! that ran out of time), and which of a split's level files an episode plays ([`split_pick`]).

use imitation::{EpisodeSpec, Split};

/// How a game can end, as the outcome tables name it: won; timed out while still getting
/// farther, or stuck (no progress for [`STUCK_SECONDS`] before time ran out); fell in a pit;
/// killed by a kind of enemy or projectile.
pub const ENDINGS: [&str; 11] = [
    "win", "timeout", "stuck", "pit", "walker", "shelled", "winged", "shell", "plant", "bullet",
    "spiky",
];

/// Game seconds without progress after which a time-out counts as stuck.
pub const STUCK_SECONDS: u32 = 3;

/// What `episode` plays from the lists of a split's files (train, validation, test): a
/// training episode draws by its seed, validation and test episodes take their index,
/// cycling. No list may be empty.
pub fn split_pick<'a, T>(lists: [&'a [T]; 3], episode: &EpisodeSpec) -> &'a T {
    let (list, pick) = match episode.split {
        Split::Train => (lists[0], episode.seed),
        Split::Validation => (lists[1], episode.index),
        Split::Test => (lists[2], episode.index),
    };
    &list[(pick % list.len() as u64) as usize]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn training_draws_by_seed_and_the_others_take_their_index_in_turn() {
        let (train, validation, test) = ([0, 1, 2], [10, 11], [20, 21, 22, 23]);
        let pick = |split, seed, index| {
            *split_pick(
                [&train, &validation, &test],
                &EpisodeSpec {
                    split,
                    iteration: 0,
                    index,
                    seed,
                },
            )
        };
        assert_eq!(pick(Split::Train, 7, 0), 1);
        assert_eq!(pick(Split::Validation, 7, 3), 11);
        assert_eq!(pick(Split::Test, 7, 5), 21);
        assert!(ENDINGS.contains(&"stuck") && ENDINGS.len() == 11);
    }
}
