//! The campaign's plots, written by hand as SVG text (no plotting dependency):
//! `dispersion.svg` ([`write_dispersion_svg`]), the plots of trade-study sweeps
//! ([`write_sweep_svg`]) and the tornado plot of a sensitivity analysis ([`write_tornado_svg`]).
//!
//! Every label goes through one [`layout::Placer`] per document, so that labels never
//! overlap each other or the markers, and never leave the canvas: a label with no free place
//! is left out (the legend still names what it would have named).

pub mod axes;
pub mod canvas;
mod dispersion;
mod heatmap;
pub mod layout;
pub mod sweep;
mod tornado;

pub use dispersion::{MAX_MARKERS, write_dispersion_svg};
pub use sweep::{SweepAxis, SweepMetric, write_sweep_svg};
pub use tornado::{tornado_svg, write_tornado_svg};
