//! Recording and replay: telemetry sessions in MCAP (docs/recording.md).
//!
//! - [`channels`]: the topics, schema names and JSON schemas (Foxglove's official
//!   `RawImage`, `ImageAnnotations`, `FrameTransform` and `SceneUpdate`, vendored in
//!   `schemas/`, for the tactile images, the pose overlay and the 3-D scene; `reorient.*`
//!   for the rest), shared by the recording and the live server;
//! - [`encode`]: telemetry records to channel messages; [`decode`]: messages back to
//!   records (frames put together from their parts), for the reader and a live client; [`overlay`] draws the
//!   pose on the image; [`scene`] builds the rig's transforms and scene in SI units;
//! - [`writer`]: the MCAP writer, chunked for crash safety; [`recorder`] runs it on its
//!   own thread from a telemetry subscription;
//! - [`metadata`]: the session's metadata records (config, calibration);
//! - [`reader`]: [`read_session`], tolerant of a file cut off mid-recording;
//! - [`scan`]: scanner sessions (`reorient scan --record`, the `replay:FILE` backend):
//!   the device's Hello and stamps beside the frames;
//! - [`reprocess`]: the pose and state estimation re-run on the recorded frames and
//!   compared with what was recorded.

pub mod channels;
pub mod decode;
pub mod encode;
pub mod metadata;
pub mod overlay;
pub mod reader;
pub mod recorder;
pub mod replay;
pub mod reprocess;
pub mod scan;
pub mod scene;
pub mod writer;

pub use channels::Channel;
pub use encode::{Encoder, LogClock};
pub use metadata::Metadata;
pub use reader::{ChannelInfo, Session, Truncation, read_session, read_session_bytes};
pub use recorder::{Recorder, RecorderHandle};
pub use scan::{ScanRecorder, ScannerFrames, scanner_frames};
pub use writer::{RecordingSummary, SessionWriter};

/// What went wrong with a recording, naming the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecordingError {
    #[error("{path}: the file exists; a recording is never overwritten without --force")]
    Exists { path: String },
    #[error("{path}: no such file")]
    NotFound { path: String },
    #[error("{path}: {reason}")]
    Io { path: String, reason: String },
    #[error("{path}: writing the recording: {reason}")]
    Write { path: String, reason: String },
    #[error("{path}: a record could not be encoded: {reason}")]
    Encode { path: String, reason: String },
    #[error("{path}: not an MCAP file: {reason}")]
    NotMcap { path: String, reason: String },
    #[error(
        "{path}: an MCAP file, but not a reorient recording (written by `{library}`; its channels: {})",
        if topics.is_empty() { "none".to_owned() } else { topics.join(", ") }
    )]
    NotReorient {
        path: String,
        library: String,
        topics: Vec<String>,
    },
    #[error("{path}: the recording has no channel {topic} ({schema})")]
    MissingChannel {
        path: String,
        topic: String,
        schema: String,
    },
    #[error("{path}: nothing could be recovered: {reason}")]
    NothingRecovered { path: String, reason: String },
    #[error("{path}: a message on {topic} at {log_time_ns} ns does not decode: {reason}")]
    BadMessage {
        path: String,
        topic: String,
        log_time_ns: u64,
        reason: String,
    },
    #[error("recorder: {0}")]
    Thread(String),
}

impl RecordingError {
    /// The error of opening or creating `path`.
    pub fn of_io(path: &str, e: &std::io::Error) -> Self {
        let path = path.to_owned();
        match e.kind() {
            std::io::ErrorKind::NotFound => RecordingError::NotFound { path },
            std::io::ErrorKind::AlreadyExists => RecordingError::Exists { path },
            _ => RecordingError::Io {
                path,
                reason: e.to_string(),
            },
        }
    }
}
