//! numpy's legacy `RandomState`, bit-exact for the calls the LEAPS tasks make.
//!
//! prog_policies draws task instance `i` from `np.random.RandomState(i)`
//! (`prog_policies/base/task.py`), using only `randint(low, high)` and `shuffle(list)`
//! (`prog_policies/karel_tasks/*.py`). This is MT19937 seeded by `init_genrand`, as
//! `RandomState(seed)` seeds it for an integer seed, with legacy `randint`'s masked rejection
//! sampling and the untyped `shuffle` path (Fisher–Yates from the end), so instance `i` of a
//! task here is the same world as there.
//!
//! ```
//! use tracesynth_karel::RandomState;
//! // np.random.RandomState(0).randint(0, 10) == 5
//! assert_eq!(RandomState::new(0).randint(0, 10), 5);
//! ```

const N: usize = 624;
const M: usize = 397;
const MATRIX_A: u32 = 0x9908_b0df;
const UPPER: u32 = 0x8000_0000;
const LOWER: u32 = 0x7fff_ffff;

/// A Mersenne Twister (MT19937) drawing as numpy's `RandomState` does.
#[derive(Clone, Debug)]
pub struct RandomState {
    key: [u32; N],
    pos: usize,
}

impl RandomState {
    /// The state of `np.random.RandomState(seed)` (`init_genrand(seed)`).
    pub fn new(seed: u32) -> RandomState {
        let mut key = [0u32; N];
        key[0] = seed;
        for i in 1..N {
            let prev = key[i - 1];
            key[i] = 1_812_433_253u32
                .wrapping_mul(prev ^ (prev >> 30))
                .wrapping_add(i as u32);
        }
        RandomState { key, pos: N }
    }

    /// The next 32-bit output (`genrand_int32`).
    pub fn next_u32(&mut self) -> u32 {
        if self.pos == N {
            self.twist();
        }
        let mut y = self.key[self.pos];
        self.pos += 1;
        y ^= y >> 11;
        y ^= (y << 7) & 0x9d2c_5680;
        y ^= (y << 15) & 0xefc6_0000;
        y ^ (y >> 18)
    }

    fn twist(&mut self) {
        for i in 0..N {
            let y = (self.key[i] & UPPER) | (self.key[(i + 1) % N] & LOWER);
            let mag = if y & 1 == 1 { MATRIX_A } else { 0 };
            self.key[i] = self.key[(i + M) % N] ^ (y >> 1) ^ mag;
        }
        self.pos = 0;
    }

    /// A uniform integer in `0..=max`, by rejection of 32-bit draws masked to `max`'s bit
    /// width (numpy's `random_interval`, also legacy `randint`'s masked path for ranges
    /// below 2^32). Each draw is accepted with probability above 1/2, so the loop ends
    /// after a few draws; `max` is at most 2^32 - 1 by its type.
    pub fn interval(&mut self, max: u32) -> u32 {
        if max == 0 {
            return 0;
        }
        let mask = u32::MAX >> max.leading_zeros();
        loop {
            let value = self.next_u32() & mask;
            if value <= max {
                return value;
            }
        }
    }

    /// `randint(low, high)`: a uniform integer in `low..high`. The LEAPS generators call it
    /// with ranges of fewer than 2^32 values, for which numpy takes the masked path;
    /// `high <= low` (where numpy raises) yields `low`: callers check their sizes first.
    pub fn randint(&mut self, low: i64, high: i64) -> i64 {
        if high <= low {
            return low;
        }
        let range = (high - 1 - low) as u64;
        match u32::try_from(range) {
            Ok(u32::MAX) => low + i64::from(self.next_u32()),
            Ok(max) => low + i64::from(self.interval(max)),
            Err(_) => low,
        }
    }

    /// `shuffle(list)` of a Python list: for `i` from the last index down to 1, swap item `i`
    /// with item `interval(i)`.
    pub fn shuffle<T>(&mut self, items: &mut [T]) {
        for i in (1..items.len()).rev() {
            let j = self.interval(i as u32) as usize;
            items.swap(i, j);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Every expected value below was printed by numpy 2.4.6 in a shell, e.g.
    // `python -c "import numpy as np; r = np.random.RandomState(5489); print(r.randint(0, 2**32, dtype=np.uint64))"`.

    #[test]
    fn raw_draws_are_mt19937s() {
        // The reference MT19937 output for init_genrand(5489): 3499211612, 581869302, ...
        let mut r = RandomState::new(5489);
        assert_eq!(
            [r.next_u32(), r.next_u32(), r.next_u32()],
            [3_499_211_612, 581_869_302, 3_890_346_734]
        );
    }

    #[test]
    fn randint_matches_numpy() {
        // [np.random.RandomState(s).randint(0, 10) for s in range(5)] == [5, 5, 8, 8, 7]
        let first: Vec<i64> = (0..5).map(|s| RandomState::new(s).randint(0, 10)).collect();
        assert_eq!(first, [5, 5, 8, 8, 7]);
        // r = np.random.RandomState(7); [r.randint(1, 9) for _ in range(6)] == [8, 5, 2, 7, 4, 4]
        let mut r = RandomState::new(7);
        let draws: Vec<i64> = (0..6).map(|_| r.randint(1, 9)).collect();
        assert_eq!(draws, [8, 5, 2, 7, 4, 4]);
    }

    #[test]
    fn shuffle_matches_numpy() {
        // x = list(range(10)); np.random.RandomState(3).shuffle(x); x == [5, 4, 1, 2, 9, 6, 7, 0, 3, 8]
        let mut x: Vec<u32> = (0..10).collect();
        RandomState::new(3).shuffle(&mut x);
        assert_eq!(x, [5, 4, 1, 2, 9, 6, 7, 0, 3, 8]);
    }
}
