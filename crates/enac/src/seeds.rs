//! Seeds derived from indices, so that results do not depend on the order in which episodes
//! or runs are computed (threads, resumption).

/// The seed of episode `episode` of update `update` in the run seeded `run_seed`: a
/// SplitMix64 hash of the three, so nearby indices give unrelated streams.
pub fn episode_seed(run_seed: u64, update: u64, episode: u64) -> u64 {
    let mut z = run_seed
        ^ update.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ episode.wrapping_mul(0xD1B5_4A32_D192_ED03);
    for _ in 0..2 {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
    }
    z
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distinct_and_stable() {
        assert_eq!(episode_seed(1, 2, 3), episode_seed(1, 2, 3));
        assert_ne!(episode_seed(1, 2, 3), episode_seed(1, 3, 2));
        assert_ne!(episode_seed(1, 2, 3), episode_seed(2, 2, 3));
    }
}
