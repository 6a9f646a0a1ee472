//! Decimation of GNC ticks to a period on the simulation clock.

/// Tolerance on tick times when deciding whether a tick is due, s (tick times accumulate
/// integration steps and are not exact multiples of the period).
pub(super) const DUE_EPS_S: f64 = 1e-6;

/// Multiples of a period on the simulation clock, for decimating ticks: a tick is due once it
/// reaches the next multiple (within [`DUE_EPS_S`]), so the mean spacing is the period even
/// when the tick period does not divide it.
#[derive(Debug, Clone, Copy)]
pub(super) struct TimeGrid {
    period_s: f64,
    /// Index of the next multiple.
    next: u64,
}

impl TimeGrid {
    /// The grid of multiples of `period_s` (s), starting at 0.
    pub(super) fn new(period_s: f64) -> Self {
        Self { period_s, next: 0 }
    }

    /// Whether a tick at `t_s` (s) has reached the next multiple.
    pub(super) fn is_due(&self, t_s: f64) -> bool {
        t_s >= self.next as f64 * self.period_s - DUE_EPS_S
    }

    /// Moves past time `t_s` (s): the next due time is the first multiple after it.
    pub(super) fn pass(&mut self, t_s: f64) {
        let k = ((t_s + DUE_EPS_S) / self.period_s).floor();
        self.next = (k as u64 + 1).max(self.next);
    }
}
