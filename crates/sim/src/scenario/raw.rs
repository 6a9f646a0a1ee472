//! Flat forms of the model-choice sections, used only to deserialise them.
//!
//! serde's internally tagged enums buffer their content before choosing the variant, which
//! loses the line, column and field path of a bad value inside. Reading a flat struct first
//! keeps every value's location; the variant is built from it afterwards, and a field that the
//! chosen model does not use is an error naming both.

use std::path::PathBuf;

use serde::Deserialize;

use super::file::{
    AtmosphereFile, GravityFile, WindProfileFile, default_gm, default_radius, default_rho0,
    default_scale_height, default_w300, default_wind_scale, default_z0,
};
use super::units::{Finite, Positive, WindSpeed};

fn unused(model: &str, present: &[(&str, bool)]) -> Result<(), String> {
    match present.iter().find(|(_, p)| *p) {
        Some((name, _)) => Err(format!("field `{name}` is not used by `model: {model}`")),
        None => Ok(()),
    }
}

fn required<T>(model: &str, name: &str, v: Option<T>) -> Result<T, String> {
    v.ok_or_else(|| format!("`model: {model}` needs the field `{name}`"))
}

#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum AtmosphereKind {
    Exponential,
    Huygens,
    Table,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct AtmosphereRaw {
    model: AtmosphereKind,
    rho0_kg_m3: Option<Positive>,
    scale_height_m: Option<Positive>,
    file: Option<PathBuf>,
}

impl TryFrom<AtmosphereRaw> for AtmosphereFile {
    type Error = String;
    fn try_from(r: AtmosphereRaw) -> Result<Self, String> {
        match r.model {
            AtmosphereKind::Exponential => {
                unused("exponential", &[("file", r.file.is_some())])?;
                Ok(Self::Exponential {
                    rho0_kg_m3: r.rho0_kg_m3.unwrap_or_else(default_rho0),
                    scale_height_m: r.scale_height_m.unwrap_or_else(default_scale_height),
                })
            }
            AtmosphereKind::Huygens => {
                unused(
                    "huygens",
                    &[
                        ("rho0_kg_m3", r.rho0_kg_m3.is_some()),
                        ("scale_height_m", r.scale_height_m.is_some()),
                        ("file", r.file.is_some()),
                    ],
                )?;
                Ok(Self::Huygens)
            }
            AtmosphereKind::Table => {
                unused(
                    "table",
                    &[
                        ("rho0_kg_m3", r.rho0_kg_m3.is_some()),
                        ("scale_height_m", r.scale_height_m.is_some()),
                    ],
                )?;
                Ok(Self::Table {
                    file: required("table", "file", r.file)?,
                })
            }
        }
    }
}

#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum GravityKind {
    InverseSquare,
    Constant,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct GravityRaw {
    model: GravityKind,
    gm_m3_s2: Option<Positive>,
    radius_m: Option<Positive>,
    g_m_s2: Option<Positive>,
}

impl TryFrom<GravityRaw> for GravityFile {
    type Error = String;
    fn try_from(r: GravityRaw) -> Result<Self, String> {
        match r.model {
            GravityKind::InverseSquare => {
                unused("inverse_square", &[("g_m_s2", r.g_m_s2.is_some())])?;
                Ok(Self::InverseSquare {
                    gm_m3_s2: r.gm_m3_s2.unwrap_or_else(default_gm),
                    radius_m: r.radius_m.unwrap_or_else(default_radius),
                })
            }
            GravityKind::Constant => {
                unused(
                    "constant",
                    &[
                        ("gm_m3_s2", r.gm_m3_s2.is_some()),
                        ("radius_m", r.radius_m.is_some()),
                    ],
                )?;
                Ok(Self::Constant {
                    g_m_s2: required("constant", "g_m_s2", r.g_m_s2)?,
                })
            }
        }
    }
}

#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum WindProfileKind {
    Calm,
    Logistic,
    Huygens,
    Table,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct WindProfileRaw {
    model: WindProfileKind,
    w300_m_s: Option<WindSpeed>,
    z0_m: Option<Finite>,
    scale_length_m: Option<Positive>,
    file: Option<PathBuf>,
}

impl TryFrom<WindProfileRaw> for WindProfileFile {
    type Error = String;
    fn try_from(r: WindProfileRaw) -> Result<Self, String> {
        let logistic = [
            ("w300_m_s", r.w300_m_s.is_some()),
            ("z0_m", r.z0_m.is_some()),
            ("scale_length_m", r.scale_length_m.is_some()),
        ];
        match r.model {
            WindProfileKind::Logistic => {
                unused("logistic", &[("file", r.file.is_some())])?;
                Ok(Self::Logistic {
                    w300_m_s: r.w300_m_s.unwrap_or_else(default_w300),
                    z0_m: r.z0_m.unwrap_or_else(default_z0),
                    scale_length_m: r.scale_length_m.unwrap_or_else(default_wind_scale),
                })
            }
            WindProfileKind::Calm | WindProfileKind::Huygens => {
                let name = if matches!(r.model, WindProfileKind::Calm) {
                    "calm"
                } else {
                    "huygens"
                };
                unused(name, &logistic)?;
                unused(name, &[("file", r.file.is_some())])?;
                Ok(if name == "calm" {
                    Self::Calm
                } else {
                    Self::Huygens
                })
            }
            WindProfileKind::Table => {
                unused("table", &logistic)?;
                Ok(Self::Table {
                    file: required("table", "file", r.file)?,
                })
            }
        }
    }
}
