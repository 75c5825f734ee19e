//! The board link's messages (`docs/protocol.md`, "Board link"): request/acknowledge with
//! sequence numbers over the tactile protocol's framing, which is reused as is from
//! `reorient_sensor::protocol` (`0x00 | COBS(body) | 0x00`, the same 8-byte header and
//! CRC-32C trailer). This module owns only the board's type codes (0x20–0x3F) and their
//! payloads; all multi-byte fields are little-endian.
//!
//! Host → board: 0x20 Configure … 0x2F Ping, each answered by one reply carrying the
//! request's `seq` as `echo_seq`. Board → host: 0x30 Hello (at boot, seq 0), 0x31 Ack,
//! 0x32 Position, 0x33 AxisStatus, 0x34 Nak, 0x35 Telemetry (periodic).

use reorient_sensor::protocol::raw::RawPacket;

use super::BoardSetup;
use super::lifecycle::{BoardLifecycle, Fault};
use super::types::{Axis, AxisSet, Breakpoint, PidFilter, StopKind, Trajectory, TrajectoryMode};

/// Errors of parsing a board message.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BoardProtocolError {
    /// A type byte outside the board's codes.
    #[error("type {0:#04x} is not a board message")]
    UnknownType(u8),
    /// A payload of the wrong length for its type.
    #[error("payload of type {kind:#04x} is {actual} bytes, expected {expected}")]
    PayloadLength {
        kind: u8,
        expected: usize,
        actual: usize,
    },
    /// A field with a value outside its documented range.
    #[error("field `{field}` has value {value}, outside its range")]
    FieldRange { field: &'static str, value: u32 },
}

/// Type codes of the board link.
pub mod code {
    pub const CONFIGURE: u8 = 0x20;
    pub const ACTIVATE: u8 = 0x21;
    pub const DEACTIVATE: u8 = 0x22;
    pub const RECOVER: u8 = 0x23;
    pub const LOAD_FILTER: u8 = 0x24;
    pub const UPDATE_FILTER: u8 = 0x25;
    pub const LOAD_TRAJECTORY: u8 = 0x26;
    pub const START: u8 = 0x27;
    pub const STOP: u8 = 0x28;
    pub const READ_POSITION: u8 = 0x29;
    pub const READ_STATUS: u8 = 0x2A;
    pub const RESET_INTERRUPTS: u8 = 0x2B;
    pub const SET_BREAKPOINT: u8 = 0x2C;
    pub const DEFINE_HOME: u8 = 0x2D;
    pub const HOME: u8 = 0x2E;
    pub const PING: u8 = 0x2F;
    pub const HELLO: u8 = 0x30;
    pub const ACK: u8 = 0x31;
    pub const POSITION: u8 = 0x32;
    pub const AXIS_STATUS: u8 = 0x33;
    pub const NAK: u8 = 0x34;
    pub const TELEMETRY: u8 = 0x35;
}

/// LM628 trajectory control word bits (datasheet Table 6) used on the wire.
pub mod control {
    pub const FORWARD: u16 = 1 << 12;
    pub const VELOCITY_MODE: u16 = 1 << 11;
    pub const LOAD_ACCELERATION: u16 = 1 << 5;
    pub const LOAD_VELOCITY: u16 = 1 << 3;
    pub const LOAD_POSITION: u16 = 1 << 1;
}

/// A host → board request.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Request {
    Configure(BoardSetup),
    Activate,
    Deactivate,
    Recover,
    LoadFilter { axis: Axis, filter: PidFilter },
    UpdateFilter(AxisSet),
    LoadTrajectory { axis: Axis, trajectory: Trajectory },
    Start(AxisSet),
    Stop { axes: AxisSet, kind: StopKind },
    ReadPosition(Axis),
    ReadStatus(Axis),
    ResetInterrupts { axis: Axis, mask: u8 },
    SetBreakpoint { axis: Axis, breakpoint: Breakpoint },
    DefineHome(Axis),
    Home(AxisSet),
    Ping,
}

