//! Reading a recording back: [`read_session`] gives the telemetry records in time order
//! and the metadata, from a whole file or from one cut off by a crash.
//!
//! The reader walks the file's top-level records itself (opcode, length, body; the MCAP
//! framing) and lets the `mcap` crate parse each one and open each chunk. A chunk counts
//! only when it is whole and opens cleanly, so a cut-off file gives every record of every
//! complete chunk and reports where the damage starts and how many bytes were lost after
//! it. A frame whose parts (stamp, bits, raw levels) did not all survive is left out and
//! counted. Nothing here panics on any input: lengths are checked before slicing and a
//! chunk's stated size is bounded before anything is allocated for it.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use mcap::records::Record;
use serde::Serialize;

use super::RecordingError;
use super::channels::Channel;
use super::decode::Decoder;
use super::encode::DeviceStamp;
use super::metadata::{Metadata, REORIENT_RECORD};
use crate::telemetry::Telemetry;

/// The largest chunk (uncompressed) the reader opens; the writer's are about 256 KiB.
const MAX_CHUNK_BYTES: u64 = 64 * 1024 * 1024;

/// A recording, read back.
#[derive(Debug, Clone, PartialEq)]
pub struct Session {
    /// Every record recovered, in time order (records of the same time in the order they
    /// were recorded).
    pub records: Vec<Telemetry>,
    pub metadata: Metadata,
    /// The MCAP header's library (the program that wrote it) and profile.
    pub library: String,
    pub profile: String,
    /// Every channel in the file with its schema name and message count.
    pub channels: Vec<ChannelInfo>,
    /// Where the file was cut off or damaged, when it was.
    pub truncation: Option<Truncation>,
    /// Frames left out because some of their parts were lost.
    pub incomplete_frames: u64,
    /// The device's stamps of the frames, in time order, when the recording has the
    /// optional `/tactile/device` channel (`reorient scan --record`).
    pub device_stamps: Vec<DeviceStamp>,
}

/// A channel of the file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ChannelInfo {
    pub topic: String,
    pub schema: String,
    pub messages: u64,
}

/// What a damaged or cut-off file lost.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Truncation {
    /// Bytes read up to the end of the last whole record.
    pub valid_bytes: u64,
    /// Bytes of the file after it, unreadable.
    pub lost_bytes: u64,
    /// Chunks recovered whole.
    pub chunks: u64,
    /// What ended the reading.
    pub reason: String,
}

/// Read the recording at `path`.
pub fn read_session(path: impl AsRef<Path>) -> Result<Session, RecordingError> {
    let path = path.as_ref();
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => RecordingError::NotFound {
            path: shown.clone(),
        },
        _ => RecordingError::Io {
            path: shown.clone(),
            reason: e.to_string(),
        },
    })?;
    read_session_bytes(&bytes, &shown)
}

/// A message as it lies in the file.
struct RawMessage {
    channel_id: u16,
    sequence: u32,
    log_time: u64,
    data: Vec<u8>,
}

/// Everything the walk through the file found.
#[derive(Default)]
struct Scan {
    library: String,
    profile: String,
    schemas: HashMap<u16, String>,
    channels: BTreeMap<u16, (String, u16)>,
    messages: Vec<RawMessage>,
    metadata: Metadata,
    chunks: u64,
    footer: bool,
}

impl Scan {
    fn take(&mut self, record: Record<'_>) {
        match record {
            Record::Header(h) => {
                self.library = h.library;
                self.profile = h.profile;
            }
            Record::Schema { header, .. } => {
                self.schemas.insert(header.id, header.name);
            }
            Record::Channel(c) => {
                self.channels.insert(c.id, (c.topic, c.schema_id));
            }
            Record::Message { header, data } => self.messages.push(RawMessage {
                channel_id: header.channel_id,
                sequence: header.sequence,
                log_time: header.log_time,
                data: data.into_owned(),
            }),
            Record::Metadata(m) => self.metadata.insert(m.name, m.metadata),
            Record::Footer(_) => self.footer = true,
            _ => {}
        }
    }
}

