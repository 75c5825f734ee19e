//! The real-time closed loop over real backends: threads joined by crossbeam channels.
//!
//! ```text
//! scanner thread: frame (any Box<dyn Scanner>) ─▶ arrival Instant ─▶ PoseEstimator ─▶
//!   controller (its lock): observation (shared with PegSim) → Reorienter → Supervisor
//!   → ArmRig over any Box<dyn Board + Send> ─▶ the Telemetry stream
//! controller thread (the same controller): operator's commands, sensor faults, silent
//!   periods, the stop
//! ```
//!
//! A frame's whole path to its board command runs on the thread that received it: a
//! hand-over to another thread would cost a scheduler wake-up (docs/runtime.md, the
//! measured stages).
//!
//! With simulated or emulated backends a physics thread ([`world`]) advances the peg from
//! the arm's true motion every ~1 ms of wall time and shares the truth; the sensor renders
//! it (the `sim` scanner on the real clock, or the sensor emulator on a pty read through
//! the real serial scanner) and the board moves the arm (a sim board shared with the
//! physics thread, or the board emulator on a pty with its motion tap). With real serial
//! devices there is no world: the peg is real, and there is no truth.
//!
//! [`Pipeline::new`] checks the settings; subscribe to [`Pipeline::telemetry`] before
//! [`Pipeline::start`], which opens the devices (an error there is returned, with
//! everything already started stopped again) and spawns the threads. The handle takes
//! [`LoopCommand`]s and [`PipelineHandle::wait`] returns the run's [`RunSummary`]. The
//! run ends at the supervisor's first stop: the arm is held, the stop is published, the
//! threads are stopped and joined, every device left idle.

pub mod controller;
pub mod latency;
pub mod stages;
pub mod world;

mod devices;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Instant;

use crossbeam_channel::{Receiver, Sender, bounded, unbounded};

use self::controller::{ControllerInputs, ControllerParts, run_controller, split};
use self::latency::StageTimes;
use self::stages::{ScannerHealth, ScannerLinks, run_scanner};
use self::world::PhysicsOptions;
use crate::arm::cartesian::CartesianConfig;
use crate::geometry::Pose;
use crate::plan::sequencer::{ReorientConfig, Reorienter};
use crate::runtime::scenario::Scenario;
use crate::runtime::step::RunSummary;
use crate::runtime::supervisor::{Supervisor, SupervisorConfig};
use crate::scan::sim::SimConfig;
use crate::tactile::{PoseConfig, PoseEstimator};
use crate::telemetry::bus::TelemetryBus;
use crate::telemetry::records::{LoopCommand, Telemetry};
use crate::world::peg::InGraspPeg;
use reorient_sensor::emulator::FaultSpec;

/// The line rate of the in-process emulators' ptys: the default scenario's 100 bit-mode
/// frames/s need at least 262 kbaud (docs/protocol.md, link budget).
pub const EMULATOR_BAUD: u32 = 1_000_000;

/// Where frames come from.
#[derive(Debug, Clone, PartialEq)]
pub enum SensorBackend {
    /// The array model in process on the real clock, rendering the world.
    Sim(SimConfig),
    /// The sensor emulator on a pty in process, rendering the world, with `faults` on its
    /// output, read through the serial scanner.
    EmulatedSerial { array: SimConfig, faults: FaultSpec },
    /// A real scanner on a serial device.
    Serial { path: String, baud: u32 },
}

/// Where the arm's commands go.
#[derive(Debug, Clone, PartialEq)]
pub enum BoardBackend {
    /// A sim board in process, advanced to the wall clock, moving the world's pusher.
    Sim,
    /// The board emulator on a pty in process, with `faults` both ways, reached through
    /// the serial board.
    EmulatedSerial { faults: FaultSpec },
    /// A real board on a serial device.
    Serial { path: String, baud: u32 },
}

impl SensorBackend {
    fn is_real(&self) -> bool {
        matches!(self, SensorBackend::Serial { .. })
    }
}

impl BoardBackend {
    fn is_real(&self) -> bool {
        matches!(self, BoardBackend::Serial { .. })
    }
}

