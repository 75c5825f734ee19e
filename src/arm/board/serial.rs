//! The host side of the board link (`docs/protocol.md`, "Board link"): a [`Board`] whose
//! every command is one request, answered by one reply that echoes its `seq`.
//!
//! - **Retries.** A request unanswered within `reply_timeout` is sent again, byte for
//!   byte (same `seq`, so the board answers a duplicate from its cache instead of
//!   executing it twice), up to `retries` more times; then the command fails with
//!   [`BoardError::NoAnswer`] and the board is taken to be in
//!   [`BoardLifecycle::Error`]`(`[`Fault::CommunicationLost`]`)`. A damaged reply (bad COBS, CRC
//!   or length) is dropped by the framing and so becomes a retry.
//! - **Safe stop.** A host that cannot reach the board cannot stop it; the board's own
//!   watchdog stops the axes when commands stop arriving. When a command fails for any
//!   other reason the host still reaches the board, and [`super::drive`] stops the axes.
//! - **Reboot.** A Hello from the board (its seq restarts at 0) means it lost its
//!   configuration with motors off; the host reports [`Fault::Rebooted`] until `recover`.
//! - **Hang-up.** A read or write error other than a timeout is a hang-up:
//!   [`BoardError::Link`], and the lifecycle becomes `Error(CommunicationLost)`.
//! - **Telemetry.** Periodic Telemetry is kept as the latest snapshot with its arrival
//!   time, and counted; so are seq gaps in the board's messages (lost messages).

use std::io::{ErrorKind, Read, Write};
use std::time::{Duration, Instant};

use reorient_sensor::protocol::MAX_WIRE_LEN;
use reorient_sensor::protocol::raw::{RawPacket, RawStats, RawStreamDecoder, encode_raw_packet};

use super::lifecycle::{BoardLifecycle, Fault};
use super::protocol::{NakCode, Reply, Request};
use super::types::{Axis, AxisSet, Breakpoint, PidFilter, Status, StopKind, Trajectory};
use super::{Board, BoardError, BoardSetup};

/// Timing of the host side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SerialConfig {
    /// How long to wait for each reply before retrying.
    pub reply_timeout: Duration,
    /// Retries after the first attempt.
    pub retries: u32,
}

impl Default for SerialConfig {
    fn default() -> Self {
        Self {
            reply_timeout: Duration::from_millis(30),
            retries: 3,
        }
    }
}

/// The latest Telemetry and when it arrived.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoardTelemetry {
    pub received_at: Instant,
    pub lifecycle: BoardLifecycle,
    pub last_host_seq: u16,
    pub positions: [i32; 2],
    pub statuses: [Status; 2],
}

/// What the host saw of the link.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SerialStats {
    /// Requests sent (first attempts).
    pub requests: u64,
    /// Repeated sends after a timeout.
    pub retries: u64,
    /// Requests answered.
    pub answered: u64,
    /// Requests that got no answer after every retry.
    pub unanswered: u64,
    /// Naks received.
    pub naks: u64,
    /// Hellos received (board boots).
    pub hellos: u64,
    /// Telemetry messages received.
    pub telemetry: u64,
    /// Board messages missing from its seq sequence.
    pub lost: u64,
    /// Board messages that parsed as framing but not as a board message.
    pub malformed: u64,
}

/// A board reached over a serial port (or a pty).
pub struct SerialBoard<P> {
    port: P,
    config: SerialConfig,
    decoder: RawStreamDecoder,
    next_seq: u16,
    lifecycle: BoardLifecycle,
    last_board_seq: Option<u16>,
    telemetry: Option<BoardTelemetry>,
    stats: SerialStats,
    started: Instant,
}

impl<P: Read + Write> SerialBoard<P> {
    /// A host side on `port`, which must read with a short timeout (a few ms).
    pub fn new(port: P, config: SerialConfig) -> Self {
        Self {
            port,
            config,
            decoder: RawStreamDecoder::new(),
            next_seq: 0,
            lifecycle: BoardLifecycle::Unconfigured,
            last_board_seq: None,
            telemetry: None,
            stats: SerialStats::default(),
            started: Instant::now(),
        }
    }

    /// The latest telemetry.
    pub fn telemetry(&self) -> Option<BoardTelemetry> {
        self.telemetry
    }

    /// Link statistics of the host side.
    pub fn stats(&self) -> SerialStats {
        self.stats
    }

    /// The framing's drop counts.
    pub fn framing_stats(&self) -> RawStats {
        self.decoder.stats()
    }

    /// Read whatever arrives for `duration` without sending anything (telemetry, Hellos).
    pub fn listen(&mut self, duration: Duration) -> Result<(), BoardError> {
        let until = Instant::now() + duration;
        while Instant::now() < until {
            self.receive(None)?;
        }
        Ok(())
    }

