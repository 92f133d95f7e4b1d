//! xorshift64*: deterministic, dependency-free random numbers for the tests' random states, the
//! same on every machine. Shared by the test binaries, each including this file with `#[path]`
//! (it is not part of the scene-support module beside it).
#![allow(dead_code)]

/// The generator's state (any nonzero value; [`Rng::new`] spreads a small seed).
pub struct Rng(pub u64);

impl Rng {
    /// Seeded by a small integer, spread by the golden-ratio multiplier (never 0).
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Uniform in [-1, 1).
    pub fn sym(&mut self) -> f64 {
        2.0 * self.uniform() - 1.0
    }
}
