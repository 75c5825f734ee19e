//! Errors of host acquisition: opening a link, the device's answers, settings, recordings
//! and the digital ports of the parallel backend.
//!
//! Every variant names the input (a path, a flag value, a line of a recording) and what was
//! wrong with it. I/O causes are kept as text so that an error can travel in a
//! [`super::ScanEvent`] and be compared in tests.

use super::lifecycle::LifecycleState;

/// What went wrong while acquiring frames.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScanError {
    #[error("{path}: no such device or file")]
    NotFound { path: String },
    #[error("{path} is busy: another program holds it ({reason})")]
    Busy { path: String, reason: String },
    #[error("{path}: cannot open: {reason}")]
    Open { path: String, reason: String },
    #[error(
        "{path}: the device said no Hello within {waited_s:.2} s (is it powered, is the baud rate right? a device sends Hello only at boot: reset it)"
    )]
    NoHello { path: String, waited_s: f64 },
    #[error(
        "the device has {rows}x{cols} taxels; this host reads the {expected_rows}x{expected_cols} array of appendix A2.1"
    )]
    Dimensions {
        rows: u8,
        cols: u8,
        expected_rows: u8,
        expected_cols: u8,
    },
    #[error("cannot {action} while {state}")]
    Lifecycle {
        action: &'static str,
        state: LifecycleState,
    },
    #[error("bad setting: {0}")]
    Setting(String),
    #[error("{0}")]
    Unsupported(String),
    #[error("the link to {path} hung up: {reason}")]
    HungUp { path: String, reason: String },
    #[error("no frame for {seconds:.3} s (the device stalled)")]
    Stalled { seconds: f64 },
    #[error("the device refused a command: {0}")]
    DeviceRefused(String),
    #[error("gave up reconnecting after {attempts} attempts: {last}")]
    GaveUp { attempts: u32, last: String },
    #[error("I/O on {path}: {reason}")]
    Io { path: String, reason: String },
    #[error("array model: {0}")]
    Array(String),
    #[error("recording {path}: {reason}")]
    Recording { path: String, reason: String },
    #[error("digital port {port}: {reason}")]
    Port { port: String, reason: String },
    #[error("firmware core: {0}")]
    Firmware(String),
    #[error("the scanner thread panicked")]
    ThreadPanicked,
}

impl ScanError {
    /// Whether a reconnect may cure this error (a hang-up, a stall, a lost device), as
    /// opposed to bad input that will fail the same way again.
    pub fn is_recoverable(&self) -> bool {
        matches!(
            self,
            ScanError::HungUp { .. }
                | ScanError::Stalled { .. }
                | ScanError::Io { .. }
                | ScanError::NotFound { .. }
        )
    }
}

impl From<reorient_sensor::array::ArrayError> for ScanError {
    fn from(e: reorient_sensor::array::ArrayError) -> Self {
        ScanError::Array(e.to_string())
    }
}
