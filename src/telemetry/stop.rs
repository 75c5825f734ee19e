//! Why the loop stopped: the reason every runner reports, the supervisor decides and the
//! observers show.

use serde::Serialize;

/// Why the loop stopped.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum StopReason {
    /// The peg is at the target within the tolerances.
    TargetReached {
        position_error_mm: f64,
        angle_error_deg: f64,
    },
    /// The loop finished where its estimate put the peg at the target, but the true pose
    /// is outside the tolerances (the estimate's error; a simulation's truth tells).
    TargetMissed {
        position_error_mm: f64,
        angle_error_deg: f64,
    },
    /// The tactile image shows no contact for several frames in a row.
    LostContact { frames: u32 },
    /// The pose estimate stayed below the confidence floor for several frames.
    LowConfidence { confidence: f64, frames: u32 },
    /// No frame arrived for longer than the timeout.
    SensorSilent { for_s: f64 },
    /// The sensor link failed.
    SensorError { message: String },
    /// The motion-control board reported an error or stopped answering.
    BoardError { message: String },
    /// A workspace limit: the peg leaving the pad, the pusher at the grasp, a joint limit.
    WorkspaceLimit { message: String },
    /// No plan reaches the target within the limits.
    NoPlan { message: String },
    /// The run's time limit.
    Timeout { after_s: f64 },
    /// The operator's emergency stop.
    EmergencyStop,
    /// The operator ended the run.
    OperatorQuit,
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StopReason::TargetReached {
                position_error_mm,
                angle_error_deg,
            } => write!(
                f,
                "target reached ({position_error_mm:.3} mm, {angle_error_deg:.3}° from it)"
            ),
            StopReason::TargetMissed {
                position_error_mm,
                angle_error_deg,
            } => write!(
                f,
                "target missed: the estimate reached it, the true pose is \
                 {position_error_mm:.3} mm, {angle_error_deg:.3}° from it"
            ),
            StopReason::LostContact { frames } => {
                write!(f, "lost contact: no contact in {frames} frames")
            }
            StopReason::LowConfidence { confidence, frames } => write!(
                f,
                "pose confidence {confidence:.2} below the floor for {frames} frames"
            ),
            StopReason::SensorSilent { for_s } => write!(f, "sensor silent for {for_s:.3} s"),
            StopReason::SensorError { message } => write!(f, "sensor error: {message}"),
            StopReason::BoardError { message } => write!(f, "board error: {message}"),
            StopReason::WorkspaceLimit { message } => write!(f, "workspace limit: {message}"),
            StopReason::NoPlan { message } => write!(f, "no plan: {message}"),
            StopReason::Timeout { after_s } => write!(f, "time limit reached after {after_s:.1} s"),
            StopReason::EmergencyStop => write!(f, "emergency stop"),
            StopReason::OperatorQuit => write!(f, "the operator ended the run"),
        }
    }
}
