//! Layer 2: Dryden-like turbulence, an AR(1) process per NED axis on its own fixed clock.

use std::cell::Cell;

use rand::Rng;

use super::{Ramp, normal};
use crate::error::{EnvError, check_non_negative, check_positive};

/// Number of turbulence samples kept, so any time within the last
/// `(TURBULENCE_HISTORY - 1) * sample_interval_s` (6.3 s at the default 0.1 s) can be evaluated:
/// an RK4 step shorter than that sees a continuous, interpolated wind at all its stages.
pub const TURBULENCE_HISTORY: usize = 64;

/// Fraction of a turbulence sample interval by which a time may fall outside the retained
/// samples and still be interpolated in the end interval, and by which a time just below a
/// sample still belongs to the interval starting there (absorbs rounding of sample times).
pub(super) const SAMPLE_EDGE_TOLERANCE: f64 = 1e-6;

/// Dryden-like turbulence, one first-order autoregressive (AR(1)) process per NED axis.
///
/// Each axis carries a unit-variance process `x[k+1] = a x[k] + sqrt(1 - a^2) n[k]` with
/// `a = exp(-V dt / L)` (docs/physics.md section 6; `V` the air-relative speed, `L` the axis' length
/// scale at the current altitude, `n` standard normal), advanced on its own fixed clock
/// `sample_interval_s`; the turbulence is `sigma(alt) * x`. For a constant sigma this is exactly
/// `u[k+1] = a u[k] + sigma sqrt(1 - a^2) n[k]`; scaling a unit process keeps the variance
/// right when the vehicle descends through a change of sigma.
///
/// Altitude dependence follows the MIL-F-8785C low-altitude forms with Earth's 1000 ft
/// (305 m) boundary layer replaced by Titan's `boundary_layer_depth_m`, h_bl:
/// - below h_bl: vertical length `L_w = h`, horizontal `L_u = L_v = h / (0.177 + 0.823 h /
///   h_bl)^1.2` (MIL-F-8785C's `h / (0.177 + 0.000823 h)^1.2`, h in ft), both at least
///   `min_length_scale_m`; sigma = `sigma_boundary_m_s`;
/// - above 2 h_bl: all lengths `length_scale_aloft_m`, sigma = `sigma_aloft_m_s`;
/// - in between, lengths and sigma are interpolated linearly (as MIL-F-8785C does between
///   1000 and 2000 ft).
///
/// Sigma is the same on all three axes: the first-order form does not resolve Dryden's
/// longitudinal/lateral spectral shapes, and horizontal axes are NED north and east rather than
/// along the flight path (isotropic horizontally, so the orientation does not matter).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurbulenceConfig {
    /// Time between AR(1) samples, s. Default 0.1 (brief of the simulator: a fixed clock,
    /// independent of the integration step; 10 samples per second resolve a 5 m/s descent
    /// through eddies of a few metres).
    pub sample_interval_s: f64,
    /// Depth of the surface boundary layer, m. Default 300 (docs/physics.md section 6).
    pub boundary_layer_depth_m: f64,
    /// Standard deviation in the boundary layer, m/s, each axis. Default 0.1
    /// (docs/physics.md section 6, Lorenz 2017 from Huygens).
    pub sigma_boundary_m_s: f64,
    /// Standard deviation above twice the boundary-layer depth, m/s, each axis. Default 0.3:
    /// no Titan measurement constrains it; three times the boundary value is a modest choice
    /// that stays well below the 2 m/s of the large-scale layer, so the layers remain distinct
    /// in scale. Scenarios should set it explicitly for sensitivity studies.
    pub sigma_aloft_m_s: f64,
    /// Length scale of all axes above twice the boundary-layer depth, m. Default 533.4
    /// (MIL-F-8785C Dryden medium/high altitude: 1750 ft).
    pub length_scale_aloft_m: f64,
    /// Lower bound on the length scales near the ground, m. Default 10 (keeps `a` away from 0
    /// at touchdown, where `L_w = h` would vanish).
    pub min_length_scale_m: f64,
}

