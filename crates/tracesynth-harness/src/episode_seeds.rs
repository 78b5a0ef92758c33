//! The episode seeds a Gymnasium env draws from its `np_random`, reproduced in Rust, so that a
//! native vector env plays, env by env, the episodes of Gymnasium's `SyncVectorEnv` over the
//! single env with the same seeds.
//!
//! A single env's `reset(seed=s)` seeds `np_random` with `s` (Gymnasium's `seeding.np_random`:
//! numpy's `Generator(PCG64(SeedSequence(s)))`) and draws its core's episode seed as
//! `np_random.integers(2**63)`; a reset without a seed draws the next one from the same
//! generator. For a range of `2**63` numpy's bounded draw (Lemire's method on one 64-bit
//! output, whose rejection threshold is 0 for this range) is the PCG64 output shifted right by
//! one, so [`SeedStream::next_seed`] is exactly that. The constants are numpy's
//! (`numpy/random/bit_generator.pyx`, `numpy/random/src/pcg64`); the tests compare with numbers
//! numpy printed.

/// The multiplier of PCG64's 128-bit linear congruential step.
const PCG_MULTIPLIER: u128 = 0x2360_ed05_1fc6_5da4_4385_df64_9fcc_f645;

/// `SeedSequence`'s hash constants.
const INIT_A: u32 = 0x43b0_d7e5;
const MULT_A: u32 = 0x931e_8875;
const INIT_B: u32 = 0x8b51_f9dd;
const MULT_B: u32 = 0x58f3_8ded;
const MIX_MULT_L: u32 = 0xca01_f9dd;
const MIX_MULT_R: u32 = 0x4973_f715;

/// `SeedSequence`'s pool: four 32-bit words.
const POOL: usize = 4;

/// One env's episode seeds: numpy's PCG64 seeded as `SeedSequence(seed)` seeds it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SeedStream {
    state: u128,
    increment: u128,
}

impl SeedStream {
    /// The stream of an env reset with `seed=seed`.
    pub fn new(seed: u64) -> SeedStream {
        let words = pcg_words(&seed_pool(seed));
        let initial = (u128::from(words[0]) << 64) | u128::from(words[1]);
        let sequence = (u128::from(words[2]) << 64) | u128::from(words[3]);
        let mut stream = SeedStream {
            state: 0,
            increment: (sequence << 1) | 1,
        };
        stream.advance();
        stream.state = stream.state.wrapping_add(initial);
        stream.advance();
        stream
    }

    /// The next episode seed, `np_random.integers(2**63)`.
    pub fn next_seed(&mut self) -> u64 {
        self.next_u64() >> 1
    }

    /// PCG64's next output (XSL-RR of the advanced state), numpy's `random_raw()`.
    pub fn next_u64(&mut self) -> u64 {
        self.advance();
        let folded = ((self.state >> 64) as u64) ^ (self.state as u64);
        folded.rotate_right((self.state >> 122) as u32)
    }

    fn advance(&mut self) {
        self.state = self
            .state
            .wrapping_mul(PCG_MULTIPLIER)
            .wrapping_add(self.increment);
    }
}

/// Reseeds a vector env's streams, env by env: `seeds[i]` is env `i`'s `reset(seed=...)`, and
/// `None` keeps its stream going (a reset without a seed). Errors, changing nothing, when
/// there is not one seed (or `None`) per env.
pub fn reseed(streams: &mut [SeedStream], seeds: &[Option<u64>]) -> Result<(), String> {
    if seeds.len() != streams.len() {
        return Err(format!(
            "seed must be one seed (or None) per env: {} for {} envs",
            seeds.len(),
            streams.len()
        ));
    }
    for (stream, seed) in streams.iter_mut().zip(seeds) {
        if let Some(seed) = *seed {
            *stream = SeedStream::new(seed);
        }
    }
    Ok(())
}

/// The streams of `n` envs before any reset: env `i`'s as if reset with seed `i`.
pub fn initial_streams(n: usize) -> Vec<SeedStream> {
    (0..n as u64).map(SeedStream::new).collect()
}

