//! FFT plans cached per thread: planning computes every twiddle factor (for 2¹⁸ points that is
//! most of the cost of one transform), and realisations and estimators reuse the same sizes.

use std::cell::RefCell;
use std::sync::Arc;

use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};

thread_local! {
    static PLANNER: RefCell<RealFftPlanner<f64>> = RefCell::new(RealFftPlanner::new());
}

/// The forward real FFT of length `n`.
pub fn forward(n: usize) -> Arc<dyn RealToComplex<f64>> {
    PLANNER.with(|p| p.borrow_mut().plan_fft_forward(n))
}

/// The inverse (unnormalised) real FFT of length `n`.
pub fn inverse(n: usize) -> Arc<dyn ComplexToReal<f64>> {
    PLANNER.with(|p| p.borrow_mut().plan_fft_inverse(n))
}
