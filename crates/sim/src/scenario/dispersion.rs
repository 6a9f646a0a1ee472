//! The `dispersions:` section of a scenario: which quantities a Monte Carlo campaign scatters
//! and by which distributions (validated at parse time). The per-run draws and their
//! application to the scenario are [`crate::campaign::draws`].

use rand::Rng;
use rand_distr::{Distribution as _, StandardNormal};
use serde::{Deserialize, Serialize};

/// A scalar distribution, chosen by `model:`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum Distribution {
    /// Always `value`.
    Fixed {
        /// The value, in the unit of the quantity.
        value: f64,
    },
    /// Uniform in `[min, max]`.
    Uniform {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// Normal with `mean` and `sigma`, optionally truncated to `[min, max]` (by redrawing).
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (>= 0).
        sigma: f64,
        /// Optional lower bound.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        min: Option<f64>,
        /// Optional upper bound.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max: Option<f64>,
    },
}

impl Distribution {
    /// Checks the parameters; the message says what is wrong.
    pub fn validate(&self) -> Result<(), String> {
        let finite = |name: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(format!("`{name}` must be finite, got {v}"))
            }
        };
        match *self {
            Self::Fixed { value } => finite("value", value),
            Self::Uniform { min, max } => {
                finite("min", min)?;
                finite("max", max)?;
                if min > max {
                    return Err(format!("`min` ({min}) is greater than `max` ({max})"));
                }
                Ok(())
            }
            Self::Normal {
                mean,
                sigma,
                min,
                max,
            } => {
                finite("mean", mean)?;
                finite("sigma", sigma)?;
                if sigma < 0.0 {
                    return Err(format!("`sigma` must be >= 0, got {sigma}"));
                }
                let lo = min.unwrap_or(f64::NEG_INFINITY);
                let hi = max.unwrap_or(f64::INFINITY);
                if let Some(m) = min {
                    finite("min", m)?;
                }
                if let Some(m) = max {
                    finite("max", m)?;
                }
                if !(lo <= mean && mean <= hi) {
                    return Err(format!("the bounds [{lo}, {hi}] exclude the mean {mean}"));
                }
                Ok(())
            }
        }
    }

    /// One draw. Truncated normals redraw (at most 1000 times, then clamp: with bounds that
    /// contain the mean the chance of getting there is below 0.5^1000).
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        match *self {
            Self::Fixed { value } => value,
            Self::Uniform { min, max } => min + (max - min) * rng.random::<f64>(),
            Self::Normal {
                mean,
                sigma,
                min,
                max,
            } => {
                let lo = min.unwrap_or(f64::NEG_INFINITY);
                let hi = max.unwrap_or(f64::INFINITY);
                for _ in 0..1000 {
                    let n: f64 = StandardNormal.sample(rng);
                    let x = mean + sigma * n;
                    if (lo..=hi).contains(&x) {
                        return x;
                    }
                }
                mean.clamp(lo, hi)
            }
        }
    }

    /// The value at cumulative probability `u` in (0, 1): the inverse CDF, for designed
    /// sampling ([`crate::campaign::sampling`]). A truncated normal maps u onto the CDF
    /// between its bounds, Phi^-1(Phi(a) + u (Phi(b) - Phi(a))), the same law as
    /// [`Self::sample`]'s redraws.
    pub fn inverse_cdf(&self, u: f64) -> f64 {
        match *self {
            Self::Fixed { value } => value,
            Self::Uniform { min, max } => min + (max - min) * u,
            Self::Normal {
                mean,
                sigma,
                min,
                max,
            } => {
                if sigma == 0.0 {
                    return mean;
                }
                let lo = min.unwrap_or(f64::NEG_INFINITY);
                let hi = max.unwrap_or(f64::INFINITY);
                let a = normal_cdf((lo - mean) / sigma);
                let b = normal_cdf((hi - mean) / sigma);
                let p = (a + u * (b - a)).clamp(f64::MIN_POSITIVE, 1.0 - f64::EPSILON / 2.0);
                (mean + sigma * normal_quantile(p)).clamp(lo, hi)
            }
        }
    }
}

/// The standard normal CDF Phi(x).
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

