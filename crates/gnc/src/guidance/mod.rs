//! Guidance (paper section 10): the configuration, the flight phases, the planning model (the
//! point mass with the *estimated* wind and the onboard density model) and the guidance laws
//! shared by the planner's simulation and the real-time loop, so that what the planner predicts
//! is what the vehicle will try to do.
//!
//! # Phases
//!
//! * **Homing**: fly toward the energy-management area (or the target): the ground course is
//!   steered to the bearing of the aim point, the air heading corrected for the estimated wind
//!   (pursuit). The paper's eq. 13 arc shaping is not used: with a heading response of a few
//!   seconds the vehicle is on the bearing within a minute either way, while a shaped path,
//!   planned on a wind estimate that is wrong by metres per second aloft, has to be re-planned
//!   to be followed. High up, where every turn costs altitude (the 6-DOF's glide ratio halves in
//!   a moderate turn at 40 km), the vehicle flies straight.
//! * **Energy management**: the planner chooses, from the excess glide distance
//!   `E = G - d - turn allowance` (G: glide distance toward the target with the planning wind):
//!   none (`E` within the terminal margin), S-turns (`E` within what the terminal weave can burn,
//!   and only within the terminal-entry distance of the target: far out the excess is not known
//!   well enough to be burnt) or a loiter on a ground-fixed circle (radius scheduled with
//!   altitude, so a slow spiral) placed downwind of the target, so that the final leg is flown
//!   into the wind. Far from the target with a modest excess the vehicle simply homes on the
//!   target and decides when it gets there. The excess is burnt where the winds are weakest and
//!   best known: over the target, low down.
//! * **Terminal approach**: the weave law: fly at an offset `theta` from the bearing to the target
//!   with `cos(theta) = D' / (D' + E)` (excess `E = G - d`), which burns the excess over the
//!   distance `D'`: the whole way `D = d - d_s` to the end of the weave (the final straight plus
//!   two turn radii to line up) when far, a fraction f of it within the burn horizon, so that the
//!   weave fades out before `d_s`; re-evaluated continuously. The offset
//!   alternates sides to stay within a corridor around the approach line that narrows toward
//!   `d_s` (S-turns).
//! * **Flare**: symmetric `delta_s` below the flare altitude, the course held.
//!
//! # Cost
//!
//! The excess needs a glide-distance integral (a few to 17 evaluations of the steady glide and
//! the planned wind). It is evaluated on a schedule rather than every tick: the excess cannot
//! fall faster than ~4 ground speeds per second, so the next check that could cross the margin
//! is `(E - margin) / (4 v_g)` away ([`GuidanceConfig::energy_recheck_s`]).
//!
//! # Layout
//!
//! * [`phase`]: the flight phases.
//! * [`config`]: the settings of the planner, the phase logic and the laws.
//! * [`wind`]: the planning wind (prior profile plus the current estimate).
//! * [`model`]: the planning model's steady glide and turn performance.
//! * [`energy`]: glide distance and the excess glide distance the phase logic decides on.
//! * [`loiter`]: the energy-management pattern and its course law.
//! * [`los`]: the paper's line-of-sight law, the alternative to the phases' own laws.
//! * [`weave`]: the terminal approach's S-turn law.

pub mod config;
pub mod energy;
pub mod loiter;
pub mod los;
pub mod model;
pub mod phase;
pub mod weave;
pub mod wind;

pub use config::{GuidanceConfig, GuidanceLaw};
pub use energy::TURN_SIMULATION_MIN_RAD;
pub use loiter::Loiter;
pub use model::{AirSample, GlideSpeeds, PlanningModel};
pub use phase::Phase;
pub use weave::{Weave, WeaveOffset};
pub use wind::{PlanningWind, WindPrior};
