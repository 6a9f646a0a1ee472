//! Titan's environment for titan-sim: atmosphere, gravity, mean winds and their perturbations.
//!
//! Units are SI throughout. Positions are in the North-East-Down (NED) local tangent frame whose
//! origin is the landing target on Titan's reference sphere (x north, y east, z down, metres);
//! altitude is measured above the reference sphere of radius [`constants::MEAN_RADIUS_M`].
//!
//! The models are plain data types behind small traits ([`Atmosphere`], [`Gravity`],
//! [`WindField`]); the enums ([`AtmosphereModel`], [`GravityModel`], [`WindModel`]) dispatch
//! statically so the integration loop never goes through a `dyn` call. Random perturbations draw
//! only from a random stream handed to them.
#![warn(missing_docs)]

pub mod constants;
pub mod frame;
pub mod sample;

pub use sample::{EnvSample, EnvSampler, UniformEnv};
