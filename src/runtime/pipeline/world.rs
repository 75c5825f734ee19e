//! The simulated world in real time: a physics thread that moves the peg from the arm's
//! TRUE motion every ~1 ms of wall time and shares the truth with the sensor (whose
//! contact source renders it) and with the controller (which publishes it and judges the
//! target and the workspace on it, as the lockstep simulation does).
//!
//! The arm's true motion reaches the physics thread one of two ways ([`MotionSource`]):
//! an in-process sim board shared with the loop ([`SharedSimBoard`], advanced to the wall
//! clock by whoever touches it first), or the board emulator's motion tap (the emulator
//! advances its own board; the tap shares the shaft positions after every advance).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use crate::arm::board::emulator::MotionTap;
use crate::arm::board::sim::SimBoard;
use crate::arm::board::{
    Axis, AxisSet, Board, BoardError, BoardLifecycle, BoardSetup, Breakpoint, Fault, PidFilter,
    Status, StopKind, Trajectory,
};
use crate::geometry::Pose;
use crate::geometry::Vec2;
use crate::runtime::arm_rig::ArmFrame;
use crate::runtime::scenario::Scenario;
use crate::world::SlidingWorld;
use crate::world::net_push::NetPush;
use crate::world::peg::InGraspPeg;

/// The world's truth at one moment.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthState {
    /// Seconds since the pipeline started.
    pub t: f64,
    pub pose: Pose,
    /// The pusher's true position (mm).
    pub tip: Vec2,
    /// Why the world stopped advancing (the peg off the pad, the pusher in the grasp...).
    pub error: Option<String>,
    /// The grip let the peg go: nothing presses on the pad any more.
    pub released: bool,
    /// The controller is stopping the axes: a pusher that drifts off the peg while they
    /// decelerate leaves it where it is (as in the lockstep simulation's hold).
    pub holding: bool,
}

/// The truth shared between the physics thread, the sensor and the controller.
#[derive(Debug, Clone)]
pub struct SharedTruth(Arc<Mutex<TruthState>>);

impl SharedTruth {
    pub fn new(pose: Pose, tip: Vec2) -> Self {
        Self(Arc::new(Mutex::new(TruthState {
            t: 0.0,
            pose,
            tip,
            error: None,
            released: false,
            holding: false,
        })))
    }

    fn lock(&self) -> Option<MutexGuard<'_, TruthState>> {
        // A poisoned lock means the physics thread panicked mid-update: there is no truth.
        self.0.lock().ok()
    }

    /// The truth now; `None` if the physics thread died.
    pub fn snapshot(&self) -> Option<TruthState> {
        self.lock().map(|t| t.clone())
    }

    pub fn set_holding(&self, holding: bool) {
        if let Some(mut t) = self.lock() {
            t.holding = holding;
        }
    }

    /// What presses on the pad: the peg's outline under its grip load, or nothing once
    /// released (the tactile array clips the outline to the pad itself).
    pub fn sensor_regions(&self, peg: &InGraspPeg) -> Vec<reorient_sensor::array::ContactRegion> {
        match self.snapshot() {
            Some(t) if !t.released => peg.sensor_regions(&t.pose).unwrap_or_default(),
            _ => Vec::new(),
        }
    }
}

/// A sim board shared by the controller (through [`Board`]) and the physics thread (which
/// reads its true motion). Every access first runs the LM628 samples due by the wall
/// clock, so the board's motion and its watchdog follow real time as the emulator's do.
#[derive(Debug, Clone)]
pub struct SharedSimBoard {
    board: Arc<Mutex<SimBoard>>,
    origin: Instant,
}

impl SharedSimBoard {
    /// `board` starting now.
    pub fn new(board: SimBoard) -> Self {
        Self {
            board: Arc::new(Mutex::new(board)),
            origin: Instant::now(),
        }
    }

    /// Run `f` on the board brought up to the wall clock.
    fn with<R>(&self, f: impl FnOnce(&mut SimBoard) -> R) -> Result<R, BoardError> {
        let mut board = self
            .board
            .lock()
            .map_err(|_| BoardError::Link("the shared sim board's lock was poisoned".into()))?;
        let behind = self.origin.elapsed().as_secs_f64() - board.now();
        if behind > 0.0 {
            board.advance(behind);
        }
        Ok(f(&mut board))
    }

    /// The true shaft positions now (counts).
    pub fn true_counts(&self) -> Option<[f64; 2]> {
        self.with(|b| b.true_counts()).ok()
    }
}

