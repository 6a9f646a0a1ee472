//! Wind perturbations beyond the mean profile: the three seeded layers of PHYSICS.md section 6
//! ("gust models extrapolated from Mars").
//!
//! 1. Large scale ([`LargeScaleConfig`]): altitude-correlated random offsets of the zonal and
//!    meridional mean wind, drawn once per run (GRAM-style perturbations).
//! 2. Small scale ([`TurbulenceConfig`]): Dryden-like turbulence (MIL-F-8785C length scales)
//!    as a first-order autoregressive process per NED axis on its own fixed clock.
//! 3. Discrete 1-cosine gusts ([`DiscreteGust`]).
//!
//! All vectors are in the target NED frame (x north, y east, z down), m/s. The wind the vehicle
//! sees is the mean wind plus [`WindPerturbation::offset_ned_m_s`]; the time derivative along
//! its path is [`WindPerturbation::offset_rate_ned_m_s2`]. Both are continuous in time and
//! altitude, so the apparent-mass terms in dW/dt stay bounded.

use nalgebra::Vector3;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::error::{EnvError, check_finite, check_non_negative, check_positive};

/// Largest number of altitude nodes a large-scale profile may have (memory guard).
const MAX_LARGE_SCALE_NODES: usize = 1_000_000;

/// Number of turbulence samples kept, so any time within the last
/// `(TURBULENCE_HISTORY - 1) * sample_interval_s` (6.3 s at the default 0.1 s) can be evaluated:
/// an RK4 step shorter than that sees a continuous, interpolated wind at all its stages.
pub const TURBULENCE_HISTORY: usize = 64;

/// Fraction of a turbulence sample interval by which a time may fall outside the retained
/// samples and still be interpolated in the end interval, and by which a time just below a
/// sample still belongs to the interval starting there (absorbs rounding of sample times).
const SAMPLE_EDGE_TOLERANCE: f64 = 1e-6;

/// Altitude-correlated random offsets of the mean horizontal wind.
///
/// Each horizontal component (north, east) is `sigma(alt) * x(alt)`, where `x` is a
/// unit-variance first-order Gauss-Markov sequence in altitude drawn once on a grid of nodes
/// `0, grid_spacing_m, 2 grid_spacing_m, ...` up to at least `top_altitude_m`, with node-to-node
/// correlation `exp(-grid_spacing_m / correlation_length_m)`, and interpolated linearly between
/// nodes (so the offset is continuous and has a gradient). Outside `[0, top]` the end node is
/// held. Linear interpolation lowers the standard deviation between nodes slightly (by ~4%
/// midway with the defaults); at the nodes it is exactly `sigma`.
///
/// `sigma(alt)` is `sigma_low_m_s` up to `low_layer_top_m`, `sigma_aloft_m_s` from
/// `low_layer_top_m + transition_depth_m` up, linear in between.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LargeScaleConfig {
    /// Standard deviation of each horizontal component aloft, m/s. Default 2.0
    /// (PHYSICS.md section 6: 1-5 m/s aloft; the lower end, as the paper's meridional
    /// "disturbance" is 1-2 m/s).
    pub sigma_aloft_m_s: f64,
    /// Standard deviation of each horizontal component in the lowest layer, m/s. Default 0.75
    /// (PHYSICS.md section 6: 0.5-1 m/s in the lowest 5 km).
    pub sigma_low_m_s: f64,
    /// Top of the low layer, m. Default 5000 (PHYSICS.md section 6: "lowest 5 km").
    pub low_layer_top_m: f64,
    /// Depth over which sigma ramps from the low to the aloft value, m. Default 5000
    /// (a choice: a smooth ramp over one layer depth, so sigma has no step).
    pub transition_depth_m: f64,
    /// Correlation length in altitude, m. Default 3000 (PHYSICS.md section 6: "a few km").
    pub correlation_length_m: f64,
    /// Spacing of the altitude grid, m. Default 500 (a sixth of the correlation length, so
    /// linear interpolation barely smooths the process).
    pub grid_spacing_m: f64,
    /// Altitude up to which the profile is drawn, m; the top node is held above. Default
    /// 200 000 (above the ~155 km start of a Huygens-like descent, PHYSICS.md section 5).
    pub top_altitude_m: f64,
}

impl Default for LargeScaleConfig {
    fn default() -> Self {
        Self {
            sigma_aloft_m_s: 2.0,
            sigma_low_m_s: 0.75,
            low_layer_top_m: 5_000.0,
            transition_depth_m: 5_000.0,
            correlation_length_m: 3_000.0,
            grid_spacing_m: 500.0,
            top_altitude_m: 200_000.0,
        }
    }
}

impl LargeScaleConfig {
    /// Checks every field; errors name it as `large_scale.<field>`.
    pub fn validate(&self) -> Result<(), EnvError> {
        check_non_negative("large_scale.sigma_aloft_m_s", self.sigma_aloft_m_s)?;
        check_non_negative("large_scale.sigma_low_m_s", self.sigma_low_m_s)?;
        check_non_negative("large_scale.low_layer_top_m", self.low_layer_top_m)?;
        check_positive("large_scale.transition_depth_m", self.transition_depth_m)?;
        check_positive(
            "large_scale.correlation_length_m",
            self.correlation_length_m,
        )?;
        check_positive("large_scale.grid_spacing_m", self.grid_spacing_m)?;
        check_positive("large_scale.top_altitude_m", self.top_altitude_m)?;
        if self.node_count() > MAX_LARGE_SCALE_NODES {
            return Err(EnvError::param(
                "large_scale.grid_spacing_m",
                self.grid_spacing_m,
                "too fine for top_altitude_m (more than 1e6 altitude nodes)",
            ));
        }
        Ok(())
    }

    /// Number of altitude nodes, the first at 0 m and the last at or above the top altitude.
    fn node_count(&self) -> usize {
        let intervals = (self.top_altitude_m / self.grid_spacing_m).ceil();
        if intervals.is_finite() && intervals < MAX_LARGE_SCALE_NODES as f64 {
            intervals as usize + 1
        } else {
            usize::MAX
        }
    }