/// Read a recording held in memory; `name` names it in errors.
pub fn read_session_bytes(bytes: &[u8], name: &str) -> Result<Session, RecordingError> {
    let magic = mcap::MAGIC;
    if bytes.len() < magic.len() || &bytes[..magic.len()] != magic {
        return Err(RecordingError::NotMcap {
            path: name.to_owned(),
            reason: if bytes.is_empty() {
                "the file is empty".into()
            } else {
                "it does not begin with the MCAP magic bytes".into()
            },
        });
    }
    let mut scan = Scan::default();
    let (end, damage) = walk(bytes, magic.len(), &mut scan);
    let truncation = damage.map(|reason| Truncation {
        valid_bytes: end as u64,
        lost_bytes: (bytes.len() - end) as u64,
        chunks: scan.chunks,
        reason,
    });
    assemble(scan, truncation, name)
}

/// Walk the records from `start`; the offset after the last whole record and, when the
/// walk stopped before the footer and closing magic, why.
fn walk(bytes: &[u8], start: usize, scan: &mut Scan) -> (usize, Option<String>) {
    let mut at = start;
    loop {
        if scan.footer {
            let rest = &bytes[at..];
            return if rest.starts_with(mcap::MAGIC) {
                (at + mcap::MAGIC.len(), None)
            } else {
                (
                    at,
                    Some("the closing magic bytes after the footer are missing".into()),
                )
            };
        }
        let rest = &bytes[at..];
        if rest.is_empty() {
            return (
                at,
                Some(format!(
                    "the file ends after {} whole chunks, without its footer (cut off while recording)",
                    scan.chunks
                )),
            );
        }
        let (op, body) = match split_record(rest) {
            Ok(r) => r,
            Err(e) => return (at, Some(format!("at byte {at}: {e} (cut off)"))),
        };
        let record = match mcap::parse_record(op, body) {
            Ok(r) => r,
            Err(e) => return (at, Some(format!("record 0x{op:02x} at byte {at}: {e}"))),
        };
        let taken = match record {
            Record::Chunk { header, data } => open_chunk(header, &data).map(|records| {
                for r in records {
                    scan.take(r);
                }
                scan.chunks += 1;
            }),
            other => {
                scan.take(other);
                Ok(())
            }
        };
        if let Err(e) = taken {
            return (at, Some(format!("chunk at byte {at}: {e}")));
        }
        at += 9 + body.len();
    }
}

/// The opcode and body of the record at the start of `bytes` (MCAP framing: opcode u8,
/// body length u64 little-endian, body), checked against what is there.
fn split_record(bytes: &[u8]) -> Result<(u8, &[u8]), String> {
    let Some((header, rest)) = bytes.split_first_chunk::<9>() else {
        return Err("a record header is cut off".into());
    };
    let op = header[0];
    let mut len = [0u8; 8];
    len.copy_from_slice(&header[1..]);
    let len = u64::from_le_bytes(len);
    if len > rest.len() as u64 {
        return Err(format!(
            "record 0x{op:02x} needs {len} bytes, {} are there",
            rest.len()
        ));
    }
    Ok((op, &rest[..len as usize]))
}

/// The records of a chunk, all or none. The chunk is opened here rather than by the
/// `mcap` crate's chunk reader, which trusts the record lengths inside a chunk and would
/// try to allocate whatever a damaged length says: the size is bounded, the data checked
/// against the chunk's CRC, and every inner length checked against what is there.
fn open_chunk(
    header: mcap::records::ChunkHeader,
    data: &[u8],
) -> Result<Vec<Record<'static>>, String> {
    let size = header.uncompressed_size;
    // zstd cannot expand data more than about 1000-fold in practice for these records;
    // anything claiming more is damage, and is refused before allocating for it.
    if size > MAX_CHUNK_BYTES || size > 4096 + 1024 * data.len() as u64 {
        return Err(format!(
            "it claims {size} bytes uncompressed from {} bytes",
            data.len()
        ));
    }
    let content = match header.compression.as_str() {
        "" => data.to_vec(),
        "zstd" => zstd::bulk::decompress(data, size as usize).map_err(|e| format!("zstd: {e}"))?,
        other => return Err(format!("compression `{other}` is not supported")),
    };
    if content.len() as u64 != size {
        return Err(format!(
            "{} bytes uncompressed, the header says {size}",
            content.len()
        ));
    }
    if header.uncompressed_crc != 0 && crc32fast::hash(&content) != header.uncompressed_crc {
        return Err("its CRC does not match".into());
    }
    let mut records = Vec::new();
    let mut at = 0;
    while at < content.len() {
        let (op, body) =
            split_record(&content[at..]).map_err(|e| format!("at byte {at} of the chunk: {e}"))?;
        let record = mcap::parse_record(op, body).map_err(|e| e.to_string())?;
        records.push(record.into_owned());
        at += 9 + body.len();
    }
    Ok(records)
}

