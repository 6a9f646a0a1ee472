//! The memory a campaign holds for every run, and the run counts refused up front because it
//! would not fit.
//!
//! Rows are streamed (written and dropped in run order), but the summary's quantiles need
//! every landing point at once: a campaign keeps a few numbers per run until its end. A run
//! count whose records would exceed [`memory_limit`] is refused before anything is written,
//! rather than aborting on an allocation failure mid-way.

use std::mem::size_of;

use super::{CampaignError, Outcome};

/// Bytes a campaign holds per run at its peak: the run's [`Outcome`] and CPU time (kept to
/// the end), and, while the summary reduces them, its landing point and miss distance (the
/// sorted buffer of the quantiles).
pub const SUMMARY_BYTES_PER_RUN: u64 =
    (size_of::<Outcome>() + size_of::<f64>() + size_of::<(f64, f64)>() + size_of::<f64>()) as u64;

/// Used where the platform does not say how much memory it has, bytes.
const FALLBACK_LIMIT_BYTES: u64 = 8 << 30;

/// The most a campaign's per-run records may take, and where the number comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct MemoryLimit {
    /// Bytes.
    pub bytes: u64,
    /// What the limit is, for the message of a refused campaign.
    pub source: String,
}

/// Half the machine's physical memory (the other half is left to the flights, the output
/// and everything else running), or 8 GiB where the platform does not report it.
pub fn memory_limit() -> MemoryLimit {
    match physical_memory_bytes() {
        Some(total) => MemoryLimit {
            bytes: total / 2,
            source: format!("half of this machine's {} of memory", human(total)),
        },
        None => MemoryLimit {
            bytes: FALLBACK_LIMIT_BYTES,
            source: "the limit where the machine's memory is unknown".to_owned(),
        },
    }
}

#[cfg(unix)]
fn physical_memory_bytes() -> Option<u64> {
    // SAFETY: sysconf only reads system configuration values.
    let (pages, page) = unsafe {
        (
            libc::sysconf(libc::_SC_PHYS_PAGES),
            libc::sysconf(libc::_SC_PAGESIZE),
        )
    };
    (pages > 0 && page > 0).then(|| (pages as u64).saturating_mul(page as u64))
}

#[cfg(not(unix))]
fn physical_memory_bytes() -> Option<u64> {
    None
}

/// A byte count in decimal units (`88.0 TB`).
fn human(bytes: u64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut v = bytes as f64;
    let mut unit = 0;
    while v >= 1000.0 && unit + 1 < units.len() {
        v /= 1000.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{bytes} B")
    } else {
        format!("{v:.1} {}", units[unit])
    }
}

/// Refuses `runs` runs holding `bytes_per_run` each when they exceed `limit`; `label` names
/// the argument and its value (`--runs 1000`) and `what` says what the bytes are.
///
/// # Errors
/// [`CampaignError::Options`] stating the memory needed, the limit and the largest count
/// that fits.
pub fn check_runs_fit(
    runs: u64,
    bytes_per_run: u64,
    limit: &MemoryLimit,
    label: &str,
    what: &str,
) -> Result<(), CampaignError> {
    let need = runs.saturating_mul(bytes_per_run);
    if need <= limit.bytes {
        return Ok(());
    }
    Err(CampaignError::Options(format!(
        "{label}: too many runs to hold in memory: {what} take {bytes_per_run} bytes \
         per run, {} for {runs} runs, over the {} limit ({}); at most {} runs fit",
        human(need),
        human(limit.bytes),
        limit.source,
        limit.bytes / bytes_per_run.max(1)
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limit(bytes: u64) -> MemoryLimit {
        MemoryLimit {
            bytes,
            source: "test".into(),
        }
    }

    #[test]
    fn a_count_fits_up_to_the_limit_and_not_one_run_beyond() {
        let l = limit(88_000);
        assert!(check_runs_fit(1000, 88, &l, "--runs 1000", "records").is_ok());
        let e = check_runs_fit(1001, 88, &l, "--runs 1001", "records")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("--runs 1001: too many runs"), "{e}");
        assert!(e.contains("88 bytes per run, 88.1 kB for 1001 runs"), "{e}");
        assert!(e.contains("at most 1000 runs fit"), "{e}");
    }

    #[test]
    fn no_count_overflows_the_product() {
        let e = check_runs_fit(u64::MAX, 88, &limit(1 << 40), "runs", "records")
            .unwrap_err()
            .to_string();
        assert!(e.contains("18446744073709551615 runs"), "{e}");
    }

    #[test]
    fn the_per_run_bytes_add_up() {
        // Outcome: run (8), status (padded to 8), landing (16), optional baseline (8 + 16).
        assert_eq!(size_of::<Outcome>(), 56);
        assert_eq!(SUMMARY_BYTES_PER_RUN, 88);
    }

    #[test]
    fn the_machine_limit_is_positive() {
        assert!(memory_limit().bytes > 0);
    }
}
