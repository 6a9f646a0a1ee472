//! Inlinable exp, atan, atan2, asin and sin_cos for the hot paths.
//!
//! Every environment sample evaluates two exponentials (density and the logistic wind) and the
//! turbulence three more per draw: a million calls per Monte Carlo run. The libm call is
//! accurate and fast, but it is a call: every live floating-point register of the caller is
//! spilled around it (all of them are caller-saved on x86-64). [`exp`] is plain arithmetic the
//! compiler inlines and schedules with the surrounding code, and, being pure Rust, gives the
//! same bits on every platform (libm versions may differ in the last bit).
//!
//! Method (Cody & Waite reduction, as in fdlibm): x = k ln2 + r with k = round(x / ln2) and
//! |r| <= ln2 / 2, ln2 split in a high part with trailing zero bits (k ln2_hi is exact) and a
//! low part; exp(r) by its Taylor series to degree 13 (truncation < r^14 / 14! = 4e-18
//! relative), evaluated by Estrin's scheme for a short dependency chain; then the exact scaling
//! by 2^k through the exponent bits. Outside |x| < 708 (overflow, subnormal results, NaN,
//! infinities) it defers to `f64::exp`. Tests: relative error within 2 ulp of `f64::exp` over
//! dense sweeps, exact at 0, and the special values.
//!
//! The trigonometric functions serve the GNC tick (air-data angles, bearings, headings) and the
//! planner, for the same reason; each documents its method and tested accuracy.

/// 1 / ln 2.
const LOG2_E: f64 = std::f64::consts::LOG2_E;
/// High part of ln 2: 32 significant bits, so k * LN2_HI is exact for |k| < 2^20.
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
/// ln 2 - LN2_HI.
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
/// 1.5 * 2^52: adding and subtracting it rounds to the nearest integer (ties to even) and
/// leaves that integer in the low bits of the sum.
const ROUND_SHIFT: f64 = 6_755_399_441_055_744.0;
/// Largest |x| handled inline: k stays within [-1021, 1022], a normal 2^k.
const FAST_LIMIT: f64 = 708.0;

/// 1 / i! for i = 0..=13.
const INV_FACTORIAL: [f64; 14] = [
    1.0,
    1.0,
    0.5,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5_040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
    1.0 / 6_227_020_800.0,
];

/// e^x, within 2 ulp of `f64::exp` (module docs); any input, including NaN and infinities.
#[inline]
pub fn exp(x: f64) -> f64 {
    // NaN fails the comparison and takes the libm path too.
    if x.abs() >= FAST_LIMIT || x.is_nan() {
        return x.exp();
    }
    let shifted = x * LOG2_E + ROUND_SHIFT;
    let kf = shifted - ROUND_SHIFT;
    // The integer k sits in the low mantissa bits of `shifted` (|k| < 2^51).
    let k = shifted.to_bits().wrapping_sub(ROUND_SHIFT.to_bits()) as i64;
    let r = (x - kf * LN2_HI) - kf * LN2_LO;
    let c = &INV_FACTORIAL;
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let p01 = c[0] + c[1] * r;
    let p23 = c[2] + c[3] * r;
    let p45 = c[4] + c[5] * r;
    let p67 = c[6] + c[7] * r;
    let p89 = c[8] + c[9] * r;
    let p1011 = c[10] + c[11] * r;
    let p1213 = c[12] + c[13] * r;
    let low = (p01 + r2 * p23) + r4 * (p45 + r2 * p67);
    let high = (p89 + r2 * p1011) + r4 * p1213;
    let poly = low + r8 * high;
    let scale = f64::from_bits(((k + 1023) as u64) << 52);
    poly * scale
}

/// Numerator coefficients of [`atan`]'s rational approximation on |x| <= 0.66 (Cephes), highest
/// power of x^2 first: shared with the SIMD-lane version in parafoil-dyn, which must give the
/// same bits.
pub const ATAN_P: [f64; 5] = [
    -8.750_608_600_031_904e-1,
    -1.615_753_718_733_365e1,
    -7.500_855_792_314_705e1,
    -1.228_866_684_490_136_2e2,
    -6.485_021_904_942_025e1,
];
/// Denominator coefficients of [`atan`]'s rational approximation (monic, highest power of x^2
/// first, the leading 1 omitted).
pub const ATAN_Q: [f64; 5] = [
    2.485_846_490_142_306_3e1,
    1.650_270_098_316_988_6e2,
    4.328_810_604_912_903e2,
    4.853_903_996_359_137e2,
    1.945_506_571_482_614e2,
];