/// Why the board refused a request (Nak `code`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NakCode {
    /// 1: not allowed in the board's lifecycle state.
    WrongState = 1,
    /// 2: the board is in the error state.
    Faulted = 2,
    /// 3: the LM628 refused it (word out of range, STT after an acceleration change).
    Refused = 3,
    /// 4: the Configure payload is unusable.
    BadSetup = 4,
    /// 5: the payload did not parse (unknown type, wrong length, field out of range).
    Malformed = 5,
}

/// A board → host message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reply {
    /// Sent once at boot, with seq 0.
    Hello {
        boot_count: u32,
        sample_period_ns: u32,
    },
    /// The request `echo_seq` was carried out.
    Ack {
        echo_seq: u16,
        lifecycle: BoardLifecycle,
    },
    /// Answer to ReadPosition.
    Position {
        echo_seq: u16,
        lifecycle: BoardLifecycle,
        axis: Axis,
        position: i32,
    },
    /// Answer to ReadStatus.
    AxisStatus {
        echo_seq: u16,
        lifecycle: BoardLifecycle,
        axis: Axis,
        status: u8,
    },
    /// The request `echo_seq` was refused.
    Nak {
        echo_seq: u16,
        lifecycle: BoardLifecycle,
        code: NakCode,
    },
    /// Periodic: lifecycle, both axes' positions and status bytes, the last host seq seen.
    Telemetry {
        lifecycle: BoardLifecycle,
        last_host_seq: u16,
        positions: [i32; 2],
        statuses: [u8; 2],
    },
}

impl Reply {
    /// The request this reply answers, if it answers one.
    pub fn echo_seq(&self) -> Option<u16> {
        match self {
            Reply::Ack { echo_seq, .. }
            | Reply::Position { echo_seq, .. }
            | Reply::AxisStatus { echo_seq, .. }
            | Reply::Nak { echo_seq, .. } => Some(*echo_seq),
            Reply::Hello { .. } | Reply::Telemetry { .. } => None,
        }
    }

    /// The board's lifecycle as this reply reports it.
    pub fn lifecycle(&self) -> Option<BoardLifecycle> {
        match self {
            Reply::Ack { lifecycle, .. }
            | Reply::Position { lifecycle, .. }
            | Reply::AxisStatus { lifecycle, .. }
            | Reply::Nak { lifecycle, .. }
            | Reply::Telemetry { lifecycle, .. } => Some(*lifecycle),
            Reply::Hello { .. } => Some(BoardLifecycle::Unconfigured),
        }
    }
}

// ---- little-endian payload writing and reading ----

#[derive(Default)]
struct Out(Vec<u8>);

impl Out {
    fn u8(&mut self, v: u8) -> &mut Self {
        self.0.push(v);
        self
    }
    fn u16(&mut self, v: u16) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn u32(&mut self, v: u32) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn i32(&mut self, v: i32) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
}

struct In<'a> {
    kind: u8,
    bytes: &'a [u8],
    expected: usize,
}

impl<'a> In<'a> {
    /// A reader that insists on exactly `expected` payload bytes.
    fn exactly(packet: &RawPacket<'a>, expected: usize) -> Result<Self, BoardProtocolError> {
        if packet.payload.len() != expected {
            return Err(BoardProtocolError::PayloadLength {
                kind: packet.kind,
                expected,
                actual: packet.payload.len(),
            });
        }
        Ok(Self {
            kind: packet.kind,
            bytes: packet.payload,
            expected,
        })
    }
    fn take<const N: usize>(&mut self) -> Result<[u8; N], BoardProtocolError> {
        let short = BoardProtocolError::PayloadLength {
            kind: self.kind,
            expected: self.expected,
            actual: 0,
        };
        let (head, tail) = self.bytes.split_first_chunk::<N>().ok_or(short)?;
        self.bytes = tail;
        Ok(*head)
    }
    fn u8(&mut self) -> Result<u8, BoardProtocolError> {
        Ok(self.take::<1>()?[0])
    }
    fn u16(&mut self) -> Result<u16, BoardProtocolError> {
        Ok(u16::from_le_bytes(self.take()?))
    }
    fn u32(&mut self) -> Result<u32, BoardProtocolError> {
        Ok(u32::from_le_bytes(self.take()?))
    }
    fn i32(&mut self) -> Result<i32, BoardProtocolError> {
        Ok(i32::from_le_bytes(self.take()?))
    }
    fn axis(&mut self) -> Result<Axis, BoardProtocolError> {
        let v = self.u8()?;
        Axis::from_index(v).ok_or(BoardProtocolError::FieldRange {
            field: "axis",
            value: v.into(),
        })
    }
    fn axes(&mut self) -> Result<AxisSet, BoardProtocolError> {
        let v = self.u8()?;
        if v & !AxisSet::BOTH.0 != 0 {
            return Err(BoardProtocolError::FieldRange {
                field: "axes",
                value: v.into(),
            });
        }
        Ok(AxisSet(v))
    }
    fn lifecycle(&mut self) -> Result<BoardLifecycle, BoardProtocolError> {
        let (state, fault) = (self.u8()?, self.u8()?);
        lifecycle_from_bytes(state, fault)
    }
    fn filter(&mut self) -> Result<PidFilter, BoardProtocolError> {
        Ok(PidFilter {
            kp: self.u16()?,
            ki: self.u16()?,
            kd: self.u16()?,
            il: self.u16()?,
            derivative_interval: self.u8()?,
        })
    }
}