impl Default for TurbulenceConfig {
    fn default() -> Self {
        Self {
            sample_interval_s: 0.1,
            boundary_layer_depth_m: 300.0,
            sigma_boundary_m_s: 0.1,
            sigma_aloft_m_s: 0.3,
            length_scale_aloft_m: 533.4,
            min_length_scale_m: 10.0,
        }
    }
}

impl TurbulenceConfig {
    /// Checks every field; errors name it as `turbulence.<field>`.
    pub fn validate(&self) -> Result<(), EnvError> {
        check_positive("turbulence.sample_interval_s", self.sample_interval_s)?;
        check_positive(
            "turbulence.boundary_layer_depth_m",
            self.boundary_layer_depth_m,
        )?;
        check_non_negative("turbulence.sigma_boundary_m_s", self.sigma_boundary_m_s)?;
        check_non_negative("turbulence.sigma_aloft_m_s", self.sigma_aloft_m_s)?;
        check_positive("turbulence.length_scale_aloft_m", self.length_scale_aloft_m)?;
        check_positive("turbulence.min_length_scale_m", self.min_length_scale_m)?;
        Ok(())
    }

    /// Fraction of the way from the boundary-layer values to the aloft values at `alt_m`.
    #[inline]
    fn blend(&self, alt_m: f64) -> f64 {
        ((alt_m - self.boundary_layer_depth_m) / self.boundary_layer_depth_m).clamp(0.0, 1.0)
    }

    /// Standard deviation, m/s (each axis), at altitude `alt_m` (m), and its derivative with
    /// respect to altitude, (m/s)/m.
    #[inline]
    pub fn sigma_m_s(&self, alt_m: f64) -> (f64, f64) {
        self.sigma_ramp().eval(alt_m)
    }

    /// The sigma profile (boundary-layer value up to h_bl, the aloft value from 2 h_bl) in the
    /// form the per-sample path evaluates.
    fn sigma_ramp(&self) -> Ramp {
        Ramp::new(
            self.boundary_layer_depth_m,
            self.boundary_layer_depth_m,
            self.sigma_boundary_m_s,
            self.sigma_aloft_m_s,
        )
    }

    /// Length scales `[north, east, down]`, m, at altitude `alt_m` (m).
    #[inline]
    pub fn length_scales_m(&self, alt_m: f64) -> [f64; 3] {
        let h_bl = self.boundary_layer_depth_m;
        let f = self.blend(alt_m);
        let (l_h, l_w) = if f > 0.0 {
            let l_h = h_bl + f * (self.length_scale_aloft_m - h_bl);
            (l_h, l_h)
        } else {
            let h = alt_m.max(0.0);
            (h / (0.177 + 0.823 * h / h_bl).powf(1.2), h)
        };
        let l_h = l_h.max(self.min_length_scale_m);
        let l_w = l_w.max(self.min_length_scale_m);
        [l_h, l_h, l_w]
    }
}

/// The running AR(1) turbulence process.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct TurbulenceState {
    config: TurbulenceConfig,
    /// Time of sample 0, s; `None` until the first `advance`.
    pub(super) origin_s: Option<f64>,
    /// Index of the newest sample.
    pub(super) newest: u64,
    /// Unit-variance samples `[north, east, down]`, sample k at `k % TURBULENCE_HISTORY`.
    ring: [[f64; 3]; TURBULENCE_HISTORY],
    /// 1 / sample_interval_s, 1/s.
    inv_interval: f64,
    /// `config.sigma_m_s` in precomputed form.
    pub(super) sigma: Ramp,
    /// The latest lookup of [`TurbulenceState::segment`].
    memo: SegmentMemo,
}

/// The latest segment lookup with its key (the time's bits and the newest sample index):
/// a run step looks up each of its two times several times between draws (the step's start,
/// its tick, its first stages; the midpoint tick and the later stages), and the same key
/// always finds the same piece. Not part of the state's value: clones start from it,
/// comparisons ignore it.
#[derive(Debug, Clone, Default)]
struct SegmentMemo(Cell<Option<(u64, u64, TurbulenceSegment)>>);

