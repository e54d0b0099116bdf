//! The fleet clock: the wall-clock time of each tick, shared by every process of a fleet from
//! the start the monitor sends.

use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// Nanoseconds since the Unix epoch now (0 on a clock set before 1970).
pub fn unix_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}

/// The fleet clock on the wall: tick `k` is due at `epoch_ns + k · period_ns`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FleetClock {
    /// When tick 0 is due (ns since the Unix epoch).
    pub epoch_ns: u64,
    /// The wall time between ticks (ns): the step `dt` over the rate.
    pub period_ns: f64,
}

impl FleetClock {
    /// The clock of a run started at `epoch_ns` (ns since the Unix epoch), stepping `dt` (s) of
    /// fleet time every `dt / rate` s of wall time.
    pub fn new(epoch_ns: u64, dt: f64, rate: f64) -> Self {
        Self {
            epoch_ns,
            period_ns: dt * 1e9 / rate,
        }
    }

    /// When tick `tick` is due (ns since the Unix epoch).
    pub fn due(&self, tick: u64) -> u64 {
        self.epoch_ns
            .saturating_add((tick as f64 * self.period_ns) as u64)
    }

    /// The newest tick due by `now` (ns since the Unix epoch; `None` before tick 0).
    pub fn tick_at(&self, now: u64) -> Option<u64> {
        (now >= self.epoch_ns).then(|| ((now - self.epoch_ns) as f64 / self.period_ns) as u64)
    }

    /// Sleeps until `ns` (since the Unix epoch); returns at once if it has passed.
    pub fn sleep_until(&self, ns: u64) {
        let now = unix_ns();
        if ns > now {
            std::thread::sleep(Duration::from_nanos(ns - now));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_due_a_period_apart_and_none_before_the_epoch() {
        let c = FleetClock::new(1_000, 0.1, 4.0);
        assert_eq!(c.period_ns, 25_000_000.0);
        assert_eq!(c.due(0), 1_000);
        assert_eq!(c.due(2), 50_001_000);
        assert_eq!(c.tick_at(999), None);
        assert_eq!(c.tick_at(1_000), Some(0));
        assert_eq!(c.tick_at(50_000_999), Some(1));
        assert_eq!(c.tick_at(50_001_000), Some(2));
    }
}
