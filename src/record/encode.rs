//! Telemetry records to channel messages and back.
//!
//! Every record becomes one JSON message on its channel, except a frame, which becomes up
//! to three: its stamp on `/tactile/frame`, its bit image on `/tactile/bits` (mono8, 255
//! for a taxel in contact, so it shows as an image) and its raw levels on `/tactile/raw`
//! (mono8) when the device sent them. The three share the log time and the MCAP sequence
//! number (the frame's `seq`, modulo 2³²), which is how the reader puts them together.
//! A pose record also draws its overlay on `/tactile/pose_overlay`, and the truth, cycle,
//! plan and status records build the 3-D scene on `/tf` and `/scene` ([`super::scene`]).
//!
//! [`Encoder`] is the one encoding of the stream: the MCAP writer and the live server both
//! call [`Encoder::encode`], so a live client receives the recording's messages byte for
//! byte. It numbers each channel's messages and puts the log times on the clock chosen
//! ([`LogClock`]): the loop's own (deterministic: the same records give the same bytes) or
//! the wall clock (the default of the command line, so Foxglove's timeline shows when the
//! run happened). Either way the records' own `t` stay on the loop's clock, and every
//! `timestamp` of a `foxglove.*` message is its log time.

use base64::Engine;
use base64::engine::general_purpose::STANDARD as BASE64;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::channels::Channel;
use super::overlay::pose_overlay;
use super::scene::SceneBuilder;
use crate::telemetry::Telemetry;
use crate::telemetry::records::FrameRecord;

/// The image frame of the tactile channels: the pad frame S.
pub const PAD_FRAME_ID: &str = "pad";

/// One message to write.
#[derive(Debug, Clone, PartialEq)]
pub struct Encoded {
    pub channel: Channel,
    /// The MCAP sequence number: a frame's `seq` (mod 2³²) on its parts, which it ties
    /// together; the message's number on its channel otherwise.
    pub sequence: u32,
    pub log_time_ns: u64,
    pub data: Vec<u8>,
}

/// The `/tactile/frame` message.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameStamp {
    pub t: f64,
    pub seq: u64,
    pub rows: u8,
    pub cols: u8,
    pub threshold: u8,
    pub has_raw: bool,
}

/// The `/tactile/device` message: the device's stamp of a frame (`reorient scan
/// --record`), tied to the frame by log time and sequence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeviceStamp {
    /// The frame's `t` (the host's receive time).
    pub t: f64,
    pub seq: u64,
    /// The device's wire sequence number of the frame.
    pub device_seq: u16,
    /// When the device started the frame's scan, s on its clock.
    pub device_time_s: f64,
}

/// A `foxglove.RawImage` message.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RawImage {
    pub timestamp: FoxgloveTime,
    pub frame_id: String,
    pub width: u32,
    pub height: u32,
    pub encoding: String,
    pub step: u32,
    /// The pixels, base64 (Foxglove's JSON encoding of `bytes`).
    pub data: String,
}

/// Foxglove's `time`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FoxgloveTime {
    pub sec: u64,
    pub nsec: u32,
}

/// A record's time (s) as MCAP log time (ns); times before 0 are clamped to 0, which MCAP
/// cannot represent (the record's own `t` keeps the exact value).
pub fn log_time_ns(t: f64) -> u64 {
    if t.is_finite() && t > 0.0 {
        (t * 1e9).round() as u64
    } else {
        0
    }
}

/// A log time (ns) as Foxglove's `{sec, nsec}`.
pub fn foxglove_time(ns: u64) -> Value {
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

fn to_json<T: Serialize>(value: &T) -> Result<Vec<u8>, String> {
    serde_json::to_vec(value).map_err(|e| e.to_string())
}

/// The clock of the log times.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LogClock {
    /// The loop's clock: log time = the record's `t`.
    #[default]
    Loop,
    /// The wall clock: log time = `epoch_ns` (ns since the Unix epoch at the loop's
    /// t = 0) + the record's `t`. A lockstep run's loop time runs ahead of the wall, so
    /// its log times do too: their spacing is the loop's.
    Wall { epoch_ns: u64 },
}

impl LogClock {
    /// The wall clock with the loop's t = 0 now.
    pub fn wall_now() -> Self {
        let epoch_ns = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX));
        LogClock::Wall { epoch_ns }
    }
}

/// Telemetry records to channel messages: the recorder's and the live server's encoding.
#[derive(Debug, Clone, Default)]
pub struct Encoder {
    clock: LogClock,
    sequences: std::collections::BTreeMap<Channel, u32>,
    scene: SceneBuilder,
}

impl Encoder {
    pub fn new(clock: LogClock) -> Self {
        Self {
            clock,
            ..Self::default()
        }
    }

