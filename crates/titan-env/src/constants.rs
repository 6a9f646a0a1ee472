//! Titan constants (docs/physics.md section 3), defined once for the whole workspace.

/// Titan's gravitational parameter GM, m^3/s^2 (JPL SSD: 8978.137 km^3/s^2).
pub const GM_M3_S2: f64 = 8.978_137e12;

/// Titan's mean radius, m (JPL SSD: 2574.76 km). The reference surface for altitudes.
pub const MEAN_RADIUS_M: f64 = 2_574_760.0;

/// Titan's rotation rate, rad/s (synchronous, 15.945 d).
pub const ROTATION_RATE_RAD_S: f64 = 4.5607e-6;

/// Surface pressure measured by Huygens/HASI, Pa (Fulchignoni et al. 2005: 1467 hPa).
pub const SURFACE_PRESSURE_PA: f64 = 146_700.0;

/// Surface temperature measured by Huygens/HASI, K (Fulchignoni et al. 2005).
pub const SURFACE_TEMPERATURE_K: f64 = 93.65;
