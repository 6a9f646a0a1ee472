//! Checked number types for scenario files.
//!
//! Range checks happen while the YAML is deserialised, so a bad value is reported with the
//! line and column of the offending scalar (serde-saphyr attaches the location), not later in
//! a separate validation pass that has lost track of where the value came from.

use std::fmt;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A rejected value as the user can read it: 1e300, not three hundred digits.
fn shown(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-6..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

macro_rules! checked_f64 {
    ($(#[$doc:meta])* $name:ident, $check:expr, $what:literal) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
        pub struct $name(f64);

        impl $name {
            /// Wraps `value`, or explains why it is out of range.
            pub fn new(value: f64) -> Result<Self, String> {
                let ok: fn(f64) -> bool = $check;
                if ok(value) {
                    Ok(Self(value))
                } else {
                    Err(format!(concat!("must be ", $what, ", got {}"), shown(value)))
                }
            }

            /// The wrapped value, in the unit its field name states.
            #[inline]
            pub fn get(self) -> f64 {
                self.0
            }
        }

        impl Serialize for $name {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_f64(self.0)
            }
        }

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let v = f64::deserialize(d)?;
                Self::new(v).map_err(serde::de::Error::custom)
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                self.0.fmt(f)
            }
        }
    };
}

checked_f64!(
    /// A finite number (no NaN, no infinity).
    Finite,
    |v| v.is_finite(),
    "a finite number"
);
checked_f64!(
    /// A finite number strictly greater than zero (masses, lengths, densities, steps).
    Positive,
    |v| v.is_finite() && v > 0.0,
    "a finite number greater than zero"
);
checked_f64!(
    /// A finite number greater than or equal to zero (standard deviations, rates).
    NonNegative,
    |v| v.is_finite() && v >= 0.0,
    "a finite number >= 0"
);
checked_f64!(
    /// A finite number in [0, 1] (fractions, probabilities).
    Fraction,
    |v| v.is_finite() && (0.0..=1.0).contains(&v),
    "a finite number between 0 and 1"
);

checked_f64!(
    /// A finite number in [-1, 1] (signed deflection fractions).
    SignedFraction,
    |v| v.is_finite() && (-1.0..=1.0).contains(&v),
    "a finite number between -1 and 1"
);

checked_f64!(
    /// An altitude above the reference sphere, m: greater than zero and at most 1 500 km,
    /// above the highest HASI measurement of Titan's atmosphere (1 380 km), where no model
    /// has air to fly in.
    Altitude,
    |v| v.is_finite() && v > 0.0 && v <= MAX_ALTITUDE_M,
    "an altitude greater than 0 and at most 1500000 m (above Titan's measured atmosphere)"
);

/// The highest altitude a scenario may start from or deploy at, m.
pub const MAX_ALTITUDE_M: f64 = 1.5e6;

checked_f64!(
    /// A wind speed component, m/s: at most 1 000 m/s either way, five times the speed of
    /// sound in Titan's lower atmosphere (~190 m/s) and far above its measured winds.
    WindSpeed,
    |v| v.is_finite() && v.abs() <= MAX_WIND_M_S,
    "a wind speed between -1000 and 1000 m/s"
);

/// The largest wind speed component a scenario may set, m/s.
pub const MAX_WIND_M_S: f64 = 1000.0;

checked_f64!(
    /// A flight-time limit, s: greater than zero and at most 10^6 s (11.6 days; a descent
    /// from 1 500 km under the smallest parafoil lasts hours), so a run always ends.
    FlightTime,
    |v| v.is_finite() && v > 0.0 && v <= 1e6,
    "a time greater than 0 and at most 1000000 s"
);

/// Shorthand constructor for defaults written in code; the value must be valid.
pub(crate) const fn pos(v: f64) -> Positive {
    Positive(v)
}

/// Shorthand constructor for defaults written in code; the value must be a valid time limit.
pub(crate) const fn flight_time(v: f64) -> FlightTime {
    FlightTime(v)
}

/// Shorthand constructor for defaults written in code; the value must be a valid altitude.
pub(crate) const fn alt(v: f64) -> Altitude {
    Altitude(v)
}

/// Shorthand constructor for defaults written in code; the value must be a valid wind speed.
pub(crate) const fn wind(v: f64) -> WindSpeed {
    WindSpeed(v)
}

/// Shorthand constructor for defaults written in code; the value must be finite.
pub(crate) const fn fin(v: f64) -> Finite {
    Finite(v)
}

/// Shorthand constructor for defaults written in code; the value must be >= 0.
pub(crate) const fn nonneg(v: f64) -> NonNegative {
    NonNegative(v)
}

/// Shorthand constructor for defaults written in code; the value must be in [-1, 1].
pub(crate) const fn sfrac(v: f64) -> SignedFraction {
    SignedFraction(v)
}

/// Shorthand constructor for defaults written in code; the value must be in [0, 1].
pub(crate) const fn frac(v: f64) -> Fraction {
    Fraction(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positive_rejects_zero_negative_nan_and_infinity() {
        for v in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(Positive::new(v).is_err(), "{v}");
        }
        assert_eq!(Positive::new(2.5).unwrap().get(), 2.5);
    }

    #[test]
    fn altitude_and_wind_bounds() {
        for v in [0.0, -1.0, 1.5e6 + 1.0, 1e300, f64::NAN] {
            assert!(Altitude::new(v).is_err(), "{v}");
        }
        assert!(Altitude::new(1.5e6).is_ok());
        for v in [1000.5, -1e6, f64::INFINITY] {
            assert!(WindSpeed::new(v).is_err(), "{v}");
        }
        assert!(WindSpeed::new(-1000.0).is_ok());
    }

    #[test]
    fn fraction_bounds() {
        assert!(Fraction::new(1.0).is_ok());
        assert!(Fraction::new(1.0001).is_err());
        assert!(Fraction::new(-0.1).is_err());
    }
}