/// Arc tangent, rad, to within 2 ulp: Moshier's Cephes `atan` (range reduction at tan(3 pi/8)
/// and 0.66, then a degree 4/5 rational approximation in x^2). Inlined: the 6-DOF
/// derivative calls it twice per stage, where a libm call would spill the caller's registers.
#[inline]
pub fn atan(x: f64) -> f64 {
    const T3P8: f64 = 2.414_213_562_373_095; // tan(3 pi / 8)
    const MOREBITS: f64 = 6.123_233_995_736_766e-17;
    const P: [f64; 5] = ATAN_P;
    const Q: [f64; 5] = ATAN_Q;
    let a = x.abs();
    let (base, t, extra) = if a > T3P8 {
        (std::f64::consts::FRAC_PI_2, -1.0 / a, MOREBITS)
    } else if a <= 0.66 {
        (0.0, a, 0.0)
    } else {
        (
            std::f64::consts::FRAC_PI_4,
            (a - 1.0) / (a + 1.0),
            0.5 * MOREBITS,
        )
    };
    let z = t * t;
    let p = (((P[0] * z + P[1]) * z + P[2]) * z + P[3]) * z + P[4];
    let q = ((((z + Q[0]) * z + Q[1]) * z + Q[2]) * z + Q[3]) * z + Q[4];
    let r = base + (t * (z * p / q) + t + extra);
    r.copysign(x)
}

/// atan2(y, x), rad in [-pi, pi], from the inline [`atan`] with the quadrant fixed up; within
/// 4 ulp of `f64::atan2` plus 1e-16 rad (tests). Zero `x`, non-finite inputs and the signed
/// zeros go to libm.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() || !y.is_finite() || (x < 0.0 && y == 0.0) {
        return y.atan2(x);
    }
    // One inline atan for both half-planes keeps the function small enough to inline.
    let a = atan(y / x);
    if x > 0.0 {
        a
    } else if y > 0.0 {
        a + std::f64::consts::PI
    } else {
        a - std::f64::consts::PI
    }
}

/// asin(x), rad, for x in [-1, 1]: atan2(x, sqrt(1 - x^2)) with 1 - x^2 formed as
/// (1 - x)(1 + x) (no cancellation near |x| = 1). NaN outside [-1, 1], like libm.
#[inline]
pub fn asin(x: f64) -> f64 {
    if x.abs() <= 1.0 {
        atan2(x, ((1.0 - x) * (1.0 + x)).sqrt())
    } else {
        x.asin()
    }
}

/// pi/2 in three parts (fdlibm's pio2_1, pio2_1t split): PIO2_HI has 33 significant bits, so
/// k * PIO2_HI is exact for |k| < 2^20.
const PIO2_HI: f64 = 1.570_796_326_734_125_6;
const PIO2_LO: f64 = 6.077_100_506_506_192e-11;
/// Largest |x| reduced inline.
const SIN_COS_LIMIT: f64 = 1.0e5;

