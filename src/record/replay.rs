//! The `replay` backend: the frames of an MCAP recording (docs/recording.md) — one of
//! `reorient scan --record`, `reorient run --record` or the fixtures — at the recorded
//! timing scaled by a speed factor, or as fast as possible, optionally looping.
//!
//! A replay hands on the recorded frames exactly: the same images, sequence numbers and
//! both timestamps (a consumer that wants the replay's own time reads its clock). At a
//! speed factor s, frame i is handed on at `t_activate + (h_i − h_0) / s` on the clock,
//! h being the recorded host times; on a [`super::VirtualClock`] that is exact. Looping
//! starts the recording again one mean frame period after its last frame.
//!
//! The device's Hello and the frames' device stamps are those `reorient scan --record`
//! stored; a recording without them gets the stand-ins of
//! [`crate::record::scan::scanner_frames`] and the default firmware's Hello for the
//! frames' size.
//!
//! Activation's rate and mode are the recording's; its threshold is ignored too unless
//! [`Scanner::set_threshold`] is called, which re-thresholds the frames that carry raw
//! levels (frames recorded as bits only keep their recorded threshold, which they show).
//!
//! The whole file is read at configure. A file that is not a recording with frames is
//! refused there. A recording cut off by a crash (or damaged) plays every frame that was
//! recovered, then reports an error event saying where it was cut and what was lost; the
//! replay then stops (it does not loop over a damaged recording).

use std::collections::VecDeque;

use crate::record::{self, RecordingError};
use reorient_sensor::firmware::FirmwareConfig;

use crate::scan::lifecycle::ScannerLifecycle;
use crate::scan::rate::RateMeter;
use crate::scan::{
    Clock, Frame, Hello, LifecycleState, ScanError, ScanEvent, ScanSettings, ScanStats, Scanner,
    accept_hello,
};

/// How fast to replay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReplaySpeed {
    /// The recorded timing divided by this factor (1 = as recorded, 2 = twice as fast).
    Factor(f64),
    /// No waiting at all.
    AsFastAsPossible,
}

/// What to replay and how.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayConfig {
    pub path: String,
    pub speed: ReplaySpeed,
    pub looping: bool,
}

/// A recording's frames, ready to replay.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The device's Hello: recorded, or the default firmware's for the frames' size.
    pub hello: Hello,
    /// At least one; host times never decrease.
    pub frames: Vec<Frame>,
    /// Why the file ended early and what was lost, when it was cut off or damaged.
    pub truncation: Option<String>,
}

/// Read the recording at `path` for replay.
pub fn read_recording(path: &str) -> Result<Recording, ScanError> {
    let bytes = std::fs::read(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => ScanError::NotFound { path: path.into() },
        _ => ScanError::Open {
            path: path.into(),
            reason: e.to_string(),
        },
    })?;
    read_recording_bytes(&bytes, path)
}

/// Read a recording held in memory; `name` names it in errors. Never panics.
pub fn read_recording_bytes(bytes: &[u8], name: &str) -> Result<Recording, ScanError> {
    let fail = |e: RecordingError| {
        let text = e.to_string();
        ScanError::Recording {
            path: name.into(),
            reason: text
                .strip_prefix(&format!("{name}: "))
                .unwrap_or(&text)
                .to_owned(),
        }
    };
    let session = record::read_session_bytes(bytes, name).map_err(fail)?;
    let scanned = record::scanner_frames(&session, name).map_err(fail)?;
    let refuse = |reason: String| ScanError::Recording {
        path: name.into(),
        reason,
    };
    let Some(first) = scanned.frames.first() else {
        let mut reason = "the recording holds no frames".to_owned();
        if let Some(t) = &session.truncation {
            reason += &format!(" (it was cut off: {})", t.reason);
        }
        return Err(refuse(reason));
    };
    let hello = scanned
        .hello
        .unwrap_or_else(|| FirmwareConfig::default().hello(first.rows, first.cols));
    if let Some(f) = scanned
        .frames
        .iter()
        .find(|f| (f.rows, f.cols) != (hello.rows, hello.cols))
    {
        return Err(refuse(format!(
            "frame {} is {}×{} taxels, the device said {}×{}",
            f.seq, f.rows, f.cols, hello.rows, hello.cols
        )));
    }
    let truncation = session.truncation.map(|t| {
        let mut text = format!(
            "cut off or damaged after byte {} ({} bytes lost: {}); played the {} frames recovered from {} whole chunks",
            t.valid_bytes,
            t.lost_bytes,
            t.reason,
            scanned.frames.len(),
            t.chunks
        );
        if session.incomplete_frames > 0 {
            text += &format!(
                ", {} frames with parts missing left out",
                session.incomplete_frames
            );
        }
        text
    });
    Ok(Recording {
        hello,
        frames: scanned.frames,
        truncation,
    })
}

