//! The first two stages of the real-time loop: the scanner thread (any [`Scanner`]) and
//! the pose thread ([`PoseEstimator`]).
//!
//! Between stages a frame travels on a one-place drop-oldest channel (a [`TelemetryBus`]
//! with one subscriber of capacity 1): when the next stage is still busy with the previous
//! frame, a new frame replaces the one waiting, and the replaced frame is counted as
//! dropped. A stage therefore always works on the newest frame, and a slow stage costs
//! frames, never latency.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, RecvTimeoutError, Sender};

use super::latency::{Stage, Stamps};
use crate::scan::{Frame, LifecycleState, ScanEvent, ScanStats, Scanner};
use crate::tactile::{ContactPose, NoPose, PoseConfig, PoseEstimator};
use crate::telemetry::bus::{TelemetryBus, TelemetrySubscriber};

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

/// The scanner thread's ends.
pub struct ScannerLinks {
    pub frames: TelemetryBus<Arrived>,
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
pub fn run_scanner(mut scanner: Box<dyn Scanner>, mut links: ScannerLinks) {
    while !links.stop.load(Ordering::Relaxed) {
        for level in links.thresholds.try_iter() {
            if let Err(e) = scanner.set_threshold(level) {
                let _ = links
                    .refusals
                    .send(format!("threshold {level} refused: {e}"));
            }
        }
        let fault = match scanner.next_event() {
            Ok(Some(ScanEvent::Frame(frame))) => {
                links.frames.publish(&Arrived {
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
        if let Ok(mut health) = links.health.lock() {
            health.state = Some(scanner.state());
            health.stats = scanner.stats();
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

/// How long the pose thread waits for a frame before looking at the stop flag.
const POSE_POLL: Duration = Duration::from_millis(20);

/// Estimate the pose of every frame that reaches the stage, until the scanner thread ends
/// or `stop` is raised.
pub fn run_pose(
    input: TelemetrySubscriber<Arrived>,
    mut output: TelemetryBus<Posed>,
    config: PoseConfig,
    stop: Arc<AtomicBool>,
) {
    let mut estimator = PoseEstimator::new(config);
    while !stop.load(Ordering::Relaxed) {
        match input.receiver.recv_timeout(POSE_POLL) {
            Ok(arrived) => {
                let mut stamps = Stamps::new(arrived.at);
                stamps.end(Stage::ToPoseThread);
                let result = arrived
                    .frame
                    .contact_image()
                    .map(|image| estimator.estimate(&image))
                    .map_err(|e| e.to_string());
                stamps.end(Stage::Pose);
                output.publish(&Posed {
                    arrived,
                    result,
                    stamps,
                });
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => break,
        }
    }
}