/// Filter bytes on the wire: kp, ki, kd, il (u16), derivative interval (u8).
const FILTER_LEN: usize = 9;

fn write_filter(out: &mut Out, f: &PidFilter) {
    out.u16(f.kp)
        .u16(f.ki)
        .u16(f.kd)
        .u16(f.il)
        .u8(f.derivative_interval);
}

fn lifecycle_bytes(l: BoardLifecycle) -> [u8; 2] {
    match l {
        BoardLifecycle::Unconfigured => [0, 0],
        BoardLifecycle::Inactive => [1, 0],
        BoardLifecycle::Active => [2, 0],
        BoardLifecycle::Error(f) => [
            3,
            match f {
                Fault::WatchdogExpired => 1,
                Fault::ExcessivePositionError => 2,
                Fault::CommunicationLost => 3,
                Fault::Rebooted => 4,
            },
        ],
    }
}

fn lifecycle_from_bytes(state: u8, fault: u8) -> Result<BoardLifecycle, BoardProtocolError> {
    let fault = match fault {
        0 => None,
        1 => Some(Fault::WatchdogExpired),
        2 => Some(Fault::ExcessivePositionError),
        3 => Some(Fault::CommunicationLost),
        4 => Some(Fault::Rebooted),
        v => {
            return Err(BoardProtocolError::FieldRange {
                field: "fault",
                value: v.into(),
            });
        }
    };
    match (state, fault) {
        (0, None) => Ok(BoardLifecycle::Unconfigured),
        (1, None) => Ok(BoardLifecycle::Inactive),
        (2, None) => Ok(BoardLifecycle::Active),
        (3, Some(f)) => Ok(BoardLifecycle::Error(f)),
        _ => Err(BoardProtocolError::FieldRange {
            field: "state",
            value: state.into(),
        }),
    }
}

fn stop_byte(kind: StopKind) -> u8 {
    match kind {
        StopKind::Smooth => 0,
        StopKind::Abrupt => 1,
        StopKind::MotorOff => 2,
    }
}

/// The control word for a trajectory load.
pub fn control_word(t: &Trajectory) -> u16 {
    let mut word = 0;
    if let TrajectoryMode::Velocity { forward } = t.mode {
        word |= control::VELOCITY_MODE;
        if forward {
            word |= control::FORWARD;
        }
    }
    if t.acceleration.is_some() {
        word |= control::LOAD_ACCELERATION;
    }
    if t.velocity.is_some() {
        word |= control::LOAD_VELOCITY;
    }
    if t.position.is_some() {
        word |= control::LOAD_POSITION;
    }
    word
}

