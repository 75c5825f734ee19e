//! Host acquisition of tactile frames: one [`Scanner`] interface and its backends, so
//! that everything downstream is the same whether frames come from a simulation, a serial
//! scanner, a parallel digital-I/O port or a recording.
//!
//! - [`frame`]: [`Frame`], a bit image (the wire's mode-0 packing, docs/protocol.md) with
//!   the raw levels when sent, the threshold, sequence numbers and both timestamps.
//! - [`event`]: [`ScanEvent`]: frames, (re)connections with the device's Hello,
//!   disconnections, errors, link statistics.
//! - [`lifecycle`]: the ros2_control-style lifecycle (unconfigured → inactive → active,
//!   error with a way back), [`ScanSettings`], the reconnect [`lifecycle::Backoff`].
//! - [`clock`]: the real clock and a virtual one, so sim and replay run at rate in tests
//!   without sleeping.
//! - [`runner`]: a scanner in its own thread, its events on a bounded `crossbeam-channel`
//!   that drops the oldest event rather than block the scanner.
//! - Backends: [`sim`] (the array model of `reorient-sensor` rendering caller-supplied
//!   contacts), [`serial`] (the wire protocol over a serial port), [`parallel`] (the
//!   thesis's scanning electronics driven from the host through a digital port, appendix
//!   A2.3). The replay of a recording is a backend too, but it reads MCAP, so it lives
//!   with the recordings (`record::replay`): this room knows nothing of MCAP. Choosing a
//!   backend from a `--sensor` string is the command line's (`reorient scan --help`).
//! - [`procedure`]: driving a scanner for calibration (frames past other events, a
//!   threshold sweep).

pub mod clock;
pub mod error;
pub mod event;
pub mod frame;
pub mod lifecycle;
pub mod parallel;
pub mod procedure;
pub mod rate;
pub mod runner;
pub mod serial;
pub mod sim;
pub mod summary;
pub mod wire;

pub use clock::{Clock, RealClock, VirtualClock};
pub use error::ScanError;
pub use event::{ScanEvent, ScanStats};
pub use frame::Frame;
pub use lifecycle::{Backoff, LifecycleState, ScanSettings};
pub use reorient_sensor::protocol::Hello;

/// Rows and columns of the array every backend must deliver (appendix A2.1).
pub const ARRAY_ROWS: u8 = 44;
pub const ARRAY_COLS: u8 = 44;

/// A source of tactile frames with a hardware-component lifecycle. Pull interface: the
/// owner (a runtime thread, see [`runner`]) calls [`Scanner::next_event`] in a loop.
///
/// A link failure never comes back as `Err` from `next_event`: it is reported as a
/// [`ScanEvent::Disconnected`] or [`ScanEvent::Error`] and leaves the scanner in
/// [`LifecycleState::Error`], from which [`Scanner::recover`] reconnects (with backoff)
/// and restores the settings. `Err` means a call the current state does not allow, or bad
/// input.
pub trait Scanner: Send {
    /// Open the link and read the device's Hello (unconfigured → inactive). The device
    /// must have 44×44 taxels.
    fn configure(&mut self) -> Result<Hello, ScanError>;
    /// Start scanning with `settings` (inactive → active).
    fn activate(&mut self, settings: ScanSettings) -> Result<(), ScanError>;
    /// Stop scanning (active → inactive).
    fn deactivate(&mut self) -> Result<(), ScanError>;
    /// Change the comparator threshold (SetThreshold where the device has a comparator
    /// DAC); takes effect from the next frame scanned.
    fn set_threshold(&mut self, level: u8) -> Result<(), ScanError>;
    /// Wait for the next event. `Ok(None)`: the source has ended (a recording played out).
    fn next_event(&mut self) -> Result<Option<ScanEvent>, ScanError>;
    /// From the error state: reconnect with backoff, read Hello again where the device
    /// sends one, restore threshold and scanning (error → active). An `Err` means it gave
    /// up, or that the error cannot be cured by reconnecting.
    fn recover(&mut self) -> Result<(), ScanError>;
    fn state(&self) -> LifecycleState;
    /// Counters so far.
    fn stats(&self) -> ScanStats;
}

impl<S: Scanner + ?Sized> Scanner for Box<S> {
    fn configure(&mut self) -> Result<Hello, ScanError> {
        (**self).configure()
    }
    fn activate(&mut self, settings: ScanSettings) -> Result<(), ScanError> {
        (**self).activate(settings)
    }
    fn deactivate(&mut self) -> Result<(), ScanError> {
        (**self).deactivate()
    }
    fn set_threshold(&mut self, level: u8) -> Result<(), ScanError> {
        (**self).set_threshold(level)
    }
    fn next_event(&mut self) -> Result<Option<ScanEvent>, ScanError> {
        (**self).next_event()
    }
    fn recover(&mut self) -> Result<(), ScanError> {
        (**self).recover()
    }
    fn state(&self) -> LifecycleState {
        (**self).state()
    }
    fn stats(&self) -> ScanStats {
        (**self).stats()
    }
}

/// Refuse a device whose Hello announces other dimensions than the 44×44 array.
pub fn check_dimensions(hello: &Hello) -> Result<(), ScanError> {
    if (hello.rows, hello.cols) == (ARRAY_ROWS, ARRAY_COLS) {
        Ok(())
    } else {
        Err(ScanError::Dimensions {
            rows: hello.rows,
            cols: hello.cols,
            expected_rows: ARRAY_ROWS,
            expected_cols: ARRAY_COLS,
        })
    }
}

/// Configure's last step in every backend: accept a 44×44 device's Hello, move to
/// inactive, and queue the [`ScanEvent::Connected`] that opens the event stream.
pub(crate) fn accept_hello(
    hello: Hello,
    life: &mut lifecycle::ScannerLifecycle,
    pending: &mut std::collections::VecDeque<ScanEvent>,
) -> Result<Hello, ScanError> {
    check_dimensions(&hello)?;
    life.set(LifecycleState::Inactive);
    pending.push_back(ScanEvent::Connected {
        hello,
        reboot: false,
    });
    Ok(hello)
}
