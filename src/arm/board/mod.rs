//! The motion-control board behind one [`Board`] trait (thesis appendix 3: the 5638 board
//! with one National Semiconductor LM628 per axis).
//!
//! The trait has a lifecycle after ros2_control ([`BoardLifecycle`]: configure, activate,
//! deactivate, error with `recover` as the way back) and per-axis commands named after the
//! LM628's: LFIL/UDF ([`Board::load_filter`], [`Board::update_filter`]), LTRJ
//! ([`Board::load_trajectory`]), STT ([`Board::start`]), RDRP
//! ([`Board::read_real_position`]), RDSTAT ([`Board::read_status`]), SBPA/SBPR
//! ([`Board::set_breakpoint`]), the manual stops ([`Board::stop`]), DFH
//! ([`Board::define_home`]) and the listing's `rtnhome` ([`Board::home`]).
//!
//! Every command feeds the board's watchdog ([`watchdog`]): when commands stop arriving
//! for the configured timeout the board stops its axes abruptly (they hold position) and
//! enters [`BoardLifecycle::Error`] with [`Fault::WatchdogExpired`].
//!
//! - [`types`]: axes, filters, trajectories, stops, breakpoints, the status byte.
//! - [`lm628`]: one LM628 axis, sample by sample.
//! - [`motor`]: motor and load model with encoder quantisation.
//! - [`sim`]: the simulated board on a virtual sample clock.
//! - [`drive`]: the cartesian controller's output applied to a board, joint positions
//!   read back, and the safe stop on bad input.
//! - [`protocol`]: the board link's messages (type codes 0x20–0x3F) over the sensor's
//!   framing.
//! - [`serial`]: the host side of the board link, a [`Board`] with retries.
//! - [`emulator`]: the sim board served on a pty with fault injection.

pub mod drive;
pub mod emulator;
pub mod lifecycle;
pub mod lm628;
pub mod motor;
pub mod protocol;
pub mod serial;
pub mod sim;
pub mod types;
pub mod watchdog;

pub use lifecycle::{BoardLifecycle, Fault};
pub use types::{
    Axis, AxisSet, Breakpoint, PidFilter, Status, StopKind, Trajectory, TrajectoryMode,
};

use serde::{Deserialize, Serialize};

/// Errors of a board.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BoardError {
    /// The operation is not allowed in the board's current lifecycle state.
    #[error("{operation} is not allowed while the board is {state:?}")]
    WrongState {
        operation: &'static str,
        state: BoardLifecycle,
    },
    /// The board is in the error state.
    #[error("the board is in the error state ({0:?}); call recover, then configure")]
    Faulted(Fault),
    /// A command the LM628 refuses.
    #[error("{axis:?} axis: {source}")]
    Refused {
        axis: Axis,
        #[source]
        source: lm628::Lm628Error,
    },
    /// A setup value that cannot be used.
    #[error("invalid board setup: {0}")]
    BadSetup(String),
    /// The board did not answer in time (after retries).
    #[error(
        "the board did not answer {operation} within {timeout_ms} ms after {attempts} attempts"
    )]
    NoAnswer {
        operation: &'static str,
        timeout_ms: u64,
        attempts: u32,
    },
    /// The link to the board failed.
    #[error("link to the board failed: {0}")]
    Link(String),
    /// The board refused a request over the link.
    #[error("the board refused {operation}: {reason}")]
    Rejected {
        operation: &'static str,
        reason: &'static str,
    },
}

/// What `configure` loads on every axis. Indexed by [`Axis::index`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BoardSetup {
    /// The PID filter of each axis (LFIL then UDF); default the listing's gains.
    pub filters: [PidFilter; 2],
    /// The acceleration word of each axis, loaded once (LTRJ) so that later velocity
    /// changes never change it during motion.
    pub acceleration: [u32; 2],
    /// Excessive-position-error threshold (counts) with motor-off on error (LPES).
    pub position_error_limit: u16,
    /// The velocity word for `home` moves (the listing's `rtnhome` uses 100000 and 200000).
    pub home_velocity: [u32; 2],
    /// Watchdog timeout (s): the axes stop when no command arrives for this long.
    pub watchdog_timeout: f64,
}

impl Default for BoardSetup {
    fn default() -> Self {
        Self {
            filters: [PidFilter::default(); 2],
            acceleration: [20, 20],
            position_error_limit: 2000,
            home_velocity: [100_000, 200_000],
            watchdog_timeout: 0.1,
        }
    }
}

impl BoardSetup {
    /// Check the values are usable.
    pub fn validate(&self) -> Result<(), BoardError> {
        if !(self.watchdog_timeout.is_finite() && self.watchdog_timeout > 0.0) {
            return Err(BoardError::BadSetup(format!(
                "watchdog timeout must be positive and finite, got {} s",
                self.watchdog_timeout
            )));
        }
        let words = self.acceleration.iter().chain(&self.home_velocity);
        if let Some(w) = words
            .into_iter()
            .find(|w| **w == 0 || **w > crate::arm::units::MAX_TRAJECTORY_WORD)
        {
            return Err(BoardError::BadSetup(format!(
                "acceleration and home velocity words must be in 1..=0x3FFFFFFF, got {w:#x}"
            )));
        }
        Ok(())
    }
}

