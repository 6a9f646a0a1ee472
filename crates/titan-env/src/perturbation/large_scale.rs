//! Layer 1: altitude-correlated random offsets of the mean horizontal wind, drawn once per run.

use nalgebra::Vector3;
use rand::Rng;

use super::{Ramp, normal};
use crate::error::{EnvError, check_non_negative, check_positive};

/// Largest number of altitude nodes a large-scale profile may have (memory guard).
const MAX_LARGE_SCALE_NODES: usize = 1_000_000;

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
    /// (docs/physics.md section 6: 1-5 m/s aloft; the lower end, as the paper's meridional
    /// "disturbance" is 1-2 m/s).
    pub sigma_aloft_m_s: f64,
    /// Standard deviation of each horizontal component in the lowest layer, m/s. Default 0.75
    /// (docs/physics.md section 6: 0.5-1 m/s in the lowest 5 km).
    pub sigma_low_m_s: f64,
    /// Top of the low layer, m. Default 5000 (docs/physics.md section 6: "lowest 5 km").
    pub low_layer_top_m: f64,
    /// Depth over which sigma ramps from the low to the aloft value, m. Default 5000
    /// (a choice: a smooth ramp over one layer depth, so sigma has no step).
    pub transition_depth_m: f64,
    /// Correlation length in altitude, m. Default 3000 (docs/physics.md section 6: "a few km").
    pub correlation_length_m: f64,
    /// Spacing of the altitude grid, m. Default 500 (a sixth of the correlation length, so
    /// linear interpolation barely smooths the process).
    pub grid_spacing_m: f64,
    /// Altitude up to which the profile is drawn, m; the top node is held above. Default
    /// 200 000 (above the ~155 km start of a Huygens-like descent, docs/physics.md section 5).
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

/// A large-scale profile drawn for one run.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct LargeScaleProfile {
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
    pub(super) fn draw<R: Rng + ?Sized>(config: LargeScaleConfig, rng: &mut R) -> Self {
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
    pub(super) fn offset_and_gradient(&self, alt_m: f64) -> (Vector3<f64>, Vector3<f64>) {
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
