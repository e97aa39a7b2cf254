//! Sweeps: how a numeric field written as a range or a list becomes one number per episode.
//!
//! Each swept field draws from its own ChaCha8 stream, keyed by the scenario's seed, the episode
//! index and the field's path, so a value does not change when another field starts or stops
//! being swept, when fields are reordered or when comments are edited; it changes when the
//! field moves (an object's index is part of its path).

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

/// Which value every swept field takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Draw {
    /// Episode `episode` of a run seeded with `seed`.
    Episode {
        /// The scenario's (or the command line's) seed.
        seed: u64,
        /// The episode index, from 0.
        episode: u64,
    },
    /// Every range at its minimum, every list at its smallest element (used by validation).
    Lower,
    /// Every range at its maximum, every list at its largest element (used by validation).
    Upper,
}

/// A random stream for `key` in episode `episode` of a run seeded with `seed`.
///
/// The 256-bit ChaCha seed is `seed`, `episode` and the FNV-1a hash of `key`, little-endian,
/// then zeros: stable across platforms and releases (rand_chacha documents its output as
/// portable).
pub fn stream(seed: u64, episode: u64, key: &str) -> ChaCha8Rng {
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    bytes[8..16].copy_from_slice(&episode.to_le_bytes());
    bytes[16..24].copy_from_slice(&fnv1a(key).to_le_bytes());
    ChaCha8Rng::from_seed(bytes)
}

/// A uniform draw from [0, 1) with 53 random bits.
pub fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A standard normal draw (Box-Muller; the second value is discarded so each draw is two
/// uniforms, whatever came before).
pub fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1 = 1.0 - unit(rng); // (0, 1]: the logarithm is finite
    let u2 = unit(rng);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// A Poisson draw with mean `mean` (Knuth's product of uniforms: exact, and fast for the small
/// means used here; capped at 1000).
pub fn poisson(mean: f64, rng: &mut ChaCha8Rng) -> usize {
    let limit = (-mean).exp();
    let (mut k, mut product) = (0, unit(rng));
    while product > limit && k < 1000 {
        k += 1;
        product *= unit(rng);
    }
    k
}

impl Draw {
    /// The value of a field written as the range [`min`, `max`] (`min <= max` checked before).
    pub(crate) fn range(self, key: &str, min: f64, max: f64) -> f64 {
        match self {
            Draw::Lower => min,
            Draw::Upper => max,
            Draw::Episode { seed, episode } => {
                let u = unit(&mut stream(seed, episode, key));
                // Never above max, even where min + u * (max - min) rounds up.
                (min + u * (max - min)).min(max)
            }
        }
    }

    /// The value of a field written as a non-empty list of choices.
    pub(crate) fn choice(self, key: &str, values: &[f64]) -> f64 {
        match self {
            Draw::Lower => values.iter().copied().fold(f64::INFINITY, f64::min),
            Draw::Upper => values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Draw::Episode { seed, episode } => {
                let r = stream(seed, episode, key).next_u64();
                // Lemire's multiply-shift: an index in 0..len, bias below 2^-50 for short lists.
                let idx = ((u128::from(r) * values.len() as u128) >> 64) as usize;
                values[idx]
            }
        }
    }
}

fn fnv1a(key: &str) -> u64 {
    key.bytes().fold(0xcbf2_9ce4_8422_2325, |hash, byte| {
        (hash ^ u64::from(byte)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_published_test_vectors() {
        // From the FNV reference (isthe.com/chongo/tech/comp/fnv): "" and "a".
        assert_eq!(fnv1a(""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a("a"), 0xaf63_dc4c_8601_ec8c);
    }

    #[test]
    fn a_range_draw_stays_inside_and_depends_on_seed_episode_and_key() {
        let at = |seed, episode, key| Draw::Episode { seed, episode }.range(key, 10.0, 14.0);
        let values: Vec<f64> = (0..200).map(|e| at(7, e, "ego.drive.speed")).collect();
        assert!(values.iter().all(|v| (10.0..=14.0).contains(v)));
        // 200 uniform draws: the mean is 12 within 4 standard errors (sd 4/sqrt(12)/sqrt(200)).
        let mean = values.iter().sum::<f64>() / 200.0;
        assert!((mean - 12.0).abs() < 4.0 * 4.0 / 12f64.sqrt() / 200f64.sqrt(), "{mean}");
        assert_ne!(at(7, 0, "a"), at(8, 0, "a"));
        assert_ne!(at(7, 0, "a"), at(7, 1, "a"));
        assert_ne!(at(7, 0, "a"), at(7, 0, "b"));
        assert_eq!(at(7, 3, "a"), at(7, 3, "a"));
    }

    #[test]
    fn poisson_draws_have_the_mean_asked_for() {
        // 4000 draws of mean 2.5: the sample mean within 4 standard errors (sqrt(2.5 / 4000)).
        let mut rng = stream(11, 0, "poisson");
        let mean = (0..4000).map(|_| poisson(2.5, &mut rng) as f64).sum::<f64>() / 4000.0;
        assert!((mean - 2.5).abs() < 4.0 * (2.5f64 / 4000.0).sqrt(), "{mean}");
        assert_eq!(poisson(0.0, &mut rng), 0);
    }

    #[test]
    fn lower_and_upper_take_the_extremes() {
        assert_eq!(Draw::Lower.choice("k", &[3.0, 1.0, 2.0]), 1.0);
        assert_eq!(Draw::Upper.choice("k", &[3.0, 1.0, 2.0]), 3.0);
        assert_eq!(Draw::Upper.range("k", -1.0, 2.0), 2.0);
    }

    #[test]
    fn every_choice_is_reached() {
        let values = [1.0, 2.0, 3.0];
        let mut seen = [false; 3];
        for episode in 0..64 {
            let v = Draw::Episode { seed: 1, episode }.choice("k", &values);
            seen[v as usize - 1] = true;
        }
        assert_eq!(seen, [true; 3]);
    }
}