/// Settings of a real-time run.
#[derive(Debug, Clone, PartialEq)]
pub struct PipelineConfig {
    pub peg: InGraspPeg,
    /// The peg's pose when the run starts (the arm is placed on its pushed end).
    pub start: Pose,
    pub target: Pose,
    pub reorient: ReorientConfig,
    pub supervisor: SupervisorConfig,
    /// Control period (s): the scanner's frame period.
    pub control_dt: f64,
    pub cartesian: CartesianConfig,
    pub pose: PoseConfig,
    pub sensor: SensorBackend,
    pub board: BoardBackend,
    /// The simulated world's thread (ignored with real devices).
    pub physics: PhysicsOptions,
    /// The scanner's comparator threshold (`Scenario::threshold`).
    pub threshold: u8,
}

impl PipelineConfig {
    /// The run of a lockstep `sim` configuration, over `sensor` and `board` (its
    /// `sensing` and `physics_substeps` do not apply: the sensor is the backend, and the
    /// physics steps at the wall clock).
    pub fn of_sim(sim: &Scenario, sensor: SensorBackend, board: BoardBackend) -> Self {
        Self {
            peg: sim.peg,
            start: sim.start,
            target: sim.target,
            reorient: sim.reorient.clone(),
            supervisor: sim.supervisor,
            control_dt: sim.control_dt,
            cartesian: sim.cartesian,
            pose: PoseConfig::default(),
            sensor,
            board,
            physics: PhysicsOptions {
                contact_slack_mm: sim.contact_slack_mm,
                ..PhysicsOptions::default()
            },
            threshold: sim.threshold,
        }
    }

    /// The scanner's frame rate for the control period.
    fn rate_hz(&self) -> Result<u16, PipelineError> {
        let rate = (1.0 / self.control_dt).round();
        if self.control_dt.is_finite() && (1.0..=f64::from(u16::MAX)).contains(&rate) {
            Ok(rate as u16)
        } else {
            Err(PipelineError::Config(format!(
                "a control period of {} s is no frame rate",
                self.control_dt
            )))
        }
    }

    fn check(&self) -> Result<(), PipelineError> {
        self.rate_hz()?;
        if self.sensor.is_real() != self.board.is_real() {
            return Err(PipelineError::Config(
                "a real sensor needs a real board and a simulated one a simulated board: \
                 a sim board cannot move a real peg, nor a real arm a simulated one"
                    .into(),
            ));
        }
        let finite = |p: &Pose| p.position.iter().all(|v| v.is_finite()) && p.angle.is_finite();
        if !(finite(&self.start) && finite(&self.target)) {
            return Err(PipelineError::Config(
                "the start and target poses must be finite".into(),
            ));
        }
        Ok(())
    }
}

