//! The calibration view's state: the raw-level histogram, the threshold asked for and the
//! one the frames show in force, Otsu's suggestion, and the creep hold test — the patch
//! area and the loaded taxels' mean level plotted live, the log-time law of appendix 2.2
//! fitted with [`fit_creep_law`] when the hold ends — on a thread of its own, so that the
//! dashboard keeps drawing and taking in telemetry while it runs (a long hold's fit takes
//! seconds) — compensation with that law switched on and off in the loop, and the result
//! written as the calibration TOML.

use std::collections::VecDeque;
use std::time::Instant;

use crossbeam_channel::{Receiver, TryRecvError, bounded};

use crate::tactile::calibration::file::{CreepCalibration, SensorIdentity, ThresholdCalibration};
use crate::tactile::calibration::onset::DEFAULT_TOUCHED_LEVEL;
use crate::tactile::calibration::threshold::otsu_threshold;
use crate::tactile::calibration::{
    Calibration, CreepFit, CreepFitOptions, HoldRecorder, ThresholdMethod, fit_creep_law,
    rfc3339_utc,
};
use crate::telemetry::records::FrameRecord;

/// Levels per histogram bin.
pub const BIN_LEVELS: usize = 8;
/// Seconds of the area and level plot.
pub const TRACE_S: f64 = 120.0;

/// One frame's patch area and loaded level, for the plot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TracePoint {
    pub t: f64,
    /// Taxels on in the contact image the loop used.
    pub area: usize,
    /// Mean raw level of the taxels above the touched level.
    pub mean_level: f64,
}

/// Where the calibration view's `w` writes, and how (`dashboard --out`, `--force`).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct CalibrationOut {
    pub path: String,
    /// `w` may replace a calibration file already at `path` (merged when it is the same
    /// kind of sensor's).
    pub force: bool,
    /// `path` is the default location: `w` makes its directory if it is missing.
    pub make_dir: bool,
}

/// A hold test in progress.
#[derive(Debug, Clone)]
pub struct Hold {
    pub started_at: f64,
    pub recorder: HoldRecorder,
}

/// A creep fit running in the background.
#[derive(Debug, Clone)]
pub struct Fitting {
    /// When it began (wall clock), for the elapsed time shown.
    pub began: Instant,
    /// What it fits: loaded taxels and their samples.
    pub taxels: usize,
    pub samples: usize,
    /// The fit's answer, once.
    answer: Receiver<Result<CreepFit, String>>,
}

/// The calibration view's state.
#[derive(Debug, Clone, Default)]
pub struct CalibrationState {
    /// The latest frame's raw-level histogram (bins of [`BIN_LEVELS`]), when it had raw levels.
    pub histogram: Option<Vec<u64>>,
    /// The threshold the frames show in force, and the one last asked for.
    pub threshold: Option<u8>,
    pub requested: Option<u8>,
    /// Otsu's level on the latest frame, or why there is none.
    pub otsu: Option<Result<u8, String>>,
    /// Whether the threshold asked for last was Otsu's suggestion (saved as `otsu`).
    pub otsu_applied: bool,
    pub trace: VecDeque<TracePoint>,
    pub hold: Option<Hold>,
    /// The last hold test: when it ran (start, end), and its fit or why there is none.
    pub last_hold: Option<(f64, f64)>,
    pub fit: Option<Result<CreepFit, String>>,
    /// The fit of the last hold test while it runs.
    pub fitting: Option<Fitting>,
    pub compensating: bool,
    /// The sensor's identity, from its Hello (the simulated sensor has one too): what the
    /// file says it was made on. `None` until the sensor has said Hello.
    pub sensor: Option<SensorIdentity>,
    /// The last save's outcome.
    pub saved: Option<Result<String, String>>,
}

impl CalibrationState {
    /// Take in a frame.
    pub fn note_frame(&mut self, frame: &FrameRecord) {
        self.threshold = Some(frame.threshold);
        let area = frame.bits.iter().filter(|&&b| b == 1).count();
        let Some(raw) = &frame.raw else {
            self.histogram = None;
            self.otsu = Some(Err("the frames carry no raw levels".into()));
            self.push_trace(frame.t, area, f64::NAN);
            return;
        };
        let mut bins = vec![0u64; 256 / BIN_LEVELS];
        for &level in raw {
            bins[usize::from(level) / BIN_LEVELS] += 1;
        }
        self.histogram = Some(bins);
        self.otsu = Some(otsu_threshold(&[raw], DEFAULT_TOUCHED_LEVEL).map_err(|e| e.to_string()));
        let loaded: Vec<f64> = raw
            .iter()
            .filter(|&&l| l >= DEFAULT_TOUCHED_LEVEL)
            .map(|&l| f64::from(l))
            .collect();
        let mean = if loaded.is_empty() {
            0.0
        } else {
            loaded.iter().sum::<f64>() / loaded.len() as f64
        };
        self.push_trace(frame.t, area, mean);
        if let Some(hold) = &mut self.hold {
            hold.recorder.note(frame.t - hold.started_at, raw);
        }
    }

