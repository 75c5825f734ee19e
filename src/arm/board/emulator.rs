//! The emulated motion-control board: the [`super::sim`] board (two LM628 axes with their
//! motors) behind the board link of `docs/protocol.md` ("Board link"), served in real
//! time on a pseudo-terminal or a serial path, with the sensor emulator's seeded fault
//! injection (`reorient_sensor::emulator::faults`) so that the serial backend is tested
//! against real bytes.
//!
//! Decisions written down here:
//! - The sim board runs on wall-clock time since its boot: before each read the loop runs
//!   the LM628 samples due (the board's watchdog therefore times real silence).
//! - The rate faults (`flip`, `drop`, `insert`) damage both directions, each with its own
//!   seeded stream, so lost and corrupted requests are exercised as well as replies. The
//!   timed faults are as in the sensor emulator: `stall=T:D` answers nothing and reads
//!   nothing for D seconds (the axes keep running, the watchdog keeps counting),
//!   `hangup=T` closes the port, `reboot=T` restarts the board: fresh state, motors off,
//!   seq from 0, a new Hello.
//! - A request repeating the `seq` of the previous one is a host retry: its cached reply is
//!   sent again and the request is not executed twice.
//! - Telemetry goes out every `telemetry_period` seconds (default 20 ms).
//! - A [`MotionTap`], when given, receives the motors' true shaft positions after every
//!   advance of the board: how an in-process simulated world learns where the emulated arm
//!   really is (the host sees only what the link says). It changes nothing on the wire.

use std::io::{ErrorKind, Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

pub use reorient_sensor::emulator::StopReason;
use reorient_sensor::emulator::faults::{FaultEvent, FaultInjector, FaultSpec};
use reorient_sensor::protocol::MAX_WIRE_LEN;
use reorient_sensor::protocol::raw::{RawPacket, RawStreamDecoder, encode_raw_packet};

use super::lifecycle::BoardLifecycle;
use super::protocol::{NakCode, Reply, Request};
use super::sim::{SimBoard, SimBoardConfig};
use super::types::Axis;
use super::{Board, BoardError};

/// Errors of the board emulator.
#[derive(Debug, thiserror::Error)]
pub enum BoardEmulatorError {
    /// The simulated board's configuration.
    #[error("sim board: {0}")]
    Board(#[from] BoardError),
    /// The port failed.
    #[error("port I/O: {0}")]
    Io(#[from] std::io::Error),
    /// A telemetry period that is not positive and finite.
    #[error("telemetry period must be positive and finite, got {0} s")]
    TelemetryPeriod(f64),
}

/// How the emulated board is built and misbehaves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoardEmulatorConfig {
    /// The simulated hardware.
    pub sim: SimBoardConfig,
    /// Faults to inject.
    pub faults: FaultSpec,
    /// Seed of the fault streams.
    pub fault_seed: u64,
    /// Seconds between Telemetry messages.
    pub telemetry_period: f64,
}

impl Default for BoardEmulatorConfig {
    fn default() -> Self {
        Self {
            sim: SimBoardConfig::default(),
            faults: FaultSpec::default(),
            fault_seed: 0,
            telemetry_period: 0.02,
        }
    }
}

/// What a serving run did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServeReport {
    pub reason: StopReason,
    pub seconds: f64,
    pub boots: u32,
    pub requests: u64,
    pub retries_answered: u64,
    pub telemetry_sent: u64,
}

/// The board's side of the link: its state between messages.
struct BoardSide {
    board: SimBoard,
    boot_at: f64,
    next_seq: u16,
    last_request: Option<(u16, Reply)>,
    last_host_seq: u16,
}

/// The emulated board's true motion at one moment.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TrueMotion {
    /// Boots so far (1 after the first); a new value means the board rebooted and its
    /// encoders restarted at zero where the arm stood.
    pub boot: u32,
    /// The board's time since this boot (s).
    pub board_time: f64,
    /// Both axes' true shaft positions (counts, unquantised), indexed by [`Axis::index`].
    pub counts: [f64; 2],
}

/// Where the emulator shares its true motion (clones share it).
#[derive(Debug, Clone, Default)]
pub struct MotionTap(Arc<Mutex<Option<TrueMotion>>>);

impl MotionTap {
    pub fn new() -> Self {
        Self::default()
    }

    /// The latest motion, once the board has booted.
    pub fn read(&self) -> Option<TrueMotion> {
        self.0.lock().ok().and_then(|m| *m)
    }

    fn publish(&self, motion: TrueMotion) {
        if let Ok(mut m) = self.0.lock() {
            *m = Some(motion);
        }
    }
}

/// The emulated board.
pub struct BoardEmulator {
    config: BoardEmulatorConfig,
    tap: Option<MotionTap>,
}

