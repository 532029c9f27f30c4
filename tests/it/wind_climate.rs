//! The long-term wind distribution's bins (FATIGUE.md §5) against hand-computed values.

use std::f64::consts::PI;

use stochtower::model::wind_climate::{bins, WindDistribution};

/// IEC class I (V_ave = 10 m/s), cut-in 3, cut-out 25 m/s: the operating range holds
/// exp(−π (3/20)²) − exp(−π (25/20)²) = 0.931755 − 0.007383 = 0.924372.
#[test]
fn rayleigh_bins_hold_the_operating_range_and_report_the_rest() {
    let rayleigh = WindDistribution::Rayleigh { mean_m_per_s: 10.0 };
    let cases: Vec<f64> = (0..15).map(|i| 4.0 + 1.5 * i as f64).collect();
    let b = bins(&rayleigh, &cases, 3.0, 25.0).unwrap();
    let operating = (-PI * 0.15f64.powi(2)).exp() - (-PI * 1.25f64.powi(2)).exp();
    assert!((b.operating_fraction - operating).abs() < 1e-15);
    assert!((operating - 0.924372).abs() < 1e-6);
    let total: f64 = b.probabilities.iter().sum();
    assert!((total - operating).abs() < 1e-14);
    assert!((b.not_covered_fraction - (1.0 - operating)).abs() < 1e-15);
    // Edges halfway between cases: the bin of 10 m/s is 9.25 … 10.75 m/s.
    assert_eq!(b.edges_m_per_s[4], 9.25);
    assert_eq!(b.edges_m_per_s[5], 10.75);
    let p10 = (-PI * (9.25f64 / 20.0).powi(2)).exp() - (-PI * (10.75f64 / 20.0).powi(2)).exp();
    assert!((b.probabilities[4] - p10).abs() < 1e-15);
    // A Rayleigh law is the Weibull of shape 2 and scale 2 V_ave / √π.
    let weibull = WindDistribution::Weibull {
        shape: 2.0,
        scale_m_per_s: 20.0 / PI.sqrt(),
    };
    let w = bins(&weibull, &cases, 3.0, 25.0).unwrap();
    for (a, b) in w.probabilities.iter().zip(&b.probabilities) {
        assert!((a - b).abs() < 1e-14);
    }
    // Cases outside the operating range or out of order are refused.
    assert!(bins(&rayleigh, &[2.0, 10.0], 3.0, 25.0).is_none());
    assert!(bins(&rayleigh, &[10.0, 8.0], 3.0, 25.0).is_none());
    assert!(bins(&rayleigh, &[], 3.0, 25.0).is_none());
}
