//! Errors of the GNC library: configuration values out of range.

use parafoil_dyn::point_mass::PointMassError;
use thiserror::Error;

/// A GNC configuration value out of its valid range.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GncError {
    /// A configuration field is out of range; `field` is its dotted path in
    /// [`crate::GncConfig`] (e.g. `sensors.nav_fix.rate_hz`).
    #[error("invalid GNC configuration `{field}` = {value}: {reason}")]
    InvalidConfig {
        /// Dotted path of the offending field.
        field: &'static str,
        /// The rejected value, in the field's SI unit.
        value: f64,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// The planning vehicle model (`vehicle`) is invalid.
    #[error("invalid GNC planning vehicle: {0}")]
    Vehicle(#[from] PointMassError),
}

pub(crate) fn positive(field: &'static str, value: f64) -> Result<(), GncError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(GncError::InvalidConfig {
            field,
            value,
            reason: "must be finite and > 0",
        })
    }
}

pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<(), GncError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(GncError::InvalidConfig {
            field,
            value,
            reason: "must be finite and >= 0",
        })
    }
}

pub(crate) fn in_range(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    reason: &'static str,
) -> Result<(), GncError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(GncError::InvalidConfig {
            field,
            value,
            reason,
        })
    }
}
