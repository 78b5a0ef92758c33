//! Stable hashing: the same text gives the same number on every platform and in every run,
//! so seeds derived from problem ids and digests of files are reproducible.

/// FNV-1a 64 of `text`: a stable hash for seeds and file digests.
pub fn fnv(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}
