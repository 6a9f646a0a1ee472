//! What the flight computer knows: the GNC configuration of every run of a scenario, built
//! once from the *nominal* scenario (its `gnc:` section and the nominal vehicle's trim). A
//! run's dispersed truth can reach the GNC only through sensor measurements: a campaign's draws
//! ([`crate::campaign::draws::apply`]) change the truth fields of a [`crate::Scenario`] and
//! cannot change this one, whose configuration is read-only outside this module.

use parafoil_dyn::point_mass::PointMassParams;
use parafoil_dyn::{Controls, SixDof, VehicleParams, trim};
use titan_env::{Gravity, GravityModel, LogisticZonal};

use super::gnc_file::{
    GncFile, GncModeFile, GuidanceLawFile, PlanningVehicleFile, WindPriorFile, assumed_sensors,
};
use super::invalid;
use crate::error::ScenarioError;

/// The GNC configuration a scenario's runs start from (read-only: see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Onboard {
    config: gnc::GncConfig,
}

/// Configuration fields that the `gnc:` section spells differently, as (config, file).
const FILE_NAMES: [(&str, &str); 2] = [
    ("guidance.plan_step_s", "planner.step_s"),
    ("guidance.terminal_plan_step_s", "planner.terminal_step_s"),
];

/// Maps a GNC validation error to the scenario field it names.
pub(super) fn gnc_error(e: &gnc::GncError) -> ScenarioError {
    match e {
        gnc::GncError::InvalidConfig { field, .. } => {
            let file = FILE_NAMES
                .iter()
                .find(|(config, _)| config == field)
                .map_or(*field, |(_, file)| file);
            invalid(&format!("gnc.{file}"), e)
        }
        _ => invalid("gnc", e),
    }
}

impl Onboard {
    /// The configuration the GNC of every run is built from.
    pub fn config(&self) -> &gnc::GncConfig {
        &self.config
    }

    /// The onboard configuration of the nominal design: the `gnc:` section `file`, with the
    /// planner's point mass trimmed from the nominal `vehicle` at the nominal parafoil
    /// deployment altitude `deploy_altitude_m` (m), in the GNC's own density model and the
    /// nominal `gravity` (unless the file gives its coefficients: then no trim is needed, the
    /// mass and area are the nominal vehicle's), and the wind prior from the nominal mean wind
    /// profile (`nominal_wind`, when it is logistic) when asked.
    pub(super) fn from_nominal(
        file: &GncFile,
        vehicle: &VehicleParams,
        nominal_wind: Option<LogisticZonal>,
        gravity: &GravityModel,
        deploy_altitude_m: f64,
    ) -> Result<Self, ScenarioError> {
        let hardware = file.sensors.hardware();
        hardware.validate().map_err(|e| gnc_error(&e))?;
        let mut config = gnc::GncConfig {
            rate_hz: file.rate_hz.get(),
            sensors: assumed_sensors(&hardware),
            ..gnc::GncConfig::default()
        };
        config.fault_detection.enabled = file.fault_detection.brakes;
        if file.mode == GncModeFile::Off {
            config.mode = gnc::GncMode::Off {
                delta_a: file.off_delta_a.get(),
                delta_s: file.off_delta_s.get(),
            };
        }
        config.guidance.wind_prior = match file.wind_prior {
            WindPriorFile::Nominal => match nominal_wind {
                Some(profile) => gnc::WindPrior::Logistic {
                    profile,
                    toward_azimuth_rad: std::f64::consts::FRAC_PI_2,
                },
                None => gnc::WindPrior::default(),
            },
            WindPriorFile::Logistic {
                w300_m_s,
                z0_m,
                scale_length_m,
                toward_deg,
            } => gnc::WindPrior::Logistic {
                profile: LogisticZonal {
                    w300_m_s: w300_m_s.get(),
                    z0_m: z0_m.get(),
                    scale_length_m: scale_length_m.get(),
                },
                toward_azimuth_rad: toward_deg.get().to_radians(),
            },
            WindPriorFile::None => gnc::WindPrior::Constant,
        };
        config.guidance.law = match file.guidance {
            GuidanceLawFile::Planner => gnc::guidance::GuidanceLaw::Planner,
            GuidanceLawFile::LineOfSight { k, bank_max_rad } => {
                gnc::guidance::GuidanceLaw::LineOfSight {
                    k: k.get(),
                    bank_max_rad: bank_max_rad.get(),
                }
            }
        };
        // Their range is checked with the rest of the configuration, below.
        config.guidance.plan_step_s = file.planner.step_s.get();
        config.guidance.terminal_plan_step_s = file.planner.terminal_step_s.get();
        config.density.model = gnc::DensityModel::Exponential(titan_env::Exponential {
            rho0_kg_m3: file.density_model.rho0_kg_m3.get(),
            scale_height_m: file.density_model.scale_height_m.get(),
        });
        let model = SixDof::new(vehicle).map_err(|e| invalid("vehicle", e))?;
        let buoyancy_volume_m3 = config.vehicle.buoyancy_volume_m3;
        let rho = config.density.model.density_kg_m3(deploy_altitude_m);
        let g = gravity.gravity_m_s2(deploy_altitude_m);
        let trimmed = trim(&model, rho, g, &Controls::NEUTRAL);
        config.vehicle = match file.planning_vehicle {
            // The mass and area of PointMassParams::from_trim, without the trim it does not
            // need (the coefficients may describe a vehicle that trims elsewhere).
            PlanningVehicleFile::Coefficients { cl, cd, .. } => PointMassParams {
                mass_kg: model.vehicle().solid_mass_kg(),
                area_m2: model.vehicle().area_m2(),
                cl: cl.get(),
                cd: cd.get(),
                buoyancy_volume_m3,
            },
            PlanningVehicleFile::NominalTrim => {
                let trimmed = trimmed.as_ref().map_err(|e| {
                    invalid(
                        "vehicle",
                        format!("no trimmed glide at the nominal deployment altitude: {e}"),
                    )
                })?;
                PointMassParams::from_trim(&model, trimmed, buoyancy_volume_m3)
            }
        };
        // The navigation ties the air-relative velocity to the attitude through the nominal
        // trim's air-flow direction in body axes (the default direction if it cannot trim).
        if let PlanningVehicleFile::Coefficients {
            trim_air_direction_body: Some(d),
            ..
        } = file.planning_vehicle
        {
            config.navigation.trim_air_direction_body = d.map(|c| c.get());
        } else if let Ok(t) = &trimmed {
            let d = t.state.velocity_body_m_s.normalize();
            config.navigation.trim_air_direction_body = [d.x, d.y, d.z];
        }
        config.validate().map_err(|e| gnc_error(&e))?;
        Ok(Self { config })
    }

    /// This configuration changed by `edit`, validated.
    pub(super) fn edited(
        &self,
        edit: impl FnOnce(&mut gnc::GncConfig),
    ) -> Result<Self, ScenarioError> {
        let mut config = self.config.clone();
        edit(&mut config);
        config.validate().map_err(|e| gnc_error(&e))?;
        Ok(Self { config })
    }
}