    /// Standard deviation, m/s, of each horizontal component at altitude `alt_m` (m), and its
    /// derivative with respect to altitude, (m/s)/m.
    #[inline]
    pub fn sigma_m_s(&self, alt_m: f64) -> (f64, f64) {
        self.sigma_ramp().eval(alt_m)
    }

    /// The sigma profile in the form the per-sample path evaluates.
    fn sigma_ramp(&self) -> Ramp {
        Ramp::new(
            self.low_layer_top_m,
            self.transition_depth_m,
            self.sigma_low_m_s,
            self.sigma_aloft_m_s,
        )
    }
}

/// Dryden-like turbulence, one first-order autoregressive (AR(1)) process per NED axis.
///
/// Each axis carries a unit-variance process `x[k+1] = a x[k] + sqrt(1 - a^2) n[k]` with
/// `a = exp(-V dt / L)` (PHYSICS.md section 6; `V` the air-relative speed, `L` the axis' length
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
    /// Depth of the surface boundary layer, m. Default 300 (PHYSICS.md section 6).
    pub boundary_layer_depth_m: f64,
    /// Standard deviation in the boundary layer, m/s, each axis. Default 0.1
    /// (PHYSICS.md section 6, Lorenz 2017 from Huygens).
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

/// A discrete 1-cosine gust: `A (1 - cos(2 pi (t - t0) / D)) / 2` for `t0 <= t <= t0 + D`,
/// zero otherwise; peak `A` at mid-duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteGust {
    /// Simulation time at which the gust starts, s.
    pub start_time_s: f64,
    /// Duration of the gust, s (> 0).
    pub duration_s: f64,
    /// Peak wind added at mid-duration, m/s, NED.
    pub amplitude_ned_m_s: [f64; 3],
}

impl DiscreteGust {
    /// Checks the fields; errors name them as `gusts[index].<field>`.
    pub fn validate(&self, index: usize) -> Result<(), EnvError> {
        check_finite(format!("gusts[{index}].start_time_s"), self.start_time_s)?;
        check_positive(format!("gusts[{index}].duration_s"), self.duration_s)?;
        for (axis, a) in ["north", "east", "down"].iter().zip(self.amplitude_ned_m_s) {
            check_finite(format!("gusts[{index}].amplitude_ned_m_s.{axis}"), a)?;
        }
        Ok(())
    }

    /// The gust's shape factor in [0, 1] at time `t_s` (s) and its time derivative, 1/s.
    #[inline]
    fn shape(&self, t_s: f64) -> (f64, f64) {
        let tau = (t_s - self.start_time_s) / self.duration_s;
        if (0.0..=1.0).contains(&tau) {
            let w = std::f64::consts::TAU / self.duration_s;
            let phase = std::f64::consts::TAU * tau;
            (0.5 * (1.0 - phase.cos()), 0.5 * w * phase.sin())
        } else {
            (0.0, 0.0)
        }
    }

    /// Gust wind, m/s, NED, at time `t_s` (s).
    #[inline]
    pub fn wind_ned_m_s(&self, t_s: f64) -> Vector3<f64> {
        Vector3::from(self.amplitude_ned_m_s) * self.shape(t_s).0
    }

    /// Time derivative of the gust wind, m/s^2, NED, at time `t_s` (s).
    #[inline]
    pub fn rate_ned_m_s2(&self, t_s: f64) -> Vector3<f64> {
        Vector3::from(self.amplitude_ned_m_s) * self.shape(t_s).1
    }
}

/// Which perturbation layers to use and their parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct PerturbationConfig {
    /// Large-scale altitude-correlated offsets, or `None` for none.
    pub large_scale: Option<LargeScaleConfig>,
    /// Small-scale turbulence, or `None` for none.
    pub turbulence: Option<TurbulenceConfig>,
    /// Discrete gusts (may be empty).
    pub gusts: Vec<DiscreteGust>,
}

impl Default for PerturbationConfig {
    /// Both random layers with their PHYSICS.md defaults, no discrete gusts (PHYSICS.md calls
    /// them optional).
    fn default() -> Self {
        Self {
            large_scale: Some(LargeScaleConfig::default()),
            turbulence: Some(TurbulenceConfig::default()),
            gusts: Vec::new(),
        }
    }
}

impl PerturbationConfig {
    /// No perturbation at all.
    pub fn none() -> Self {
        Self {
            large_scale: None,
            turbulence: None,
            gusts: Vec::new(),
        }
    }

    /// Checks every layer; errors name the field.
    pub fn validate(&self) -> Result<(), EnvError> {
        if let Some(ls) = &self.large_scale {
            ls.validate()?;
        }
        if let Some(tc) = &self.turbulence {
            tc.validate()?;
        }
        for (i, g) in self.gusts.iter().enumerate() {
            g.validate(i)?;
        }
        Ok(())
    }
}

/// A standard deviation that ramps linearly from `low` below `start_m` to `high` above
/// `start_m + depth`, with its reciprocal depth and slope precomputed: built once per run for
/// the per-sample path, and behind the configurations' public `sigma_m_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ramp {
    start_m: f64,
    inv_depth: f64,
    low: f64,
    high: f64,
    slope: f64,
}

impl Ramp {
    fn new(start_m: f64, depth_m: f64, low: f64, high: f64) -> Self {
        Self {
            start_m,
            inv_depth: 1.0 / depth_m,
            low,
            high,
            slope: (high - low) / depth_m,
        }
    }

    /// Value (m/s) and altitude slope ((m/s)/m) at `alt_m` (m).
    #[inline]
    fn eval(&self, alt_m: f64) -> (f64, f64) {
        let f = (alt_m - self.start_m) * self.inv_depth;
        if f <= 0.0 {
            (self.low, 0.0)
        } else if f >= 1.0 {
            (self.high, 0.0)
        } else {
            (self.low + f * (self.high - self.low), self.slope)
        }
    }
}

/// A large-scale profile drawn for one run.
#[derive(Debug, Clone, PartialEq)]
struct LargeScaleProfile {
    config: LargeScaleConfig,
    /// Unit-variance (north, east) values at nodes `i * grid_spacing_m`.
    nodes: Vec<[f64; 2]>,
    /// 1 / grid_spacing_m, 1/m.
    inv_spacing: f64,
    /// Index of the last node, as a float (the lookup compares against it per sample).
    last_node: f64,
    /// `config.sigma_m_s` in precomputed form.
    sigma: Ramp,
}