impl Request {
    /// Type code and payload.
    pub fn encode(&self) -> (u8, Vec<u8>) {
        let mut out = Out::default();
        let kind = match self {
            Request::Configure(s) => {
                for i in 0..2 {
                    write_filter(&mut out, &s.filters[i]);
                    out.u32(s.acceleration[i]).u32(s.home_velocity[i]);
                }
                let watchdog_us = (s.watchdog_timeout * 1e6)
                    .round()
                    .clamp(0.0, f64::from(u32::MAX)) as u32;
                out.u16(s.position_error_limit).u32(watchdog_us);
                code::CONFIGURE
            }
            Request::Activate => code::ACTIVATE,
            Request::Deactivate => code::DEACTIVATE,
            Request::Recover => code::RECOVER,
            Request::LoadFilter { axis, filter } => {
                out.u8(axis.index() as u8);
                write_filter(&mut out, filter);
                code::LOAD_FILTER
            }
            Request::UpdateFilter(axes) => {
                out.u8(axes.0);
                code::UPDATE_FILTER
            }
            Request::LoadTrajectory { axis, trajectory } => {
                out.u8(axis.index() as u8)
                    .u16(control_word(trajectory))
                    .u32(trajectory.acceleration.unwrap_or(0))
                    .u32(trajectory.velocity.unwrap_or(0))
                    .i32(trajectory.position.unwrap_or(0));
                code::LOAD_TRAJECTORY
            }
            Request::Start(axes) => {
                out.u8(axes.0);
                code::START
            }
            Request::Stop { axes, kind } => {
                out.u8(axes.0).u8(stop_byte(*kind));
                code::STOP
            }
            Request::ReadPosition(axis) => {
                out.u8(axis.index() as u8);
                code::READ_POSITION
            }
            Request::ReadStatus(axis) => {
                out.u8(axis.index() as u8);
                code::READ_STATUS
            }
            Request::ResetInterrupts { axis, mask } => {
                out.u8(axis.index() as u8).u8(*mask);
                code::RESET_INTERRUPTS
            }
            Request::SetBreakpoint { axis, breakpoint } => {
                let (relative, at) = match breakpoint {
                    Breakpoint::Absolute(p) => (0, *p),
                    Breakpoint::Relative(p) => (1, *p),
                };
                out.u8(axis.index() as u8).u8(relative).i32(at);
                code::SET_BREAKPOINT
            }
            Request::DefineHome(axis) => {
                out.u8(axis.index() as u8);
                code::DEFINE_HOME
            }
            Request::Home(axes) => {
                out.u8(axes.0);
                code::HOME
            }
            Request::Ping => code::PING,
        };
        (kind, out.0)
    }

