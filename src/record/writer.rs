//! The MCAP session writer: telemetry records to the channels of [`super::channels`],
//! in zstd-compressed chunks, with the session's metadata.
//!
//! Crash safety comes from the chunking. A chunk is assembled in memory and written whole
//! (the writer does not seek back into it), and a chunk is closed and flushed to the file
//! after at most [`CHUNK_BYTES`] of messages or [`CHUNK_SECONDS`] of recorded time, always
//! between two records. A recording cut off by a crash or a kill therefore ends in a whole
//! number of chunks plus at most one partial chunk, which the reader drops: it loses at
//! most the last second or so, and never half a frame. A channel and its schema are
//! declared in the chunk of the channel's first message, so a channel with no data is not
//! in the file and a whole chunk never refers to a channel declared after it.
//!
//! Chunk boundaries depend on the records only (their times and sizes), never on the wall
//! clock. With [`LogClock::Loop`] (the library's default) nothing in the file comes from
//! the wall clock, so the same records give the same bytes; the command line records on
//! [`LogClock::Wall`].

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};

use mcap::records::{MessageHeader, Metadata as McapMetadata};
use mcap::{Compression, WriteOptions};
use serde::Serialize;

use super::RecordingError;
use super::channels::{Channel, MESSAGE_ENCODING, SCHEMA_ENCODING};
use super::encode::{DeviceStamp, Encoder, LogClock};
use super::metadata::{Metadata, RECORDER_RECORD, REORIENT_RECORD};
use crate::scan::Frame;
use crate::telemetry::Telemetry;
use crate::telemetry::records::FrameRecord;

/// A chunk is closed once its messages pass this many bytes (uncompressed).
pub const CHUNK_BYTES: usize = 256 * 1024;
/// … or once it spans this much recorded time (s).
pub const CHUNK_SECONDS: f64 = 1.0;
/// The MCAP header's profile.
pub const PROFILE: &str = "reorient";

/// What a recording holds.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct RecordingSummary {
    /// The file, when written to one.
    pub path: Option<PathBuf>,
    /// Telemetry records written.
    pub records: u64,
    /// Messages written, by topic.
    pub messages: BTreeMap<String, u64>,
    /// Records the recorder lost by falling behind the loop.
    pub dropped: u64,
    /// Chunks closed.
    pub chunks: u64,
}

/// Writes one session.
pub struct SessionWriter<W: Write + Seek> {
    mcap: mcap::Writer<W>,
    /// The channels this recording may hold, and the MCAP id of those declared so far.
    allowed: Vec<Channel>,
    ids: BTreeMap<Channel, u16>,
    encoder: Encoder,
    /// Bytes of messages in the open chunk, and the time of its first record.
    pending_bytes: usize,
    chunk_opened_at: Option<f64>,
    summary: RecordingSummary,
    what: String,
}

impl SessionWriter<BufWriter<File>> {
    /// Start a recording at `path`. An existing file is refused unless `force`.
    pub fn create(
        path: impl AsRef<Path>,
        force: bool,
        metadata: &Metadata,
    ) -> Result<Self, RecordingError> {
        Self::create_with(path, force, metadata, &[])
    }

    /// [`Self::create`] declaring `extra` channels (of [`Channel::OPTIONAL`]) too.
    pub fn create_with(
        path: impl AsRef<Path>,
        force: bool,
        metadata: &Metadata,
        extra: &[Channel],
    ) -> Result<Self, RecordingError> {
        let path = path.as_ref();
        let shown = path.display().to_string();
        let opened = if force {
            File::create(path)
        } else {
            File::create_new(path)
        };
        let file = opened.map_err(|e| match e.kind() {
            std::io::ErrorKind::AlreadyExists => RecordingError::Exists {
                path: shown.clone(),
            },
            _ => RecordingError::Io {
                path: shown.clone(),
                reason: e.to_string(),
            },
        })?;
        let mut writer = Self::new_with(BufWriter::new(file), metadata, &shown, extra)?;
        writer.summary.path = Some(path.to_path_buf());
        Ok(writer)
    }
}

impl<W: Write + Seek> SessionWriter<W> {
    /// Start a recording on `out`; `what` names it in errors.
    pub fn new(out: W, metadata: &Metadata, what: &str) -> Result<Self, RecordingError> {
        Self::new_with(out, metadata, what, &[])
    }

    /// [`Self::new`] declaring `extra` channels (of [`Channel::OPTIONAL`]) too.
    pub fn new_with(
        out: W,
        metadata: &Metadata,
        what: &str,
        extra: &[Channel],
    ) -> Result<Self, RecordingError> {
        let options = WriteOptions::new()
            .profile(PROFILE)
            .library(format!("reorient {}", env!("CARGO_PKG_VERSION")))
            .compression(Some(Compression::Zstd))
            // One thread: the same bytes every time, and no pool beside the loop.
            .compression_threads(0)
            .chunk_size(None)
            .disable_seeking(true);
        let fail = mcap_error(what);
        let mcap = options.create(out).map_err(&fail)?;
        let mut writer = Self {
            mcap,
            allowed: Channel::ALL.iter().chain(extra).copied().collect(),
            ids: BTreeMap::new(),
            encoder: Encoder::new(LogClock::Loop),
            pending_bytes: 0,
            chunk_opened_at: None,
            summary: RecordingSummary::default(),
            what: what.to_owned(),
        };
        // The metadata record closes the chunk of schemas and channels first.
        writer.write_metadata(REORIENT_RECORD, &Metadata::program_record())?;
        for (name, map) in metadata.records() {
            writer.write_metadata(name, map)?;
        }
        writer.mcap.flush().map_err(&fail)?;
        writer.summary.chunks = 1;
        Ok(writer)
    }

