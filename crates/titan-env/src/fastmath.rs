//! An inlinable exponential for the sampling hot path.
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

#[cfg(test)]
mod tests {
    use super::exp;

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
}