/// The replaying scanner.
pub struct ReplayScanner<C: Clock> {
    config: ReplayConfig,
    clock: C,
    recording: Option<Recording>,
    /// The next frame of the recording to hand on.
    next: usize,
    life: ScannerLifecycle,
    threshold: Option<u8>,
    /// Clock time the recording's first frame maps to, s.
    start_s: f64,
    /// Recorded time added per completed loop, s.
    loop_offset_s: f64,
    /// The damage that stopped the replay.
    failure: Option<ScanError>,
    stats: ScanStats,
    meter: RateMeter,
    pending: VecDeque<ScanEvent>,
}

impl<C: Clock> ReplayScanner<C> {
    pub fn new(config: ReplayConfig, clock: C) -> Result<Self, ScanError> {
        if let ReplaySpeed::Factor(f) = config.speed
            && !(f.is_finite() && f > 0.0)
        {
            return Err(ScanError::Setting(format!(
                "replay speed {f}: it must be a positive factor"
            )));
        }
        Ok(Self {
            config,
            clock,
            recording: None,
            next: 0,
            life: ScannerLifecycle::default(),
            threshold: None,
            start_s: 0.0,
            loop_offset_s: 0.0,
            failure: None,
            stats: ScanStats::default(),
            meter: RateMeter::default(),
            pending: VecDeque::new(),
        })
    }

    /// The next recorded frame, looping if asked; `Ok(None)` at the end, the damage of a
    /// cut-off recording once its recovered frames are played.
    fn read_next(&mut self) -> Result<Option<Frame>, ScanError> {
        let Some(recording) = self.recording.as_ref() else {
            return Ok(None);
        };
        let frames = &recording.frames;
        if self.next == frames.len() {
            if let Some(reason) = &recording.truncation {
                return Err(ScanError::Recording {
                    path: self.config.path.clone(),
                    reason: reason.clone(),
                });
            }
            if !self.config.looping {
                return Ok(None);
            }
            let (first, last) = (frames[0].host_time_s, frames[frames.len() - 1].host_time_s);
            let span = last - first;
            let period = span / (frames.len().max(2) - 1) as f64;
            self.loop_offset_s += span + period;
            self.next = 0;
        }
        self.next += 1;
        Ok(Some(frames[self.next - 1].clone()))
    }

    /// Wait until `frame`'s turn.
    fn pace(&mut self, frame: &Frame) {
        let Some(recording) = &self.recording else {
            return;
        };
        if let ReplaySpeed::Factor(factor) = self.config.speed {
            let first = recording.frames[0].host_time_s;
            let recorded = frame.host_time_s - first + self.loop_offset_s;
            self.clock.sleep_until_s(self.start_s + recorded / factor);
        }
    }
}

impl<C: Clock> Scanner for ReplayScanner<C> {
    fn configure(&mut self) -> Result<Hello, ScanError> {
        self.life
            .require("configure", &[LifecycleState::Unconfigured])?;
        let recording = read_recording(&self.config.path)?;
        let hello = accept_hello(recording.hello, &mut self.life, &mut self.pending)?;
        self.recording = Some(recording);
        Ok(hello)
    }

    fn activate(&mut self, _settings: ScanSettings) -> Result<(), ScanError> {
        self.life.require("activate", &[LifecycleState::Inactive])?;
        self.start_s = self.clock.now_s();
        self.life.set(LifecycleState::Active);
        Ok(())
    }

