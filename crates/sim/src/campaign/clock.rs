//! Clocks for a campaign's timing report: the CPU time of the calling thread, and the share of
//! the machine's CPU time that its hypervisor stole while the campaign ran.
//!
//! On a shared virtual machine the host can take a large part of the guest's CPU time (steal
//! time): the campaign's wall time then grows although the code runs no slower. Timing each run
//! by its thread's CPU clock rather than the wall clock, and reporting the steal, keeps the two
//! apart. Both are machine-dependent, so they go to `summary.json`, never to `runs.csv`.

use std::time::Instant;

/// CPU time consumed so far by the calling thread, s (`CLOCK_THREAD_CPUTIME_ID`), or `None`
/// where the platform has no such clock.
#[cfg(unix)]
pub fn thread_cpu_s() -> Option<f64> {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec and the clock id is a constant the platform
    // defines; clock_gettime writes nothing else.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    (rc == 0).then_some(ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9)
}

/// CPU time consumed so far by the calling thread: `None`, this platform has no such clock.
#[cfg(not(unix))]
pub fn thread_cpu_s() -> Option<f64> {
    None
}

/// Times one run: thread CPU time where available, else wall time.
#[derive(Debug, Clone, Copy)]
pub struct RunTimer {
    wall: Instant,
    cpu_s: Option<f64>,
}

impl RunTimer {
    /// Starts timing on the calling thread.
    pub fn start() -> Self {
        Self {
            wall: Instant::now(),
            cpu_s: thread_cpu_s(),
        }
    }

    /// Seconds since [`RunTimer::start`]: the thread's CPU time, or the wall time if the
    /// thread clock is unavailable. Call on the thread that started the timer.
    pub fn elapsed_s(&self) -> f64 {
        match (self.cpu_s, thread_cpu_s()) {
            (Some(a), Some(b)) => b - a,
            _ => self.wall.elapsed().as_secs_f64(),
        }
    }
}

/// Machine-wide CPU time counters (the `cpu` line of Linux's `/proc/stat`), clock ticks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CpuCounters {
    /// user + nice + system + idle + iowait + irq + softirq + steal.
    pub total: u64,
    /// Time the hypervisor ran something else while a virtual CPU wanted to run.
    pub steal: u64,
}

impl CpuCounters {
    /// The counters now, or `None` off Linux (or if `/proc/stat` cannot be read).
    pub fn read() -> Option<Self> {
        let text = std::fs::read_to_string("/proc/stat").ok()?;
        Self::parse(&text)
    }

    /// Parses the aggregate `cpu` line of `/proc/stat` text; `None` if it is missing or has
    /// fewer than the eight fields up to `steal`.
    pub fn parse(proc_stat: &str) -> Option<Self> {
        let line = proc_stat.lines().find(|l| l.starts_with("cpu "))?;
        let fields: Vec<u64> = line
            .split_whitespace()
            .skip(1)
            .take(8)
            .map(|f| f.parse().ok())
            .collect::<Option<_>>()?;
        (fields.len() == 8).then(|| Self {
            total: fields.iter().sum(),
            steal: fields[7],
        })
    }

    /// Share of the machine's CPU time stolen between `earlier` and `self`, in [0, 1];
    /// `None` if no time passed.
    pub fn steal_fraction_since(&self, earlier: &Self) -> Option<f64> {
        let total = self.total.checked_sub(earlier.total)?;
        let steal = self.steal.checked_sub(earlier.steal)?;
        (total > 0).then(|| steal as f64 / total as f64)
    }
}

/// Wall clock and machine counters from the start of a campaign.
#[derive(Debug, Clone, Copy)]
pub struct CampaignClock {
    start: Instant,
    counters: Option<CpuCounters>,
}

impl CampaignClock {
    /// Starts the clock.
    pub fn start() -> Self {
        Self {
            start: Instant::now(),
            counters: CpuCounters::read(),
        }
    }

    /// Wall time since the start, s.
    pub fn wall_s(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    /// Share of the machine's CPU time stolen by the hypervisor since the start, or `None`
    /// where the counters are unavailable.
    pub fn steal_fraction(&self) -> Option<f64> {
        CpuCounters::read()?.steal_fraction_since(self.counters.as_ref()?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_aggregate_line_and_the_steal_share() {
        let a = "cpu  100 0 50 800 10 0 0 40 0 0\ncpu0 50 0 25 400 5 0 0 20 0 0\n";
        let b = "cpu  160 0 70 830 10 0 0 130 0 0\n";
        let (a, b) = (
            CpuCounters::parse(a).unwrap(),
            CpuCounters::parse(b).unwrap(),
        );
        assert_eq!(a.total, 1000);
        assert_eq!(a.steal, 40);
        // 90 of the 200 ticks between the two readings were stolen.
        assert_eq!(b.steal_fraction_since(&a), Some(0.45));
        assert_eq!(a.steal_fraction_since(&a), None);
        // Older kernels without the steal field, and text without a cpu line.
        assert_eq!(CpuCounters::parse("cpu  1 2 3 4 5 6 7\n"), None);
        assert_eq!(CpuCounters::parse("intr 5\n"), None);
    }

    #[test]
    fn thread_cpu_clock_advances_with_work_not_with_sleep() {
        let Some(t0) = thread_cpu_s() else { return };
        std::thread::sleep(std::time::Duration::from_millis(50));
        let slept = thread_cpu_s().unwrap() - t0;
        let timer = RunTimer::start();
        let mut x = 0u64;
        let spin = Instant::now();
        while spin.elapsed().as_millis() < 50 {
            x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
        }
        let worked = timer.elapsed_s();
        assert!(slept < 0.02, "{slept} s of CPU while sleeping 50 ms");
        assert!(
            worked > 0.005 && worked < 0.5,
            "{worked} s of CPU for 50 ms of work"
        );
    }
}
