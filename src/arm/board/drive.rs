//! The cartesian controller's output applied to a board (the lower half of thesis
//! Fig. 3.5 and the listing's control loop): read the joints (RDRP on both axes, counts →
//! mm and rad), compute the joint command, load both velocity-mode trajectories (LTRJ)
//! and start them together (STT to both axes). Any refused command stops both axes
//! abruptly before the error is returned, so bad input never leaves the arm moving.

use super::types::{Axis, AxisSet, StopKind, Trajectory};
use super::{Board, BoardError};
use crate::arm::cartesian::{
    CartesianError, CartesianVelocityController, JointCommand, ToolVelocity,
};
use crate::arm::kinematics::JointPositions;
use crate::arm::units::CountConversion;

/// Errors of driving the arm.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DriveError {
    /// The controller refused the command; the axes were stopped.
    #[error("command refused, axes stopped: {0}")]
    Refused(#[from] CartesianError),
    /// The board failed; a stop was attempted.
    #[error("board error, stop attempted: {0}")]
    Board(#[from] BoardError),
}

/// Joint positions ↔ encoder counts for one arm: the conversion and the joint values at
/// encoder zero (where the board was homed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointEncoders {
    /// Counts per mm and per rad.
    pub conversion: CountConversion,
    /// Joint positions when both encoders read zero.
    pub home: JointPositions,
}

impl JointEncoders {
    /// Joint positions for encoder counts (prismatic, revolute).
    pub fn joints_from_counts(&self, prismatic: i32, revolute: i32) -> JointPositions {
        JointPositions {
            d: self.home.d + f64::from(prismatic) / self.conversion.prismatic_counts_per_mm(),
            theta: self.home.theta
                + f64::from(revolute) / self.conversion.revolute_counts_per_rad(),
        }
    }

    /// Read both axes' real positions (RDRP) as joint positions.
    pub fn read_joints(&self, board: &mut dyn Board) -> Result<JointPositions, BoardError> {
        let revolute = board.read_real_position(Axis::Revolute)?;
        let prismatic = board.read_real_position(Axis::Prismatic)?;
        Ok(self.joints_from_counts(prismatic, revolute))
    }
}

/// Load both axes' velocity-mode trajectories from `command` and start them in the same
/// sample.
pub fn apply_joint_command(
    board: &mut dyn Board,
    command: &JointCommand,
) -> Result<(), BoardError> {
    for (axis, word) in [
        (Axis::Revolute, command.revolute_word),
        (Axis::Prismatic, command.prismatic_word),
    ] {
        board.load_trajectory(axis, Trajectory::velocity(word.velocity, word.forward))?;
    }
    board.start(AxisSet::BOTH)
}

/// One control cycle: read the joints, compute the command for the tool-frame tip
/// velocity, apply it. On any error both axes are stopped abruptly (best effort) and the
/// error returned.
pub fn drive_tip_velocity(
    board: &mut dyn Board,
    encoders: &JointEncoders,
    controller: &mut CartesianVelocityController,
    tip: ToolVelocity,
    dt: f64,
) -> Result<JointCommand, DriveError> {
    match encoders.read_joints(board) {
        Ok(joints) => drive_tip_velocity_at(board, joints, controller, tip, dt),
        Err(e) => {
            stop_after_failure(board, controller);
            Err(e.into())
        }
    }
}

/// [`drive_tip_velocity`] from joints the caller has just read: a loop that needs the
/// joints for its own observation reads them once, not twice, which over a serial link
/// saves two round trips a cycle.
pub fn drive_tip_velocity_at(
    board: &mut dyn Board,
    joints: JointPositions,
    controller: &mut CartesianVelocityController,
    tip: ToolVelocity,
    dt: f64,
) -> Result<JointCommand, DriveError> {
    let result = controller
        .command(joints, tip, dt)
        .map_err(DriveError::from)
        .and_then(|command| {
            apply_joint_command(board, &command)?;
            Ok(command)
        });
    if result.is_err() {
        stop_after_failure(board, controller);
    }
    result
}

fn stop_after_failure(board: &mut dyn Board, controller: &mut CartesianVelocityController) {
    controller.reset();
    // Best effort: the original error is the one worth reporting.
    let _ = board.stop(AxisSet::BOTH, StopKind::Abrupt);
}