/// The standard normal quantile Phi^-1(p), 0 < p < 1: Acklam's rational approximation
/// (relative error 1.2e-9) refined by one Halley step on [`normal_cdf`], which brings it to
/// about machine precision.
pub fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    const P_LOW: f64 = 0.02425;
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    let x = if p < P_LOW {
        tail((-2.0 * p.ln()).sqrt())
    } else if p <= 1.0 - P_LOW {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    };
    let e = normal_cdf(x) - p;
    let u = e * (2.0 * std::f64::consts::PI).sqrt() * (0.5 * x * x).exp();
    x - u / (1.0 + 0.5 * x * u)
}

/// How the deployment (or entry) point is scattered horizontally.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum PositionDispersion {
    /// Not dispersed.
    None,
    /// Uniform over a disk of `radius_m` (m) about the nominal point (the paper's 5 km).
    Disk {
        /// Radius, m.
        radius_m: f64,
    },
    /// Independent normal offsets north and east with `sigma_m` (m) each.
    Normal {
        /// Standard deviation per axis, m.
        sigma_m: f64,
    },
}

impl PositionDispersion {
    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), String> {
        match *self {
            Self::None => Ok(()),
            Self::Disk { radius_m: v } | Self::Normal { sigma_m: v } => {
                if v.is_finite() && v >= 0.0 {
                    Ok(())
                } else {
                    Err(format!("must be a finite number >= 0, got {v}"))
                }
            }
        }
    }

    /// Offset (north, east), m.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> (f64, f64) {
        match *self {
            Self::None => (0.0, 0.0),
            Self::Disk { radius_m } => {
                let r = radius_m * rng.random::<f64>().sqrt();
                let a = std::f64::consts::TAU * rng.random::<f64>();
                (r * a.cos(), r * a.sin())
            }
            Self::Normal { sigma_m } => {
                let n: f64 = StandardNormal.sample(rng);
                let e: f64 = StandardNormal.sample(rng);
                (sigma_m * n, sigma_m * e)
            }
        }
    }

    /// Offset (north, east), m, at the design's uniforms (u1, u2) in (0, 1)^2: the inverse
    /// of [`Self::sample`] (radius then azimuth for the disk, north then east for normals).
    pub fn inverse_cdf(&self, u1: f64, u2: f64) -> (f64, f64) {
        match *self {
            Self::None => (0.0, 0.0),
            Self::Disk { radius_m } => {
                let r = radius_m * u1.sqrt();
                let a = std::f64::consts::TAU * u2;
                (r * a.cos(), r * a.sin())
            }
            Self::Normal { sigma_m } => {
                (sigma_m * normal_quantile(u1), sigma_m * normal_quantile(u2))
            }
        }
    }
}

/// `dispersions:` section of the scenario: what a Monte Carlo campaign scatters from run to
/// run. A quantity left out (or `null`) is not dispersed. Offsets add to the nominal value;
/// `_scale` factors multiply it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DispersionsFile {
    /// Horizontal scatter of the deployment point (default: uniform disk of 5 km, the paper's).
    pub deploy_position: PositionDispersion,
    /// Offset of the deployment altitude, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deploy_altitude_m: Option<Distribution>,
    /// Offset of the deployment heading, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deploy_heading_deg: Option<Distribution>,
    /// Offset of the deployment airspeed, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deploy_airspeed_m_s: Option<Distribution>,
    /// Factor on the mean wind speed (W300 of the logistic profile, or every row of a table).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wind_speed_scale: Option<Distribution>,
    /// Factor on the logistic profile's reference altitude z0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wind_z0_scale: Option<Distribution>,
    /// Factor on the logistic profile's length scale L.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wind_length_scale: Option<Distribution>,
    /// Offset of the constant meridional (northward) wind, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wind_meridional_m_s: Option<Distribution>,
    /// Factor on the turbulence standard deviations (intensity).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub turbulence_scale: Option<Distribution>,
    /// Factor on the atmosphere's density (the onboard density model is not told).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density_scale: Option<Distribution>,
    /// Factor on the payload mass.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub payload_mass_scale: Option<Distribution>,
    /// Factor on the lift coefficients (C_L0, C_La, C_Lds).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lift_scale: Option<Distribution>,
    /// Factor on the drag coefficients (C_D0, C_Da2, C_Dds and the Table 2 terms).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drag_scale: Option<Distribution>,
    /// Factor on every sensor noise standard deviation of the hardware flown (the GNC keeps
    /// assuming the design's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensor_noise_scale: Option<Distribution>,
    /// Offset of the radar altimeter's relative bias (dimensionless; Huygens' error was 2.4%).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub altimeter_bias: Option<Distribution>,
    /// Offset of the TRN fixes' bias, m, drawn independently for north and east (a map-tie
    /// error).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nav_fix_bias_m: Option<Distribution>,
    /// Factor on the drag area C_D A of the drogue (`mission.drogue`): the drogue's mass per
    /// drag area, kg/m^2, is divided by it. The unguided baseline's parachute is not scaled.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drogue_drag_area_scale: Option<Distribution>,
    /// Offset of every `faults:` entry's `at_s` trigger, s (one draw per run, shared by the
    /// faults; a trigger stays >= 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fault_at_s: Option<Distribution>,
    /// Offset of every `faults:` entry's `below_altitude_m` trigger, m (one draw per run,
    /// shared by the faults; a trigger stays >= 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fault_below_altitude_m: Option<Distribution>,
}