fn assemble(
    scan: Scan,
    truncation: Option<Truncation>,
    name: &str,
) -> Result<Session, RecordingError> {
    let mut ours: HashMap<u16, Channel> = HashMap::new();
    let mut channels = Vec::new();
    for (&id, (topic, schema_id)) in &scan.channels {
        let schema = scan.schemas.get(schema_id).cloned().unwrap_or_default();
        if let Some(c) = Channel::of(topic, &schema) {
            ours.insert(id, c);
        }
        channels.push(ChannelInfo {
            topic: topic.clone(),
            schema,
            messages: scan.messages.iter().filter(|m| m.channel_id == id).count() as u64,
        });
    }
    // Channels are declared with their first message: a session of ours that recorded
    // nothing (its header's profile and its program record, but no channel) is empty,
    // not foreign.
    let empty_session = scan.channels.is_empty()
        && scan.profile == super::writer::PROFILE
        && scan.metadata.get(REORIENT_RECORD).is_some();
    if ours.is_empty() && !empty_session {
        if let Some(t) = &truncation
            && scan.channels.is_empty()
        {
            return Err(RecordingError::NothingRecovered {
                path: name.to_owned(),
                reason: t.reason.clone(),
            });
        }
        return Err(RecordingError::NotReorient {
            path: name.to_owned(),
            library: scan.library,
            topics: channels
                .iter()
                .map(|c| format!("{} ({})", c.topic, c.schema))
                .collect(),
        });
    }
    // Channels are declared with their first message, so any may be absent; but a
    // frame's pixels are on /tactile/bits, so frames without it are a broken file.
    let has = |c: Channel| ours.values().any(|o| *o == c);
    if has(Channel::Frame) && !has(Channel::Bits) {
        let missing = Channel::Bits;
        return Err(RecordingError::MissingChannel {
            path: name.to_owned(),
            topic: missing.topic().to_owned(),
            schema: missing.schema_name().to_owned(),
        });
    }
    let (records, incomplete_frames, device_stamps) = decode_messages(&scan, &ours, name)?;
    Ok(Session {
        records,
        metadata: scan.metadata,
        library: scan.library,
        profile: scan.profile,
        channels,
        truncation,
        incomplete_frames,
        device_stamps,
    })
}

/// The records of the messages, frames put together from their parts ([`Decoder`]), in
/// time order.
fn decode_messages(
    scan: &Scan,
    ours: &HashMap<u16, Channel>,
    name: &str,
) -> Result<(Vec<Telemetry>, u64, Vec<DeviceStamp>), RecordingError> {
    let bad = |m: &RawMessage, topic: &str, reason: String| RecordingError::BadMessage {
        path: name.to_owned(),
        topic: topic.to_owned(),
        log_time_ns: m.log_time,
        reason,
    };
    let mut decoder = Decoder::new();
    let mut records = Vec::new();
    let mut stamps = Vec::new();
    for m in &scan.messages {
        let Some(&channel) = ours.get(&m.channel_id) else {
            if scan.channels.contains_key(&m.channel_id) {
                // Another program's channel in the file: not ours to read.
                continue;
            }
            return Err(bad(
                m,
                "?",
                format!("channel {} was never declared", m.channel_id),
            ));
        };
        if channel == Channel::Device {
            let stamp: DeviceStamp = serde_json::from_slice(&m.data)
                .map_err(|e| bad(m, channel.topic(), e.to_string()))?;
            stamps.push(stamp);
            continue;
        }
        let key = (m.log_time, Some(m.sequence));
        match decoder.message(channel, key, &m.data) {
            Ok(record) => records.extend(record),
            Err(e) => return Err(bad(m, e.channel.topic(), e.reason)),
        }
    }
    records.sort_by(|a, b| a.time().total_cmp(&b.time()));
    stamps.sort_by(|a, b| a.t.total_cmp(&b.t));
    Ok((records, decoder.incomplete(), stamps))
}
