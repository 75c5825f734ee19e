//! The serial board backend against the board emulator over a pseudo-terminal, opened by
//! path like a real port: commands acknowledged, positions read, and every injected fault
//! (lost and corrupted messages, stall, hang-up, reboot) detected, retried or turned into
//! a safe stop; the board's watchdog stopping the axes when the host goes quiet; a board
//! that never answers. Real time (a pty cannot be put on a virtual clock); every wait is a
//! bounded read loop, not a sleep.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread;
use std::time::{Duration, Instant};

use reorient::arm::board::drive::{JointEncoders, drive_tip_velocity};
use reorient::arm::board::emulator::{BoardEmulator, BoardEmulatorConfig, ServeReport, StopReason};
use reorient::arm::board::serial::{SerialBoard, SerialConfig};
use reorient::arm::board::{
    Axis, AxisSet, Board, BoardError, BoardLifecycle, BoardSetup, Fault, Status, Trajectory,
};
use reorient::arm::cartesian::{CartesianConfig, CartesianVelocityController, ToolVelocity};
use reorient::arm::kinematics::JointPositions;
use reorient_sensor::emulator::FaultSpec;
use reorient_sensor::emulator::pty::open_pty;

type Host = SerialBoard<Box<dyn serialport::SerialPort>>;

/// For the tests that count retries: patient enough that a loaded machine (the pty and
/// the emulator thread share two cores with other builds) never causes one.
fn patient() -> SerialConfig {
    SerialConfig {
        reply_timeout: Duration::from_millis(250),
        ..SerialConfig::default()
    }
}

struct Served {
    stop: Arc<AtomicBool>,
    handle: thread::JoinHandle<Result<ServeReport, String>>,
}

impl Served {
    fn finish(self) -> ServeReport {
        self.stop.store(true, Ordering::Relaxed);
        self.handle
            .join()
            .expect("emulator thread")
            .expect("serving")
    }
}

/// The emulator on a fresh pty with `faults`, and a host opened on its path.
fn spawn(faults: &str, config: SerialConfig) -> (Host, Served) {
    let pty = open_pty().expect("a pseudo-terminal");
    let path = pty.path.clone();
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    let emulator_config = BoardEmulatorConfig {
        faults: FaultSpec::parse(faults).expect("fault spec"),
        fault_seed: 11,
        ..BoardEmulatorConfig::default()
    };
    let handle = thread::spawn(move || {
        let mut device = pty.device;
        let _host_side = pty.host_side;
        let mut emulator = BoardEmulator::new(emulator_config).map_err(|e| e.to_string())?;
        emulator
            .serve(&mut device, &flag)
            .map_err(|e| e.to_string())
    });
    let port = serialport::new(&path, 1_000_000)
        .timeout(Duration::from_millis(2))
        .open()
        .expect("open the pty by path");
    (SerialBoard::new(port, config), Served { stop, handle })
}

fn configure_and_activate(host: &mut Host) {
    host.configure(&BoardSetup::default()).expect("configure");
    host.activate().expect("activate");
    assert_eq!(host.lifecycle(), BoardLifecycle::Active);
}

/// 1,000 counts/s forward on the prismatic axis (velocity word for 256 µs samples).
fn run_prismatic(host: &mut impl Board) {
    let word = (1000.0f64 * 256e-6 * 65536.0).round() as u32;
    host.load_trajectory(Axis::Prismatic, Trajectory::velocity(word, true))
        .expect("LTRJ");
    host.start(AxisSet::BOTH).expect("STT");
}

/// Ping every 20 ms for `duration`, keeping the watchdog fed; returns the first error.
fn keep_alive(host: &mut Host, duration: Duration) -> Result<(), BoardError> {
    let until = Instant::now() + duration;
    while Instant::now() < until {
        host.ping()?;
        host.listen(Duration::from_millis(20))?;
    }
    Ok(())
}

#[test]
fn commands_are_acknowledged_and_positions_read() {
    let (mut host, served) = spawn("none", patient());
    configure_and_activate(&mut host);
    // Activate started a zero-velocity trajectory: servo on, not complete.
    let status = host.read_status(Axis::Prismatic).unwrap();
    assert!(!status.has(Status::TRAJECTORY_COMPLETE) && !status.has(Status::MOTOR_OFF));
    let before = host.read_real_position(Axis::Prismatic).unwrap();
    let t0 = Instant::now();
    run_prismatic(&mut host);
    keep_alive(&mut host, Duration::from_millis(400)).unwrap();
    let after = host.read_real_position(Axis::Prismatic).unwrap();
    let elapsed = t0.elapsed().as_secs_f64();
    let moved = f64::from(after - before);
    eprintln!("moved {moved} counts in {elapsed:.3} s at 1000 counts/s");
    // The ramp (word 20: ~4,700 counts/s²) costs ~0.1 s of travel; the rest is 1000/s.
    assert!(
        moved > 1000.0 * (elapsed - 0.35) && moved < 1000.0 * elapsed + 5.0,
        "{moved}"
    );
    let telemetry = host.telemetry().expect("telemetry arrived");
    assert_eq!(telemetry.lifecycle, BoardLifecycle::Active);
    let stats = host.stats();
    assert_eq!(
        (stats.retries, stats.unanswered, stats.lost, stats.naks),
        (0, 0, 0, 0)
    );
    assert!(stats.telemetry >= 10, "{stats:?}");
    // A refused command comes back as a Nak, not as silence.
    let err = host
        .load_trajectory(Axis::Revolute, Trajectory::velocity(0x4000_0000, true))
        .unwrap_err();
    assert!(
        matches!(
            err,
            BoardError::Rejected {
                operation: "LTRJ",
                ..
            }
        ),
        "{err}"
    );
    let report = served.finish();
    assert_eq!((report.boots, report.retries_answered), (1, 0));
}