impl BoardEmulator {
    /// An emulator, after checking its configuration.
    pub fn new(config: BoardEmulatorConfig) -> Result<Self, BoardEmulatorError> {
        SimBoard::new(config.sim)?;
        let p = config.telemetry_period;
        if !(p.is_finite() && p > 0.0) {
            return Err(BoardEmulatorError::TelemetryPeriod(p));
        }
        Ok(Self { config, tap: None })
    }

    /// Share the board's true motion on `tap` after every advance.
    pub fn with_motion_tap(mut self, tap: MotionTap) -> Self {
        self.tap = Some(tap);
        self
    }

    /// Serve on `port` (reads with a short timeout) until `stop` is set or a hang-up fault.
    pub fn serve<P: Read + Write>(
        &mut self,
        port: &mut P,
        stop: &AtomicBool,
    ) -> Result<ServeReport, BoardEmulatorError> {
        let start = Instant::now();
        let mut out_faults = FaultInjector::new(self.config.faults, self.config.fault_seed);
        let mut in_faults =
            FaultInjector::new(self.config.faults, self.config.fault_seed.wrapping_add(1));
        let mut report = ServeReport {
            reason: StopReason::Requested,
            seconds: 0.0,
            boots: 0,
            requests: 0,
            retries_answered: 0,
            telemetry_sent: 0,
        };
        let mut side = self.boot(0.0, &mut report)?;
        let mut link = Link {
            port,
            faults: &mut out_faults,
        };
        let greeting = hello(report.boots, &side.board);
        link.send(&mut side, 0.0, &greeting)?;
        let mut decoder = RawStreamDecoder::new();
        let mut stalled_until = 0.0;
        let mut next_telemetry = self.config.telemetry_period;
        let mut buf = [0u8; 512];
        let mut damaged = Vec::new();
        while !stop.load(Ordering::Relaxed) {
            let t = start.elapsed().as_secs_f64();
            for event in link.faults.due(t) {
                match event {
                    FaultEvent::Hangup => {
                        report.reason = StopReason::HungUp;
                        report.seconds = t;
                        return Ok(report);
                    }
                    FaultEvent::Stall(seconds) => stalled_until = t + seconds,
                    FaultEvent::Garbage(bytes) => link.port.write_all(&bytes)?,
                    FaultEvent::Reboot => {
                        side = self.boot(t, &mut report)?;
                        decoder = RawStreamDecoder::new();
                        let greeting = hello(report.boots, &side.board);
                        link.send(&mut side, t, &greeting)?;
                    }
                }
            }
            run_samples_due(&mut side, t);
            if let Some(tap) = &self.tap {
                tap.publish(TrueMotion {
                    boot: report.boots,
                    board_time: side.board.now(),
                    counts: side.board.true_counts(),
                });
            }
            let n = match link.port.read(&mut buf) {
                Ok(n) => n,
                Err(e) if matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::WouldBlock) => 0,
                Err(e) => return Err(e.into()),
            };
            if t < stalled_until {
                continue;
            }
            damaged.clear();
            in_faults.corrupt(&buf[..n], &mut damaged);
            let mut requests = Vec::new();
            decoder.push(&damaged, |p| requests.push((p.seq, Request::decode(&p))));
            for (seq, request) in requests {
                report.requests += 1;
                let reply = answer(&mut side, seq, request, &mut report);
                link.send(&mut side, t, &reply)?;
            }
            if t >= next_telemetry {
                next_telemetry += self.config.telemetry_period;
                let telemetry = telemetry(&mut side);
                link.send(&mut side, t, &telemetry)?;
                report.telemetry_sent += 1;
            }
        }
        report.seconds = start.elapsed().as_secs_f64();
        Ok(report)
    }

    fn boot(&self, t: f64, report: &mut ServeReport) -> Result<BoardSide, BoardEmulatorError> {
        report.boots += 1;
        Ok(BoardSide {
            board: SimBoard::new(self.config.sim)?,
            boot_at: t,
            next_seq: 0,
            last_request: None,
            last_host_seq: 0,
        })
    }
}

/// The port with the output fault stream.
struct Link<'a, P> {
    port: &'a mut P,
    faults: &'a mut FaultInjector,
}

impl<P: Write> Link<'_, P> {
    /// Frame `reply` with the board's next seq and its clock, damage it, write it.
    fn send(&mut self, side: &mut BoardSide, t: f64, reply: &Reply) -> std::io::Result<()> {
        let (kind, payload) = reply.encode();
        let t_us = ((t - side.boot_at) * 1e6) as u64 as u32;
        let packet = RawPacket {
            kind,
            seq: side.next_seq,
            t_us,
            payload: &payload,
        };
        side.next_seq = side.next_seq.wrapping_add(1);
        let mut wire = [0u8; MAX_WIRE_LEN];
        let n = encode_raw_packet(&packet, &mut wire)
            .map_err(|e| std::io::Error::new(ErrorKind::InvalidData, e.to_string()))?;
        let mut damaged = Vec::with_capacity(n + 8);
        self.faults.corrupt(&wire[..n], &mut damaged);
        self.port.write_all(&damaged)?;
        self.port.flush()
    }
}

