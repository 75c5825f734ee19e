//! Scanner sessions in a recording: what `reorient scan --record` writes and what the
//! `replay:FILE` scanner backend reads back (docs/fixtures.md; the channel and the
//! metadata record are in docs/recording.md).
//!
//! A scanner recording is an ordinary session (the channels of [`Channel::ALL`] it has
//! data for declared, frames on `/tactile/frame`, `/tactile/bits` and, in raw mode,
//! `/tactile/raw`, each at `t` = the frame's host time) plus what a loop's telemetry does
//! not carry: the device's Hello as the metadata record [`DEVICE_RECORD`], and each
//! frame's device stamp (wire sequence number, device clock) on the optional channel
//! `/tactile/device`. [`scanner_frames`] rebuilds the scanner's frames from any session
//! with frames; a recording without the device's parts (`reorient run --record`, the
//! fixtures) gets the stand-ins documented there.

use std::collections::HashMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::RecordingError;
use super::channels::Channel;
use super::encode::log_time_ns;
use super::metadata::Metadata;
use super::reader::Session;
use super::writer::{RecordingSummary, SessionWriter};
use crate::scan::frame::packed;
use crate::scan::{Frame, Hello};
use crate::telemetry::Telemetry;

/// The metadata record holding the device's Hello.
pub const DEVICE_RECORD: &str = "device";

/// The device's Hello as the [`DEVICE_RECORD`] metadata record stores it, one field a key
/// (serde's remote derive for the sensor crate's `Hello`, which has no serde).
#[derive(Serialize, Deserialize)]
#[serde(remote = "Hello", deny_unknown_fields)]
struct HelloFields {
    firmware_major: u8,
    firmware_minor: u8,
    rows: u8,
    cols: u8,
    pitch_um: u16,
    max_rate_hz: u16,
    boot_count: u32,
}

/// The metadata of a scanner recording of the device that said `hello`, with `extra`
/// records (the command's settings, say) added.
pub fn scanner_metadata(hello: &Hello, extra: Metadata) -> Result<Metadata, String> {
    let fields = HelloFields::serialize(hello, serde_json::value::Serializer)
        .map_err(|e| format!("metadata {DEVICE_RECORD}: {e}"))?;
    extra.with_json(DEVICE_RECORD, &fields)
}

/// Writes a scanner's frames to a new recording, chunk by chunk (each chunk is flushed
/// whole: a crash loses at most the one being filled).
pub struct ScanRecorder {
    writer: SessionWriter<BufWriter<File>>,
}

impl ScanRecorder {
    /// A new recording at `path` of the device that said `hello`; `extra` metadata is
    /// stored beside the Hello. An existing file is refused unless `force`.
    pub fn create(
        path: impl AsRef<Path>,
        force: bool,
        hello: &Hello,
        extra: Metadata,
    ) -> Result<Self, RecordingError> {
        let path = path.as_ref();
        let metadata = scanner_metadata(hello, extra).map_err(|reason| RecordingError::Encode {
            path: path.display().to_string(),
            reason,
        })?;
        Ok(Self {
            writer: SessionWriter::create_with(path, force, &metadata, &[Channel::Device])?,
        })
    }

    /// Put the recording's log times on `clock` (the loop's by default).
    pub fn with_log_clock(mut self, clock: super::encode::LogClock) -> Self {
        self.writer.set_log_clock(clock);
        self
    }

    /// Append `frame`.
    pub fn write_frame(&mut self, frame: &Frame) -> Result<(), RecordingError> {
        self.writer.write_scan_frame(frame)
    }

    /// Close the recording (summary section and footer).
    pub fn finish(self) -> Result<RecordingSummary, RecordingError> {
        self.writer.finish(0).map(|(summary, _)| summary)
    }
}

/// A session's frames as a scanner delivered them.
#[derive(Debug, Clone, PartialEq)]
pub struct ScannerFrames {
    /// The recorded Hello, when the recording has the [`DEVICE_RECORD`] record.
    pub hello: Option<Hello>,
    /// The frames in time order.
    pub frames: Vec<Frame>,
    /// Frames that carry a recorded device stamp (the others got the stand-ins).
    pub stamped: usize,
}

/// The frames of `session` as [`Frame`]s: `host_time_s` is the record's `t`, the bits
/// packed as the wire's mode 0. `device_seq` and `device_time_s` come from the frame's
/// `/tactile/device` stamp (same sequence and log time); a frame without one (a
/// recording of `reorient run --record`, the fixtures) gets `device_seq` = `seq` mod 2¹⁶
/// and `device_time_s` = `t`. A [`DEVICE_RECORD`] that does not parse is an error.
pub fn scanner_frames(session: &Session, name: &str) -> Result<ScannerFrames, RecordingError> {
    let hello = match session.metadata.json(DEVICE_RECORD) {
        Some(value) => {
            Some(
                HelloFields::deserialize(value).map_err(|e| RecordingError::BadMessage {
                    path: name.to_owned(),
                    topic: format!("metadata `{DEVICE_RECORD}`"),
                    log_time_ns: 0,
                    reason: e.to_string(),
                })?,
            )
        }
        None => None,
    };
    let stamps: HashMap<(u64, u64), _> = session
        .device_stamps
        .iter()
        .map(|s| ((s.seq, log_time_ns(s.t)), s))
        .collect();
    let mut frames = Vec::new();
    let mut stamped = 0;
    for record in &session.records {
        let Telemetry::Frame(f) = record else {
            continue;
        };
        let stamp = stamps.get(&(f.seq, log_time_ns(f.t)));
        stamped += usize::from(stamp.is_some());
        frames.push(Frame {
            seq: f.seq,
            device_seq: stamp.map_or(f.seq as u16, |s| s.device_seq),
            device_time_s: stamp.map_or(f.t, |s| s.device_time_s),
            host_time_s: f.t,
            rows: f.rows,
            cols: f.cols,
            threshold: f.threshold,
            bits: packed(f.bits.iter().map(|&b| b != 0)),
            raw: f.raw.clone(),
        });
    }
    Ok(ScannerFrames {
        hello,
        frames,
        stamped,
    })
}