#[test]
fn the_cartesian_controller_drives_the_emulated_board() {
    let (mut host, served) = spawn("none", SerialConfig::default());
    let config = CartesianConfig::default();
    let mut controller = CartesianVelocityController::new(config).unwrap();
    let (prismatic_acc, revolute_acc) = controller.acceleration_words().unwrap();
    let setup = BoardSetup {
        acceleration: [revolute_acc, prismatic_acc],
        ..BoardSetup::default()
    };
    host.configure(&setup).unwrap();
    host.activate().unwrap();
    let encoders = JointEncoders {
        conversion: config.conversion,
        home: JointPositions {
            d: 60.0,
            theta: 0.0,
        },
    };
    let tip = ToolVelocity::from_push(0.0, 5.0);
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_millis(500) {
        drive_tip_velocity(&mut host, &encoders, &mut controller, tip, 0.01).unwrap();
        host.listen(Duration::from_millis(10)).unwrap();
    }
    let joints = encoders.read_joints(&mut host).unwrap();
    let travelled = joints.d - 60.0;
    eprintln!(
        "cartesian over the pty: {travelled:.3} mm in {:.3} s",
        t0.elapsed().as_secs_f64()
    );
    assert!(
        travelled > 5.0 * 0.3 && travelled < 5.0 * 0.6,
        "{travelled}"
    );
    served.finish();
}

#[test]
fn lost_and_corrupted_messages_are_retried() {
    let config = SerialConfig {
        retries: 8,
        ..SerialConfig::default()
    };
    let (mut host, served) = spawn("drop=0.004,flip=0.0005", config);
    configure_and_activate(&mut host);
    for _ in 0..150 {
        host.read_real_position(Axis::Revolute)
            .expect("every read gets through");
    }
    let stats = host.stats();
    let framing = host.framing_stats();
    let report = served.finish();
    eprintln!(
        "faults: host {stats:?}, framing {framing:?}, board answered {} retries from cache",
        report.retries_answered
    );
    assert_eq!(stats.unanswered, 0);
    assert!(stats.retries > 0, "some requests or replies were lost");
    assert!(framing.crc_errors + framing.cobs_errors + framing.length_errors > 0);
    assert!(
        report.retries_answered > 0,
        "lost replies were answered from the cache, not re-executed"
    );
}

#[test]
fn a_stall_is_detected_and_the_watchdog_stops_the_axes() {
    let (mut host, served) = spawn("stall=0.4:0.4", SerialConfig::default());
    configure_and_activate(&mut host);
    run_prismatic(&mut host);
    let err = keep_alive(&mut host, Duration::from_secs(2)).unwrap_err();
    assert!(
        matches!(err, BoardError::NoAnswer { attempts: 4, .. }),
        "{err}"
    );
    assert_eq!(
        host.lifecycle(),
        BoardLifecycle::Error(Fault::CommunicationLost)
    );
    assert!(matches!(
        run_prismatic_result(&mut host),
        Err(BoardError::Faulted(Fault::CommunicationLost))
    ));
    // After the stall the board talks again and reports what its watchdog did.
    host.listen(Duration::from_millis(500)).unwrap();
    let telemetry = host.telemetry().expect("telemetry after the stall");
    assert_eq!(
        telemetry.lifecycle,
        BoardLifecycle::Error(Fault::WatchdogExpired)
    );
    host.listen(Duration::from_millis(100)).unwrap();
    let p0 = host.telemetry().unwrap().positions[Axis::Prismatic.index()];
    host.listen(Duration::from_millis(100)).unwrap();
    let p1 = host.telemetry().unwrap().positions[Axis::Prismatic.index()];
    assert!((p1 - p0).abs() <= 2, "axes stopped: {p0} → {p1}");
    host.recover().unwrap();
    assert_eq!(host.lifecycle(), BoardLifecycle::Unconfigured);
    configure_and_activate(&mut host);
    served.finish();
}

fn run_prismatic_result(host: &mut Host) -> Result<(), BoardError> {
    host.load_trajectory(Axis::Prismatic, Trajectory::velocity(1000, true))
}

