//! Errors of the vehicle-dynamics library.

use thiserror::Error;

/// Everything that can go wrong when building a vehicle or trimming it.
///
/// Physical failures during a run (a non-finite state, a crash) are not errors of this
/// library: the integrator returns the non-finite state and the runner classifies it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DynError {
    /// A parameter is out of its physical range; `field` is its dotted path in
    /// [`crate::VehicleParams`] (e.g. `payload.mass_kg`).
    #[error("invalid vehicle parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// Dotted path of the offending field, e.g. `canopy.span_m`.
        field: &'static str,
        /// The rejected value (in the field's SI unit).
        value: f64,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// An argument of a function call (not a vehicle parameter) is out of range.
    #[error("invalid argument `{name}` = {value}: {reason}")]
    InvalidArgument {
        /// Name of the argument, e.g. `density_kg_m3`.
        name: &'static str,
        /// The rejected value (SI unit of the argument).
        value: f64,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// The trim solver did not find a fixed point of the dynamics.
    #[error("trim did not converge: {reason} (residual {residual:e})")]
    TrimFailed {
        /// What went wrong.
        reason: &'static str,
        /// Infinity norm of the last residual (m/s^2 and rad/s^2 mixed), or NaN.
        residual: f64,
    },
    /// The linearisation or its eigen-analysis failed (non-finite Jacobian, no Schur form).
    #[error("linearisation failed: {0}")]
    LinearizationFailed(&'static str),
}