    fn deactivate(&mut self) -> Result<(), ScanError> {
        self.life.deactivate()
    }

    fn set_threshold(&mut self, level: u8) -> Result<(), ScanError> {
        self.life.require_configured("set the threshold")?;
        self.threshold = Some(level);
        Ok(())
    }

    fn next_event(&mut self) -> Result<Option<ScanEvent>, ScanError> {
        if let Some(event) = self.pending.pop_front() {
            return Ok(Some(event));
        }
        self.life
            .require("read frames", &[LifecycleState::Active])?;
        let frame = match self.read_next() {
            Ok(Some(frame)) => frame,
            Ok(None) => return Ok(None),
            Err(e) => {
                self.life.set(LifecycleState::Error);
                self.failure = Some(e.clone());
                return Ok(Some(ScanEvent::Error(e)));
            }
        };
        self.pace(&frame);
        let frame = match self.threshold {
            Some(level) => frame.rethresholded(level).unwrap_or(frame),
            None => frame,
        };
        self.stats.frames += 1;
        self.meter.note(self.clock.now_s());
        self.stats.achieved_rate_hz = self.meter.rate_hz();
        Ok(Some(ScanEvent::Frame(frame)))
    }

    fn recover(&mut self) -> Result<(), ScanError> {
        self.life.require("recover", &[LifecycleState::Error])?;
        // a recording cannot be read past its damage: the error stands
        Err(self.failure.clone().unwrap_or_else(|| {
            ScanError::Unsupported(format!("the recording {} failed", self.config.path))
        }))
    }

    fn state(&self) -> LifecycleState {
        self.life.state()
    }

    fn stats(&self) -> ScanStats {
        self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::ScanRecorder;
    use crate::record::metadata::Metadata;
    use proptest::prelude::*;

    fn hello() -> Hello {
        FirmwareConfig::default().hello(44, 44)
    }

    /// A small scanner recording: `n` frames at 100 Hz, every 4th with raw levels.
    fn recording(n: u64) -> Vec<u8> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.mcap");
        let mut w = ScanRecorder::create(&path, false, &hello(), Metadata::new()).unwrap();
        for seq in 0..n {
            let raw = (seq % 4 == 0).then(|| (0..44 * 44).map(|k| (k + seq) as u8).collect());
            w.write_frame(&Frame {
                seq,
                device_seq: (seq + 3) as u16,
                device_time_s: 7.0 + seq as f64 * 0.01,
                host_time_s: seq as f64 * 0.01,
                rows: 44,
                cols: 44,
                threshold: 27,
                bits: (0..242).map(|k| (k as u64 * 31 + seq) as u8).collect(),
                raw,
            })
            .unwrap();
        }
        w.finish().unwrap();
        std::fs::read(&path).unwrap()
    }

    #[test]
    fn a_recording_reads_back_with_its_hello_and_device_stamps() {
        let r = read_recording_bytes(&recording(5), "r").unwrap();
        assert_eq!(r.hello, hello());
        assert_eq!(r.frames.len(), 5);
        assert_eq!(r.frames[2].device_seq, 5);
        assert_eq!(r.frames[2].device_time_s, 7.0 + 2.0 * 0.01);
        assert_eq!(r.truncation, None);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..2000)) {
            let _ = read_recording_bytes(&bytes, "x");
        }

        #[test]
        fn corrupted_or_cut_recordings_never_panic(
            cut in 0usize..100_000,
            flips in proptest::collection::vec((0usize..100_000, any::<u8>()), 0..8),
        ) {
            let mut bytes = recording(30);
            for (at, value) in flips {
                let n = bytes.len();
                bytes[at % n] = value;
            }
            bytes.truncate(cut % (bytes.len() + 1));
            if let Ok(r) = read_recording_bytes(&bytes, "x") {
                prop_assert!(!r.frames.is_empty());
                prop_assert!(r.frames.windows(2).all(|w| w[0].host_time_s <= w[1].host_time_s));
            }
        }
    }
}