impl LargeScaleProfile {
    fn draw<R: Rng + ?Sized>(config: LargeScaleConfig, rng: &mut R) -> Self {
        let n = config.node_count();
        let phi = (-config.grid_spacing_m / config.correlation_length_m).exp();
        let innovation = (1.0 - phi * phi).sqrt();
        let mut nodes = Vec::with_capacity(n);
        // Stationary start: the first node already has unit variance.
        let mut x = [normal(rng), normal(rng)];
        nodes.push(x);
        for _ in 1..n {
            for xi in &mut x {
                *xi = phi * *xi + innovation * normal(rng);
            }
            nodes.push(x);
        }
        Self {
            config,
            sigma: config.sigma_ramp(),
            inv_spacing: 1.0 / config.grid_spacing_m,
            last_node: (nodes.len() - 1) as f64,
            nodes,
        }
    }

    /// Unit-variance (north, east) value at `alt_m` and its altitude derivative, 1/m.
    #[inline]
    fn unit(&self, alt_m: f64) -> ([f64; 2], [f64; 2]) {
        let inv_dz = self.inv_spacing;
        let last = self.nodes.len() - 1;
        let s = alt_m * inv_dz;
        if s <= 0.0 {
            (self.nodes[0], [0.0; 2])
        } else if s >= self.last_node {
            (self.nodes[last], [0.0; 2])
        } else if s > 0.0 {
            // 0 <= i < last because 0 < s < last. Truncation is the floor of a positive s; the
            // signed conversion is one instruction (unsigned ones and libm's floor are not, on
            // baseline x86-64), and this runs several times per integration step.
            let i = (s as i64 as usize).min(last - 1);
            let f = s - i as i64 as f64;
            let (a, b) = (self.nodes[i], self.nodes[i + 1]);
            (
                [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])],
                [(b[0] - a[0]) * inv_dz, (b[1] - a[1]) * inv_dz],
            )
        } else {
            ([f64::NAN; 2], [f64::NAN; 2])
        }
    }

    /// Offset (m/s, NED) and its altitude gradient ((m/s)/m, NED) at `alt_m`.
    #[inline]
    fn offset_and_gradient(&self, alt_m: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (x, dx) = self.unit(alt_m);
        let (sigma, dsigma) = self.sigma.eval(alt_m);
        (
            Vector3::new(sigma * x[0], sigma * x[1], 0.0),
            Vector3::new(
                dsigma * x[0] + sigma * dx[0],
                dsigma * x[1] + sigma * dx[1],
                0.0,
            ),
        )
    }
}

/// The running AR(1) turbulence process.
#[derive(Debug, Clone, PartialEq)]
struct TurbulenceState {
    config: TurbulenceConfig,
    /// Time of sample 0, s; `None` until the first `advance`.
    origin_s: Option<f64>,
    /// Index of the newest sample.
    newest: u64,
    /// Unit-variance samples `[north, east, down]`, sample k at `k % TURBULENCE_HISTORY`.
    ring: [[f64; 3]; TURBULENCE_HISTORY],
    /// 1 / sample_interval_s, 1/s.
    inv_interval: f64,
    /// `config.sigma_m_s` in precomputed form.
    sigma: Ramp,
}

