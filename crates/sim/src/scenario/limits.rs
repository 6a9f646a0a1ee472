//! Physical limits on what a campaign's dispersions may draw (docs/physics.md section 29).
//!
//! A scenario's own numbers are range-checked as the file is read ([`super::units`]); a
//! dispersion multiplies or offsets them afterwards, so a factor can carry a valid wind far
//! beyond any wind the models were built for. Where a distribution's support is bounded the
//! scenario is refused at parse time; an unbounded normal can still draw such a value, and
//! that run alone ends with status `error` naming the field ([`check_drawn`]). Every `_scale`
//! factor is bounded by [`MAX_SCALE_FACTOR`], every wind by [`MAX_WIND_M_S`].

use titan_env::{WindModel, WindProfile};

use super::Scenario;
use super::dispersion::{DispersionsFile, Distribution};
use super::units::MAX_WIND_M_S;
use crate::campaign::draws::DispersedInputs;
use crate::error::ScenarioError;

/// Largest |component| of the mean wind, m/s: (zonal, meridional) over the whole profile,
/// each multiplied by `scale`, the meridional one offset by the constant northward wind and
/// by any offset in `offset_m_s` (lowest, highest).
fn largest_components(wind: &WindModel, scale: f64, offset_m_s: (f64, f64)) -> (f64, f64) {
    let northward = |n: f64| {
        let n = n * scale + wind.meridional_m_s;
        (n + offset_m_s.0).abs().max((n + offset_m_s.1).abs())
    };
    match &wind.profile {
        WindProfile::Calm => (0.0, northward(0.0)),
        // The logistic profile rises monotonically to its asymptote W300.
        WindProfile::Logistic(l) => (l.w300_m_s.abs() * scale, northward(0.0)),
        WindProfile::Table(t) => t.rows().iter().fold((0.0, 0.0), |(e, n), r| {
            (
                e.max(r.east_m_s.abs() * scale),
                n.max(northward(r.north_m_s)),
            )
        }),
    }
}

/// The lowest and highest values a draw of `d` can take (None: an unbounded normal).
fn support(d: &Distribution) -> Option<(f64, f64)> {
    match *d {
        Distribution::Fixed { value } => Some((value, value)),
        Distribution::Uniform { min, max } => Some((min, max)),
        Distribution::Normal { min, max, .. } => Some((min?, max?)),
    }
}

fn beyond(field: &str, what: String) -> ScenarioError {
    ScenarioError::Invalid {
        field: field.to_owned(),
        message: format!(
            "{what}, beyond {MAX_WIND_M_S} m/s (five times the speed of sound near Titan's \
             surface and far above its measured winds: no model here holds there)"
        ),
    }
}

/// The largest factor a `_scale` dispersion may draw (`density_scale`, `payload_mass_scale`,
/// `lift_scale`, the wind, turbulence, sensor-noise and drogue factors). A dispersion is the
/// uncertainty of a value the file sets, and the file's checks bound that value; ten times it
/// (an order of magnitude) is no longer an uncertainty of this vehicle, atmosphere or sensor
/// but another one, to be set as the nominal value, where its own checks apply.
pub const MAX_SCALE_FACTOR: f64 = 10.0;

fn scale_beyond(field: &str, what: String) -> ScenarioError {
    ScenarioError::Invalid {
        field: field.to_owned(),
        message: format!(
            "{what}, beyond {MAX_SCALE_FACTOR} (a dispersion scatters the value the file sets; \
             ten times it is another vehicle, atmosphere or sensor: set that as the nominal \
             value instead)"
        ),
    }
}

/// Refuses `_scale` dispersions whose bounded support reaches beyond [`MAX_SCALE_FACTOR`].
pub(super) fn check_dispersion_scales(d: &DispersionsFile) -> Result<(), ScenarioError> {
    for (name, dist) in d.scalars() {
        if let Some((_, k)) = dist.filter(|_| name.ends_with("_scale")).and_then(support)
            && k > MAX_SCALE_FACTOR
        {
            return Err(scale_beyond(
                &format!("dispersions.{name}"),
                format!("its largest factor is {k}"),
            ));
        }
    }
    Ok(())
}

/// Refuses wind dispersions whose bounded support reaches a mean wind component beyond
/// [`MAX_WIND_M_S`] from the nominal `wind`.
pub(super) fn check_dispersion_winds(
    wind: &WindModel,
    d: &DispersionsFile,
) -> Result<(), ScenarioError> {
    // Scale factors are positive (checked with the dispersions): the largest one is the worst.
    if let Some((_, k)) = d.wind_speed_scale.as_ref().and_then(support) {
        let (e, n) = largest_components(wind, k, (0.0, 0.0));
        if e.max(n) > MAX_WIND_M_S {
            return Err(beyond(
                "dispersions.wind_speed_scale",
                format!(
                    "its largest factor, {k}, gives a mean wind of {:.0} m/s",
                    e.max(n)
                ),
            ));
        }
    }
    if let Some(o) = d.wind_meridional_m_s.as_ref().and_then(support) {
        let (_, n) = largest_components(wind, 1.0, o);
        if n > MAX_WIND_M_S {
            return Err(beyond(
                "dispersions.wind_meridional_m_s",
                format!(
                    "its offsets from {} to {} m/s give a northward wind of up to {n:.0} m/s",
                    o.0, o.1
                ),
            ));
        }
    }
    Ok(())
}

