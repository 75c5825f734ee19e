//! The board's lifecycle, after ros2_control's hardware components: unconfigured →
//! inactive → active, and an error state with a way back through `recover`.

use serde::{Deserialize, Serialize};

/// Why a board is in the error state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Fault {
    /// No command arrived within the watchdog timeout; the axes were stopped.
    WatchdogExpired,
    /// An axis exceeded its position-error threshold (a stall or a runaway).
    ExcessivePositionError,
    /// The board stopped answering or its answers were unusable.
    CommunicationLost,
    /// The board restarted on its own and lost its configuration.
    Rebooted,
}

/// Where a board is in its lifecycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "state", content = "fault")]
pub enum BoardLifecycle {
    /// After power-up or `recover`: nothing loaded, motors off.
    Unconfigured,
    /// Filters loaded, motors off; positions can be read.
    Inactive,
    /// Servos on; motion commands accepted.
    Active,
    /// Axes stopped after a fault; only reads and `recover` are accepted.
    Error(Fault),
}

/// What an operation needs of the lifecycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Requirement {
    /// Only from `Unconfigured`.
    Unconfigured,
    /// From `Inactive` or `Active`.
    Configured,
    /// Only from `Active`.
    Active,
    /// Only from `Error`.
    InError,
}

impl BoardLifecycle {
    /// Whether this state meets `need`.
    pub fn meets(self, need: Requirement) -> bool {
        matches!(
            (self, need),
            (BoardLifecycle::Unconfigured, Requirement::Unconfigured)
                | (
                    BoardLifecycle::Inactive | BoardLifecycle::Active,
                    Requirement::Configured
                )
                | (BoardLifecycle::Active, Requirement::Active)
                | (BoardLifecycle::Error(_), Requirement::InError)
        )
    }
}