impl PartialEq for SegmentMemo {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl TurbulenceState {
    pub(super) fn new(config: TurbulenceConfig) -> Self {
        Self {
            config,
            origin_s: None,
            newest: 0,
            ring: [[0.0; 3]; TURBULENCE_HISTORY],
            inv_interval: 1.0 / config.sample_interval_s,
            sigma: config.sigma_ramp(),
            memo: SegmentMemo::default(),
        }
    }

    #[inline]
    fn slot(k: u64) -> usize {
        (k % TURBULENCE_HISTORY as u64) as usize
    }

    #[inline]
    fn sample_time(&self, origin: f64, k: u64) -> f64 {
        origin + k as f64 * self.config.sample_interval_s
    }

    pub(super) fn advance<R: Rng + ?Sized>(
        &mut self,
        t_s: f64,
        airspeed_m_s: f64,
        alt_m: f64,
        rng: &mut R,
    ) {
        if !t_s.is_finite() {
            return;
        }
        let origin = match self.origin_s {
            Some(o) => o,
            None => {
                // Stationary start: the first sample already has unit variance.
                self.ring[0] = [normal(rng), normal(rng), normal(rng)];
                self.newest = 0;
                self.origin_s = Some(t_s);
                t_s
            }
        };
        if self.newest > 0 && self.sample_time(origin, self.newest) >= t_s {
            return;
        }
        // Sanitise the inputs the vehicle state supplies, so a bad state cannot poison the
        // process: a non-finite speed freezes it for this draw, a bad altitude uses the aloft
        // length scales.
        let v = if airspeed_m_s.is_finite() {
            airspeed_m_s.abs()
        } else {
            0.0
        };
        let alt = if alt_m.is_nan() { f64::INFINITY } else { alt_m };
        let dt = self.config.sample_interval_s;
        let lengths = self.config.length_scales_m(alt);
        let mut a = [0.0; 3];
        let mut b = [0.0; 3];
        for j in 0..3 {
            // Axes with the previous axis's length scale (the horizontal pair always, all three
            // above the boundary layer) share its coefficients: one exponential serves them.
            if j > 0 && lengths[j] == lengths[j - 1] {
                (a[j], b[j]) = (a[j - 1], b[j - 1]);
            } else {
                a[j] = crate::fastmath::exp(-v * dt / lengths[j]);
                b[j] = (1.0 - a[j] * a[j]).max(0.0).sqrt();
            }
        }
        while self.newest == 0 || self.sample_time(origin, self.newest) < t_s {
            let prev = self.ring[Self::slot(self.newest)];
            let mut next = [0.0; 3];
            for j in 0..3 {
                next[j] = a[j] * prev[j] + b[j] * normal(rng);
            }
            self.newest += 1;
            self.ring[Self::slot(self.newest)] = next;
        }
    }

    /// Unit-variance value at `t_s` and its time derivative, 1/s.
    #[inline]
    pub(super) fn unit(&self, t_s: f64) -> ([f64; 3], [f64; 3]) {
        let segment = self.segment(t_s);
        segment.eval(segment.position(t_s))
    }

    /// The piece of the piecewise-linear process that [`TurbulenceState::unit`] evaluates at
    /// `t_s`: an interval between two samples, or a held value before the first, beyond the
    /// newest or older than the retained history.
    #[inline]
    pub(super) fn segment(&self, t_s: f64) -> TurbulenceSegment {
        let key = (t_s.to_bits(), self.newest);
        if let Some((t_bits, newest, piece)) = self.memo.0.get()
            && (t_bits, newest) == key
        {
            return piece;
        }
        let piece = self.lookup(t_s);
        self.memo.0.set(Some((key.0, key.1, piece)));
        piece
    }

