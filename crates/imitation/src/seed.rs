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