/// A motion-control board with LM628-style axes.
pub trait Board {
    /// Where the board is in its lifecycle.
    fn lifecycle(&self) -> BoardLifecycle;

    /// Unconfigured → Inactive: RESET every axis, load and update the filters, load the
    /// accelerations and the position-error limit, set the watchdog timeout.
    fn configure(&mut self, setup: &BoardSetup) -> Result<(), BoardError>;

    /// Inactive → Active: servo every axis at its current position; arm the watchdog.
    fn activate(&mut self) -> Result<(), BoardError>;

    /// Active → Inactive: stop every axis abruptly, then turn the motors off.
    fn deactivate(&mut self) -> Result<(), BoardError>;

    /// Error → Unconfigured: motors off, faults cleared; `configure` must follow.
    fn recover(&mut self) -> Result<(), BoardError>;

    /// LFIL: load `axis`'s filter buffer.
    fn load_filter(&mut self, axis: Axis, filter: PidFilter) -> Result<(), BoardError>;

    /// UDF: make the buffered filters of `axes` active.
    fn update_filter(&mut self, axes: AxisSet) -> Result<(), BoardError>;

    /// LTRJ: load `axis`'s trajectory buffer.
    fn load_trajectory(&mut self, axis: Axis, trajectory: Trajectory) -> Result<(), BoardError>;

    /// STT: start the buffered trajectories of `axes` in the same sample.
    fn start(&mut self, axes: AxisSet) -> Result<(), BoardError>;

    /// A manual stop on `axes`. Allowed in every state but `Unconfigured`, faults included.
    fn stop(&mut self, axes: AxisSet, kind: StopKind) -> Result<(), BoardError>;

    /// RDRP: `axis`'s real position (counts).
    fn read_real_position(&mut self, axis: Axis) -> Result<i32, BoardError>;

    /// RDSTAT: `axis`'s status byte.
    fn read_status(&mut self, axis: Axis) -> Result<Status, BoardError>;

    /// RSTI: clear the interrupt bits in `mask` on `axis`.
    fn reset_interrupts(&mut self, axis: Axis, mask: u8) -> Result<(), BoardError>;

    /// SBPA/SBPR: set a position breakpoint on `axis`.
    fn set_breakpoint(&mut self, axis: Axis, breakpoint: Breakpoint) -> Result<(), BoardError>;

    /// DFH: `axis`'s current position becomes zero.
    fn define_home(&mut self, axis: Axis) -> Result<(), BoardError>;

    /// The listing's `rtnhome`: position-mode moves of `axes` back to zero at the setup's
    /// home velocity and the loaded acceleration.
    fn home(&mut self, axes: AxisSet) -> Result<(), BoardError>;
}

/// A boxed board is a board, so that the runtime can hold any backend as
/// `Box<dyn Board + Send>` behind the same code as a concrete one.
impl<B: Board + ?Sized> Board for Box<B> {
    fn lifecycle(&self) -> BoardLifecycle {
        (**self).lifecycle()
    }
    fn configure(&mut self, setup: &BoardSetup) -> Result<(), BoardError> {
        (**self).configure(setup)
    }
    fn activate(&mut self) -> Result<(), BoardError> {
        (**self).activate()
    }
    fn deactivate(&mut self) -> Result<(), BoardError> {
        (**self).deactivate()
    }
    fn recover(&mut self) -> Result<(), BoardError> {
        (**self).recover()
    }
    fn load_filter(&mut self, axis: Axis, filter: PidFilter) -> Result<(), BoardError> {
        (**self).load_filter(axis, filter)
    }
    fn update_filter(&mut self, axes: AxisSet) -> Result<(), BoardError> {
        (**self).update_filter(axes)
    }
    fn load_trajectory(&mut self, axis: Axis, trajectory: Trajectory) -> Result<(), BoardError> {
        (**self).load_trajectory(axis, trajectory)
    }
    fn start(&mut self, axes: AxisSet) -> Result<(), BoardError> {
        (**self).start(axes)
    }
    fn stop(&mut self, axes: AxisSet, kind: StopKind) -> Result<(), BoardError> {
        (**self).stop(axes, kind)
    }
    fn read_real_position(&mut self, axis: Axis) -> Result<i32, BoardError> {
        (**self).read_real_position(axis)
    }
    fn read_status(&mut self, axis: Axis) -> Result<Status, BoardError> {
        (**self).read_status(axis)
    }
    fn reset_interrupts(&mut self, axis: Axis, mask: u8) -> Result<(), BoardError> {
        (**self).reset_interrupts(axis, mask)
    }
    fn set_breakpoint(&mut self, axis: Axis, breakpoint: Breakpoint) -> Result<(), BoardError> {
        (**self).set_breakpoint(axis, breakpoint)
    }
    fn define_home(&mut self, axis: Axis) -> Result<(), BoardError> {
        (**self).define_home(axis)
    }
    fn home(&mut self, axes: AxisSet) -> Result<(), BoardError> {
        (**self).home(axes)
    }
}
