//! Validation of the models against measured descents: Huygens' parachute descent through
//! Titan's atmosphere ([`huygens`]).

pub mod huygens;
