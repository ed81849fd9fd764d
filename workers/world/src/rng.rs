//! Seeded random streams: every random choice in the world model flows from an explicit seed
//! through a portable generator (ChaCha8), with independent streams derived by label.
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The generator used everywhere in the world model.
pub type WorldRng = ChaCha8Rng;

/// A stream for `seed` and a label path, independent of other labels (FNV-1a over the labels,
/// mixed with the seed by SplitMix64), identical on every platform.
pub fn derived_rng(seed: u64, labels: &[&str]) -> WorldRng {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for label in labels {
        for b in label.bytes().chain(std::iter::once(0xff)) {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    let mut z = seed ^ h;
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    ChaCha8Rng::seed_from_u64(z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: u64 = derived_rng(1, &["x"]).random();
        let b: u64 = derived_rng(1, &["x"]).random();
        let c: u64 = derived_rng(1, &["y"]).random();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}