    /// The log time (ns) of loop time `t` (s); times before the clock's 0 are clamped to
    /// 0, which MCAP cannot go below (the record's own `t` keeps the exact value).
    pub fn log_time_ns(&self, t: f64) -> u64 {
        match self.clock {
            LogClock::Loop => log_time_ns(t),
            LogClock::Wall { epoch_ns } => {
                let t_ns = if t.is_finite() {
                    (t * 1e9).round() as i128
                } else {
                    0
                };
                (i128::from(epoch_ns) + t_ns).clamp(0, i128::from(u64::MAX)) as u64
            }
        }
    }

    /// The messages of one record, numbered.
    pub fn encode(&mut self, record: &Telemetry) -> Result<Vec<Encoded>, String> {
        let log_time_ns = self.log_time_ns(record.time());
        let stamp = foxglove_time(log_time_ns);
        let mut parts: Vec<(Channel, Option<u32>, Vec<u8>)> = match record {
            Telemetry::Frame(frame) => encode_frame(frame, log_time_ns)?,
            Telemetry::Pose(pose) => vec![
                (Channel::Pose, None, to_json(pose)?),
                (
                    Channel::PoseOverlay,
                    None,
                    to_json(&pose_overlay(pose, &stamp))?,
                ),
            ],
            Telemetry::Cycle(r) => vec![(Channel::Cycle, None, to_json(r)?)],
            Telemetry::Plan(r) => vec![(Channel::Plan, None, to_json(r)?)],
            Telemetry::Truth(r) => vec![(Channel::Truth, None, to_json(r)?)],
            Telemetry::Status(r) => vec![(Channel::Status, None, to_json(r)?)],
            Telemetry::Stopped(r) => vec![(Channel::Stopped, None, to_json(r)?)],
            Telemetry::Transit(r) => vec![(Channel::Transit, None, to_json(r)?)],
        };
        for (channel, value) in self.scene.messages(record, &stamp) {
            parts.push((channel, None, to_json(&value)?));
        }
        Ok(parts
            .into_iter()
            .map(|(channel, tied, data)| {
                let counter = self.sequences.entry(channel).or_insert(0);
                let sequence = tied.unwrap_or(*counter);
                *counter = counter.wrapping_add(1);
                Encoded {
                    channel,
                    sequence,
                    log_time_ns,
                    data,
                }
            })
            .collect())
    }
}

/// The messages of one record, on the loop's clock, numbered from 0 on each channel (a
/// fresh [`Encoder`]).
pub fn encode(record: &Telemetry) -> Result<Vec<Encoded>, String> {
    Encoder::new(LogClock::Loop).encode(record)
}

type Part = (Channel, Option<u32>, Vec<u8>);

fn encode_frame(frame: &FrameRecord, log_time_ns: u64) -> Result<Vec<Part>, String> {
    let taxels = usize::from(frame.rows) * usize::from(frame.cols);
    if frame.bits.len() != taxels || frame.raw.as_ref().is_some_and(|r| r.len() != taxels) {
        return Err(format!(
            "frame {}: {}×{} taxels but {} bits",
            frame.seq,
            frame.rows,
            frame.cols,
            frame.bits.len()
        ));
    }
    let sequence = Some(frame.seq as u32);
    let stamp = FrameStamp {
        t: frame.t,
        seq: frame.seq,
        rows: frame.rows,
        cols: frame.cols,
        threshold: frame.threshold,
        has_raw: frame.raw.is_some(),
    };
    let image = |pixels: &[u8]| RawImage {
        timestamp: FoxgloveTime {
            sec: log_time_ns / 1_000_000_000,
            nsec: (log_time_ns % 1_000_000_000) as u32,
        },
        frame_id: PAD_FRAME_ID.into(),
        width: u32::from(frame.cols),
        height: u32::from(frame.rows),
        encoding: "mono8".into(),
        step: u32::from(frame.cols),
        data: BASE64.encode(pixels),
    };
    let bits: Vec<u8> = frame
        .bits
        .iter()
        .map(|&b| if b != 0 { 255 } else { 0 })
        .collect();
    let mut out = vec![
        (Channel::Frame, sequence, to_json(&stamp)?),
        (Channel::Bits, sequence, to_json(&image(&bits))?),
    ];
    if let Some(raw) = &frame.raw {
        out.push((Channel::Raw, sequence, to_json(&image(raw))?));
    }
    Ok(out)
}