/// (sin x, cos x) within 2 ulp of libm (plus 1e-24 absolute, for results near zero): Cody-Waite
/// reduction by multiples of pi/2 and the fdlibm kernels on [-pi/4, pi/4]. |x| > 1e5 and
/// non-finite x go to libm.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // NaN fails the comparison: libm too.
    if x.abs() > SIN_COS_LIMIT || x.is_nan() {
        return x.sin_cos();
    }
    let shifted = x * std::f64::consts::FRAC_2_PI + ROUND_SHIFT;
    let kf = shifted - ROUND_SHIFT;
    let k = shifted.to_bits().wrapping_sub(ROUND_SHIFT.to_bits());
    let r = (x - kf * PIO2_HI) - kf * PIO2_LO;
    let z = r * r;
    // fdlibm __kernel_sin / __kernel_cos coefficients (|r| <= pi/4, tail neglected).
    let s = r + r
        * z
        * (-1.666_666_666_666_663_2e-1
            + z * (8.333_333_333_322_49e-3
                + z * (-1.984_126_982_985_795e-4
                    + z * (2.755_731_370_707_006_8e-6
                        + z * (-2.505_076_025_340_686_3e-8 + z * 1.589_690_995_211_55e-10)))));
    let cr = z
        * z
        * (4.166_666_666_666_66e-2
            + z * (-1.388_888_888_887_411e-3
                + z * (2.480_158_728_947_673e-5
                    + z * (-2.755_731_435_139_066_3e-7
                        + z * (2.087_572_321_298_175e-9 + z * -1.135_964_755_778_819_5e-11)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + (((1.0 - w) - hz) + cr);
    match k & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::{asin, atan2, exp, sin_cos};

    fn ulps(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs() / f64::EPSILON
    }

    #[test]
    fn matches_libm_within_two_ulp() {
        // Dense sweeps over the ranges the models use (density exponents -0.01..-10, logistic
        // arguments -10..10, turbulence -1e-4..0) and the whole inline range.
        let mut worst: f64 = 0.0;
        for i in -200_000..=200_000 {
            for x in [i as f64 * 3.54e-3, i as f64 * 5.0e-5, i as f64 * 1.3e-9] {
                let (ours, reference) = (exp(x), x.exp());
                worst = worst.max(ulps(ours, reference));
            }
        }
        assert!(worst <= 2.0, "worst error {worst} ulp");
        // Both ends of the inline range, and just outside it.
        for x in [-707.99, -700.5, 700.5, 707.99, -708.5, 708.5, 709.7, -745.0] {
            assert!(ulps(exp(x), x.exp()) <= 2.0, "x {x}");
        }
    }

    #[test]
    fn exact_and_special_values() {
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-0.0), 1.0);
        assert_eq!(exp(f64::INFINITY), f64::INFINITY);
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
        assert!(exp(f64::NAN).is_nan());
        assert_eq!(exp(1_000.0), f64::INFINITY);
        assert_eq!(exp(-1_000.0), 0.0);
        // A subnormal result comes from libm.
        assert_eq!(exp(-740.0), (-740.0f64).exp());
    }

    #[test]
    fn trig_matches_libm() {
        let close = |ours: f64, reference: f64, ulp: f64, abs: f64| {
            (ours - reference).abs() <= ulp * f64::EPSILON * reference.abs() + abs
        };
        for i in -300_000..=300_000 {
            let x = i as f64 * 3.3e-4; // -99..99 rad
            let (s, c) = sin_cos(x);
            let (rs, rc) = x.sin_cos();
            assert!(
                close(s, rs, 2.0, 1e-24) && close(c, rc, 2.0, 1e-24),
                "sin_cos({x})"
            );
            for y in [x, x * 1e-3, x * 1e3] {
                for xx in [1.7, -0.3, 1e-3, -250.0] {
                    assert!(
                        close(atan2(y, xx), y.atan2(xx), 4.0, 1e-16),
                        "atan2({y}, {xx})"
                    );
                    assert!(
                        close(atan2(xx, y), xx.atan2(y), 4.0, 1e-16),
                        "atan2({xx}, {y})"
                    );
                }
            }
            let u = i as f64 / 300_000.0;
            assert!(close(asin(u), u.asin(), 4.0, 1e-16), "asin({u})");
        }
        for x in [0.0, -0.0, 1e5, -1e5, 2e5, f64::INFINITY, f64::NAN] {
            let (s, c) = sin_cos(x);
            let (rs, rc) = x.sin_cos();
            assert!(
                s.to_bits() == rs.to_bits()
                    || close(s, rs, 2.0, 1e-24)
                    || (s.is_nan() && rs.is_nan())
            );
            assert!(
                c.to_bits() == rc.to_bits()
                    || close(c, rc, 2.0, 1e-24)
                    || (c.is_nan() && rc.is_nan())
            );
        }
        for (y, x) in [
            (0.0, 0.0),
            (-0.0, -1.0),
            (0.0, -1.0),
            (1.0, 0.0),
            (-1.0, -0.0),
            (f64::NAN, 1.0),
        ] {
            let (a, b) = (atan2(y, x), y.atan2(x));
            assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                "atan2({y}, {x})"
            );
        }
        assert_eq!(asin(1.0), std::f64::consts::FRAC_PI_2);
        assert!(asin(1.5).is_nan());
    }
}