    /// Parse a request from a packet that passed its CRC.
    pub fn decode(packet: &RawPacket<'_>) -> Result<Self, BoardProtocolError> {
        let r = |n| In::exactly(packet, n);
        Ok(match packet.kind {
            code::CONFIGURE => {
                let mut i = r(2 * (FILTER_LEN + 8) + 6)?;
                let mut s = BoardSetup::default();
                for axis in 0..2 {
                    s.filters[axis] = i.filter()?;
                    s.acceleration[axis] = i.u32()?;
                    s.home_velocity[axis] = i.u32()?;
                }
                s.position_error_limit = i.u16()?;
                s.watchdog_timeout = f64::from(i.u32()?) / 1e6;
                Request::Configure(s)
            }
            code::ACTIVATE => r(0).map(|_| Request::Activate)?,
            code::DEACTIVATE => r(0).map(|_| Request::Deactivate)?,
            code::RECOVER => r(0).map(|_| Request::Recover)?,
            code::PING => r(0).map(|_| Request::Ping)?,
            code::LOAD_FILTER => {
                let mut i = r(1 + FILTER_LEN)?;
                Request::LoadFilter {
                    axis: i.axis()?,
                    filter: i.filter()?,
                }
            }
            code::UPDATE_FILTER => Request::UpdateFilter(r(1)?.axes()?),
            code::LOAD_TRAJECTORY => {
                let mut i = r(15)?;
                let axis = i.axis()?;
                let word = i.u16()?;
                let (acceleration, velocity, position) = (i.u32()?, i.u32()?, i.i32()?);
                let mode = if word & control::VELOCITY_MODE != 0 {
                    TrajectoryMode::Velocity {
                        forward: word & control::FORWARD != 0,
                    }
                } else {
                    TrajectoryMode::Position
                };
                let flag = |bit: u16| word & bit != 0;
                Request::LoadTrajectory {
                    axis,
                    trajectory: Trajectory {
                        mode,
                        acceleration: flag(control::LOAD_ACCELERATION).then_some(acceleration),
                        velocity: flag(control::LOAD_VELOCITY).then_some(velocity),
                        position: flag(control::LOAD_POSITION).then_some(position),
                    },
                }
            }
            code::START => Request::Start(r(1)?.axes()?),
            code::STOP => {
                let mut i = r(2)?;
                let axes = i.axes()?;
                let kind = match i.u8()? {
                    0 => StopKind::Smooth,
                    1 => StopKind::Abrupt,
                    2 => StopKind::MotorOff,
                    v => {
                        return Err(BoardProtocolError::FieldRange {
                            field: "stop kind",
                            value: v.into(),
                        });
                    }
                };
                Request::Stop { axes, kind }
            }
            code::READ_POSITION => Request::ReadPosition(r(1)?.axis()?),
            code::READ_STATUS => Request::ReadStatus(r(1)?.axis()?),
            code::RESET_INTERRUPTS => {
                let mut i = r(2)?;
                Request::ResetInterrupts {
                    axis: i.axis()?,
                    mask: i.u8()?,
                }
            }
            code::SET_BREAKPOINT => {
                let mut i = r(6)?;
                let axis = i.axis()?;
                let breakpoint = match (i.u8()?, i.i32()?) {
                    (0, p) => Breakpoint::Absolute(p),
                    (1, p) => Breakpoint::Relative(p),
                    (v, _) => {
                        return Err(BoardProtocolError::FieldRange {
                            field: "relative",
                            value: v.into(),
                        });
                    }
                };
                Request::SetBreakpoint { axis, breakpoint }
            }
            code::DEFINE_HOME => Request::DefineHome(r(1)?.axis()?),
            code::HOME => Request::Home(r(1)?.axes()?),
            other => return Err(BoardProtocolError::UnknownType(other)),
        })
    }
}

impl Reply {
    /// Type code and payload.
    pub fn encode(&self) -> (u8, Vec<u8>) {
        let mut out = Out::default();
        let life = |out: &mut Out, l: BoardLifecycle| {
            let [s, f] = lifecycle_bytes(l);
            out.u8(s).u8(f);
        };
        let kind = match self {
            Reply::Hello {
                boot_count,
                sample_period_ns,
            } => {
                out.u32(*boot_count).u32(*sample_period_ns);
                code::HELLO
            }
            Reply::Ack {
                echo_seq,
                lifecycle,
            } => {
                out.u16(*echo_seq);
                life(&mut out, *lifecycle);
                code::ACK
            }
            Reply::Position {
                echo_seq,
                lifecycle,
                axis,
                position,
            } => {
                out.u16(*echo_seq);
                life(&mut out, *lifecycle);
                out.u8(axis.index() as u8).i32(*position);
                code::POSITION
            }
            Reply::AxisStatus {
                echo_seq,
                lifecycle,
                axis,
                status,
            } => {
                out.u16(*echo_seq);
                life(&mut out, *lifecycle);
                out.u8(axis.index() as u8).u8(*status);
                code::AXIS_STATUS
            }
            Reply::Nak {
                echo_seq,
                lifecycle,
                code,
            } => {
                out.u16(*echo_seq);
                life(&mut out, *lifecycle);
                out.u8(*code as u8);
                code::NAK
            }
            Reply::Telemetry {
                lifecycle,
                last_host_seq,
                positions,
                statuses,
            } => {
                life(&mut out, *lifecycle);
                out.u16(*last_host_seq)
                    .i32(positions[0])
                    .i32(positions[1])
                    .u8(statuses[0])
                    .u8(statuses[1]);
                code::TELEMETRY
            }
        };
        (kind, out.0)
    }