    fn push_trace(&mut self, t: f64, area: usize, mean_level: f64) {
        self.trace.push_back(TracePoint {
            t,
            area,
            mean_level,
        });
        while self.trace.front().is_some_and(|p| t - p.t > TRACE_S) {
            self.trace.pop_front();
        }
    }

    /// The threshold `delta` levels from the one in force (or asked for), clamped to 1–255.
    pub fn stepped_threshold(&self, delta: i16) -> u8 {
        let base = self.requested.or(self.threshold).unwrap_or(27);
        (i16::from(base) + delta).clamp(1, 255) as u8
    }

    /// Start a hold test at `now` (frames from now on are recorded).
    pub fn start_hold(&mut self, now: f64, taxels: usize) {
        self.hold = Some(Hold {
            started_at: now,
            recorder: HoldRecorder::new(taxels, DEFAULT_TOUCHED_LEVEL),
        });
        self.fit = None;
        // A fit still running belongs to the earlier test: its answer is not wanted.
        self.fitting = None;
    }

    /// End the hold test at `now` and start fitting the creep law to it in the
    /// background ([`CalibrationState::poll_fit`] takes the answer).
    pub fn end_hold(&mut self, now: f64) {
        let Some(hold) = self.hold.take() else {
            return;
        };
        self.last_hold = Some((hold.started_at, now));
        self.fit = None;
        let holds = hold.recorder.holds();
        let samples = holds.iter().map(|h| h.samples.len()).sum();
        let taxels = holds.len();
        let fit =
            move || fit_creep_law(&holds, CreepFitOptions::default()).map_err(|e| e.to_string());
        let (tell, answer) = bounded(1);
        let spawned = std::thread::Builder::new()
            .name("dashboard-creep-fit".into())
            .spawn(move || {
                // The dashboard may have gone (or started another test): nobody to tell.
                let _ = tell.send(fit());
            });
        match spawned {
            Ok(_) => {
                self.fitting = Some(Fitting {
                    began: Instant::now(),
                    taxels,
                    samples,
                    answer,
                })
            }
            Err(e) => {
                self.fit = Some(Err(format!("cannot start the fit's thread: {e}")));
            }
        }
    }

    /// Take the background fit's answer if it has come. Whether anything changed (the
    /// answer, or the elapsed time shown while it runs).
    pub fn poll_fit(&mut self) -> bool {
        let Some(fitting) = &self.fitting else {
            return false;
        };
        match fitting.answer.try_recv() {
            Ok(answer) => self.fit = Some(answer),
            Err(TryRecvError::Empty) => return true,
            Err(TryRecvError::Disconnected) => {
                self.fit = Some(Err("the fit's thread ended without an answer".into()));
            }
        }
        self.fitting = None;
        true
    }

    /// The fitted law, if the last hold test gave one.
    pub fn fitted(&self) -> Option<&CreepFit> {
        self.fit.as_ref().and_then(|f| f.as_ref().ok())
    }

    /// The calibration to save, dated `unix_s`: the sensor's identity from its Hello, the
    /// threshold in force (how it was chosen), and the creep law only if a hold test was
    /// fitted this session (else no creep section: no compensation). Refused before the
    /// sensor has said Hello: a file must name the device it was made on.
    pub fn calibration(&self, unix_s: u64) -> Result<Calibration, String> {
        let sensor = self
            .sensor
            .ok_or("the sensor has not said Hello yet: its identity is unknown")?;
        Ok(Calibration {
            created: rfc3339_utc(unix_s),
            sensor,
            threshold: ThresholdCalibration {
                level: self
                    .threshold
                    .unwrap_or(ThresholdCalibration::default().level),
                method: if self.otsu_applied {
                    ThresholdMethod::Otsu
                } else {
                    ThresholdMethod::Fixed
                },
                plateau: None,
            },
            creep: self.fitted().map(CreepCalibration::from_fit),
        })
    }
}
