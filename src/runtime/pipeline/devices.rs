//! Opening the pipeline's backends: the world (when simulated), the board (configured and
//! activated, its arm placed on the peg's pushed end) and the scanner (configured: its
//! Hello read), with the in-process emulators served on fresh ptys.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use reorient_sensor::emulator::pty::open_pty;
use reorient_sensor::emulator::{Emulator, EmulatorConfig};
use reorient_sensor::firmware::FirmwareConfig;

use super::controller::PipelineArm;
use super::world::{MotionSource, SharedSimBoard, SharedTruth};
use super::{BoardBackend, EMULATOR_BAUD, PipelineConfig, PipelineError, SensorBackend, Threads};
use crate::arm::board::Board;
use crate::arm::board::emulator::{BoardEmulator, BoardEmulatorConfig, MotionTap};
use crate::arm::board::serial::{SerialBoard, SerialConfig as BoardSerialConfig};
use crate::arm::board::sim::{SimBoard, SimBoardConfig};
use crate::runtime::arm_rig::{ArmFrame, ArmRig};
use crate::scan::lifecycle::DEFAULT_THRESHOLD;
use crate::scan::serial::{SerialConfig, SerialScanner};
use crate::scan::sim::SimScanner;
use crate::scan::{RealClock, Scanner};
use crate::world::SlidingWorld;
use crate::world::peg::InGraspPeg;

/// The simulated world's parts for the physics thread.
pub struct WorldParts {
    pub world: SlidingWorld<InGraspPeg>,
    pub frame: ArmFrame,
    pub motion: MotionSource,
    pub truth: SharedTruth,
}

/// The opened backends.
pub struct Devices {
    pub scanner: Box<dyn Scanner>,
    pub arm: PipelineArm,
    pub truth: Option<SharedTruth>,
    pub world: Option<WorldParts>,
    pub scanner_label: String,
    pub board_label: String,
}

/// How long the host side of a serial board waits for a reply: the default 30 ms, so that
/// a board that stopped answering is known within ~0.12 s (4 attempts).
fn board_serial_config() -> BoardSerialConfig {
    BoardSerialConfig::default()
}

/// Open every backend of `config`; emulators are served on threads in `threads`.
pub fn open(config: &PipelineConfig, threads: &mut Threads) -> Result<Devices, PipelineError> {
    let world_err = |e: crate::world::WorldError| PipelineError::World(e.to_string());
    let simulated = !config.sensor.is_real();
    // The arm homed with its link along the pure translation line, its tip on the end.
    let world = SlidingWorld::new(config.peg, config.start).map_err(world_err)?;
    let heading = config.peg.ptl_heading(&config.start).map_err(world_err)?;
    let tip = world.pusher_point(&config.start);
    let frame = ArmFrame::homed_along(config.cartesian, tip, heading);
    let truth = simulated.then(|| SharedTruth::new(config.start, tip));
    let sim_board = || {
        SimBoard::new(SimBoardConfig {
            conversion: config.cartesian.conversion,
            ..SimBoardConfig::default()
        })
        .map_err(|e| PipelineError::Board(e.to_string()))
    };
    let (board, motion, board_label): (Box<dyn Board + Send>, _, _) = match &config.board {
        BoardBackend::Sim => {
            let shared = SharedSimBoard::new(sim_board()?);
            let motion = MotionSource::Shared(shared.clone());
            (Box::new(shared), Some(motion), "sim".to_owned())
        }
        BoardBackend::EmulatedSerial { faults } => {
            let tap = MotionTap::new();
            let emulator = BoardEmulator::new(BoardEmulatorConfig {
                sim: SimBoardConfig {
                    conversion: config.cartesian.conversion,
                    ..SimBoardConfig::default()
                },
                faults: *faults,
                ..BoardEmulatorConfig::default()
            })
            .map_err(|e| PipelineError::Board(e.to_string()))?
            .with_motion_tap(tap.clone());
            let mut emulator = emulator;
            // A hang-up fault ends serving; the host then sees the link fail.
            let path = serve_on_pty("board-emulator", threads, move |port, stop| {
                let _ = emulator.serve(port, stop);
            })
            .map_err(PipelineError::Board)?;
            let board = open_serial_board(&path, EMULATOR_BAUD)?;
            (
                board,
                Some(MotionSource::Tap(tap)),
                format!("emulated serial {path}"),
            )
        }
        BoardBackend::Serial { path, baud } => {
            let board = open_serial_board(path, *baud)?;
            (board, None, format!("serial {path}"))
        }
    };
    let arm = ArmRig::on_board(frame, board).map_err(|e| PipelineError::Board(e.to_string()))?;
    let (scanner, scanner_label) = open_scanner(config, truth.as_ref(), threads)?;
    let world = match (truth.clone(), motion) {
        (Some(truth), Some(motion)) => Some(WorldParts {
            world,
            frame,
            motion,
            truth,
        }),
        _ => None,
    };
    Ok(Devices {
        scanner,
        arm,
        truth,
        world,
        scanner_label,
        board_label,
    })
}

