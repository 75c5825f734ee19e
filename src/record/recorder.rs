//! The recorder: a thread that writes the telemetry stream to a recording while the loop
//! runs. It observes like the dashboard does — it never sits in the control path — and a
//! recorder that falls behind loses the oldest records, which the summary counts.
//!
//! ```no_run
//! # use reorient::record::{Metadata, Recorder};
//! # use reorient::runtime::lockstep::PegSim;
//! # use reorient::runtime::scenario::Scenario;
//! let mut sim = PegSim::new(Scenario::default()).unwrap();
//! let recorder = Recorder::create("run.mcap", false, &Metadata::new()).unwrap();
//! let handle = recorder.spawn(sim.telemetry.subscribe(4096)).unwrap();
//! sim.run();
//! drop(sim); // the stream ends
//! let summary = handle.wait().unwrap();
//! ```

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::thread::JoinHandle;

use crossbeam_channel::{Receiver, Sender, bounded, select};

use super::RecordingError;
use super::metadata::Metadata;
use super::writer::{RecordingSummary, SessionWriter};
use crate::telemetry::{Telemetry, TelemetrySubscriber};

/// A recording opened and waiting for its stream.
pub struct Recorder {
    writer: SessionWriter<BufWriter<File>>,
}

impl Recorder {
    /// Open a new recording at `path` with `metadata` (`config`, `calibration`, ...). An
    /// existing file is refused unless `force`.
    pub fn create(
        path: impl AsRef<Path>,
        force: bool,
        metadata: &Metadata,
    ) -> Result<Self, RecordingError> {
        Ok(Self {
            writer: SessionWriter::create(path, force, metadata)?,
        })
    }

    /// Put the recording's log times on `clock` (the loop's by default).
    pub fn with_log_clock(mut self, clock: super::encode::LogClock) -> Self {
        self.writer.set_log_clock(clock);
        self
    }

    /// Write `records` now, before the stream: the latched records a recording begun
    /// mid-run needs (the plan in force).
    pub fn with_latched(mut self, records: &[Telemetry]) -> Result<Self, RecordingError> {
        for r in records {
            self.writer.write(r)?;
        }
        Ok(self)
    }

    /// Write everything `subscriber` receives, on a new thread.
    pub fn spawn(
        self,
        subscriber: TelemetrySubscriber<Telemetry>,
    ) -> Result<RecorderHandle, RecordingError> {
        let (stop, stopped) = bounded(1);
        let join = std::thread::Builder::new()
            .name("reorient-recorder".into())
            .spawn(move || record(self.writer, &subscriber, &stopped))
            .map_err(|e| RecordingError::Thread(format!("cannot start the recorder: {e}")))?;
        Ok(RecorderHandle { stop, join })
    }
}

/// The running recorder.
pub struct RecorderHandle {
    stop: Sender<()>,
    join: JoinHandle<Result<RecordingSummary, RecordingError>>,
}

impl RecorderHandle {
    /// Stop now: the records already waiting are written, then the file is closed.
    pub fn finish(self) -> Result<RecordingSummary, RecordingError> {
        let _ = self.stop.send(());
        join(self.join)
    }

    /// Record until the stream ends (the loop and its telemetry bus are gone), then close
    /// the file.
    pub fn wait(self) -> Result<RecordingSummary, RecordingError> {
        let Self { stop, join: handle } = self;
        let summary = join(handle);
        drop(stop);
        summary
    }

    /// Whether the recorder has ended (its stream ended, or writing failed).
    pub fn is_finished(&self) -> bool {
        self.join.is_finished()
    }
}

fn join(
    handle: JoinHandle<Result<RecordingSummary, RecordingError>>,
) -> Result<RecordingSummary, RecordingError> {
    handle
        .join()
        .map_err(|_| RecordingError::Thread("the recorder thread panicked".into()))?
}

/// The recorder's loop. A write error ends it; the chunks written before stay readable
/// and the file is still closed properly when it can be.
fn record(
    mut writer: SessionWriter<BufWriter<File>>,
    subscriber: &TelemetrySubscriber<Telemetry>,
    stop: &Receiver<()>,
) -> Result<RecordingSummary, RecordingError> {
    // A subscription may be older than the recording (the dashboard keeps one open and
    // records on demand): only the drops from now on are this recording's.
    let dropped_before = subscriber.dropped();
    let mut failure = None;
    loop {
        select! {
            recv(subscriber.receiver) -> record => match record {
                Ok(r) => if let Err(e) = writer.write(&r) {
                    failure = Some(e);
                    break;
                },
                Err(_) => break,
            },
            recv(stop) -> _ => {
                for r in subscriber.receiver.try_iter() {
                    if let Err(e) = writer.write(&r) {
                        failure = Some(e);
                        break;
                    }
                }
                break;
            }
        }
    }
    let closed = writer.finish(subscriber.dropped() - dropped_before);
    match (failure, closed) {
        (Some(e), _) => Err(e),
        (None, result) => result.map(|(summary, _)| summary),
    }
}
