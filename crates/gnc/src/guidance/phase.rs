//! The flight phases of a guided descent.

/// Flight phase, in the order they are flown (the real-time phase only moves forward).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Phase {
    /// GNC off: fixed controls.
    Unguided,
    /// Flying toward the energy-management area or the target.
    Homing,
    /// Burning excess altitude on a loiter circle.
    EnergyManagement,
    /// Final approach with S-turns toward the target.
    TerminalApproach,
    /// Flare: symmetric brakes near the ground.
    Flare,
}
