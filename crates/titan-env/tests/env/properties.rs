//! Property tests: the models stay physical for any altitude a trajectory can reach.

use proptest::prelude::*;
use titan_env::{Atmosphere, LogisticZonal, TabulatedAtmosphere, WindField};

proptest! {
    /// The Huygens table's density is finite, positive and non-increasing with altitude over
    /// [-10 km, 500 km], including the extrapolated ends.
    #[test]
    fn huygens_density_positive_finite_monotone(a in -10_000.0..500_000.0_f64, b in -10_000.0..500_000.0_f64) {
        let t = TabulatedAtmosphere::huygens();
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        let (rho_lo, rho_hi) = (t.density_kg_m3(lo), t.density_kg_m3(hi));
        prop_assert!(rho_lo.is_finite() && rho_lo > 0.0);
        prop_assert!(rho_hi.is_finite() && rho_hi > 0.0);
        prop_assert!(rho_hi <= rho_lo, "rho({hi}) = {rho_hi} > rho({lo}) = {rho_lo}");
        let p = t.pressure_pa(lo).unwrap();
        prop_assert!(p.is_finite() && p > 0.0);
    }

    /// The logistic wind stays within [0, W300] and its gradient is finite and non-negative
    /// for any finite altitude and any valid parameters.
    #[test]
    fn logistic_wind_bounded(
        z in -1.0e9..1.0e9_f64,
        w300 in 0.0..200.0_f64,
        z0 in -1.0e5..3.0e5_f64,
        l in 1.0..1.0e5_f64,
    ) {
        let w = LogisticZonal::new(w300, z0, l).unwrap();
        let v = w.wind_ned_m_s(z);
        prop_assert!(v.y >= 0.0 && v.y <= w300, "W = {}", v.y);
        let g = w.wind_gradient_ned(z).y;
        prop_assert!(g.is_finite() && g >= 0.0);
    }
}