/// Checks a run's draws `inputs` and its dispersed scenario `s`: an error naming the
/// dispersion when a draw (of an unbounded normal) took a factor beyond [`MAX_SCALE_FACTOR`]
/// or a mean wind component beyond [`MAX_WIND_M_S`].
pub fn check_drawn(s: &Scenario, inputs: &DispersedInputs) -> Result<(), ScenarioError> {
    if let Some(&(name, k)) = inputs
        .values
        .iter()
        .find(|&&(name, k)| name.ends_with("_scale") && k > MAX_SCALE_FACTOR)
    {
        return Err(scale_beyond(
            &format!("dispersions.{name}"),
            format!("this run's draw gives a factor of {k}"),
        ));
    }
    check_drawn_wind(s)
}

/// Checks the mean wind of a run's dispersed scenario: an error naming the wind dispersions
/// when a draw (of an unbounded normal) took a component beyond [`MAX_WIND_M_S`].
pub fn check_drawn_wind(s: &Scenario) -> Result<(), ScenarioError> {
    if !s.dispersed {
        return Ok(());
    }
    let (e, n) = largest_components(&s.environment.wind, 1.0, (0.0, 0.0));
    if e.max(n) > MAX_WIND_M_S {
        let field = if s.dispersions.wind_speed_scale.is_some() {
            "dispersions.wind_speed_scale"
        } else {
            "dispersions.wind_meridional_m_s"
        };
        return Err(beyond(
            field,
            format!("this run's draw gives a mean wind of {:.0} m/s", e.max(n)),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use titan_env::LogisticZonal;

    fn logistic(w300_m_s: f64) -> WindModel {
        WindModel {
            profile: WindProfile::Logistic(LogisticZonal {
                w300_m_s,
                ..LogisticZonal::default()
            }),
            meridional_m_s: 3.0,
        }
    }

    #[test]
    fn every_scale_factor_is_bounded_and_an_offset_is_not() {
        for (name, _) in DispersionsFile::default().scalars() {
            let mut yaml = format!("{name}: {{model: uniform, min: 0.5, max: 10}}");
            let d: DispersionsFile = serde_saphyr::from_str(&yaml).unwrap();
            assert!(check_dispersion_scales(&d).is_ok(), "{name}");
            yaml = yaml.replace("max: 10", "max: 10.5");
            let d: DispersionsFile = serde_saphyr::from_str(&yaml).unwrap();
            let refused = check_dispersion_scales(&d).is_err();
            assert_eq!(refused, name.ends_with("_scale"), "{name}");
        }
        let d = DispersionsFile {
            density_scale: Some(Distribution::Normal {
                mean: 1.0,
                sigma: 100.0,
                min: Some(0.5),
                max: None,
            }),
            ..DispersionsFile::default()
        };
        // An unbounded normal is checked run by run.
        assert!(check_dispersion_scales(&d).is_ok());
    }

    #[test]
    fn a_bounded_scale_beyond_the_limit_is_refused_and_one_within_is_not() {
        // 46.5 m/s x 21.5 = 999.75 m/s: within; x 21.6 = 1004.4 m/s: beyond.
        let mut d = DispersionsFile {
            wind_speed_scale: Some(Distribution::Fixed { value: 21.5 }),
            ..DispersionsFile::default()
        };
        assert!(check_dispersion_winds(&logistic(46.5), &d).is_ok());
        d.wind_speed_scale = Some(Distribution::Uniform {
            min: 0.5,
            max: 21.6,
        });
        let e = check_dispersion_winds(&logistic(46.5), &d).unwrap_err();
        assert!(
            e.to_string().contains("dispersions.wind_speed_scale"),
            "{e}"
        );
        assert!(e.to_string().contains("1004 m/s"), "{e}");
        // An unbounded normal is not refused here (its rare draws are, run by run).
        d.wind_speed_scale = Some(Distribution::Normal {
            mean: 1.0,
            sigma: 100.0,
            min: Some(0.1),
            max: None,
        });
        assert!(check_dispersion_winds(&logistic(46.5), &d).is_ok());
        // 3 m/s nominal northward: offsets down to -998 m/s reach -995 m/s (within), down
        // to -1004 m/s reach -1001 m/s (beyond).
        d.wind_meridional_m_s = Some(Distribution::Uniform {
            min: -998.0,
            max: 10.0,
        });
        assert!(check_dispersion_winds(&logistic(46.5), &d).is_ok());
        d.wind_meridional_m_s = Some(Distribution::Uniform {
            min: -1004.0,
            max: 10.0,
        });
        let e = check_dispersion_winds(&logistic(46.5), &d).unwrap_err();
        assert!(e.to_string().contains("wind_meridional_m_s"), "{e}");
    }
}