fn open_serial_board(path: &str, baud: u32) -> Result<Box<dyn Board + Send>, PipelineError> {
    let port = serialport::new(path, baud)
        .timeout(Duration::from_millis(2))
        .open()
        .map_err(|e| PipelineError::Board(format!("cannot open {path}: {e}")))?;
    Ok(Box::new(SerialBoard::new(port, board_serial_config())))
}

/// Serve an emulator on a fresh pty in a thread of `threads` until the stop flag (or its
/// own hang-up fault); the path for the host to open.
fn serve_on_pty(
    name: &'static str,
    threads: &mut Threads,
    serve: impl FnOnce(&mut serialport::TTYPort, &AtomicBool) + Send + 'static,
) -> Result<String, String> {
    let pty = open_pty().map_err(|e| e.to_string())?;
    let path = pty.path.clone();
    let stop: Arc<AtomicBool> = threads.stop.clone();
    threads
        .spawn(name, move || {
            let mut device = pty.device;
            // Held open so that the pty stays usable until serving ends.
            let _host_side = pty.host_side;
            serve(&mut device, &stop);
        })
        .map_err(|e| e.to_string())?;
    Ok(path)
}

/// The configured scanner of `config` and its label.
fn open_scanner(
    config: &PipelineConfig,
    truth: Option<&SharedTruth>,
    threads: &mut Threads,
) -> Result<(Box<dyn Scanner>, String), PipelineError> {
    let sensor_err = |e: String| PipelineError::Sensor(e);
    let peg = config.peg;
    let source = |truth: Option<&SharedTruth>| {
        let truth = truth.cloned();
        move |_t: f64| {
            truth
                .as_ref()
                .map_or_else(Vec::new, |t| t.sensor_regions(&peg))
        }
    };
    let (mut scanner, label): (Box<dyn Scanner>, String) = match &config.sensor {
        SensorBackend::Sim(sim) => {
            let scanner = SimScanner::new(*sim, Box::new(source(truth)), RealClock::start())
                .map_err(|e| sensor_err(e.to_string()))?;
            (Box::new(scanner), "sim".into())
        }
        SensorBackend::EmulatedSerial { array, faults } => {
            let emulator = Emulator::new(
                EmulatorConfig {
                    baud: EMULATOR_BAUD,
                    layout: array.layout,
                    array: array.array,
                    firmware: FirmwareConfig {
                        boot_threshold: DEFAULT_THRESHOLD,
                        ..FirmwareConfig::default()
                    },
                    faults: *faults,
                    fault_seed: array.array.seed.wrapping_add(1),
                    autostart: None,
                },
                source(truth),
            )
            .map_err(|e| sensor_err(e.to_string()))?;
            let mut emulator = emulator;
            let path = serve_on_pty("sensor-emulator", threads, move |port, stop| {
                let _ = emulator.serve(port, stop);
            })
            .map_err(sensor_err)?;
            let scanner = SerialScanner::new(SerialConfig::new(&path, EMULATOR_BAUD));
            (Box::new(scanner), format!("emulated serial {path}"))
        }
        SensorBackend::Serial { path, baud } => (
            Box::new(SerialScanner::new(SerialConfig::new(path, *baud))),
            format!("serial {path}"),
        ),
    };
    scanner.configure().map_err(|e| sensor_err(e.to_string()))?;
    Ok((scanner, label))
}