    /// Send a request and wait for its reply, retrying as configured.
    pub fn transact(
        &mut self,
        operation: &'static str,
        request: Request,
    ) -> Result<Reply, BoardError> {
        let seq = self.next_seq;
        self.next_seq = self.next_seq.wrapping_add(1);
        let (kind, payload) = request.encode();
        let t_us = self.started.elapsed().as_micros() as u64 as u32;
        let mut wire = [0u8; MAX_WIRE_LEN];
        let n = encode_raw_packet(
            &RawPacket {
                kind,
                seq,
                t_us,
                payload: &payload,
            },
            &mut wire,
        )
        .map_err(|e| BoardError::Link(e.to_string()))?;
        self.stats.requests += 1;
        for attempt in 0..=self.config.retries {
            if attempt > 0 {
                self.stats.retries += 1;
            }
            self.write(&wire[..n])?;
            let deadline = Instant::now() + self.config.reply_timeout;
            while Instant::now() < deadline {
                if let Some(reply) = self.receive(Some(seq))? {
                    self.stats.answered += 1;
                    return self.accept(operation, reply);
                }
            }
        }
        self.stats.unanswered += 1;
        self.lifecycle = BoardLifecycle::Error(Fault::CommunicationLost);
        Err(BoardError::NoAnswer {
            operation,
            timeout_ms: self.config.reply_timeout.as_millis() as u64,
            attempts: self.config.retries + 1,
        })
    }

    fn write(&mut self, bytes: &[u8]) -> Result<(), BoardError> {
        let result = self.port.write_all(bytes).and_then(|_| self.port.flush());
        result.map_err(|e| self.hung_up(&e))
    }

    fn hung_up(&mut self, e: &std::io::Error) -> BoardError {
        self.lifecycle = BoardLifecycle::Error(Fault::CommunicationLost);
        BoardError::Link(format!("the port failed (hang-up?): {e}"))
    }

    /// One read: handle every message that completes; the reply to `waiting_for`, if it
    /// came.
    fn receive(&mut self, waiting_for: Option<u16>) -> Result<Option<Reply>, BoardError> {
        let mut buf = [0u8; 512];
        let n = match self.port.read(&mut buf) {
            Ok(0) => return Err(self.hung_up(&std::io::Error::from(ErrorKind::UnexpectedEof))),
            Ok(n) => n,
            Err(e) if matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::WouldBlock) => {
                return Ok(None);
            }
            Err(e) => return Err(self.hung_up(&e)),
        };
        let mut packets = Vec::new();
        self.decoder
            .push(&buf[..n], |p| packets.push((p.seq, Reply::decode(&p))));
        let mut answer = None;
        for (seq, reply) in packets {
            let Ok(reply) = reply else {
                self.stats.malformed += 1;
                continue;
            };
            self.note_seq(seq, &reply);
            self.observe(&reply);
            if waiting_for.is_some() && reply.echo_seq() == waiting_for {
                answer = Some(reply);
            }
        }
        Ok(answer)
    }

    fn note_seq(&mut self, seq: u16, reply: &Reply) {
        if let (Some(previous), false) = (self.last_board_seq, matches!(reply, Reply::Hello { .. }))
        {
            self.stats.lost += u64::from(seq.wrapping_sub(previous).wrapping_sub(1));
        }
        self.last_board_seq = Some(seq);
    }

    /// Keep telemetry, notice reboots, follow the board's lifecycle.
    fn observe(&mut self, reply: &Reply) {
        match *reply {
            Reply::Hello { .. } => {
                self.stats.hellos += 1;
                // The first Hello may be the boot we connected to; any later one is a reboot.
                if self.stats.hellos > 1 || self.stats.answered > 0 {
                    self.lifecycle = BoardLifecycle::Error(Fault::Rebooted);
                }
                return;
            }
            Reply::Telemetry {
                lifecycle,
                last_host_seq,
                positions,
                statuses,
            } => {
                self.stats.telemetry += 1;
                self.telemetry = Some(BoardTelemetry {
                    received_at: Instant::now(),
                    lifecycle,
                    last_host_seq,
                    positions,
                    statuses: statuses.map(Status),
                });
            }
            Reply::Nak { .. } => self.stats.naks += 1,
            _ => {}
        }
        let rebooted = self.lifecycle == BoardLifecycle::Error(Fault::Rebooted);
        if let (Some(lifecycle), false) = (reply.lifecycle(), rebooted) {
            self.lifecycle = lifecycle;
        }
    }

    /// A reply to the request: a Nak becomes an error.
    fn accept(&mut self, operation: &'static str, reply: Reply) -> Result<Reply, BoardError> {
        let Reply::Nak {
            code, lifecycle, ..
        } = reply
        else {
            return Ok(reply);
        };
        Err(match (code, lifecycle) {
            (NakCode::Faulted, BoardLifecycle::Error(fault)) => BoardError::Faulted(fault),
            (NakCode::WrongState | NakCode::Faulted, state) => {
                BoardError::WrongState { operation, state }
            }
            (NakCode::Refused, _) => BoardError::Rejected {
                operation,
                reason: "refused by the LM628",
            },
            (NakCode::BadSetup, _) => BoardError::Rejected {
                operation,
                reason: "setup refused by the board",
            },
            (NakCode::Malformed, _) => BoardError::Rejected {
                operation,
                reason: "request malformed",
            },
        })
    }

    /// Refuse motion while the host knows the board rebooted or went silent.
    fn check_not_lost(&self) -> Result<(), BoardError> {
        match self.lifecycle {
            BoardLifecycle::Error(fault @ (Fault::Rebooted | Fault::CommunicationLost)) => {
                Err(BoardError::Faulted(fault))
            }
            _ => Ok(()),
        }
    }

    fn command(&mut self, operation: &'static str, request: Request) -> Result<(), BoardError> {
        self.check_not_lost()?;
        self.transact(operation, request).map(|_| ())
    }
}