/// Why a pipeline could not start or end cleanly.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PipelineError {
    #[error("settings: {0}")]
    Config(String),
    #[error("world: {0}")]
    World(String),
    #[error("sensor: {0}")]
    Sensor(String),
    #[error("board: {0}")]
    Board(String),
    #[error("cannot start the {0} thread: {1}")]
    Thread(&'static str, String),
    #[error("the {0} thread panicked")]
    Panicked(&'static str),
}

/// A pipeline not yet started: subscribe to its telemetry first.
pub struct Pipeline {
    config: PipelineConfig,
    pub telemetry: TelemetryBus<Telemetry>,
    stage_times: Option<Sender<StageTimes>>,
}

/// Background threads to stop and join, in order.
struct Threads {
    stop: Arc<AtomicBool>,
    joins: Vec<(&'static str, JoinHandle<()>)>,
}

impl Threads {
    fn new() -> Self {
        Self {
            stop: Arc::new(AtomicBool::new(false)),
            joins: Vec::new(),
        }
    }

    fn spawn(
        &mut self,
        name: &'static str,
        body: impl FnOnce() + Send + 'static,
    ) -> Result<(), PipelineError> {
        let join = std::thread::Builder::new()
            .name(format!("reorient-{name}"))
            .spawn(body)
            .map_err(|e| PipelineError::Thread(name, e.to_string()))?;
        self.joins.push((name, join));
        Ok(())
    }

    /// Stop every thread and wait for it; the first that panicked, if any.
    fn join(mut self) -> Result<(), PipelineError> {
        self.stop.store(true, Ordering::Relaxed);
        let mut result = Ok(());
        for (name, join) in std::mem::take(&mut self.joins) {
            if join.join().is_err() && result.is_ok() {
                result = Err(PipelineError::Panicked(name));
            }
        }
        result
    }
}

impl Drop for Threads {
    /// Threads are never left running: a handle dropped without `join` raises the flag.
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

impl Pipeline {
    pub fn new(config: PipelineConfig) -> Result<Self, PipelineError> {
        config.check()?;
        Ok(Self {
            config,
            telemetry: TelemetryBus::new(),
            stage_times: None,
        })
    }

    /// Where the time of each cycle that commands the board went, stage by stage: the
    /// first `capacity` such cycles of the run (later ones are not kept, so the loop never
    /// waits on this reader).
    pub fn time_stages(&mut self, capacity: usize) -> Receiver<StageTimes> {
        let (tx, rx) = bounded(capacity.max(1));
        self.stage_times = Some(tx);
        rx
    }

    /// Open the devices and start the threads.
    pub fn start(self) -> Result<PipelineHandle, PipelineError> {
        let Pipeline {
            config,
            telemetry,
            stage_times,
        } = self;
        let mut threads = Threads::new();
        // On an error every thread started so far is stopped and joined by `threads`' drop
        // flag; the emulators and the physics thread end at the flag.
        let devices = devices::open(&config, &mut threads)?;
        let rate_hz = config.rate_hz()?;
        let origin = Instant::now();
        let mut scanner = devices.scanner;
        scanner
            .activate(crate::scan::ScanSettings {
                rate_hz,
                threshold: config.threshold,
                ..crate::scan::ScanSettings::default()
            })
            .map_err(|e| PipelineError::Sensor(e.to_string()))?;
        if let Some(world) = devices.world {
            let stop = threads.stop.clone();
            let physics = config.physics;
            threads.spawn("physics", move || {
                world::run_physics(
                    world.world,
                    world.frame,
                    world.motion,
                    world.truth,
                    physics,
                    origin,
                    stop,
                )
            })?;
        }
        let (commands, command_inbox) = unbounded();
        let (refused, refusals) = unbounded();
        let (fault_tx, fault_rx) = unbounded();
        let (threshold_tx, threshold_rx) = unbounded();
        let health = Arc::new(Mutex::new(ScannerHealth::default()));
        let parts = ControllerParts {
            peg: config.peg,
            start: config.start,
            control_dt: config.control_dt,
            arm: devices.arm,
            reorienter: Reorienter::new(config.reorient.clone(), config.peg, config.target),
            supervisor: Supervisor::new(config.supervisor),
            truth: devices.truth,
            telemetry,
            origin,
            scanner_label: devices.scanner_label,
            board_label: devices.board_label,
            health: health.clone(),
            thresholds: threshold_tx,
            refusals: refused.clone(),
            stage_times,
        };
        let (frame_cycle, controller_loop) = split(parts, PoseEstimator::new(config.pose));
        let links = ScannerLinks {
            frames: frame_cycle,
            faults: fault_tx,
            thresholds: threshold_rx,
            refusals: refused,
            health,
            stop: threads.stop.clone(),
        };
        threads.spawn("scanner", move || run_scanner(scanner, links))?;
        let inputs = ControllerInputs {
            sensor_faults: fault_rx,
            commands: command_inbox,
        };
        let controller = std::thread::Builder::new()
            .name("reorient-controller".into())
            .spawn(move || run_controller(controller_loop, inputs))
            .map_err(|e| PipelineError::Thread("controller", e.to_string()))?;
        Ok(PipelineHandle {
            commands,
            refusals,
            controller,
            threads,
        })
    }
}

/// Check `config`, open its devices and start the loop, with no telemetry observer.
pub fn spawn_pipeline(config: PipelineConfig) -> Result<PipelineHandle, PipelineError> {
    Pipeline::new(config)?.start()
}

/// The running pipeline.
pub struct PipelineHandle {
    commands: Sender<LoopCommand>,
    refusals: Receiver<String>,
    controller: JoinHandle<RunSummary>,
    threads: Threads,
}

impl PipelineHandle {
    /// Hand a command to the loop; false when the loop has ended.
    pub fn send(&self, command: LoopCommand) -> bool {
        self.commands.send(command).is_ok()
    }

    /// Commands the loop refused and the sensor's non-fatal complaints, oldest first.
    pub fn refusals(&self) -> Vec<String> {
        self.refusals.try_iter().collect()
    }

    /// Whether the loop has stopped.
    pub fn is_finished(&self) -> bool {
        self.controller.is_finished()
    }

    /// Wait for the loop's stop, then stop and join every other thread (scanner, physics,
    /// emulators); the run's summary.
    pub fn wait(self) -> Result<RunSummary, PipelineError> {
        let summary = self
            .controller
            .join()
            .map_err(|_| PipelineError::Panicked("controller"));
        let joined = self.threads.join();
        let summary = summary?;
        joined?;
        Ok(summary)
    }
}