impl TurbulenceState {
    fn new(config: TurbulenceConfig) -> Self {
        Self {
            config,
            origin_s: None,
            newest: 0,
            ring: [[0.0; 3]; TURBULENCE_HISTORY],
            inv_interval: 1.0 / config.sample_interval_s,
            sigma: config.sigma_ramp(),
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

    fn advance<R: Rng + ?Sized>(&mut self, t_s: f64, airspeed_m_s: f64, alt_m: f64, rng: &mut R) {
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
    fn unit(&self, t_s: f64) -> ([f64; 3], [f64; 3]) {
        let segment = self.segment(t_s);
        segment.eval(segment.position(t_s))
    }

    /// The piece of the piecewise-linear process that [`TurbulenceState::unit`] evaluates at
    /// `t_s`: an interval between two samples, or a held value before the first, beyond the
    /// newest or older than the retained history.
    #[inline]
    fn segment(&self, t_s: f64) -> TurbulenceSegment {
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
    fn position(&self, t_s: f64) -> f64 {
        (t_s - self.origin_s) * self.inv_interval
    }

    #[inline(always)]
    fn contains(&self, s: f64) -> bool {
        s >= self.lo && s <= self.hi
    }

    /// Unit value and its time derivative (1/s) at normalised time `s`.
    #[inline(always)]
    fn eval(&self, s: f64) -> ([f64; 3], [f64; 3]) {
        let f = s - self.k;
        (
            std::array::from_fn(|j| self.x0[j] + f * self.step[j]),
            self.rate,
        )
    }
}

#[inline]
fn normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    StandardNormal.sample(rng)
}

/// The per-run state of the wind perturbations: a large-scale profile drawn at construction,
/// a turbulence process advanced on its own clock, and deterministic gusts.
///
/// Use in a run loop:
/// 1. build once per run with [`WindPerturbation::new`] (draws the large-scale profile);
/// 2. before each integration step from `t` to `t + h`, call
///    [`advance`](WindPerturbation::advance)`(t + h, airspeed, altitude, rng)` (the first call
///    sets the turbulence clock's origin: make it at the run's start time, e.g. `advance(t0,
///    ..)`);
/// 3. evaluate [`offset_ned_m_s`](WindPerturbation::offset_ned_m_s) and
///    [`offset_rate_ned_m_s2`](WindPerturbation::offset_rate_ned_m_s2) anywhere in
///    `[t, t + h]`; they do not draw and do not mutate.
///
/// Determinism: the turbulence draws exactly 3 standard normals per sample interval elapsed
/// since the origin, whatever the integration step or how often `advance` is called. With
/// constant airspeed and altitude the samples are bit-identical for any call pattern; when they
/// vary, each sample uses the airspeed and altitude of the `advance` call that draws it.
/// Times older than the last [`TURBULENCE_HISTORY`] samples hold the oldest retained sample;
/// times beyond the newest sample hold the newest (zero rate). Before the first `advance` the
/// turbulence is zero.
#[derive(Debug, Clone, PartialEq)]
pub struct WindPerturbation {
    large_scale: Option<LargeScaleProfile>,
    turbulence: Option<TurbulenceState>,
    gusts: Vec<DiscreteGust>,
}

impl WindPerturbation {
    /// Validates `config` and draws the large-scale profile from `profile_rng` (the only draws
    /// made here; turbulence draws come from the stream handed to [`advance`](Self::advance)).
    pub fn new<R: Rng + ?Sized>(
        config: &PerturbationConfig,
        profile_rng: &mut R,
    ) -> Result<Self, EnvError> {
        config.validate()?;
        Ok(Self {
            large_scale: config
                .large_scale
                .map(|c| LargeScaleProfile::draw(c, profile_rng)),
            turbulence: config.turbulence.map(TurbulenceState::new),
            gusts: config.gusts.clone(),
        })
    }

    /// Advances the turbulence clock so its samples cover time `t_s` (s), drawing from `rng`
    /// (zero, one or several AR(1) samples). `airspeed_m_s` (m/s, air-relative speed) and
    /// `alt_m` (m) set the AR(1) coefficient of the samples drawn now. Non-finite `t_s` is
    /// ignored.
    pub fn advance<R: Rng + ?Sized>(
        &mut self,
        t_s: f64,
        airspeed_m_s: f64,
        alt_m: f64,
        rng: &mut R,
    ) {
        if let Some(tb) = &mut self.turbulence {
            tb.advance(t_s, airspeed_m_s, alt_m, rng);
        }
    }

    /// Sum of all perturbation layers, m/s, NED, at time `t_s` (s) and altitude `alt_m` (m).
    #[inline]
    pub fn offset_ned_m_s(&self, t_s: f64, alt_m: f64) -> Vector3<f64> {
        self.offset_and_rate_ned(t_s, alt_m, 0.0).0
    }

    /// Total time derivative of [`offset_ned_m_s`](Self::offset_ned_m_s), m/s^2, NED, along a
    /// path at altitude `alt_m` (m) climbing at `climb_rate_m_s` (m/s, positive up): explicit
    /// time rate plus altitude gradient times climb rate.
    #[inline]
    pub fn offset_rate_ned_m_s2(&self, t_s: f64, alt_m: f64, climb_rate_m_s: f64) -> Vector3<f64> {
        self.offset_and_rate_ned(t_s, alt_m, climb_rate_m_s).1
    }

    /// Both [`offset_ned_m_s`](Self::offset_ned_m_s) and
    /// [`offset_rate_ned_m_s2`](Self::offset_rate_ned_m_s2) (m/s and m/s^2, NED) in one pass
    /// over the layers, each located once: what an environment sample evaluates.
    #[inline]
    pub fn offset_and_rate_ned(
        &self,
        t_s: f64,
        alt_m: f64,
        climb_rate_m_s: f64,
    ) -> (Vector3<f64>, Vector3<f64>) {
        self.near(t_s, alt_m)
            .offset_and_rate_ned(t_s, 0.0, climb_rate_m_s)
    }

    /// The layers about time `t_s` (s) and altitude `alt_m` (m): the altitude-dependent parts
    /// to first order in the altitude, the turbulence piece that holds `t_s`; what
    /// [`crate::LocalEnv`] carries across one integration step.
    #[inline]
    pub(crate) fn near(&self, t_s: f64, alt_m: f64) -> PerturbationNear<'_> {
        PerturbationNear {
            large_scale: self
                .large_scale
                .as_ref()
                .map(|ls| ls.offset_and_gradient(alt_m)),
            turbulence: self
                .turbulence
                .as_ref()
                .map(|tb| (tb, tb.segment(t_s), tb.sigma.eval(alt_m))),
            gusts: &self.gusts,
        }
    }

    /// Large-scale offset alone, m/s, NED, at altitude `alt_m` (m); zero if the layer is off.
    pub fn large_scale_offset_ned_m_s(&self, alt_m: f64) -> Vector3<f64> {
        self.large_scale
            .as_ref()
            .map_or(Vector3::zeros(), |ls| ls.offset_and_gradient(alt_m).0)
    }

    /// Turbulence alone, m/s, NED, at time `t_s` (s) and altitude `alt_m` (m); zero if the
    /// layer is off or not yet advanced.
    pub fn turbulence_ned_m_s(&self, t_s: f64, alt_m: f64) -> Vector3<f64> {
        self.turbulence.as_ref().map_or(Vector3::zeros(), |tb| {
            Vector3::from(tb.unit(t_s).0) * tb.sigma.eval(alt_m).0
        })
    }

    /// Number of turbulence samples drawn so far (each costs 3 standard normals); 0 if the
    /// layer is off or not yet advanced.
    pub fn turbulence_samples_drawn(&self) -> u64 {
        self.turbulence
            .as_ref()
            .filter(|tb| tb.origin_s.is_some())
            .map_or(0, |tb| tb.newest + 1)
    }
}

/// A [`WindPerturbation`] seen from a reference altitude: the large-scale offset and the
/// turbulence intensity to first order in the altitude change `dalt` (the large-scale
/// profile and the intensity ramps are piecewise linear, so this is exact while no node is
/// crossed), the time-dependent parts (turbulence process, gusts) exact at any time (the
/// turbulence piece holding the reference time is kept, so later times in it need no lookup).
#[derive(Debug, Clone, Copy)]
pub(crate) struct PerturbationNear<'a> {
    /// Large-scale offset (m/s, NED) and its altitude gradient ((m/s)/m) at the reference.
    large_scale: Option<(Vector3<f64>, Vector3<f64>)>,
    /// The turbulence process, its piece at the reference time, and its intensity (m/s) and
    /// intensity slope ((m/s)/m) at the reference altitude.
    turbulence: Option<(&'a TurbulenceState, TurbulenceSegment, (f64, f64))>,
    gusts: &'a [DiscreteGust],
}

/// The parts of a [`PerturbationNear`] that do not borrow the perturbation state.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NearParts {
    large_scale: Option<(Vector3<f64>, Vector3<f64>)>,
    turbulence_sigma: Option<(f64, f64)>,
}

impl NearParts {
    /// The layers of `perturbation` with these altitude parts and the turbulence piece that
    /// holds `t_s` (s).
    #[inline]
    pub(crate) fn attach(self, perturbation: &WindPerturbation, t_s: f64) -> PerturbationNear<'_> {
        PerturbationNear {
            large_scale: self.large_scale,
            turbulence: perturbation
                .turbulence
                .as_ref()
                .zip(self.turbulence_sigma)
                .map(|(tb, sigma)| (tb, tb.segment(t_s), sigma)),
            gusts: &perturbation.gusts,
        }
    }
}