    /// Put the log times on `clock` (before the first record).
    pub fn set_log_clock(&mut self, clock: LogClock) {
        self.encoder = Encoder::new(clock);
    }

    /// The MCAP id of `channel`, declaring it (and its schema) on first use.
    fn channel_id(&mut self, channel: Channel) -> Result<u16, RecordingError> {
        if let Some(&id) = self.ids.get(&channel) {
            return Ok(id);
        }
        if !self.allowed.contains(&channel) {
            return Err(RecordingError::Encode {
                path: self.what.clone(),
                reason: format!(
                    "the recording was created without the {} channel",
                    channel.topic()
                ),
            });
        }
        let fail = mcap_error(&self.what);
        let schema = serde_json::to_vec(&channel.schema()).map_err(|e| fail_text(&self.what, e))?;
        let schema_id = self
            .mcap
            .add_schema(channel.schema_name(), SCHEMA_ENCODING, &schema)
            .map_err(&fail)?;
        let id = self
            .mcap
            .add_channel(
                schema_id,
                channel.topic(),
                MESSAGE_ENCODING,
                &BTreeMap::new(),
            )
            .map_err(&fail)?;
        self.ids.insert(channel, id);
        Ok(id)
    }

    fn write_metadata(
        &mut self,
        name: &str,
        map: &BTreeMap<String, String>,
    ) -> Result<(), RecordingError> {
        self.mcap
            .write_metadata(&McapMetadata {
                name: name.to_owned(),
                metadata: map.clone(),
            })
            .map_err(mcap_error(&self.what))
    }

    /// Append one record; closes the chunk when it is full or old enough.
    pub fn write(&mut self, record: &Telemetry) -> Result<(), RecordingError> {
        let t = record.time();
        let messages = self
            .encoder
            .encode(record)
            .map_err(|e| RecordingError::Encode {
                path: self.what.clone(),
                reason: e,
            })?;
        for message in messages {
            let channel_id = self.channel_id(message.channel)?;
            let header = MessageHeader {
                channel_id,
                sequence: message.sequence,
                log_time: message.log_time_ns,
                publish_time: message.log_time_ns,
            };
            self.mcap
                .write_to_known_channel(&header, &message.data)
                .map_err(mcap_error(&self.what))?;
            self.pending_bytes += message.data.len();
            *self
                .summary
                .messages
                .entry(message.channel.topic().to_owned())
                .or_insert(0) += 1;
        }
        self.summary.records += 1;
        let opened = *self.chunk_opened_at.get_or_insert(t);
        if self.pending_bytes >= CHUNK_BYTES || t - opened >= CHUNK_SECONDS {
            self.close_chunk()?;
        }
        Ok(())
    }

    /// Append a frame as a scanner delivered it: its device stamp on `/tactile/device`,
    /// then the frame's record at `t` = its host time. The writer must have been created
    /// with [`Channel::Device`]. The stamp goes first so that the chunk, which may close
    /// after the record, never separates it from its frame.
    pub fn write_scan_frame(&mut self, frame: &Frame) -> Result<(), RecordingError> {
        let channel_id = self.channel_id(Channel::Device)?;
        let stamp = DeviceStamp {
            t: frame.host_time_s,
            seq: frame.seq,
            device_seq: frame.device_seq,
            device_time_s: frame.device_time_s,
        };
        let data = serde_json::to_vec(&stamp).map_err(|e| RecordingError::Encode {
            path: self.what.clone(),
            reason: e.to_string(),
        })?;
        let log_time = self.encoder.log_time_ns(frame.host_time_s);
        let header = MessageHeader {
            channel_id,
            sequence: frame.seq as u32,
            log_time,
            publish_time: log_time,
        };
        self.mcap
            .write_to_known_channel(&header, &data)
            .map_err(mcap_error(&self.what))?;
        self.pending_bytes += data.len();
        *self
            .summary
            .messages
            .entry(Channel::Device.topic().to_owned())
            .or_insert(0) += 1;
        self.write(&Telemetry::Frame(FrameRecord::of_frame(
            frame,
            frame.host_time_s,
        )))
    }

    /// Close the open chunk and flush it to the file.
    pub fn close_chunk(&mut self) -> Result<(), RecordingError> {
        if self.chunk_opened_at.take().is_some() {
            self.mcap.flush().map_err(mcap_error(&self.what))?;
            self.pending_bytes = 0;
            self.summary.chunks += 1;
        }
        Ok(())
    }

    /// The summary so far.
    pub fn summary(&self) -> &RecordingSummary {
        &self.summary
    }

    /// End the recording: the last chunk, a metadata record with the counts (`dropped`:
    /// records the recorder lost), the summary section and the footer.
    pub fn finish(mut self, dropped: u64) -> Result<(RecordingSummary, W), RecordingError> {
        self.close_chunk()?;
        self.summary.dropped = dropped;
        let counts = BTreeMap::from([
            ("records".to_owned(), self.summary.records.to_string()),
            ("dropped".to_owned(), dropped.to_string()),
        ]);
        self.write_metadata(RECORDER_RECORD, &counts)?;
        let fail = mcap_error(&self.what);
        self.mcap.finish().map_err(&fail)?;
        let mut out = self.mcap.into_inner();
        out.flush().map_err(|e| fail_text(&self.what, e))?;
        Ok((self.summary, out))
    }
}

fn mcap_error(what: &str) -> impl Fn(mcap::McapError) -> RecordingError + '_ {
    move |e| fail_text(what, e)
}

fn fail_text(what: &str, e: impl std::fmt::Display) -> RecordingError {
    RecordingError::Write {
        path: what.to_owned(),
        reason: e.to_string(),
    }
}
