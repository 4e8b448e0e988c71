//! Seeds for every episode, derived from the run seed so that parallel and serial runs agree.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The random number generator used everywhere in the lab: portable and reproducible.
pub type Rng = ChaCha8Rng;

/// SplitMix64's finaliser: a bijective mix with good avalanche, used to derive seeds.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A seed that depends on `base` and every part of `path`, in order.
pub fn derive(base: u64, path: &[u64]) -> u64 {
    path.iter()
        .fold(mix(base ^ 0x9e37_79b9_7f4a_7c15), |acc, &p| {
            mix(acc.wrapping_add(mix(p.wrapping_add(0x632b_e59b_d9b4_e019))))
        })
}

/// A generator seeded from `base` and `path`.
pub fn rng(base: u64, path: &[u64]) -> Rng {
    Rng::seed_from_u64(derive(base, path))
}

/// The generator the expert draws from at `step` of the episode seeded `episode_seed`: it
/// depends on the episode and step alone, so a label asked for later (a DAgger query, an
/// environment check) is the label asked for at once.
pub fn expert_rng(episode_seed: u64, step: u32) -> Rng {
    rng(episode_seed, &[salt::EXPERT, u64::from(step)])
}

/// The salts that keep the lab's random streams apart: each is the first part of a
/// [`derive()`] path (or mixed into a seed) for one purpose, named here so that no two purposes
/// share one by accident. Changing a value changes every result that uses it.
pub mod salt {
    /// A roll-out's draws between expert and learner (the mixing policy), per episode.
    pub const MIXING: u64 = 1;
    /// A roll-out's draws drawn once for the whole episode (mixtures drawn per episode).
    pub const MIXING_EPISODE: u64 = 0xe915;
    /// The expert's own draws, per episode and step.
    pub const EXPERT: u64 = 2;
    /// The disagreement roll-outs' draws, per episode and step.
    pub const DISAGREEMENT: u64 = 0xd15a;
    /// A learner's fit, per iteration.
    pub const FIT: u64 = 0xf17;
    /// The stream an ensemble's members are handed to act (single fits never draw from it).
    pub const GATE: u64 = 0x6a7e;
    /// An ensemble's resamples: how often each row enters each member, per row.
    pub const RESAMPLE: u64 = 0x7e5a;
    /// Kääriäinen's chain: where an episode starts.
    pub const CHAIN_START: u64 = 0xc4a1;
    /// The kart: where a test lap starts.
    pub const KART_START: u64 = 0x57a7;
    /// The kart: the scenery's positions (mixed with the track's sample count).
    pub const KART_SCENERY: u64 = 0x5eed;
    /// The platformer's level generator (mixed with the seed and the difficulty: "level").
    pub const LEVEL: u64 = 0x6c65_7665_6c00_0000;
    /// `mario --levels`: the shuffle that splits the level files into train, validation, test.
    pub const LEVEL_SPLIT: u64 = 0x5b117;
    /// `frames`: a mixture policy's draws.
    pub const FRAMES: u64 = 0xf4a3e;
    /// The learners' synthetic data sets, one each.
    pub const SYNTHETIC: [u64; 3] = [1, 2, 3];
    /// The old rows an online SVM update revisits (drawn from the fit's own seed).
    pub const REPLAY: u64 = 1;
}

/// A standard normal number (Box-Muller), drawing two uniforms from `rng`.
pub fn normal(rng: &mut Rng) -> f64 {
    use rand::Rng as _;
    let u: f64 = rng.random::<f64>().max(f64::MIN_POSITIVE);
    let v: f64 = rng.random();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_seeds_differ_by_every_part() {
        let a = derive(1, &[0, 0, 0]);
        assert_ne!(a, derive(2, &[0, 0, 0]));
        assert_ne!(a, derive(1, &[1, 0, 0]));
        assert_ne!(a, derive(1, &[0, 0, 1]));
        assert_ne!(derive(1, &[0, 1]), derive(1, &[1, 0]));
        assert_eq!(a, derive(1, &[0, 0, 0]));
    }
}
