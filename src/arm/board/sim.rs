//! The simulated board: two LM628 axes ([`super::lm628`]) each servoing a motor and load
//! ([`super::motor`]) at the LM628 sample period, on a virtual clock that only
//! [`SimBoard::advance`] moves. Deterministic: the same commands at the same virtual
//! times give the same samples, bit for bit.
//!
//! The board's firmware duties beyond the chip are modelled here: the lifecycle, the
//! command watchdog (checked every sample, so a trip is exact to one sample), and the
//! reaction to an excessive position error (the chip's LPES has turned the motor off;
//! the board stops the other axis too and enters the error state).

use serde::{Deserialize, Serialize};

use super::lifecycle::{BoardLifecycle, Fault, Requirement};
use super::lm628::Lm628;
use super::motor::{DiscreteMotor, MotorModel, MotorState, encoder_count};
use super::types::{
    Axis, AxisSet, Breakpoint, PidFilter, Status, StopKind, Trajectory, TrajectoryMode,
};
use super::watchdog::Watchdog;
use super::{Board, BoardError, BoardSetup};
use crate::arm::units::CountConversion;

/// Settings of the simulated hardware. Indexed by [`Axis::index`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SimBoardConfig {
    /// LM628 clock (and the encoders, which only the clock's period matters for here).
    pub conversion: CountConversion,
    /// Motor and load of each axis.
    pub motors: [MotorModel; 2],
    /// Initial shaft positions (counts) of each axis.
    pub initial_counts: [f64; 2],
}

impl Default for SimBoardConfig {
    fn default() -> Self {
        Self {
            conversion: CountConversion::default(),
            motors: [MotorModel::default(); 2],
            initial_counts: [0.0; 2],
        }
    }
}

#[derive(Debug, Clone)]
struct SimAxis {
    chip: Lm628,
    motor: DiscreteMotor,
    state: MotorState,
}

impl SimAxis {
    fn sample(&mut self) {
        let dac = self.chip.sample(encoder_count(&self.state));
        self.motor.step(&mut self.state, dac);
    }
}

/// The simulated two-axis board.
#[derive(Debug, Clone)]
pub struct SimBoard {
    axes: [SimAxis; 2],
    period: f64,
    samples: u64,
    lifecycle: BoardLifecycle,
    setup: BoardSetup,
    watchdog: Watchdog,
    watchdog_trip: Option<f64>,
}

impl SimBoard {
    /// A powered-up, unconfigured board.
    pub fn new(config: SimBoardConfig) -> Result<Self, BoardError> {
        config
            .conversion
            .validate()
            .map_err(|e| BoardError::BadSetup(e.to_string()))?;
        let period = config.conversion.sample_period();
        for m in &config.motors {
            if !(m.speed_per_dac.is_finite()
                && m.time_constant.is_finite()
                && m.time_constant > 0.0)
            {
                return Err(BoardError::BadSetup(format!(
                    "motor speed per DAC count must be finite and time constant positive, got {m:?}"
                )));
            }
        }
        let axis = |i: usize| {
            let state = MotorState {
                position: config.initial_counts[i],
                velocity: 0.0,
            };
            SimAxis {
                chip: Lm628::after_reset(encoder_count(&state)),
                motor: DiscreteMotor::new(config.motors[i], period),
                state,
            }
        };
        Ok(Self {
            axes: [axis(0), axis(1)],
            period,
            samples: 0,
            lifecycle: BoardLifecycle::Unconfigured,
            setup: BoardSetup::default(),
            watchdog: Watchdog::new(0.0),
            watchdog_trip: None,
        })
    }

    /// The virtual time (s): samples run × sample period.
    pub fn now(&self) -> f64 {
        self.samples as f64 * self.period
    }

    /// The LM628 sample period (s).
    pub fn sample_period(&self) -> f64 {
        self.period
    }

    /// Run whole samples until at least `dt` seconds of virtual time have passed.
    pub fn advance(&mut self, dt: f64) {
        let n = if dt.is_finite() && dt > 0.0 {
            (dt / self.period).ceil() as u64
        } else {
            0
        };
        for _ in 0..n {
            self.sample();
        }
    }

    /// One LM628 sample on both axes, then the watchdog and fault checks.
    pub fn sample(&mut self) {
        for axis in &mut self.axes {
            axis.sample();
        }
        self.samples += 1;
        if self.lifecycle == BoardLifecycle::Active {
            self.check_faults();
        }
    }