impl Board for SharedSimBoard {
    fn lifecycle(&self) -> BoardLifecycle {
        self.with(|b| b.lifecycle())
            .unwrap_or(BoardLifecycle::Error(Fault::CommunicationLost))
    }
    fn configure(&mut self, setup: &BoardSetup) -> Result<(), BoardError> {
        self.with(|b| b.configure(setup))?
    }
    fn activate(&mut self) -> Result<(), BoardError> {
        self.with(|b| b.activate())?
    }
    fn deactivate(&mut self) -> Result<(), BoardError> {
        self.with(|b| b.deactivate())?
    }
    fn recover(&mut self) -> Result<(), BoardError> {
        self.with(|b| b.recover())?
    }
    fn load_filter(&mut self, axis: Axis, filter: PidFilter) -> Result<(), BoardError> {
        self.with(|b| b.load_filter(axis, filter))?
    }
    fn update_filter(&mut self, axes: AxisSet) -> Result<(), BoardError> {
        self.with(|b| b.update_filter(axes))?
    }
    fn load_trajectory(&mut self, axis: Axis, trajectory: Trajectory) -> Result<(), BoardError> {
        self.with(|b| b.load_trajectory(axis, trajectory))?
    }
    fn start(&mut self, axes: AxisSet) -> Result<(), BoardError> {
        self.with(|b| b.start(axes))?
    }
    fn stop(&mut self, axes: AxisSet, kind: StopKind) -> Result<(), BoardError> {
        self.with(|b| b.stop(axes, kind))?
    }
    fn read_real_position(&mut self, axis: Axis) -> Result<i32, BoardError> {
        self.with(|b| b.read_real_position(axis))?
    }
    fn read_status(&mut self, axis: Axis) -> Result<Status, BoardError> {
        self.with(|b| b.read_status(axis))?
    }
    fn reset_interrupts(&mut self, axis: Axis, mask: u8) -> Result<(), BoardError> {
        self.with(|b| b.reset_interrupts(axis, mask))?
    }
    fn set_breakpoint(&mut self, axis: Axis, breakpoint: Breakpoint) -> Result<(), BoardError> {
        self.with(|b| b.set_breakpoint(axis, breakpoint))?
    }
    fn define_home(&mut self, axis: Axis) -> Result<(), BoardError> {
        self.with(|b| b.define_home(axis))?
    }
    fn home(&mut self, axes: AxisSet) -> Result<(), BoardError> {
        self.with(|b| b.home(axes))?
    }
}

/// Where the physics thread reads the arm's true motion.
#[derive(Debug, Clone)]
pub enum MotionSource {
    Shared(SharedSimBoard),
    Tap(MotionTap),
}

impl MotionSource {
    /// The boot the positions belong to and the true shaft positions (counts).
    fn read(&self) -> Option<(u32, [f64; 2])> {
        match self {
            MotionSource::Shared(board) => board.true_counts().map(|c| (1, c)),
            MotionSource::Tap(tap) => tap.read().map(|m| (m.boot, m.counts)),
        }
    }
}

/// The arm's shaft positions carried across board reboots: a rebooted board's encoders
/// restart at zero where the arm stands, but the arm has not moved.
#[derive(Debug, Clone, Default)]
struct Continuous {
    boot: u32,
    offset: [f64; 2],
    last: [f64; 2],
}

impl Continuous {
    fn counts(&mut self, boot: u32, raw: [f64; 2]) -> [f64; 2] {
        if boot != self.boot {
            if self.boot != 0 {
                self.offset = [self.last[0] - raw[0], self.last[1] - raw[1]];
            }
            self.boot = boot;
        }
        self.last = [raw[0] + self.offset[0], raw[1] + self.offset[1]];
        self.last
    }
}

/// How the physics thread runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhysicsOptions {
    /// The wall time between steps (the step itself is the time actually elapsed).
    pub period: Duration,
    /// The grip lets the peg go at this many seconds (a lost-contact fault).
    pub release_at_s: Option<f64>,
    /// How far (mm) the pusher may back off before the notch lets the end go
    /// ([`NetPush`]; `Scenario::contact_slack_mm`).
    pub contact_slack_mm: f64,
}

impl Default for PhysicsOptions {
    fn default() -> Self {
        Self {
            period: Duration::from_millis(1),
            release_at_s: None,
            contact_slack_mm: Scenario::default().contact_slack_mm,
        }
    }
}

/// Advance `world` from the arm's true motion until `stop`, publishing on `truth`.
pub fn run_physics(
    mut world: SlidingWorld<InGraspPeg>,
    frame: ArmFrame,
    motion: MotionSource,
    truth: SharedTruth,
    options: PhysicsOptions,
    origin: Instant,
    stop: Arc<AtomicBool>,
) {
    let mut counts = Continuous::default();
    let mut last: Option<(f64, Vec2)> = None;
    let mut pending = NetPush::default();
    while !stop.load(Ordering::Relaxed) {
        std::thread::sleep(options.period);
        let Some((boot, raw)) = motion.read() else {
            continue;
        };
        let t = origin.elapsed().as_secs_f64();
        let tip = frame.tip(frame.joints_of_counts(counts.counts(boot, raw)));
        let Some(state) = truth.snapshot() else {
            return;
        };
        let released = options.release_at_s.is_some_and(|at| t >= at);
        let mut error = None;
        if let Some((t0, tip0)) = last
            && t > t0
            && !released
            && let Err(e) = pending.step(
                &mut world,
                tip - tip0,
                t - t0,
                state.holding,
                options.contact_slack_mm,
            )
        {
            error = Some(e.to_string());
        }
        last = Some((t, tip));
        let Some(mut shared) = truth.lock() else {
            return;
        };
        shared.t = t;
        shared.pose = world.pose;
        shared.tip = tip;
        shared.released |= released;
        if error.is_some() {
            shared.error = error;
            // The world cannot go on from a pose it refused; the truth stays where it was.
            return;
        }
    }
}