    /// The lookup behind [`TurbulenceState::segment`].
    #[inline]
    pub(super) fn lookup(&self, t_s: f64) -> TurbulenceSegment {
        let inv_dt = self.inv_interval;
        let held = |origin_s: f64, x0: [f64; 3], lo: f64, hi: f64| TurbulenceSegment {
            origin_s,
            inv_interval: inv_dt,
            lo,
            hi,
            k: 0.0,
            x0,
            step: [0.0; 3],
            rate: [0.0; 3],
        };
        let Some(origin) = self.origin_s else {
            return held(0.0, [0.0; 3], f64::NEG_INFINITY, f64::INFINITY);
        };
        let oldest = self.newest.saturating_sub(TURBULENCE_HISTORY as u64 - 1);
        let s = (t_s - origin) * inv_dt;
        if s.is_nan() {
            return held(origin, [f64::NAN; 3], f64::NAN, f64::NAN);
        }
        // Sample indices stay far below 2^53, so the signed conversions are exact (and one
        // instruction each on baseline x86-64, unlike the unsigned ones).
        let (newest, oldest_i) = (self.newest as i64, oldest as i64);
        // A time that lands on the newest (oldest) sample up to rounding, e.g. the last RK4
        // stage at exactly the time just advanced to, still belongs to the last (first)
        // interval, so it gets that interval's slope rather than a held value and zero rate.
        let top = newest as f64 + SAMPLE_EDGE_TOLERANCE;
        let bottom = oldest_i as f64 - SAMPLE_EDGE_TOLERANCE;
        if newest == 0 || s > top {
            // Not advanced this far: hold the newest sample.
            let lo = if newest == 0 { f64::NEG_INFINITY } else { top };
            return held(
                origin,
                self.ring[Self::slot(self.newest)],
                lo,
                f64::INFINITY,
            );
        }
        if s < bottom {
            // Older than the retained history: hold the oldest sample.
            return held(
                origin,
                self.ring[Self::slot(oldest)],
                f64::NEG_INFINITY,
                bottom,
            );
        }
        // oldest <= k < newest. A time within the tolerance below a sample belongs to the
        // interval that starts there: a step that begins on a sample time up to rounding (the
        // runner's steps start on the turbulence clock's ticks) gets the rate of the interval
        // it integrates over. f may leave [0, 1] by the tolerance (negligible extrapolation,
        // keeps the value continuous). s + tolerance >= 0 here, so truncation is the floor.
        let k = ((s + SAMPLE_EDGE_TOLERANCE) as i64).clamp(oldest_i, newest - 1);
        let kf = k as f64;
        // The piece reaches the tolerance past its upper sample too: a step's last stage there,
        // up to rounding, stays on the interval the step integrates over.
        let (lo, hi) = (kf - SAMPLE_EDGE_TOLERANCE, kf + 1.0 + SAMPLE_EDGE_TOLERANCE);
        let k = k as u64;
        let (x0, x1) = (self.ring[Self::slot(k)], self.ring[Self::slot(k + 1)]);
        let mut step = [0.0; 3];
        let mut rate = [0.0; 3];
        for j in 0..3 {
            step[j] = x1[j] - x0[j];
            rate[j] = step[j] * inv_dt;
        }
        TurbulenceSegment {
            origin_s: origin,
            inv_interval: inv_dt,
            lo,
            hi,
            k: kf,
            x0,
            step,
            rate,
        }
    }
}

/// One linear piece of the unit turbulence process: between samples `k` and `k + 1`, or a held
/// value (zero step and rate). Valid for normalised times `s = (t - origin) / interval` in
/// `[lo, hi]`, the interval widened by the edge tolerance on both sides; within the tolerance
/// of its upper sample the lookup takes the next piece instead: the same value to 1e-6 of a
/// step, that piece's slope.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TurbulenceSegment {
    origin_s: f64,
    inv_interval: f64,
    lo: f64,
    hi: f64,
    k: f64,
    x0: [f64; 3],
    step: [f64; 3],
    rate: [f64; 3],
}

impl TurbulenceSegment {
    /// Normalised time of `t_s` (s): sample index units since the origin.
    #[inline(always)]
    pub(super) fn position(&self, t_s: f64) -> f64 {
        (t_s - self.origin_s) * self.inv_interval
    }

    #[inline(always)]
    pub(super) fn contains(&self, s: f64) -> bool {
        s >= self.lo && s <= self.hi
    }

    /// Unit value and its time derivative (1/s) at normalised time `s`.
    #[inline(always)]
    pub(super) fn eval(&self, s: f64) -> ([f64; 3], [f64; 3]) {
        let f = s - self.k;
        (
            std::array::from_fn(|j| self.x0[j] + f * self.step[j]),
            self.rate,
        )
    }
}