    fn check_faults(&mut self) {
        let now = self.now();
        if self.watchdog.expired(now) {
            self.watchdog_trip = Some(now);
            self.fault(Fault::WatchdogExpired, StopKind::Abrupt);
        } else if self
            .axes
            .iter()
            .any(|a| a.chip.status().has(Status::EXCESSIVE_POSITION_ERROR))
        {
            self.fault(Fault::ExcessivePositionError, StopKind::MotorOff);
        }
    }

    fn fault(&mut self, fault: Fault, kind: StopKind) {
        for axis in &mut self.axes {
            axis.chip.stop(kind);
        }
        self.watchdog.disarm();
        self.lifecycle = BoardLifecycle::Error(fault);
    }

    /// When the watchdog last tripped (virtual s), if it did.
    pub fn watchdog_trip_time(&self) -> Option<f64> {
        self.watchdog_trip
    }

    /// When the watchdog was last fed (virtual s).
    pub fn last_command_time(&self) -> f64 {
        self.watchdog.last_feed()
    }

    /// A command that does nothing but feed the watchdog (the link's Ping).
    pub fn keep_alive(&mut self) {
        self.watchdog.feed(self.now());
    }

    /// `axis`'s real position, read without feeding the watchdog (for telemetry).
    pub fn real_position(&self, axis: Axis) -> i32 {
        self.axes[axis.index()].chip.real_position() as i32
    }

    /// `axis`'s status byte, read without feeding the watchdog (for telemetry).
    pub fn status(&self, axis: Axis) -> Status {
        self.axes[axis.index()].chip.status()
    }

    /// The physical truth of `axis`: shaft position (counts, unquantised) and speed.
    pub fn motor_state(&self, axis: Axis) -> MotorState {
        self.axes[axis.index()].state
    }

    /// Both axes' true shaft positions (counts, unquantised), indexed by [`Axis::index`].
    pub fn true_counts(&self) -> [f64; 2] {
        [self.axes[0].state.position, self.axes[1].state.position]
    }

    /// `axis`'s desired position (counts) and last DAC output.
    pub fn servo_state(&self, axis: Axis) -> (i64, i32) {
        let chip = &self.axes[axis.index()].chip;
        (chip.desired_position(), chip.output())
    }

    /// Force `axis`'s shaft to stand still (a mechanical jam), for fault tests.
    pub fn jam(&mut self, axis: Axis, speed_per_dac: f64) {
        let a = &mut self.axes[axis.index()];
        a.motor = DiscreteMotor::new(
            MotorModel {
                speed_per_dac,
                ..MotorModel::default()
            },
            self.period,
        );
    }

    fn command(&mut self, operation: &'static str, need: Requirement) -> Result<(), BoardError> {
        self.watchdog.feed(self.now());
        if self.lifecycle.meets(need) {
            return Ok(());
        }
        Err(match self.lifecycle {
            BoardLifecycle::Error(fault) if need != Requirement::InError => {
                BoardError::Faulted(fault)
            }
            state => BoardError::WrongState { operation, state },
        })
    }

    fn each(&mut self, axes: AxisSet, mut f: impl FnMut(&mut Lm628)) {
        for axis in axes.axes() {
            f(&mut self.axes[axis.index()].chip);
        }
    }

    fn refused(axis: Axis) -> impl Fn(super::lm628::Lm628Error) -> BoardError {
        move |source| BoardError::Refused { axis, source }
    }
}

impl Board for SimBoard {
    fn lifecycle(&self) -> BoardLifecycle {
        self.lifecycle
    }

    fn configure(&mut self, setup: &BoardSetup) -> Result<(), BoardError> {
        self.command("configure", Requirement::Unconfigured)?;
        setup.validate()?;
        for axis in Axis::ALL {
            let i = axis.index();
            let a = &mut self.axes[i];
            a.chip = Lm628::after_reset(encoder_count(&a.state));
            a.chip.load_filter(setup.filters[i]);
            a.chip.update_filter();
            a.chip
                .load_trajectory(Trajectory {
                    mode: TrajectoryMode::Velocity { forward: true },
                    acceleration: Some(setup.acceleration[i]),
                    velocity: Some(0),
                    position: None,
                })
                .map_err(Self::refused(axis))?;
            a.chip
                .set_position_error_threshold(setup.position_error_limit, true);
        }
        self.setup = *setup;
        self.watchdog = Watchdog::new(setup.watchdog_timeout);
        self.watchdog_trip = None;
        self.lifecycle = BoardLifecycle::Inactive;
        Ok(())
    }