impl Default for DispersionsFile {
    fn default() -> Self {
        Self {
            deploy_position: PositionDispersion::Disk { radius_m: 5_000.0 },
            deploy_altitude_m: None,
            deploy_heading_deg: None,
            deploy_airspeed_m_s: None,
            wind_speed_scale: Some(Distribution::Normal {
                mean: 1.0,
                sigma: 0.1,
                min: Some(0.6),
                max: Some(1.4),
            }),
            wind_z0_scale: None,
            wind_length_scale: None,
            wind_meridional_m_s: Some(Distribution::Normal {
                mean: 0.0,
                sigma: 1.0,
                min: None,
                max: None,
            }),
            turbulence_scale: None,
            density_scale: Some(Distribution::Normal {
                mean: 1.0,
                sigma: 0.03,
                min: Some(0.85),
                max: Some(1.15),
            }),
            // The aerodynamic and mass uncertainty of a vehicle not yet flown on Titan: Table
            // 3 is another canopy's flight-identified set (docs/physics.md correction 9).
            payload_mass_scale: Some(Distribution::Uniform {
                min: 0.95,
                max: 1.05,
            }),
            lift_scale: Some(Distribution::Uniform { min: 0.9, max: 1.1 }),
            drag_scale: Some(Distribution::Uniform { min: 0.9, max: 1.1 }),
            sensor_noise_scale: None,
            altimeter_bias: None,
            nav_fix_bias_m: None,
            drogue_drag_area_scale: None,
            fault_at_s: None,
            fault_below_altitude_m: None,
        }
    }
}

