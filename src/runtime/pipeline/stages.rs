//! The scanner thread: it reads any [`Scanner`], stamps each frame with its arrival, and
//! hands it to a [`FrameSink`] on the same thread — the pipeline's sink estimates the pose
//! ([`pose_of`]) and runs the controller's cycle, so no other thread has to be woken
//! between a frame's arrival and its board command (a hand-over to a sleeping thread costs
//! a scheduler wake-up, tens to hundreds of µs on a loaded machine: docs/runtime.md).
//!
//! A cycle slower than the frame period delays the next read rather than dropping a frame
//! on a channel: the sim scanner's schedule moves (a late frame is not caught up), a serial
//! link buffers, and the link's own losses are counted by the scanner.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use crossbeam_channel::{Receiver, Sender};

use super::latency::{Stage, Stamps};
use crate::scan::{Frame, LifecycleState, ScanEvent, ScanStats, Scanner};
use crate::tactile::{ContactPose, NoPose, PoseEstimator};

/// A frame and the moment the scanner thread received it.
#[derive(Debug, Clone)]
pub struct Arrived {
    pub frame: Frame,
    pub at: Instant,
}

/// A frame with the pose stage's result: the pose, no pose, or an image that could not be
/// read (a frame of the wrong size).
#[derive(Debug, Clone)]
pub struct Posed {
    pub arrived: Arrived,
    pub result: Result<Result<ContactPose, NoPose>, String>,
    /// When the frame arrived and passed each stage so far.
    pub stamps: Stamps,
}

/// What the scanner thread shares with the controller for the status record.
#[derive(Debug, Clone, Default)]
pub struct ScannerHealth {
    pub state: Option<LifecycleState>,
    pub stats: ScanStats,
}

/// What the scanner thread does with each frame it receives, on its own thread.
pub trait FrameSink: Send {
    fn frame(&mut self, arrived: Arrived);
}

/// The pose stage: the estimate of `arrived`'s image (or why it could not be read), the
/// stamps started at its arrival.
pub fn pose_of(estimator: &mut PoseEstimator, arrived: Arrived) -> Posed {
    let mut stamps = Stamps::new(arrived.at);
    let result = arrived
        .frame
        .contact_image()
        .map(|image| estimator.estimate(&image))
        .map_err(|e| e.to_string());
    stamps.end(Stage::Pose);
    Posed {
        arrived,
        result,
        stamps,
    }
}

/// The scanner thread's ends.
pub struct ScannerLinks<S: FrameSink> {
    pub frames: S,
    /// A fault that ends the sensor's part in the run (hang-up, stall, link error).
    pub faults: Sender<String>,
    /// Thresholds the operator asked for.
    pub thresholds: Receiver<u8>,
    /// Commands the scanner refused, and the link's non-fatal complaints.
    pub refusals: Sender<String>,
    pub health: Arc<Mutex<ScannerHealth>>,
    pub stop: Arc<AtomicBool>,
}

/// Pull events from the active `scanner` until stopped or the link fails; then leave the
/// device idle. The run does not reconnect: a sensor gone for longer than the supervisor's
/// timeout has already stopped the loop, and a reorientation is not resumed on a link that
/// failed under it.
pub fn run_scanner<S: FrameSink>(mut scanner: Box<dyn Scanner>, mut links: ScannerLinks<S>) {
    while !links.stop.load(Ordering::Relaxed) {
        for level in links.thresholds.try_iter() {
            if let Err(e) = scanner.set_threshold(level) {
                let _ = links
                    .refusals
                    .send(format!("threshold {level} refused: {e}"));
            }
        }
        let mut arrived = None;
        let fault = match scanner.next_event() {
            Ok(Some(ScanEvent::Frame(frame))) => {
                arrived = Some(Arrived {
                    frame,
                    at: Instant::now(),
                });
                None
            }
            Ok(Some(ScanEvent::Disconnected { reason })) => {
                Some(format!("the sensor hung up: {reason}"))
            }
            Ok(Some(ScanEvent::Error(e))) if scanner.state() == LifecycleState::Error => {
                Some(e.to_string())
            }
            Ok(Some(ScanEvent::Error(e))) => {
                let _ = links.refusals.send(format!("sensor: {e}"));
                None
            }
            // A reboot mid-run is handled by the backend (scanning is started again);
            // statistics are read below.
            Ok(Some(ScanEvent::Connected { .. } | ScanEvent::Stats(_))) => None,
            Ok(None) => Some("the sensor's source ended".into()),
            Err(e) => Some(e.to_string()),
        };
        // The health first, so that the frame's cycle reports the statistics with it.
        if let Ok(mut health) = links.health.lock() {
            health.state = Some(scanner.state());
            health.stats = scanner.stats();
        }
        if let Some(arrived) = arrived {
            links.frames.frame(arrived);
        }
        if let Some(fault) = fault {
            let _ = links.faults.send(fault);
            break;
        }
    }
    if scanner.state() == LifecycleState::Active {
        // A device left scanning would keep sending.
        let _ = scanner.deactivate();
    }
}
