//! The arm as the closed loop uses it: the cartesian velocity controller and a board,
//! placed in the workspace so that its tip starts on the pushed contact.
//!
//! [`ArmFrame`] is the geometry alone (placement, encoders, link): what the loop needs to
//! turn joint readings into the tip's position, and what the real-time pipeline's physics
//! thread needs to turn the board's true motor positions into the pusher's motion.
//! [`ArmRig`] adds a board — the lockstep simulations' [`SimBoard`] by default, any
//! [`Board`] (a serial link, a shared sim board) for the real-time pipeline.

use crate::arm::board::drive::{
    DriveError, JointEncoders, drive_tip_velocity, drive_tip_velocity_at,
};
use crate::arm::board::sim::{SimBoard, SimBoardConfig};
use crate::arm::board::{Axis, AxisSet, Board, BoardError, BoardSetup, StopKind};
use crate::arm::cartesian::{
    CartesianConfig, CartesianError, CartesianVelocityController, ToolVelocity,
};
use crate::arm::kinematics::JointPositions;
use crate::geometry::{Vec2, rotation};

/// Where the arm's base frame 0 sits in the workspace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmPlacement {
    pub origin: Vec2,
    pub angle: f64,
}

/// The arm's geometry: the link, the encoders and where the base sits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmFrame {
    pub config: CartesianConfig,
    pub encoders: JointEncoders,
    pub placement: ArmPlacement,
}

impl ArmFrame {
    /// The arm homed at the joints `home`, its prismatic axis (X̂₀) at `base_angle` (rad)
    /// in the workspace, its tip at `tip`.
    pub fn placed(
        config: CartesianConfig,
        tip: Vec2,
        base_angle: f64,
        home: JointPositions,
    ) -> Self {
        let t = config.geometry.tip_position(home);
        Self {
            config,
            encoders: JointEncoders {
                conversion: config.conversion,
                home,
            },
            placement: ArmPlacement {
                origin: tip - rotation(base_angle) * Vec2::new(t.x, t.y),
                angle: base_angle,
            },
        }
    }