/// The pixels of a mono8 image of `rows` × `cols`, checked against the frame's stamp.
pub fn decode_image(data: &[u8], rows: u8, cols: u8) -> Result<Vec<u8>, String> {
    let image: RawImage = serde_json::from_slice(data).map_err(|e| e.to_string())?;
    if image.encoding != "mono8" {
        return Err(format!("encoding `{}`, expected mono8", image.encoding));
    }
    if (image.width, image.height) != (u32::from(cols), u32::from(rows)) {
        return Err(format!(
            "{}×{} pixels, the frame is {cols}×{rows}",
            image.width, image.height
        ));
    }
    let width = image.width as usize;
    let step = image.step as usize;
    if step < width {
        return Err(format!("step {step} is less than the width {width}"));
    }
    let bytes = BASE64
        .decode(image.data.as_bytes())
        .map_err(|e| format!("data is not base64: {e}"))?;
    if bytes.len() != step * usize::from(rows) {
        return Err(format!(
            "{} bytes of data, {rows} rows of {step} need {}",
            bytes.len(),
            step * usize::from(rows)
        ));
    }
    Ok(bytes
        .chunks(step.max(1))
        .flat_map(|row| row[..width].iter().copied())
        .collect())
}

/// A record from a message on one of the record channels (not the frame's parts or the
/// overlay).
pub fn decode_record(channel: Channel, data: &[u8]) -> Result<Option<Telemetry>, String> {
    fn parse<T: serde::de::DeserializeOwned>(data: &[u8]) -> Result<T, String> {
        serde_json::from_slice(data).map_err(|e| e.to_string())
    }
    Ok(Some(match channel {
        Channel::Pose => Telemetry::Pose(parse(data)?),
        Channel::Cycle => Telemetry::Cycle(parse(data)?),
        Channel::Plan => Telemetry::Plan(parse(data)?),
        Channel::Truth => Telemetry::Truth(parse(data)?),
        Channel::Status => Telemetry::Status(parse(data)?),
        Channel::Stopped => Telemetry::Stopped(parse(data)?),
        Channel::Transit => Telemetry::Transit(parse(data)?),
        Channel::Frame
        | Channel::Bits
        | Channel::Raw
        | Channel::PoseOverlay
        | Channel::Transforms
        | Channel::Scene
        | Channel::Device => {
            return Ok(None);
        }
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::channels::conforms;
    use crate::telemetry::StopReason;
    use crate::telemetry::records::{StatusRecord, StoppedRecord};

    #[test]
    fn a_raw_frame_is_three_messages_tied_by_sequence_and_time() {
        let frame = FrameRecord {
            t: 0.25,
            seq: 7,
            rows: 2,
            cols: 3,
            threshold: 27,
            bits: vec![0, 1, 0, 1, 1, 0],
            raw: Some(vec![3, 40, 5, 90, 30, 1]),
        };
        let out = encode(&Telemetry::Frame(frame.clone())).unwrap();
        let channels: Vec<Channel> = out.iter().map(|e| e.channel).collect();
        assert_eq!(channels, [Channel::Frame, Channel::Bits, Channel::Raw]);
        assert!(
            out.iter()
                .all(|e| e.sequence == 7 && e.log_time_ns == 250_000_000)
        );
        for e in &out {
            let value: Value = serde_json::from_slice(&e.data).unwrap();
            assert_eq!(conforms(&value, &e.channel.schema()), Ok(()), "{value}");
        }
        let bits = decode_image(&out[1].data, 2, 3).unwrap();
        assert_eq!(bits, [0, 255, 0, 255, 255, 0]);
        assert_eq!(
            decode_image(&out[2].data, 2, 3).unwrap(),
            frame.raw.unwrap()
        );
        assert!(
            decode_image(&out[2].data, 3, 2)
                .unwrap_err()
                .contains("pixels")
        );
    }

    #[test]
    fn records_conform_to_their_schemas() {
        let records = [
            Telemetry::Stopped(StoppedRecord {
                t: 2.0,
                reason: StopReason::TargetReached {
                    position_error_mm: 0.1,
                    angle_error_deg: 0.2,
                },
            }),
            Telemetry::Status(StatusRecord {
                t: 0.1,
                scanner: "sim: active".into(),
                board: "sim: active".into(),
                frames: 10,
                scan_rate_hz: 100.0,
                latency_median_s: None,
                latency_p99_s: Some(0.001),
                dropped_frames: 0,
                lost_frames: 0,
                paused: false,
                telemetry_dropped: 0,
            }),
        ];
        for record in records {
            let mut messages = encode(&record).unwrap().into_iter();
            let e = messages.next().unwrap();
            // A status record re-sends the scene too; those conform to theirs.
            for scene in messages {
                let value: Value = serde_json::from_slice(&scene.data).unwrap();
                assert_eq!(conforms(&value, &scene.channel.schema()), Ok(()), "{value}");
            }
            let value: Value = serde_json::from_slice(&e.data).unwrap();
            assert_eq!(conforms(&value, &e.channel.schema()), Ok(()), "{value}");
            assert_eq!(decode_record(e.channel, &e.data).unwrap(), Some(record));
        }
    }
}
