//! The GNC's per-sample filters at another tick rate than the one they were designed for.
//!
//! Three filters of the GNC are defined per sample, as the paper defines them: the wind
//! estimator's window (eqs. 10-11, a number of samples), the density filter's fading-memory
//! factor (eq. 12) and the heading tracker's alpha-beta gains. Their defaults are designed at
//! [`DESIGN_RATE_HZ`]. At another rate [`Gnc::new`](crate::Gnc::new) flies them with the same
//! time behaviour: the window spans the same seconds, the fading memory forgets at the same
//! rate per second, and the tracker's error dynamics keep the same continuous-time poles
//! (`z' = z^(T'/T)`). At the design rate every setting is used exactly as given, so a 10 Hz GNC
//! is unchanged; a screening campaign can tick at 1-2 Hz and keep the filters' bandwidths.

/// The tick rate, Hz, at which the per-sample defaults of the wind window, the density
/// filter and the heading tracker are designed (the runner's default GNC rate).
pub const DESIGN_RATE_HZ: f64 = 10.0;

/// Window of `design_samples` samples at [`DESIGN_RATE_HZ`] carried to `rate_hz` (Hz): the
/// same duration, rounded to whole samples, at least one.
pub fn window_samples_at(design_samples: usize, rate_hz: f64) -> usize {
    if rate_hz == DESIGN_RATE_HZ {
        return design_samples;
    }
    let n = (design_samples as f64 * rate_hz / DESIGN_RATE_HZ).round();
    n.clamp(1.0, 1.0e6) as usize
}

/// Fading-memory factor `beta` (0 <= beta < 1, per sample at [`DESIGN_RATE_HZ`]) carried to
/// `rate_hz` (Hz): `beta^(design rate / rate)`, the same memory per second.
pub fn fading_memory_at(beta: f64, rate_hz: f64) -> f64 {
    if rate_hz == DESIGN_RATE_HZ {
        return beta;
    }
    beta.powf(DESIGN_RATE_HZ / rate_hz)
}

/// Alpha-beta tracker gains `(alpha, beta)` per sample at [`DESIGN_RATE_HZ`] carried to
/// `rate_hz` (Hz) with the same continuous-time poles. The tracker's error obeys
/// `z^2 - (2 - alpha - beta) z + (1 - alpha) = 0`; each root maps as `z^(T'/T)`, and the new
/// gains follow from the new roots' product and sum. Gains whose roots are not inside (0, 1)
/// on the real axis or the unit disc (no continuous-time equivalent) are returned unchanged.
pub fn alpha_beta_at(alpha: f64, beta: f64, rate_hz: f64) -> (f64, f64) {
    if rate_hz == DESIGN_RATE_HZ {
        return (alpha, beta);
    }
    let k = DESIGN_RATE_HZ / rate_hz;
    let sum = 2.0 - alpha - beta;
    let product = 1.0 - alpha;
    let disc = sum * sum - 4.0 * product;
    let (new_sum, new_product) = if disc < 0.0 {
        // Complex pair r e^(+-i theta): r^k e^(+-i k theta).
        let r = product.sqrt();
        let theta = (sum / (2.0 * r)).clamp(-1.0, 1.0).acos();
        let rk = r.powf(k);
        (2.0 * rk * (k * theta).cos(), rk * rk)
    } else {
        let (z1, z2) = ((sum + disc.sqrt()) / 2.0, (sum - disc.sqrt()) / 2.0);
        if !(z2 > 0.0 && z1 < 1.0) {
            return (alpha, beta);
        }
        let (a, b) = (z1.powf(k), z2.powf(k));
        (a + b, a * b)
    };
    let new_alpha = 1.0 - new_product;
    (new_alpha, 2.0 - new_alpha - new_sum)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tracker's error after `n` samples of its own recursion from a unit heading error,
    /// with the gains `g` at period `dt_s`.
    fn tracker_error(g: (f64, f64), dt_s: f64, steps: usize) -> f64 {
        // Track a constant heading of zero from an initial estimate of 1 rad: the estimate is
        // the error.
        let (mut psi, mut rate) = (1.0, 0.0);
        for _ in 0..steps {
            let pred = psi + rate * dt_s;
            let res = -pred;
            rate += g.1 / dt_s * res;
            psi = pred + g.0 * res;
        }
        psi
    }

    #[test]
    fn the_design_rate_keeps_every_setting_exactly() {
        assert_eq!(window_samples_at(100, DESIGN_RATE_HZ), 100);
        assert_eq!(fading_memory_at(0.8, DESIGN_RATE_HZ), 0.8);
        assert_eq!(alpha_beta_at(0.12, 0.006, DESIGN_RATE_HZ), (0.12, 0.006));
    }

    #[test]
    fn window_and_memory_keep_their_seconds() {
        // 100 samples at 10 Hz are 10 s: 20 samples at 2 Hz, 10 at 1 Hz.
        assert_eq!(window_samples_at(100, 2.0), 20);
        assert_eq!(window_samples_at(100, 1.0), 10);
        assert_eq!(window_samples_at(3, 1.0), 1);
        // beta = 0.8 per 0.1 s keeps 0.8^10 = 0.107 per second: one 1 Hz sample.
        assert!((fading_memory_at(0.8, 1.0) - 0.8f64.powi(10)).abs() < 1e-15);
        // Two 5 Hz samples forget as much as four 10 Hz samples.
        assert!((fading_memory_at(0.8, 5.0).powi(2) - 0.8f64.powi(4)).abs() < 1e-15);
    }

    #[test]
    fn the_tracker_at_a_lower_rate_follows_the_same_error_history() {
        // The defaults (0.12, 0.006) at 10 Hz against the mapped gains at 2 Hz and 1 Hz, from
        // the same 1 rad error. The same poles give the same decay: once the first coarse
        // steps are past, the errors at 5, 8 and 10 s agree within 0.02 rad (the error is
        // still 0.065 rad at 5 s). The unmapped gains at those rates decay 5-10 times slower.
        let design = (0.12, 0.006);
        for rate in [2.0, 1.0] {
            let g = alpha_beta_at(design.0, design.1, rate);
            let at =
                |gains, seconds: usize| tracker_error(gains, 1.0 / rate, seconds * rate as usize);
            for seconds in [5, 8, 10] {
                let fine = tracker_error(design, 0.1, seconds * 10);
                let coarse = at(g, seconds);
                assert!(
                    (fine - coarse).abs() < 0.02,
                    "{rate} Hz at {seconds} s: {fine} vs {coarse} (gains {g:?})"
                );
            }
            let unmapped = at(design, 5);
            assert!(unmapped > 0.15, "{rate} Hz unmapped at 5 s: {unmapped}");
            assert!(g.0 > design.0 && g.0 < 1.0 && g.1 > design.1, "{g:?}");
        }
    }

    #[test]
    fn the_mapped_poles_are_the_design_poles_to_the_ratio() {
        // Hand calculation for (0.12, 0.006): z^2 - 1.874 z + 0.88 = 0, r = sqrt(0.88),
        // cos(theta) = 1.874 / (2 r). At 1 Hz (k = 10): product r^20, sum 2 r^10 cos(10 theta).
        let r = 0.88f64.sqrt();
        let theta = (1.874 / (2.0 * r)).acos();
        let (a, b) = alpha_beta_at(0.12, 0.006, 1.0);
        assert!(((1.0 - a) - r.powi(20)).abs() < 1e-12);
        assert!(((2.0 - a - b) - 2.0 * r.powi(10) * (10.0 * theta).cos()).abs() < 1e-12);
    }
}
