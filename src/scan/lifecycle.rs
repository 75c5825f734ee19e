//! The lifecycle of a scanner, after ros2_control's hardware components: unconfigured →
//! (configure: open the link, read Hello) → inactive → (activate: start scanning) → active,
//! back by deactivate; any state → error when the link fails, and back from error by a
//! reconnect with backoff.

use std::fmt;

use reorient_sensor::protocol::FrameMode;

use super::{Clock, ScanError};

/// Where a scanner is in its lifecycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LifecycleState {
    /// Nothing open.
    Unconfigured,
    /// The link is open and the device said Hello; not scanning.
    Inactive,
    /// Scanning: frames come.
    Active,
    /// The link failed; `recover` reconnects.
    Error,
}

impl fmt::Display for LifecycleState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            LifecycleState::Unconfigured => "unconfigured",
            LifecycleState::Inactive => "inactive",
            LifecycleState::Active => "active",
            LifecycleState::Error => "in the error state",
        })
    }
}

/// The lifecycle state with the checks of each transition.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScannerLifecycle {
    state: LifecycleState,
}

impl Default for ScannerLifecycle {
    fn default() -> Self {
        Self {
            state: LifecycleState::Unconfigured,
        }
    }
}

impl ScannerLifecycle {
    pub fn state(&self) -> LifecycleState {
        self.state
    }

    /// Refuse `action` unless the state is one of `allowed`.
    pub fn require(
        &self,
        action: &'static str,
        allowed: &[LifecycleState],
    ) -> Result<(), ScanError> {
        if allowed.contains(&self.state) {
            Ok(())
        } else {
            Err(ScanError::Lifecycle {
                action,
                state: self.state,
            })
        }
    }

    /// Refuse `action` unless the link is up (inactive or active).
    pub fn require_configured(&self, action: &'static str) -> Result<(), ScanError> {
        self.require(action, &[LifecycleState::Inactive, LifecycleState::Active])
    }

    /// Active → inactive.
    pub fn deactivate(&mut self) -> Result<(), ScanError> {
        self.require("deactivate", &[LifecycleState::Active])?;
        self.state = LifecycleState::Inactive;
        Ok(())
    }

    /// Error → the state the scanner was in before the link failed.
    pub fn resume(&mut self, scanning: bool) {
        self.state = if scanning {
            LifecycleState::Active
        } else {
            LifecycleState::Inactive
        };
    }

    pub fn set(&mut self, state: LifecycleState) {
        self.state = state;
    }
}

/// How to scan: rate, mode and threshold (sent as Start and SetThreshold on a link).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScanSettings {
    /// Frames per second, 1 … the device's `max_rate_hz`.
    pub rate_hz: u16,
    pub mode: FrameMode,
    /// Comparator threshold level (0–255 of the ADC's scale).
    pub threshold: u8,
}

/// The comparator level of a half-covered taxel under the scenes' 10 psi grip (the sensor
/// emulator's boot threshold; a fully covered taxel reads 75).
pub const DEFAULT_THRESHOLD: u8 = 27;

impl Default for ScanSettings {
    /// The default scenario of ARCHITECTURE.md: bit mode at 100 frames/s.
    fn default() -> Self {
        Self {
            rate_hz: 100,
            mode: FrameMode::Bits,
            threshold: DEFAULT_THRESHOLD,
        }
    }
}

impl ScanSettings {
    /// Refuse a rate of 0 or above `max_rate_hz`.
    pub fn check_rate(&self, max_rate_hz: u16) -> Result<(), ScanError> {
        if (1..=max_rate_hz).contains(&self.rate_hz) {
            Ok(())
        } else {
            Err(ScanError::Setting(format!(
                "rate {} Hz: the device scans at 1 to {max_rate_hz} Hz",
                self.rate_hz
            )))
        }
    }
}

/// The frame period in whole microseconds, as the firmware core schedules it
/// (`1_000_000 / rate`, rounded down): every backend keeps the same schedule, so that the
/// same scene gives frames at the same times.
pub fn frame_period_us(rate_hz: u16) -> u64 {
    1_000_000 / u64::from(rate_hz.max(1))
}

/// Reconnect delays: `initial_s · factor^attempt`, at most `max_s`, for `attempts` tries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Backoff {
    pub initial_s: f64,
    pub factor: f64,
    pub max_s: f64,
    pub attempts: u32,
}

impl Default for Backoff {
    fn default() -> Self {
        Self {
            initial_s: 0.02,
            factor: 2.0,
            max_s: 0.5,
            attempts: 20,
        }
    }
}

impl Backoff {
    /// The wait before attempt `attempt` (0-based), s.
    pub fn delay_s(&self, attempt: u32) -> f64 {
        (self.initial_s * self.factor.powi(attempt.min(60) as i32)).min(self.max_s)
    }

    /// Call `attempt` after each delay until it succeeds, it fails with an error that
    /// `retrying_cannot_cure`, or the attempts are used up ([`ScanError::GaveUp`] with the
    /// last error).
    pub fn retry<T>(
        &self,
        clock: &impl Clock,
        mut attempt: impl FnMut() -> Result<T, ScanError>,
        retrying_cannot_cure: impl Fn(&ScanError) -> bool,
    ) -> Result<T, ScanError> {
        let mut last = String::from("no attempt made");
        for n in 0..self.attempts {
            clock.sleep_until_s(clock.now_s() + self.delay_s(n));
            match attempt() {
                Ok(value) => return Ok(value),
                Err(e) if retrying_cannot_cure(&e) => return Err(e),
                Err(e) => last = e.to_string(),
            }
        }
        Err(ScanError::GaveUp {
            attempts: self.attempts,
            last,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transitions_are_checked() {
        let mut life = ScannerLifecycle::default();
        assert!(
            life.require("activate", &[LifecycleState::Inactive])
                .is_err()
        );
        life.set(LifecycleState::Inactive);
        assert!(
            life.require("activate", &[LifecycleState::Inactive])
                .is_ok()
        );
        let err = ScannerLifecycle::default()
            .require("activate", &[LifecycleState::Inactive])
            .unwrap_err();
        assert_eq!(err.to_string(), "cannot activate while unconfigured");
    }

    #[test]
    fn backoff_grows_to_its_cap_and_retries_until_success_or_a_final_error() {
        let b = Backoff::default();
        assert_eq!(b.delay_s(0), 0.02);
        assert_eq!(b.delay_s(2), 0.08);
        assert_eq!(b.delay_s(10), 0.5);
        let clock = crate::scan::VirtualClock::new();
        let mut calls = 0;
        let third = b.retry(
            &clock,
            || {
                calls += 1;
                if calls < 3 {
                    Err(ScanError::Stalled { seconds: 1.0 })
                } else {
                    Ok(calls)
                }
            },
            |_| false,
        );
        assert_eq!(third, Ok(3));
        // waited 0.02 + 0.04 + 0.08 s on the virtual clock
        assert!((clock.now_s() - 0.14).abs() < 1e-12);
        let gave_up = b.retry(
            &clock,
            || Err::<(), _>(ScanError::Stalled { seconds: 1.0 }),
            |_| false,
        );
        assert!(matches!(
            gave_up,
            Err(ScanError::GaveUp { attempts: 20, .. })
        ));
        let final_error = b.retry(
            &clock,
            || Err::<(), _>(ScanError::Setting("x".into())),
            |_| true,
        );
        assert_eq!(final_error, Err(ScanError::Setting("x".into())));
    }
}