impl PerturbationNear<'_> {
    /// The parts that do not borrow the perturbation state.
    #[inline]
    pub(crate) fn detach(&self) -> NearParts {
        NearParts {
            large_scale: self.large_scale,
            turbulence_sigma: self.turbulence.as_ref().map(|t| t.2),
        }
    }

    /// The same layers with the turbulence piece that holds `t_s` (s).
    #[inline]
    pub(crate) fn with_turbulence_piece_at(mut self, t_s: f64) -> Self {
        if let Some((tb, segment, _)) = &mut self.turbulence {
            *segment = tb.segment(t_s);
        }
        self
    }

    /// Offset (m/s, NED) and its total rate (m/s^2, NED) at time `t_s` (s), `dalt_m` (m) above
    /// the reference altitude, climbing at `climb_rate_m_s` (m/s). With `dalt_m` = 0 this is
    /// [`WindPerturbation::offset_and_rate_ned`] at the reference, to the bit.
    #[inline(always)]
    pub(crate) fn offset_and_rate_ned(
        &self,
        t_s: f64,
        dalt_m: f64,
        climb_rate_m_s: f64,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let mut w = Vector3::zeros();
        let mut r = Vector3::zeros();
        if let Some((offset, gradient)) = &self.large_scale {
            w += offset + gradient * dalt_m;
            r += gradient * climb_rate_m_s;
        }
        if let Some((tb, segment, (sigma0, dsigma))) = &self.turbulence {
            let s = segment.position(t_s);
            let (x, dx) = if segment.contains(s) {
                segment.eval(s)
            } else {
                tb.unit(t_s)
            };
            let sigma = sigma0 + dsigma * dalt_m;
            let x = Vector3::from(x);
            w += x * sigma;
            r += Vector3::from(dx) * sigma + x * (dsigma * climb_rate_m_s);
        }
        for g in self.gusts {
            let (shape, rate) = g.shape(t_s);
            let a = Vector3::from(g.amplitude_ned_m_s);
            w += a * shape;
            r += a * rate;
        }
        (w, r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn turbulence_only(cfg: TurbulenceConfig) -> PerturbationConfig {
        PerturbationConfig {
            large_scale: None,
            turbulence: Some(cfg),
            gusts: Vec::new(),
        }
    }

    fn large_scale_only(cfg: LargeScaleConfig) -> PerturbationConfig {
        PerturbationConfig {
            large_scale: Some(cfg),
            turbulence: None,
            gusts: Vec::new(),
        }
    }

    /// Series of turbulence samples (north, east, down), m/s, at the sample times, advancing
    /// once per sample at constant airspeed and altitude.
    fn turbulence_series(
        cfg: TurbulenceConfig,
        v: f64,
        alt: f64,
        n: usize,
        seed: u64,
    ) -> Vec<[f64; 3]> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut p = WindPerturbation::new(&turbulence_only(cfg), &mut rng).unwrap();
        let dt = cfg.sample_interval_s;
        (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                p.advance(t, v, alt, &mut rng);
                let w = p.offset_ned_m_s(t, alt);
                [w.x, w.y, w.z]
            })
            .collect()
    }

    #[test]
    fn sigma_ramps_by_hand() {
        // Large scale: 0.75 m/s up to 5 km, 2 m/s from 10 km, linear between: at 7.5 km
        // 0.75 + 0.5 x 1.25 = 1.375 m/s, slope 1.25 / 5000 = 2.5e-4 (m/s)/m. Turbulence:
        // 0.1 m/s up to h_bl = 300 m, 0.3 m/s from 600 m: at 450 m 0.2 m/s, slope 0.2 / 300.
        let ls = LargeScaleConfig::default();
        let tb = TurbulenceConfig::default();
        let cases = [
            (ls.sigma_m_s(-10.0), (0.75, 0.0)),
            (ls.sigma_m_s(5_000.0), (0.75, 0.0)),
            (ls.sigma_m_s(7_500.0), (1.375, 2.5e-4)),
            (ls.sigma_m_s(10_000.0), (2.0, 0.0)),
            (ls.sigma_m_s(60_000.0), (2.0, 0.0)),
            (tb.sigma_m_s(0.0), (0.1, 0.0)),
            (tb.sigma_m_s(300.0), (0.1, 0.0)),
            (tb.sigma_m_s(450.0), (0.2, 0.2 / 300.0)),
            (tb.sigma_m_s(600.0), (0.3, 0.0)),
        ];
        for ((v, dv), (ev, edv)) in cases {
            assert!(
                (v - ev).abs() < 1e-14 && (dv - edv).abs() < 1e-18,
                "{v} {dv} vs {ev} {edv}"
            );
        }
    }

    #[test]
    fn turbulence_same_seed_is_bit_identical() {
        let cfg = TurbulenceConfig::default();
        let a = turbulence_series(cfg, 8.0, 2_000.0, 5_000, 42);
        let b = turbulence_series(cfg, 8.0, 2_000.0, 5_000, 42);
        let c = turbulence_series(cfg, 8.0, 2_000.0, 5_000, 43);
        assert!(
            a.iter()
                .zip(&b)
                .all(|(x, y)| x.map(f64::to_bits) == y.map(f64::to_bits))
        );
        assert_ne!(a, c);
    }

    #[test]
    fn turbulence_std_and_autocorrelation_match_ar1() {
        // Aloft (1 km > 2 x 300 m) the configured sigma and length hold on every axis.
        // L = 50 m, V = 10 m/s, dt = 0.1 s: a = exp(-0.02) = 0.98020 and ~2000 effective
        // independent samples in 200 000, so the std estimate is good to ~2%.
        let cfg = TurbulenceConfig {
            sigma_aloft_m_s: 0.4,
            length_scale_aloft_m: 50.0,
            ..TurbulenceConfig::default()
        };
        let (v, alt, n) = (10.0, 1_000.0, 200_000);
        let series = turbulence_series(cfg, v, alt, n, 7);
        let a_expected = (-v * cfg.sample_interval_s / 50.0_f64).exp();
        for j in 0..3 {
            let x: Vec<f64> = series.iter().map(|s| s[j]).collect();
            let mean = x.iter().sum::<f64>() / n as f64;
            let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            let std = var.sqrt();
            assert!((std / 0.4 - 1.0).abs() < 0.10, "axis {j}: std {std}");
            let cov1 = x
                .windows(2)
                .map(|w| (w[0] - mean) * (w[1] - mean))
                .sum::<f64>()
                / (n - 1) as f64;
            let rho1 = cov1 / var;
            assert!(
                (rho1 - a_expected).abs() < 0.05,
                "axis {j}: lag-1 {rho1} vs {a_expected}"
            );
        }
    }

    #[test]
    fn turbulence_boundary_layer_uses_its_sigma_and_lengths() {
        // 100 m in the 300 m boundary layer: sigma 0.1 m/s; L_w = h = 100 m and
        // L_u = 100 / (0.177 + 0.823 / 3)^1.2 = 100 / 0.451333^1.2 = 259.78 m (MIL-F-8785C form).
        let cfg = TurbulenceConfig::default();
        assert_eq!(cfg.sigma_m_s(100.0), (0.1, 0.0));
        let l = cfg.length_scales_m(100.0);
        assert!((l[2] - 100.0).abs() < 1e-12);
        assert!((l[0] - 259.78).abs() < 0.01, "L_u {}", l[0]);
        // Continuity at the top of the boundary layer (L = h_bl) and aloft values above 600 m.
        let below = cfg.length_scales_m(300.0 - 1e-9);
        let above = cfg.length_scales_m(300.0 + 1e-9);
        for j in 0..3 {
            assert!((below[j] - 300.0).abs() < 1e-6 && (above[j] - 300.0).abs() < 1e-3);
        }
        assert_eq!(cfg.length_scales_m(601.0), [533.4; 3]);
        assert_eq!(cfg.sigma_m_s(601.0).0, 0.3);
        assert_eq!(cfg.length_scales_m(0.0), [10.0; 3]);

        // Statistics at 100 m, V = 5 m/s: a_w = exp(-0.5 / 100) = 0.99501; std within 10%.
        let series = turbulence_series(cfg, 5.0, 100.0, 200_000, 3);
        let x: Vec<f64> = series.iter().map(|s| s[2]).collect();
        let n = x.len() as f64;
        let mean = x.iter().sum::<f64>() / n;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        assert!((var.sqrt() / 0.1 - 1.0).abs() < 0.10, "std {}", var.sqrt());
        let rho1 = x
            .windows(2)
            .map(|w| (w[0] - mean) * (w[1] - mean))
            .sum::<f64>()
            / (n - 1.0)
            / var;
        assert!((rho1 - (-0.005_f64).exp()).abs() < 0.05, "lag-1 {rho1}");
    }

    #[test]
    fn turbulence_draws_do_not_depend_on_advance_step() {
        let cfg = TurbulenceConfig::default();
        let mut rng_fine = ChaCha8Rng::seed_from_u64(11);
        let mut rng_coarse = ChaCha8Rng::seed_from_u64(11);
        let mut fine = WindPerturbation::new(&turbulence_only(cfg), &mut rng_fine).unwrap();
        let mut coarse = WindPerturbation::new(&turbulence_only(cfg), &mut rng_coarse).unwrap();
        let (v, alt) = (6.0, 1_500.0);
        fine.advance(0.0, v, alt, &mut rng_fine);
        coarse.advance(0.0, v, alt, &mut rng_coarse);
        for k in 1..=3_000 {
            let t_coarse = k as f64 * 0.1;
            coarse.advance(t_coarse, v, alt, &mut rng_coarse);
            for m in 1..=10 {
                fine.advance((10 * (k - 1) + m) as f64 * 0.01, v, alt, &mut rng_fine);
            }
            // Compare at sample times and between them, inside the covered window.
            for frac in [0.0, 0.25, 0.5, 0.9] {
                let t = t_coarse - 0.1 * frac;
                assert_eq!(
                    fine.offset_ned_m_s(t, alt),
                    coarse.offset_ned_m_s(t, alt),
                    "t = {t}"
                );
                assert_eq!(
                    fine.offset_rate_ned_m_s2(t, alt, -5.0),
                    coarse.offset_rate_ned_m_s2(t, alt, -5.0)
                );
            }
        }
        assert_eq!(
            fine.turbulence_samples_drawn(),
            coarse.turbulence_samples_drawn()
        );
        assert_eq!(coarse.turbulence_samples_drawn(), 3_001);
        // Both streams consumed the same number of draws: their next outputs agree.
        assert_eq!(rng_fine.random::<u64>(), rng_coarse.random::<u64>());
    }

    #[test]
    fn turbulence_is_continuous_and_rate_is_slope() {
        let cfg = TurbulenceConfig::default();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut p = WindPerturbation::new(&turbulence_only(cfg), &mut rng).unwrap();
        let alt = 2_000.0;
        p.advance(0.0, 10.0, alt, &mut rng);
        p.advance(2.0, 10.0, alt, &mut rng);
        // Continuity across a sample time.
        let t = 1.0;
        let jump = p.offset_ned_m_s(t + 1e-9, alt) - p.offset_ned_m_s(t - 1e-9, alt);
        assert!(jump.norm() < 1e-7, "jump {jump}");
        // Inside an interval the rate is the slope (linear interpolation: exact up to rounding).
        let t = 1.234;
        let h = 1e-4;
        let fd = (p.offset_ned_m_s(t + h, alt) - p.offset_ned_m_s(t - h, alt)) / (2.0 * h);
        let rate = p.offset_rate_ned_m_s2(t, alt, 0.0);
        assert!((fd - rate).norm() < 1e-8, "{fd} vs {rate}");
        // At exactly the newest sample time the rate is the last interval's slope (an RK4
        // stage at the end of the step), not zero.
        let h = 1e-4;
        let fd_left = (p.offset_ned_m_s(2.0, alt) - p.offset_ned_m_s(2.0 - h, alt)) / h;
        let rate_end = p.offset_rate_ned_m_s2(2.0, alt, 0.0);
        assert!(rate_end.norm() > 0.0);
        assert!(
            (fd_left - rate_end).norm() < 1e-8,
            "{fd_left} vs {rate_end}"
        );
        // Beyond the newest sample the newest value is held.
        // (At 2.0 s exactly the value is x19 + 1 * (x20 - x19): equal up to one rounding.)
        assert!((p.offset_ned_m_s(50.0, alt) - p.offset_ned_m_s(2.0, alt)).norm() < 1e-15);
        assert_eq!(p.offset_rate_ned_m_s2(50.0, alt, 0.0), Vector3::zeros());
    }

    #[test]
    fn turbulence_piece_evaluates_like_the_lookup() {
        // The piece found at one time gives the lookup's value and rate at every other time it
        // holds (to rounding: the lookup interpolates from the same two samples), and refuses
        // times outside it.
        let cfg = TurbulenceConfig::default();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut tb = TurbulenceState::new(cfg);
        tb.advance(0.0, 8.0, 2_000.0, &mut rng);
        tb.advance(10.0, 8.0, 2_000.0, &mut rng);
        let mut inside = 0;
        for i in 0..400 {
            let t_ref = -1.0 + i as f64 * 0.031;
            let piece = tb.segment(t_ref);
            for dt in [0.0, 0.013, 0.05, 0.0999, 0.1, 0.25] {
                let t = t_ref + dt;
                let s = piece.position(t);
                if !piece.contains(s) {
                    continue;
                }
                inside += 1;
                let (x, dx) = piece.eval(s);
                let (xu, dxu) = tb.unit(t);
                let on_knot = (s - s.round()).abs() <= 2.0 * SAMPLE_EDGE_TOLERANCE;
                for j in 0..3 {
                    assert!((x[j] - xu[j]).abs() < 1e-12, "t {t}: {x:?} vs {xu:?}");
                    if !on_knot {
                        assert_eq!(dx[j], dxu[j], "t {t}");
                    }
                }
            }
            // Inside the retained history (the newest 64 samples: from 3.7 s) and the drawn
            // range, a piece spans one 0.1 s interval.
            if (3.7..9.9).contains(&t_ref) {
                assert!(
                    !piece.contains(piece.position(t_ref + 0.11)),
                    "t_ref {t_ref}"
                );
            }
        }
        assert!(inside > 1000, "{inside}");
    }

    #[test]
    fn turbulence_is_zero_before_first_advance() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let p =
            WindPerturbation::new(&turbulence_only(TurbulenceConfig::default()), &mut rng).unwrap();
        assert_eq!(p.offset_ned_m_s(3.0, 100.0), Vector3::zeros());
        assert_eq!(p.turbulence_samples_drawn(), 0);
    }

    #[test]
    fn large_scale_same_seed_same_profile() {
        let cfg = LargeScaleConfig::default();
        let a = WindPerturbation::new(&large_scale_only(cfg), &mut ChaCha8Rng::seed_from_u64(9))
            .unwrap();
        let b = WindPerturbation::new(&large_scale_only(cfg), &mut ChaCha8Rng::seed_from_u64(9))
            .unwrap();
        let c = WindPerturbation::new(&large_scale_only(cfg), &mut ChaCha8Rng::seed_from_u64(10))
            .unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
        for z in [0.0, 1234.5, 40_000.0, 199_999.0] {
            assert_eq!(a.offset_ned_m_s(0.0, z), b.offset_ned_m_s(0.0, z));
            assert_eq!(a.offset_ned_m_s(0.0, z).z, 0.0);
        }
    }

    #[test]
    fn large_scale_std_over_seeds_matches_sigma() {
        // At grid nodes the offset is sigma times a unit-variance normal. 4000 seeds:
        // the std estimate has ~1.1% relative error; allow 7%.
        let cfg = LargeScaleConfig::default();
        let n = 4_000;
        let alts = [1_000.0, 50_000.0, 120_000.0];
        let sigmas = [0.75, 2.0, 2.0];
        let mut sums = [[0.0_f64; 2]; 3];
        let mut lagged = 0.0;
        for seed in 0..n {
            let p =
                WindPerturbation::new(&large_scale_only(cfg), &mut ChaCha8Rng::seed_from_u64(seed))
                    .unwrap();
            for (i, z) in alts.iter().enumerate() {
                let w = p.offset_ned_m_s(0.0, *z);
                sums[i][0] += w.x * w.x;
                sums[i][1] += w.y * w.y;
            }
            // Correlation one correlation length apart (both nodes aloft): exp(-1) = 0.368.
            lagged += p.offset_ned_m_s(0.0, 50_000.0).y * p.offset_ned_m_s(0.0, 53_000.0).y;
        }
        for ((sum, sigma), alt) in sums.iter().zip(sigmas).zip(alts) {
            for (c, s2) in sum.iter().enumerate() {
                let std = (s2 / n as f64).sqrt();
                assert!(
                    (std / sigma - 1.0).abs() < 0.07,
                    "alt {alt} comp {c}: std {std}"
                );
            }
        }
        let corr = lagged / n as f64 / (sums[1][1] / n as f64);
        assert!((corr - (-1.0_f64).exp()).abs() < 0.05, "corr {corr}");
    }

    #[test]
    fn large_scale_rate_is_gradient_times_climb() {
        let cfg = LargeScaleConfig::default();
        let p = WindPerturbation::new(&large_scale_only(cfg), &mut ChaCha8Rng::seed_from_u64(2))
            .unwrap();
        // In the sigma ramp (5-10 km) and off the 500 m nodes: central difference of the offset
        // along z(t) = z0 + c t. Exact for piecewise-linear pieces, up to rounding and the
        // quadratic term of sigma * x (h^2 scale, negligible).
        let c = -7.0;
        for z0 in [2_250.0, 7_130.0, 60_321.0] {
            let h = 1e-3;
            let fd =
                (p.offset_ned_m_s(h, z0 + c * h) - p.offset_ned_m_s(-h, z0 - c * h)) / (2.0 * h);
            let rate = p.offset_rate_ned_m_s2(0.0, z0, c);
            assert!((fd - rate).norm() < 1e-8, "z0 {z0}: {fd} vs {rate}");
        }
        // Continuous across a node.
        let jump = p.offset_ned_m_s(0.0, 10_500.0 + 1e-7) - p.offset_ned_m_s(0.0, 10_500.0 - 1e-7);
        assert!(jump.norm() < 1e-8);
        // Held outside the grid.
        assert_eq!(p.offset_ned_m_s(0.0, -100.0), p.offset_ned_m_s(0.0, 0.0));
        assert_eq!(
            p.offset_ned_m_s(0.0, 300_000.0),
            p.offset_ned_m_s(0.0, 200_000.0)
        );
    }

    #[test]
    fn one_cosine_gust_shape() {
        let g = DiscreteGust {
            start_time_s: 10.0,
            duration_s: 4.0,
            amplitude_ned_m_s: [1.0, -2.0, 0.5],
        };
        // Peak amplitude at mid-duration (t = 12 s): 1 - cos(pi) = 2, halved.
        let peak = g.wind_ned_m_s(12.0);
        assert!((peak - Vector3::new(1.0, -2.0, 0.5)).norm() < 1e-12);
        assert!(g.rate_ned_m_s2(12.0).norm() < 1e-12);
        // Zero outside and at both ends.
        assert_eq!(g.wind_ned_m_s(9.99), Vector3::zeros());
        assert_eq!(g.wind_ned_m_s(14.01), Vector3::zeros());
        assert!(g.wind_ned_m_s(10.0).norm() < 1e-15);
        assert!(g.wind_ned_m_s(14.0).norm() < 1e-12);
        // Quarter duration: (1 - cos(pi/2)) / 2 = 0.5 of the amplitude; rate pi A / D.
        assert!((g.wind_ned_m_s(11.0).x - 0.5).abs() < 1e-12);
        assert!((g.rate_ned_m_s2(11.0).x - std::f64::consts::PI / 4.0).abs() < 1e-12);

        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let p = WindPerturbation::new(
            &PerturbationConfig {
                large_scale: None,
                turbulence: None,
                gusts: vec![g],
            },
            &mut rng,
        )
        .unwrap();
        assert_eq!(p.offset_ned_m_s(12.0, 500.0), peak);
        let h = 1e-5;
        let fd = (p.offset_ned_m_s(11.3 + h, 0.0) - p.offset_ned_m_s(11.3 - h, 0.0)) / (2.0 * h);
        assert!((fd - p.offset_rate_ned_m_s2(11.3, 0.0, 3.0)).norm() < 1e-8);
    }

    #[test]
    fn config_validation_names_fields() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let check = |cfg: PerturbationConfig, field: &str, rng: &mut ChaCha8Rng| {
            let e = WindPerturbation::new(&cfg, rng).unwrap_err();
            assert!(e.to_string().contains(field), "{e} should name {field}");
        };
        check(
            large_scale_only(LargeScaleConfig {
                sigma_aloft_m_s: -1.0,
                ..Default::default()
            }),
            "large_scale.sigma_aloft_m_s",
            &mut rng,
        );
        check(
            large_scale_only(LargeScaleConfig {
                correlation_length_m: 0.0,
                ..Default::default()
            }),
            "large_scale.correlation_length_m",
            &mut rng,
        );
        check(
            large_scale_only(LargeScaleConfig {
                grid_spacing_m: 1e-6,
                ..Default::default()
            }),
            "large_scale.grid_spacing_m",
            &mut rng,
        );
        check(
            turbulence_only(TurbulenceConfig {
                sample_interval_s: f64::NAN,
                ..Default::default()
            }),
            "turbulence.sample_interval_s",
            &mut rng,
        );
        check(
            turbulence_only(TurbulenceConfig {
                length_scale_aloft_m: -3.0,
                ..Default::default()
            }),
            "turbulence.length_scale_aloft_m",
            &mut rng,
        );
        check(
            turbulence_only(TurbulenceConfig {
                sigma_boundary_m_s: f64::INFINITY,
                ..Default::default()
            }),
            "turbulence.sigma_boundary_m_s",
            &mut rng,
        );
        let gust = DiscreteGust {
            start_time_s: 0.0,
            duration_s: 1.0,
            amplitude_ned_m_s: [0.0; 3],
        };
        check(
            PerturbationConfig {
                large_scale: None,
                turbulence: None,
                gusts: vec![
                    gust,
                    DiscreteGust {
                        duration_s: 0.0,
                        ..gust
                    },
                ],
            },
            "gusts[1].duration_s",
            &mut rng,
        );
        check(
            PerturbationConfig {
                large_scale: None,
                turbulence: None,
                gusts: vec![DiscreteGust {
                    amplitude_ned_m_s: [0.0, f64::NAN, 0.0],
                    ..gust
                }],
            },
            "gusts[0].amplitude_ned_m_s.east",
            &mut rng,
        );
        assert!(PerturbationConfig::default().validate().is_ok());
        assert!(PerturbationConfig::none().validate().is_ok());
    }

    #[test]
    fn bad_vehicle_inputs_do_not_poison_turbulence() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut p = WindPerturbation::new(&PerturbationConfig::default(), &mut rng).unwrap();
        p.advance(0.0, f64::NAN, f64::NAN, &mut rng);
        p.advance(1.0, f64::INFINITY, -50.0, &mut rng);
        p.advance(f64::NAN, 5.0, 100.0, &mut rng);
        let w = p.offset_ned_m_s(0.55, 100.0);
        assert!(w.iter().all(|c| c.is_finite()), "{w}");
    }
}