#[test]
fn a_hang_up_is_a_link_error_not_a_panic() {
    let (mut host, served) = spawn("hangup=0.3", SerialConfig::default());
    configure_and_activate(&mut host);
    let err = keep_alive(&mut host, Duration::from_secs(2)).unwrap_err();
    eprintln!("hang-up seen as: {err}");
    assert!(
        matches!(err, BoardError::Link(_) | BoardError::NoAnswer { .. }),
        "{err}"
    );
    assert_eq!(
        host.lifecycle(),
        BoardLifecycle::Error(Fault::CommunicationLost)
    );
    let report = served.finish();
    assert_eq!(report.reason, StopReason::HungUp);
}

#[test]
fn a_reboot_is_detected_and_recovered_from() {
    let (mut host, served) = spawn("reboot=0.3", SerialConfig::default());
    configure_and_activate(&mut host);
    run_prismatic(&mut host);
    let t0 = Instant::now();
    while host.lifecycle() == BoardLifecycle::Active && t0.elapsed() < Duration::from_secs(2) {
        let _ = host.ping();
        host.listen(Duration::from_millis(10)).unwrap();
    }
    assert_eq!(host.lifecycle(), BoardLifecycle::Error(Fault::Rebooted));
    assert_eq!(
        run_prismatic_result(&mut host),
        Err(BoardError::Faulted(Fault::Rebooted))
    );
    host.recover().unwrap();
    assert_eq!(host.lifecycle(), BoardLifecycle::Unconfigured);
    assert!(
        host.read_status(Axis::Prismatic)
            .unwrap()
            .has(Status::MOTOR_OFF),
        "motors off after the reboot"
    );
    configure_and_activate(&mut host);
    let report = served.finish();
    assert_eq!(report.boots, 2);
}

#[test]
fn the_watchdog_stops_the_axes_when_the_host_goes_quiet() {
    let (mut host, served) = spawn("none", SerialConfig::default());
    configure_and_activate(&mut host);
    run_prismatic(&mut host);
    keep_alive(&mut host, Duration::from_millis(200)).unwrap();
    host.ping().unwrap();
    let quiet_from = Instant::now();
    let mut tripped_after = None;
    while quiet_from.elapsed() < Duration::from_secs(1) {
        host.listen(Duration::from_millis(2)).unwrap();
        if host.telemetry().map(|t| t.lifecycle)
            == Some(BoardLifecycle::Error(Fault::WatchdogExpired))
        {
            tripped_after = Some(quiet_from.elapsed());
            break;
        }
    }
    let tripped_after = tripped_after.expect("the watchdog tripped");
    eprintln!(
        "watchdog over the pty: reported {:.1} ms after the last command (timeout 100 ms, telemetry every 20 ms)",
        tripped_after.as_secs_f64() * 1e3
    );
    // 100 ms of silence, then at most one telemetry period (20 ms) and the loop's latency.
    assert!(
        tripped_after >= Duration::from_millis(100) && tripped_after < Duration::from_millis(250)
    );
    // The abrupt stop rings for ~0.2 s under the listing's PI gains; then nothing moves.
    host.listen(Duration::from_millis(250)).unwrap();
    let p0 = host.telemetry().unwrap().positions[Axis::Prismatic.index()];
    host.listen(Duration::from_millis(300)).unwrap();
    let p1 = host.telemetry().unwrap().positions[Axis::Prismatic.index()];
    assert!((p1 - p0).abs() <= 2, "axes stopped: {p0} → {p1}");
    served.finish();
}

#[test]
fn a_board_that_never_answers_is_a_clear_error() {
    let pty = open_pty().expect("a pseudo-terminal");
    let port = serialport::new(&pty.path, 115_200)
        .timeout(Duration::from_millis(2))
        .open()
        .expect("open the pty");
    let mut host = SerialBoard::new(port, SerialConfig::default());
    let err = host.configure(&BoardSetup::default()).unwrap_err();
    assert_eq!(
        err,
        BoardError::NoAnswer {
            operation: "configure",
            timeout_ms: 30,
            attempts: 4
        }
    );
    assert!(
        err.to_string().contains("did not answer configure"),
        "{err}"
    );
    assert_eq!(
        host.lifecycle(),
        BoardLifecycle::Error(Fault::CommunicationLost)
    );
    let config = CartesianConfig::default();
    let mut controller = CartesianVelocityController::new(config).unwrap();
    let encoders = JointEncoders {
        conversion: config.conversion,
        home: JointPositions {
            d: 60.0,
            theta: 0.0,
        },
    };
    let err = drive_tip_velocity(
        &mut host,
        &encoders,
        &mut controller,
        ToolVelocity::from_push(0.0, 5.0),
        0.01,
    )
    .unwrap_err();
    assert!(err.to_string().contains("did not answer"), "{err}");
    drop(pty);
}
