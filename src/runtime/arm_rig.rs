//! The simulated arm as the closed loop uses it: the cartesian velocity controller and
//! the sim board, placed in the workspace so that its tip starts on the pushed contact.

use crate::arm::board::drive::{DriveError, JointEncoders, drive_tip_velocity};
use crate::arm::board::sim::{SimBoard, SimBoardConfig};
use crate::arm::board::{Axis, AxisSet, Board, BoardSetup, StopKind};
use crate::arm::cartesian::{CartesianConfig, CartesianVelocityController, ToolVelocity};
use crate::arm::kinematics::JointPositions;
use crate::mechanics::geometry::{Vec2, rotation};

/// Where the arm's base frame 0 sits in the workspace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmPlacement {
    pub origin: Vec2,
    pub angle: f64,
}

/// The arm: board, encoders, controller and placement.
pub struct ArmRig {
    config: CartesianConfig,
    board: SimBoard,
    encoders: JointEncoders,
    controller: CartesianVelocityController,
    placement: ArmPlacement,
}

impl ArmRig {
    /// An arm homed at mid travel with its link along `heading` (rad), its tip at `tip`.
    pub fn new(config: CartesianConfig, tip: Vec2, heading: f64) -> Result<Self, String> {
        let g = config.geometry;
        let home = JointPositions {
            d: 0.5 * (g.prismatic.min + g.prismatic.max),
            theta: 0.0,
        };
        Self::placed(config, tip, heading, home)
    }

    /// An arm homed at the joints `home`, its prismatic axis (X̂₀) at `base_angle` (rad)
    /// in the workspace, its tip at `tip`.
    pub fn placed(
        config: CartesianConfig,
        tip: Vec2,
        base_angle: f64,
        home: JointPositions,
    ) -> Result<Self, String> {
        let controller = CartesianVelocityController::new(config).map_err(|e| e.to_string())?;
        let (prismatic_acc, revolute_acc) =
            controller.acceleration_words().map_err(|e| e.to_string())?;
        let mut board = SimBoard::new(SimBoardConfig {
            conversion: config.conversion,
            ..SimBoardConfig::default()
        })
        .map_err(|e| e.to_string())?;
        board
            .configure(&BoardSetup {
                acceleration: [revolute_acc, prismatic_acc],
                ..BoardSetup::default()
            })
            .and_then(|()| board.activate())
            .map_err(|e| e.to_string())?;
        let t = config.geometry.tip_position(home);
        Ok(Self {
            config,
            board,
            encoders: JointEncoders {
                conversion: config.conversion,
                home,
            },
            controller,
            placement: ArmPlacement {
                origin: tip - rotation(base_angle) * Vec2::new(t.x, t.y),
                angle: base_angle,
            },
        })
    }

    /// The joints as the encoders read them.
    pub fn measured_joints(&self) -> JointPositions {
        self.encoders.joints_from_counts(
            self.board.real_position(Axis::Prismatic),
            self.board.real_position(Axis::Revolute),
        )
    }

    /// The true (unquantised) joints.
    pub fn true_joints(&self) -> JointPositions {
        let c = self.encoders.conversion;
        let home = self.encoders.home;
        JointPositions {
            d: home.d
                + self.board.motor_state(Axis::Prismatic).position / c.prismatic_counts_per_mm(),
            theta: home.theta
                + self.board.motor_state(Axis::Revolute).position / c.revolute_counts_per_rad(),
        }
    }

    /// The tip for joints `q`, workspace frame.
    pub fn tip(&self, q: JointPositions) -> Vec2 {
        let t = self.config.geometry.tip_position(q);
        self.placement.origin + rotation(self.placement.angle) * Vec2::new(t.x, t.y)
    }

    /// The link's direction for joints `q`, workspace frame (rad).
    pub fn link_angle(&self, q: JointPositions) -> f64 {
        self.placement.angle + q.theta
    }

    /// Command a push along `direction` (unit, workspace frame) at `speed` for the coming
    /// period `dt`: the tool frame is the link's, so the angle is taken from it (Fig. 3.5).
    pub fn drive(&mut self, direction: Vec2, speed: f64, dt: f64) -> Result<(), DriveError> {
        let q = self.measured_joints();
        let tool_angle = direction.y.atan2(direction.x) - self.link_angle(q);
        let tool = ToolVelocity::from_push(tool_angle, speed);
        drive_tip_velocity(
            &mut self.board,
            &self.encoders,
            &mut self.controller,
            tool,
            dt,
        )
        .map(|_| ())
    }

    /// Run the board for `dt`; returns the true tip's displacement.
    pub fn advance(&mut self, dt: f64) -> Vec2 {
        let before = self.tip(self.true_joints());
        self.board.advance(dt);
        self.tip(self.true_joints()) - before
    }

    /// The board's lifecycle state.
    pub fn lifecycle(&self) -> crate::arm::board::Lifecycle {
        self.board.lifecycle()
    }

    /// Stop both axes smoothly (best effort: a stop that fails leaves the watchdog to do it).
    pub fn stop(&mut self) {
        let _ = self.board.stop(AxisSet::BOTH, StopKind::Smooth);
    }
}