impl<P: Read + Write> Board for SerialBoard<P> {
    fn lifecycle(&self) -> BoardLifecycle {
        self.lifecycle
    }

    fn configure(&mut self, setup: &BoardSetup) -> Result<(), BoardError> {
        setup.validate()?;
        self.command("configure", Request::Configure(*setup))
    }

    fn activate(&mut self) -> Result<(), BoardError> {
        self.command("activate", Request::Activate)
    }

    fn deactivate(&mut self) -> Result<(), BoardError> {
        self.command("deactivate", Request::Deactivate)
    }

    /// Recover is also the way back from a lost link or a reboot: if the board answers,
    /// the host takes the board's own state (Unconfigured after a reboot or a recover).
    fn recover(&mut self) -> Result<(), BoardError> {
        self.lifecycle = BoardLifecycle::Unconfigured;
        match self.transact("recover", Request::Recover)? {
            Reply::Ack { lifecycle, .. } => {
                self.lifecycle = lifecycle;
                Ok(())
            }
            other => Err(BoardError::Link(format!(
                "unexpected answer to recover: {other:?}"
            ))),
        }
    }

    fn load_filter(&mut self, axis: Axis, filter: PidFilter) -> Result<(), BoardError> {
        self.command("LFIL", Request::LoadFilter { axis, filter })
    }

    fn update_filter(&mut self, axes: AxisSet) -> Result<(), BoardError> {
        self.command("UDF", Request::UpdateFilter(axes))
    }

    fn load_trajectory(&mut self, axis: Axis, trajectory: Trajectory) -> Result<(), BoardError> {
        self.command("LTRJ", Request::LoadTrajectory { axis, trajectory })
    }

    fn start(&mut self, axes: AxisSet) -> Result<(), BoardError> {
        self.command("STT", Request::Start(axes))
    }

    /// Stops are sent even when the host believes the link lost: they are always safe.
    fn stop(&mut self, axes: AxisSet, kind: StopKind) -> Result<(), BoardError> {
        self.transact("stop", Request::Stop { axes, kind })
            .map(|_| ())
    }

    fn read_real_position(&mut self, axis: Axis) -> Result<i32, BoardError> {
        match self.transact("RDRP", Request::ReadPosition(axis))? {
            Reply::Position {
                axis: a, position, ..
            } if a == axis => Ok(position),
            other => Err(BoardError::Link(format!(
                "unexpected answer to RDRP: {other:?}"
            ))),
        }
    }

    fn read_status(&mut self, axis: Axis) -> Result<Status, BoardError> {
        match self.transact("RDSTAT", Request::ReadStatus(axis))? {
            Reply::AxisStatus {
                axis: a, status, ..
            } if a == axis => Ok(Status(status)),
            other => Err(BoardError::Link(format!(
                "unexpected answer to RDSTAT: {other:?}"
            ))),
        }
    }

    fn reset_interrupts(&mut self, axis: Axis, mask: u8) -> Result<(), BoardError> {
        self.command("RSTI", Request::ResetInterrupts { axis, mask })
    }

    fn set_breakpoint(&mut self, axis: Axis, breakpoint: Breakpoint) -> Result<(), BoardError> {
        self.command("SBPA/SBPR", Request::SetBreakpoint { axis, breakpoint })
    }

    fn define_home(&mut self, axis: Axis) -> Result<(), BoardError> {
        self.command("DFH", Request::DefineHome(axis))
    }

    fn home(&mut self, axes: AxisSet) -> Result<(), BoardError> {
        self.command("home", Request::Home(axes))
    }
}

impl<P: Read + Write> SerialBoard<P> {
    /// Ping: a request that only feeds the board's watchdog.
    pub fn ping(&mut self) -> Result<(), BoardError> {
        self.transact("ping", Request::Ping).map(|_| ())
    }
}