    fn activate(&mut self) -> Result<(), BoardError> {
        self.command("activate", Requirement::Configured)?;
        if self.lifecycle == BoardLifecycle::Active {
            return Ok(());
        }
        for axis in Axis::ALL {
            self.axes[axis.index()]
                .chip
                .start()
                .map_err(Self::refused(axis))?;
        }
        self.watchdog.arm(self.now());
        self.lifecycle = BoardLifecycle::Active;
        Ok(())
    }

    fn deactivate(&mut self) -> Result<(), BoardError> {
        self.command("deactivate", Requirement::Configured)?;
        self.each(AxisSet::BOTH, |c| c.stop(StopKind::MotorOff));
        self.watchdog.disarm();
        self.lifecycle = BoardLifecycle::Inactive;
        Ok(())
    }

    fn recover(&mut self) -> Result<(), BoardError> {
        self.command("recover", Requirement::InError)?;
        self.each(AxisSet::BOTH, |c| c.stop(StopKind::MotorOff));
        self.lifecycle = BoardLifecycle::Unconfigured;
        Ok(())
    }

    fn load_filter(&mut self, axis: Axis, filter: PidFilter) -> Result<(), BoardError> {
        self.command("LFIL", Requirement::Configured)?;
        self.axes[axis.index()].chip.load_filter(filter);
        Ok(())
    }

    fn update_filter(&mut self, axes: AxisSet) -> Result<(), BoardError> {
        self.command("UDF", Requirement::Configured)?;
        self.each(axes, Lm628::update_filter);
        Ok(())
    }

    fn load_trajectory(&mut self, axis: Axis, trajectory: Trajectory) -> Result<(), BoardError> {
        self.command("LTRJ", Requirement::Active)?;
        self.axes[axis.index()]
            .chip
            .load_trajectory(trajectory)
            .map_err(Self::refused(axis))
    }

    fn start(&mut self, axes: AxisSet) -> Result<(), BoardError> {
        self.command("STT", Requirement::Active)?;
        let mut first_error = None;
        for axis in axes.axes() {
            if let Err(e) = self.axes[axis.index()].chip.start() {
                first_error.get_or_insert(BoardError::Refused { axis, source: e });
            }
        }
        first_error.map_or(Ok(()), Err)
    }

    fn stop(&mut self, axes: AxisSet, kind: StopKind) -> Result<(), BoardError> {
        self.watchdog.feed(self.now());
        if self.lifecycle == BoardLifecycle::Unconfigured {
            return Err(BoardError::WrongState {
                operation: "stop",
                state: self.lifecycle,
            });
        }
        self.each(axes, |c| c.stop(kind));
        Ok(())
    }

    fn read_real_position(&mut self, axis: Axis) -> Result<i32, BoardError> {
        self.watchdog.feed(self.now());
        // The register is 32 bits; positions past ±0x3FFFFFFF set the wraparound bit.
        Ok(self.real_position(axis))
    }

    fn read_status(&mut self, axis: Axis) -> Result<Status, BoardError> {
        self.watchdog.feed(self.now());
        Ok(self.status(axis))
    }

    fn reset_interrupts(&mut self, axis: Axis, mask: u8) -> Result<(), BoardError> {
        self.watchdog.feed(self.now());
        self.axes[axis.index()].chip.reset_interrupts(mask);
        Ok(())
    }

    fn set_breakpoint(&mut self, axis: Axis, breakpoint: Breakpoint) -> Result<(), BoardError> {
        self.command("SBPA/SBPR", Requirement::Configured)?;
        self.axes[axis.index()]
            .chip
            .set_breakpoint(breakpoint)
            .map_err(Self::refused(axis))
    }

    fn define_home(&mut self, axis: Axis) -> Result<(), BoardError> {
        self.command("DFH", Requirement::Configured)?;
        self.axes[axis.index()].chip.define_home();
        Ok(())
    }

    fn home(&mut self, axes: AxisSet) -> Result<(), BoardError> {
        self.command("home", Requirement::Active)?;
        for axis in axes.axes() {
            let chip = &mut self.axes[axis.index()].chip;
            chip.load_trajectory(Trajectory {
                mode: TrajectoryMode::Position,
                acceleration: None,
                velocity: Some(self.setup.home_velocity[axis.index()]),
                position: Some(0),
            })
            .map_err(Self::refused(axis))?;
            chip.start().map_err(Self::refused(axis))?;
        }
        Ok(())
    }
}