/// `SeedSequence(seed).pool`: the seed's 32-bit words (low first; one word when it fits),
/// hashed and mixed into four words.
fn seed_pool(seed: u64) -> [u32; POOL] {
    let entropy: &[u32] = &[seed as u32, (seed >> 32) as u32];
    let entropy = if seed >> 32 == 0 {
        &entropy[..1]
    } else {
        entropy
    };
    let mut hash = INIT_A;
    let mut hashmix = |value: u32| {
        let mut value = value ^ hash;
        hash = hash.wrapping_mul(MULT_A);
        value = value.wrapping_mul(hash);
        value ^ (value >> 16)
    };
    let mut pool = [0u32; POOL];
    for (i, slot) in pool.iter_mut().enumerate() {
        *slot = hashmix(entropy.get(i).copied().unwrap_or(0));
    }
    for src in 0..POOL {
        for dst in (0..POOL).filter(|&dst| dst != src) {
            let hashed = hashmix(pool[src]);
            pool[dst] = mix(pool[dst], hashed);
        }
    }
    pool
}

/// `SeedSequence`'s mix of two words.
fn mix(x: u32, y: u32) -> u32 {
    let result = MIX_MULT_L
        .wrapping_mul(x)
        .wrapping_sub(MIX_MULT_R.wrapping_mul(y));
    result ^ (result >> 16)
}

/// `generate_state(4, uint64)` of a pool: eight 32-bit words, paired low word first.
fn pcg_words(pool: &[u32; POOL]) -> [u64; 4] {
    let mut hash = INIT_B;
    let mut words = [0u32; 8];
    for (word, &source) in words.iter_mut().zip(pool.iter().cycle()) {
        let mut value = source ^ hash;
        hash = hash.wrapping_mul(MULT_B);
        value = value.wrapping_mul(hash);
        *word = value ^ (value >> 16);
    }
    [0, 1, 2, 3].map(|i| u64::from(words[2 * i]) | (u64::from(words[2 * i + 1]) << 32))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `[int(g.integers(2**63)) for _ in range(3)]` for `g, _ = gymnasium.utils.seeding.np_random(s)`,
    /// printed by numpy 2 and Gymnasium 1.4.
    const NUMPY: [(u64, [u64; 3]); 6] = [
        (
            0,
            [5874934615388537135, 2488343231644625808, 377914054924498012],
        ),
        (
            1,
            [
                4720721261117928063,
                8766480278738261043,
                1329637740802083942,
            ],
        ),
        (
            42,
            [
                7138484576005690180,
                4047939128787533792,
                7919168045412322066,
            ],
        ),
        (
            1 << 32,
            [
                8206391887579712274,
                5138691512939900390,
                7387073252730270943,
            ],
        ),
        (
            u64::MAX,
            [6272139055050500935, 7796624836349661612, 68281375809169701],
        ),
        (
            123456789012345,
            [4888451446932539251, 409905968253644231, 6985422188269523246],
        ),
    ];

    #[test]
    fn seed_streams_draw_what_gymnasiums_np_random_draws() {
        for (seed, expected) in NUMPY {
            let mut stream = SeedStream::new(seed);
            let drawn = [(); 3].map(|()| stream.next_seed());
            assert_eq!(drawn, expected, "seed {seed}");
        }
    }

    #[test]
    fn reseeding_restarts_the_seeded_streams_and_keeps_the_others_going() {
        let mut streams = initial_streams(3);
        streams[1].next_seed();
        let kept = streams[1];
        reseed(&mut streams, &[Some(42), None, Some(0)]).unwrap();
        assert_eq!(streams[0].next_seed(), NUMPY[2].1[0]);
        assert_eq!(streams[1], kept);
        assert_eq!(streams[2].next_seed(), NUMPY[0].1[0]);
        let e = reseed(&mut streams, &[None]).unwrap_err();
        assert!(e.contains("1 for 3 envs"), "{e}");
    }
}