    /// The arm homed at mid travel with its link along `heading` (rad), its tip at `tip`.
    pub fn homed_along(config: CartesianConfig, tip: Vec2, heading: f64) -> Self {
        let g = config.geometry;
        let home = JointPositions {
            d: 0.5 * (g.prismatic.min + g.prismatic.max),
            theta: 0.0,
        };
        Self::placed(config, tip, heading, home)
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

    /// The joints at unquantised shaft positions (counts, indexed by [`Axis::index`]).
    pub fn joints_of_counts(&self, counts: [f64; 2]) -> JointPositions {
        let c = self.encoders.conversion;
        let home = self.encoders.home;
        JointPositions {
            d: home.d + counts[Axis::Prismatic.index()] / c.prismatic_counts_per_mm(),
            theta: home.theta + counts[Axis::Revolute.index()] / c.revolute_counts_per_rad(),
        }
    }

    /// The tool-frame velocity of a push along `direction` (unit, workspace frame) at
    /// `speed` with the arm at `q`: the tool frame is the link's (Fig. 3.5).
    pub fn tool_velocity(&self, q: JointPositions, direction: Vec2, speed: f64) -> ToolVelocity {
        let tool_angle = direction.y.atan2(direction.x) - self.link_angle(q);
        ToolVelocity::from_push(tool_angle, speed)
    }
}

/// Why an arm cannot be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RigError {
    /// The board refused its configuration or activation (or a sim board its settings).
    #[error(transparent)]
    Board(#[from] BoardError),
    /// The cartesian controller's settings (limits, acceleration words).
    #[error(transparent)]
    Controller(#[from] CartesianError),
}

/// The arm: board, encoders, controller and placement.
pub struct ArmRig<B: Board = SimBoard> {
    pub frame: ArmFrame,
    board: B,
    controller: CartesianVelocityController,
}

impl ArmRig<SimBoard> {
    /// An arm on a sim board, homed at mid travel with its link along `heading` (rad), its
    /// tip at `tip`.
    pub fn new(config: CartesianConfig, tip: Vec2, heading: f64) -> Result<Self, RigError> {
        Self::sim(ArmFrame::homed_along(config, tip, heading))
    }

    /// An arm on a sim board, homed at the joints `home`, its prismatic axis (X̂₀) at
    /// `base_angle` (rad) in the workspace, its tip at `tip`.
    pub fn placed(
        config: CartesianConfig,
        tip: Vec2,
        base_angle: f64,
        home: JointPositions,
    ) -> Result<Self, RigError> {
        Self::sim(ArmFrame::placed(config, tip, base_angle, home))
    }

    fn sim(frame: ArmFrame) -> Result<Self, RigError> {
        let board = SimBoard::new(SimBoardConfig {
            conversion: frame.config.conversion,
            ..SimBoardConfig::default()
        })?;
        Self::on_board(frame, board)
    }

    /// The joints as the encoders read them.
    pub fn measured_joints(&self) -> JointPositions {
        self.frame.encoders.joints_from_counts(
            self.board.real_position(Axis::Prismatic),
            self.board.real_position(Axis::Revolute),
        )
    }

    /// The true (unquantised) joints.
    pub fn true_joints(&self) -> JointPositions {
        self.frame.joints_of_counts(self.board.true_counts())
    }

    /// Run the board for `dt`; returns the true tip's displacement.
    pub fn advance(&mut self, dt: f64) -> Vec2 {
        let before = self.tip(self.true_joints());
        self.board.advance(dt);
        self.tip(self.true_joints()) - before
    }

    /// Command a push along `direction` (unit, workspace frame) at `speed` for the coming
    /// period `dt`.
    pub fn drive(&mut self, direction: Vec2, speed: f64, dt: f64) -> Result<(), DriveError> {
        let tool = self
            .frame
            .tool_velocity(self.measured_joints(), direction, speed);
        drive_tip_velocity(
            &mut self.board,
            &self.frame.encoders,
            &mut self.controller,
            tool,
            dt,
        )
        .map(|_| ())
    }
}

impl<B: Board> ArmRig<B> {
    /// An arm on `board` at `frame`: the board is configured with the controller's
    /// acceleration words (loaded once, so later velocity changes never change them during
    /// motion) and activated.
    pub fn on_board(frame: ArmFrame, mut board: B) -> Result<Self, RigError> {
        let controller = CartesianVelocityController::new(frame.config)?;
        let (prismatic_acc, revolute_acc) = controller.acceleration_words()?;
        board
            .configure(&BoardSetup {
                acceleration: [revolute_acc, prismatic_acc],
                ..BoardSetup::default()
            })
            .and_then(|()| board.activate())?;
        Ok(Self {
            frame,
            board,
            controller,
        })
    }

    /// The tip for joints `q`, workspace frame.
    pub fn tip(&self, q: JointPositions) -> Vec2 {
        self.frame.tip(q)
    }

    /// Read the joints from the board's encoders (RDRP on both axes).
    pub fn read_joints(&mut self) -> Result<JointPositions, BoardError> {
        self.frame.encoders.read_joints(&mut self.board)
    }

    /// Command a push along `direction` at `speed` for the coming period `dt`, from the
    /// joints `q` just read.
    pub fn drive_at(
        &mut self,
        q: JointPositions,
        direction: Vec2,
        speed: f64,
        dt: f64,
    ) -> Result<(), DriveError> {
        let tool = self.frame.tool_velocity(q, direction, speed);
        drive_tip_velocity_at(&mut self.board, q, &mut self.controller, tool, dt).map(|_| ())
    }

    /// The board's lifecycle state.
    pub fn lifecycle(&self) -> crate::arm::board::BoardLifecycle {
        self.board.lifecycle()
    }

    /// Stop both axes smoothly (best effort: a stop that fails leaves the watchdog to do it).
    pub fn stop(&mut self) {
        let _ = self.board.stop(AxisSet::BOTH, StopKind::Smooth);
    }
}
