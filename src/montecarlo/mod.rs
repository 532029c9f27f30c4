//! Monte Carlo in the time domain (MODEL.md §3, §6, §9): force synthesis, time integration and
//! estimators. Every random stream is ChaCha8 seeded by `(seed, realisation)`, so the same seed
//! gives bit-identical results whatever the thread count.

pub mod estimators;
pub mod fft;
pub mod integrate;
pub mod synthesis;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The random stream of realisation `index` of a run seeded `seed`.
pub fn stream(seed: u64, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    rng
}