    /// Parse a reply from a packet that passed its CRC.
    pub fn decode(packet: &RawPacket<'_>) -> Result<Self, BoardProtocolError> {
        let r = |n| In::exactly(packet, n);
        Ok(match packet.kind {
            code::HELLO => {
                let mut i = r(8)?;
                Reply::Hello {
                    boot_count: i.u32()?,
                    sample_period_ns: i.u32()?,
                }
            }
            code::ACK => {
                let mut i = r(4)?;
                Reply::Ack {
                    echo_seq: i.u16()?,
                    lifecycle: i.lifecycle()?,
                }
            }
            code::POSITION => {
                let mut i = r(9)?;
                Reply::Position {
                    echo_seq: i.u16()?,
                    lifecycle: i.lifecycle()?,
                    axis: i.axis()?,
                    position: i.i32()?,
                }
            }
            code::AXIS_STATUS => {
                let mut i = r(6)?;
                Reply::AxisStatus {
                    echo_seq: i.u16()?,
                    lifecycle: i.lifecycle()?,
                    axis: i.axis()?,
                    status: i.u8()?,
                }
            }
            code::NAK => {
                let mut i = r(5)?;
                let (echo_seq, lifecycle) = (i.u16()?, i.lifecycle()?);
                let code = match i.u8()? {
                    1 => NakCode::WrongState,
                    2 => NakCode::Faulted,
                    3 => NakCode::Refused,
                    4 => NakCode::BadSetup,
                    5 => NakCode::Malformed,
                    v => {
                        return Err(BoardProtocolError::FieldRange {
                            field: "nak code",
                            value: v.into(),
                        });
                    }
                };
                Reply::Nak {
                    echo_seq,
                    lifecycle,
                    code,
                }
            }
            code::TELEMETRY => {
                let mut i = r(14)?;
                Reply::Telemetry {
                    lifecycle: i.lifecycle()?,
                    last_host_seq: i.u16()?,
                    positions: [i.i32()?, i.i32()?],
                    statuses: [i.u8()?, i.u8()?],
                }
            }
            other => return Err(BoardProtocolError::UnknownType(other)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn packet(kind: u8, payload: &[u8]) -> RawPacket<'_> {
        RawPacket {
            kind,
            seq: 3,
            t_us: 9,
            payload,
        }
    }

    #[test]
    fn every_request_round_trips() {
        let requests = [
            Request::Configure(BoardSetup::default()),
            Request::Activate,
            Request::Deactivate,
            Request::Recover,
            Request::LoadFilter {
                axis: Axis::Prismatic,
                filter: PidFilter::default(),
            },
            Request::UpdateFilter(AxisSet::BOTH),
            Request::LoadTrajectory {
                axis: Axis::Revolute,
                trajectory: Trajectory::velocity(123_456, false),
            },
            Request::LoadTrajectory {
                axis: Axis::Prismatic,
                trajectory: Trajectory {
                    mode: TrajectoryMode::Position,
                    acceleration: Some(7),
                    velocity: None,
                    position: Some(-42),
                },
            },
            Request::Start(AxisSet::only(Axis::Prismatic)),
            Request::Stop {
                axes: AxisSet::BOTH,
                kind: StopKind::MotorOff,
            },
            Request::ReadPosition(Axis::Revolute),
            Request::ReadStatus(Axis::Prismatic),
            Request::ResetInterrupts {
                axis: Axis::Revolute,
                mask: 0x40,
            },
            Request::SetBreakpoint {
                axis: Axis::Prismatic,
                breakpoint: Breakpoint::Relative(-8000),
            },
            Request::DefineHome(Axis::Prismatic),
            Request::Home(AxisSet::BOTH),
            Request::Ping,
        ];
        for request in requests {
            let (kind, payload) = request.encode();
            assert!((0x20..=0x2F).contains(&kind));
            assert_eq!(Request::decode(&packet(kind, &payload)).unwrap(), request);
        }
    }

    #[test]
    fn every_reply_round_trips() {
        let replies = [
            Reply::Hello {
                boot_count: 2,
                sample_period_ns: 256_000,
            },
            Reply::Ack {
                echo_seq: 65535,
                lifecycle: BoardLifecycle::Active,
            },
            Reply::Position {
                echo_seq: 1,
                lifecycle: BoardLifecycle::Inactive,
                axis: Axis::Prismatic,
                position: -123_456,
            },
            Reply::AxisStatus {
                echo_seq: 2,
                lifecycle: BoardLifecycle::Error(Fault::WatchdogExpired),
                axis: Axis::Revolute,
                status: 0x84,
            },
            Reply::Nak {
                echo_seq: 3,
                lifecycle: BoardLifecycle::Unconfigured,
                code: NakCode::WrongState,
            },
            Reply::Telemetry {
                lifecycle: BoardLifecycle::Error(Fault::ExcessivePositionError),
                last_host_seq: 9,
                positions: [5, -6],
                statuses: [0x84, 0x04],
            },
        ];
        for reply in replies {
            let (kind, payload) = reply.encode();
            assert!((0x30..=0x3F).contains(&kind));
            assert_eq!(Reply::decode(&packet(kind, &payload)).unwrap(), reply);
        }
    }

    #[test]
    fn malformed_payloads_are_refused() {
        assert!(matches!(
            Request::decode(&packet(code::START, &[])),
            Err(BoardProtocolError::PayloadLength { .. })
        ));
        assert!(matches!(
            Request::decode(&packet(code::START, &[4])),
            Err(BoardProtocolError::FieldRange { .. })
        ));
        assert!(matches!(
            Request::decode(&packet(code::READ_POSITION, &[2])),
            Err(BoardProtocolError::FieldRange { .. })
        ));
        assert!(matches!(
            Request::decode(&packet(0x10, &[])),
            Err(BoardProtocolError::UnknownType(0x10))
        ));
        assert!(matches!(
            Reply::decode(&packet(code::ACK, &[0, 0, 7, 0])),
            Err(BoardProtocolError::FieldRange { .. })
        ));
    }
}

#[cfg(test)]
mod doc_examples {
    //! The wire examples of `docs/protocol.md` ("Board link"), byte for byte. The expected
    //! bytes were computed independently of this crate (a bitwise CRC-32C with polynomial
    //! 0x82F63B78 reflected, checked on "123456789", and a textbook COBS, in Python).
    use super::*;
    use crate::arm::board::types::Trajectory;
    use reorient_sensor::protocol::MAX_WIRE_LEN;
    use reorient_sensor::protocol::raw::encode_raw_packet;

    fn wire(seq: u16, t_us: u32, kind: u8, payload: &[u8]) -> String {
        let mut out = [0u8; MAX_WIRE_LEN];
        let packet = RawPacket {
            kind,
            seq,
            t_us,
            payload,
        };
        let n = encode_raw_packet(&packet, &mut out).unwrap();
        out[..n]
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect::<Vec<_>>()
            .join(" ")
    }

    #[test]
    fn load_trajectory_and_ack_examples() {
        // The example's velocity word is the units' for 5 mm/s on the default prismatic
        // axis (2000 counts/rev, 10 TPI, 256 µs): 3937.0 counts/s · 256 µs · 2^16.
        let units = crate::arm::units::CountConversion::default();
        let word = units
            .velocity_word(5.0 * units.prismatic_counts_per_mm())
            .unwrap();
        assert_eq!(word, 66_052);
        let doc = include_str!("../../../docs/protocol.md");
        assert!(
            doc.contains("velocity word\n66052 (5 mm/s"),
            "docs/protocol.md"
        );
        let (kind, payload) = Request::LoadTrajectory {
            axis: Axis::Prismatic,
            trajectory: Trajectory::velocity(word, true),
        }
        .encode();
        assert_eq!(
            wire(7, 70_000, kind, &payload),
            "00 04 01 26 07 04 70 11 01 04 01 08 18 01 01 01 04 04 02 01 01 01 01 01 05 e7 ba 32 99 00"
        );
        let (kind, payload) = Reply::Ack {
            echo_seq: 7,
            lifecycle: BoardLifecycle::Active,
        }
        .encode();
        assert_eq!(
            wire(12, 70_400, kind, &payload),
            "00 04 01 31 0c 01 03 13 01 02 07 02 02 05 5d a3 4d fb 00"
        );
    }
}