fn hello(boots: u32, board: &SimBoard) -> Reply {
    Reply::Hello {
        boot_count: boots,
        sample_period_ns: (board.sample_period() * 1e9).round() as u32,
    }
}

/// Run the LM628 samples due by wall-clock time `t`.
fn run_samples_due(side: &mut BoardSide, t: f64) {
    let behind = (t - side.boot_at) - side.board.now();
    if behind > 0.0 {
        side.board.advance(behind);
    }
}

fn telemetry(side: &mut BoardSide) -> Reply {
    let board = &mut side.board;
    let mut positions = [0i32; 2];
    let mut statuses = [0u8; 2];
    for axis in Axis::ALL {
        positions[axis.index()] = board.real_position(axis);
        statuses[axis.index()] = board.status(axis).0;
    }
    Reply::Telemetry {
        lifecycle: board.lifecycle(),
        last_host_seq: side.last_host_seq,
        positions,
        statuses,
    }
}

/// The reply to one request: the cached one for a retry, else execute it.
fn answer(
    side: &mut BoardSide,
    seq: u16,
    request: Result<Request, super::protocol::BoardProtocolError>,
    report: &mut ServeReport,
) -> Reply {
    if let Some((last, reply)) = side.last_request
        && last == seq
    {
        report.retries_answered += 1;
        return reply;
    }
    side.last_host_seq = seq;
    let reply = match request {
        Ok(request) => execute(&mut side.board, seq, request),
        Err(_) => Reply::Nak {
            echo_seq: seq,
            lifecycle: side.board.lifecycle(),
            code: NakCode::Malformed,
        },
    };
    side.last_request = Some((seq, reply));
    reply
}

fn execute(board: &mut SimBoard, seq: u16, request: Request) -> Reply {
    let result = match request {
        Request::Configure(setup) => board.configure(&setup).map(|_| None),
        Request::Activate => board.activate().map(|_| None),
        Request::Deactivate => board.deactivate().map(|_| None),
        Request::Recover if board.lifecycle() == BoardLifecycle::Unconfigured => Ok(None),
        Request::Recover => board.recover().map(|_| None),
        Request::LoadFilter { axis, filter } => board.load_filter(axis, filter).map(|_| None),
        Request::UpdateFilter(axes) => board.update_filter(axes).map(|_| None),
        Request::LoadTrajectory { axis, trajectory } => {
            board.load_trajectory(axis, trajectory).map(|_| None)
        }
        Request::Start(axes) => board.start(axes).map(|_| None),
        Request::Stop { axes, kind } => board.stop(axes, kind).map(|_| None),
        Request::ReadPosition(axis) => board
            .read_real_position(axis)
            .map(|p| Some((axis, Readout::Position(p)))),
        Request::ReadStatus(axis) => board
            .read_status(axis)
            .map(|s| Some((axis, Readout::Status(s.0)))),
        Request::ResetInterrupts { axis, mask } => board.reset_interrupts(axis, mask).map(|_| None),
        Request::SetBreakpoint { axis, breakpoint } => {
            board.set_breakpoint(axis, breakpoint).map(|_| None)
        }
        Request::DefineHome(axis) => board.define_home(axis).map(|_| None),
        Request::Home(axes) => board.home(axes).map(|_| None),
        Request::Ping => {
            board.keep_alive();
            Ok(None)
        }
    };
    let lifecycle = board.lifecycle();
    match result {
        Ok(None) => Reply::Ack {
            echo_seq: seq,
            lifecycle,
        },
        Ok(Some((axis, Readout::Position(position)))) => Reply::Position {
            echo_seq: seq,
            lifecycle,
            axis,
            position,
        },
        Ok(Some((axis, Readout::Status(status)))) => Reply::AxisStatus {
            echo_seq: seq,
            lifecycle,
            axis,
            status,
        },
        Err(e) => Reply::Nak {
            echo_seq: seq,
            lifecycle,
            code: nak_code(&e),
        },
    }
}

enum Readout {
    Position(i32),
    Status(u8),
}

fn nak_code(error: &BoardError) -> NakCode {
    match error {
        BoardError::WrongState { .. } => NakCode::WrongState,
        BoardError::Faulted(_) => NakCode::Faulted,
        BoardError::Refused { .. } => NakCode::Refused,
        BoardError::BadSetup(_) => NakCode::BadSetup,
        _ => NakCode::Malformed,
    }
}