impl DispersionsFile {
    /// The scalar dispersions with their names, in a fixed order (the runs.csv column order).
    pub fn scalars(&self) -> [(&'static str, Option<&Distribution>); 17] {
        [
            ("deploy_altitude_m", self.deploy_altitude_m.as_ref()),
            ("deploy_heading_deg", self.deploy_heading_deg.as_ref()),
            ("deploy_airspeed_m_s", self.deploy_airspeed_m_s.as_ref()),
            ("wind_speed_scale", self.wind_speed_scale.as_ref()),
            ("wind_z0_scale", self.wind_z0_scale.as_ref()),
            ("wind_length_scale", self.wind_length_scale.as_ref()),
            ("wind_meridional_m_s", self.wind_meridional_m_s.as_ref()),
            ("turbulence_scale", self.turbulence_scale.as_ref()),
            ("density_scale", self.density_scale.as_ref()),
            ("payload_mass_scale", self.payload_mass_scale.as_ref()),
            ("lift_scale", self.lift_scale.as_ref()),
            ("drag_scale", self.drag_scale.as_ref()),
            ("sensor_noise_scale", self.sensor_noise_scale.as_ref()),
            ("altimeter_bias", self.altimeter_bias.as_ref()),
            (
                "drogue_drag_area_scale",
                self.drogue_drag_area_scale.as_ref(),
            ),
            ("fault_at_s", self.fault_at_s.as_ref()),
            (
                "fault_below_altitude_m",
                self.fault_below_altitude_m.as_ref(),
            ),
        ]
    }

    /// Checks every distribution; the error names the field (`dispersions.<name>`).
    pub fn validate(&self) -> Result<(), (String, String)> {
        self.deploy_position
            .validate()
            .map_err(|m| ("dispersions.deploy_position".to_owned(), m))?;
        if let Some(d) = &self.nav_fix_bias_m {
            d.validate()
                .map_err(|m| ("dispersions.nav_fix_bias_m".to_owned(), m))?;
        }
        for (name, d) in self.scalars() {
            if let Some(d) = d {
                d.validate()
                    .map_err(|m| (format!("dispersions.{name}"), m))?;
                let scale = name.ends_with("_scale");
                let positive_support = match *d {
                    Distribution::Fixed { value } => value > 0.0,
                    Distribution::Uniform { min, .. } => min > 0.0,
                    Distribution::Normal { min, .. } => min.is_some_and(|m| m > 0.0),
                };
                if scale && !positive_support {
                    return Err((
                        format!("dispersions.{name}"),
                        "a scale factor must stay positive: give `min` > 0".to_owned(),
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn bad_specs_are_rejected() {
        assert!(
            Distribution::Normal {
                mean: 1.0,
                sigma: -0.1,
                min: None,
                max: None
            }
            .validate()
            .is_err()
        );
        assert!(
            Distribution::Normal {
                mean: 1.0,
                sigma: 0.1,
                min: Some(1.5),
                max: None
            }
            .validate()
            .unwrap_err()
            .contains("exclude the mean")
        );
        assert!(
            Distribution::Uniform { min: 2.0, max: 1.0 }
                .validate()
                .is_err()
        );
        assert!(
            PositionDispersion::Disk { radius_m: -1.0 }
                .validate()
                .is_err()
        );
    }

    #[test]
    fn normal_quantile_inverts_the_cdf_to_machine_precision() {
        // Phi^-1(0.975) = 1.959963984540054 (Abramowitz & Stegun 26.2 tables, 16 digits).
        assert!((normal_quantile(0.975) - 1.959_963_984_540_054).abs() < 1e-14);
        assert!(normal_quantile(0.5).abs() < 1e-15);
        for &p in &[
            1e-300,
            1e-12,
            1e-4,
            0.02,
            0.1,
            0.3,
            0.7,
            0.9,
            0.99,
            1.0 - 1e-9,
        ] {
            let x = normal_quantile(p);
            assert!((normal_cdf(x) / p - 1.0).abs() < 1e-12, "{p} -> {x}");
        }
    }

    #[test]
    fn inverse_cdf_draws_follow_the_law_of_the_redraws() {
        // The truncated normal's median is the mean (symmetric bounds), its quartiles are
        // mean +- sigma Phi^-1(0.5 +- 0.25 (Phi(2) - Phi(-2))) and the bounds are reached at
        // u -> 0 and 1.
        let d = Distribution::Normal {
            mean: 1.0,
            sigma: 0.1,
            min: Some(0.8),
            max: Some(1.2),
        };
        assert!((d.inverse_cdf(0.5) - 1.0).abs() < 1e-15);
        let w = normal_cdf(2.0) - normal_cdf(-2.0);
        let q3 = 1.0 + 0.1 * normal_quantile(0.5 + 0.25 * w);
        assert!((d.inverse_cdf(0.75) - q3).abs() < 1e-12);
        assert!((d.inverse_cdf(1e-12) - 0.8).abs() < 1e-9);
        assert!((d.inverse_cdf(1.0 - 1e-12) - 1.2).abs() < 1e-9);
        let u = Distribution::Uniform { min: 2.0, max: 4.0 };
        assert_eq!(u.inverse_cdf(0.25), 2.5);
        let disk = PositionDispersion::Disk { radius_m: 100.0 };
        let (n, e) = disk.inverse_cdf(0.25, 0.25);
        assert!(n.abs() < 1e-12 && (e - 50.0).abs() < 1e-12);
    }

    #[test]
    fn truncated_normal_stays_in_bounds_and_uniform_disk_fills_area() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let d = Distribution::Normal {
            mean: 0.0,
            sigma: 1.0,
            min: Some(-0.5),
            max: Some(2.0),
        };
        for _ in 0..10_000 {
            let x = d.sample(&mut rng);
            assert!((-0.5..=2.0).contains(&x));
        }
        // Uniform disk: the fraction inside half the radius is 1/4 (area ratio), +- 4 sigma.
        let disk = PositionDispersion::Disk { radius_m: 1000.0 };
        let n = 40_000;
        let inside = (0..n)
            .filter(|_| {
                let (a, b) = disk.sample(&mut rng);
                a.hypot(b) < 500.0
            })
            .count() as f64
            / n as f64;
        let sigma = (0.25_f64 * 0.75 / n as f64).sqrt();
        assert!((inside - 0.25).abs() < 4.0 * sigma, "{inside}");
    }
}
