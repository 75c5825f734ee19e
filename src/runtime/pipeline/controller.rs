//! The controller: state estimation from each frame's [`ContactPose`] and the arm's
//! joints (the shared [`crate::estimate`] logic of the lockstep simulation), the
//! sequencer, the supervisor, and the board through the cartesian controller. It owns the
//! telemetry bus, so the stream is published in the loop's order.
//!
//! It is shared by two threads under one lock. A frame's cycle runs on the scanner thread
//! that received it ([`FrameCycle`], after the pose), so nothing has to wake between a
//! frame's arrival and its board command. The controller thread ([`run_controller`])
//! does the rest: the operator's commands, the sensor's faults, the silence between frames
//! and the stop. If no frame came for a period (plus half a period of grace for a late
//! one) it wakes: after [`HOLD_AFTER_PERIODS`] periods without a frame the arm is held (a
//! late frame must not leave the arm pushing blind), the board is read (which feeds its
//! watchdog and shows a board that stopped answering), and the supervisor judges the
//! silence.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, Sender, bounded, never, select};

use super::latency::{LatencyWindow, Stage, StageTimes, Stamps};
use super::stages::{Arrived, FrameSink, Posed, ScannerHealth, pose_of};
use super::world::SharedTruth;
use crate::arm::board::drive::DriveError;
use crate::arm::board::{Board, BoardLifecycle};
use crate::arm::kinematics::JointPositions;
use crate::estimate::PegObservation;
use crate::estimate::{HeadingTracker, peg_pose_from_tactile};
use crate::geometry::Pose;
use crate::plan::sequencer::{Decision, Reorienter};
use crate::runtime::arm_rig::ArmRig;
use crate::runtime::step::{CommandEffect, PlanPublisher, PushCounts, RunSummary, obey_operator};
use crate::runtime::supervisor::{Observations, Supervisor};
use crate::tactile::PoseEstimator;
use crate::telemetry::StopReason;
use crate::telemetry::bus::TelemetryBus;
use crate::telemetry::records::{
    CycleRecord, FrameRecord, LoopCommand, PoseRecord, StatusRecord, StoppedRecord, Telemetry,
    TruthRecord,
};
use crate::world::peg::InGraspPeg;
use crate::world::peg::PegEnd;

/// Control periods without a frame after which the arm is held.
pub const HOLD_AFTER_PERIODS: f64 = 2.5;

/// How late (in control periods) a frame may be before the controller thread treats the
/// period as silent: the frame period is the control period, so without grace the idle
/// timer would race every frame.
const IDLE_GRACE_PERIODS: f64 = 0.5;

/// Seconds between status records; latencies are summarised over this window.
const STATUS_PERIOD_S: f64 = 0.1;
const LATENCY_WINDOW_S: f64 = 1.0;

/// The board as the pipeline holds it.
pub type PipelineArm = ArmRig<Box<dyn Board + Send>>;

/// What the controller is given.
pub struct ControllerParts {
    pub peg: InGraspPeg,
    pub start: Pose,
    pub control_dt: f64,
    pub arm: PipelineArm,
    pub reorienter: Reorienter,
    pub supervisor: Supervisor,
    pub truth: Option<SharedTruth>,
    pub telemetry: TelemetryBus<Telemetry>,
    pub origin: Instant,
    pub scanner_label: String,
    pub board_label: String,
    pub health: Arc<Mutex<ScannerHealth>>,
    pub thresholds: Sender<u8>,
    pub refusals: Sender<String>,
    /// Where each commanding cycle's stage times go, if anyone asked
    /// ([`super::Pipeline::time_stages`]); a full channel loses them, never waits.
    pub stage_times: Option<Sender<StageTimes>>,
}

/// The controller thread's channels in.
pub struct ControllerInputs {
    pub sensor_faults: Receiver<String>,
    pub commands: Receiver<LoopCommand>,
}

/// The running controller.
struct Controller {
    p: ControllerParts,
    heading: HeadingTracker,
    plans: PlanPublisher,
    pushes: PushCounts,
    paused: bool,
    last_frame_at: Option<f64>,
    last_cycle_at: Option<f64>,
    /// The pose the loop last saw, for the summary when there is no truth.
    last_seen: Option<Pose>,
    latency: LatencyWindow,
    last_status_at: Option<f64>,
}

type Shared = Arc<Mutex<Controller>>;

/// The controller, even if a cycle panicked holding it: the controller thread must still
/// hold the arm and end the run.
fn lock(controller: &Shared) -> MutexGuard<'_, Controller> {
    controller.lock().unwrap_or_else(PoisonError::into_inner)
}

/// When the last frame arrived, readable by the controller thread without the lock (its
/// idle timer looks at it every period).
#[derive(Debug, Clone)]
struct LastArrival {
    origin: Instant,
    /// Nanoseconds after `origin`, plus one; 0 before the first frame.
    nanos: Arc<AtomicU64>,
}

impl LastArrival {
    fn note(&self, at: Instant) {
        let nanos = at.saturating_duration_since(self.origin).as_nanos();
        let nanos = u64::try_from(nanos).unwrap_or(u64::MAX - 1);
        self.nanos.store(nanos + 1, Ordering::Relaxed);
    }

    fn get(&self) -> Option<Instant> {
        match self.nanos.load(Ordering::Relaxed) {
            0 => None,
            n => Some(self.origin + Duration::from_nanos(n - 1)),
        }
    }
}

/// The scanner thread's part: each frame's pose and cycle, on the thread that received it.
pub struct FrameCycle {
    controller: Shared,
    estimator: PoseEstimator,
    arrivals: LastArrival,
    /// Wakes the controller thread when a cycle stopped the run.
    stopped: Sender<()>,
}

impl FrameSink for FrameCycle {
    fn frame(&mut self, arrived: Arrived) {
        self.arrivals.note(arrived.at);
        let posed = pose_of(&mut self.estimator, arrived);
        let mut c = lock(&self.controller);
        // After the stop no frame is cycled: the controller thread ends the run.
        if c.p.supervisor.stopped().is_some() {
            return;
        }
        c.cycle(posed);
        if c.p.supervisor.stopped().is_some() {
            let _ = self.stopped.try_send(());
        }
    }
}

/// The controller thread's part.
pub struct ControllerLoop {
    controller: Shared,
    arrivals: LastArrival,
    stopped: Receiver<()>,
    control_dt: f64,
}

/// The controller of `parts`, split between the scanner thread (`FrameCycle`, which
/// estimates each frame's pose with `estimator`) and the controller thread.
pub fn split(parts: ControllerParts, estimator: PoseEstimator) -> (FrameCycle, ControllerLoop) {
    let arrivals = LastArrival {
        origin: parts.origin,
        nanos: Arc::new(AtomicU64::new(0)),
    };
    let control_dt = parts.control_dt;
    let controller = Arc::new(Mutex::new(Controller {
        p: parts,
        heading: HeadingTracker::default(),
        plans: PlanPublisher::default(),
        pushes: PushCounts::default(),
        paused: false,
        last_frame_at: None,
        last_cycle_at: None,
        last_seen: None,
        latency: LatencyWindow::new(LATENCY_WINDOW_S),
        last_status_at: None,
    }));
    let (stopped_tx, stopped_rx) = bounded(1);
    (
        FrameCycle {
            controller: controller.clone(),
            estimator,
            arrivals: arrivals.clone(),
            stopped: stopped_tx,
        },
        ControllerLoop {
            controller,
            arrivals,
            stopped: stopped_rx,
            control_dt,
        },
    )
}

/// What woke the controller thread.
enum Wake {
    Command(LoopCommand),
    SensorFault(String),
    /// A cycle may have stopped the run.
    Check,
    /// The idle timer ran out.
    Timer,
}

/// Run the controller thread until the supervisor stops the loop; the run's summary.
pub fn run_controller(parts: ControllerLoop, inputs: ControllerInputs) -> RunSummary {
    let ControllerLoop {
        controller,
        arrivals,
        mut stopped,
        control_dt,
    } = parts;
    let tick = Duration::from_secs_f64(control_dt);
    let grace = Duration::from_secs_f64(IDLE_GRACE_PERIODS * control_dt);
    let mut faults = inputs.sensor_faults;
    let mut commands = inputs.commands;
    // The idle timer runs a period from the controller thread's last own wake (a command,
    // an idle period), or a period and the grace from the last frame, whichever is later.
    let mut woke = Instant::now();
    let deadline = |woke: Instant| {
        let after_frame = arrivals.get().map(|at| at + tick + grace);
        after_frame.map_or(woke + tick, |f| f.max(woke + tick))
    };
    loop {
        let wake = select! {
            recv(commands) -> command => match command {
                Ok(command) => Wake::Command(command),
                // The handle is gone: nobody can stop the run any more, so end it.
                Err(_) => {
                    commands = never();
                    Wake::Command(LoopCommand::Quit)
                }
            },
            recv(faults) -> fault => match fault {
                Ok(fault) => Wake::SensorFault(fault),
                // The scanner thread sends its fault before it ends: one that ended
                // without (a panic) is a fault of its own.
                Err(_) => {
                    faults = never();
                    Wake::SensorFault("the scanner thread ended".into())
                }
            },
            recv(stopped) -> message => {
                if message.is_err() {
                    stopped = never();
                }
                Wake::Check
            },
            default(deadline(woke).saturating_duration_since(Instant::now())) => Wake::Timer,
        };
        if matches!(wake, Wake::Timer) && deadline(woke) > Instant::now() {
            // A frame came meanwhile: the timer runs from it.
            continue;
        }
        let mut c = lock(&controller);
        let own = !matches!(wake, Wake::Check);
        match wake {
            Wake::Command(command) => c.obey(command),
            Wake::SensorFault(fault) => c.sensor_fault(fault),
            Wake::Check => {}
            Wake::Timer => c.idle(),
        }
        if let Some(reason) = c.p.supervisor.stopped().cloned() {
            return c.finish(reason);
        }
        if own {
            woke = Instant::now();
        }
    }
}

impl Controller {
    fn now(&self) -> f64 {
        self.p.origin.elapsed().as_secs_f64()
    }

    fn secs(&self, at: Instant) -> f64 {
        at.saturating_duration_since(self.p.origin).as_secs_f64()
    }

    /// The period to integrate over: the time since the last cycle, bounded so that a
    /// stall or a burst does not wind the integral up or freeze it.
    fn cycle_dt(&mut self, now: f64) -> f64 {
        let dt = self.p.control_dt;
        let elapsed = self.last_cycle_at.map_or(dt, |t| now - t);
        self.last_cycle_at = Some(now);
        elapsed.clamp(0.25 * dt, 4.0 * dt)
    }

    fn obey(&mut self, command: LoopCommand) {
        let what = format!("{command:?}");
        let effect = obey_operator(
            command,
            &mut self.p.reorienter,
            &mut self.p.supervisor,
            &mut self.paused,
        );
        match effect {
            Ok(CommandEffect::Nothing) => {}
            Ok(CommandEffect::StopAxes) => self.hold(),
            Ok(CommandEffect::Threshold(level)) => {
                if self.p.thresholds.send(level).is_err() {
                    let _ = self
                        .p
                        .refusals
                        .send(format!("{what} refused: the scanner has ended"));
                }
            }
            Ok(CommandEffect::CreepCompensation(_)) => {
                let _ = self.p.refusals.send(format!(
                    "{what} refused: the real-time pipeline does not compensate creep"
                ));
            }
            Err(why) => {
                let _ = self.p.refusals.send(format!("{what} refused: {why}"));
            }
        }
    }

    /// Stop the axes (every call: a stop also feeds the board's watchdog).
    fn hold(&mut self) {
        self.p.arm.stop();
        if let Some(truth) = &self.p.truth {
            truth.set_holding(true);
        }
    }

    fn observations(&self, now: f64) -> Observations {
        Observations {
            now,
            last_frame_at: self.last_frame_at,
            ..Observations::default()
        }
    }

    fn sensor_fault(&mut self, fault: String) {
        let mut seen = self.observations(self.now());
        seen.sensor_error = Some(fault);
        self.supervise(&seen);
    }

    /// No frame this period.
    fn idle(&mut self) {
        let now = self.now();
        let mut seen = self.observations(now);
        if self
            .last_frame_at
            .is_none_or(|t| now - t > HOLD_AFTER_PERIODS * self.p.control_dt)
        {
            self.hold();
        }
        let _ = self.joints(&mut seen);
        self.check_world(&mut seen);
        self.publish_truth_and_status(now);
        self.supervise(&seen);
    }

    /// Read the joints (RDRP on both axes); a failure or a faulted board is a board error.
    fn joints(&mut self, seen: &mut Observations) -> Option<JointPositions> {
        match self.p.arm.read_joints() {
            Ok(q) => match self.p.arm.lifecycle() {
                BoardLifecycle::Error(fault) => {
                    seen.board_error = Some(format!("the board reports {fault:?}"));
                    None
                }
                _ => Some(q),
            },
            Err(e) => {
                seen.board_error = Some(e.to_string());
                None
            }
        }
    }

    /// The world's complaint, if it stopped (the peg off the pad, the pusher in the grasp).
    fn check_world(&self, seen: &mut Observations) {
        if let Some(truth) = &self.p.truth {
            match truth.snapshot() {
                Some(state) => seen.workspace_violation = state.error,
                None => seen.workspace_violation = Some("the simulated world has failed".into()),
            }
        }
    }

    /// The distance and angle (degrees) to the target: on the truth when there is one (as
    /// the lockstep simulation judges it), else on what the loop sees.
    fn target_error(&self, seen_pose: &Pose) -> (f64, f64) {
        let pose = self
            .p
            .truth
            .as_ref()
            .and_then(SharedTruth::snapshot)
            .map_or(*seen_pose, |t| t.pose);
        let (dp, da) = pose.error_to(&self.p.reorienter.target());
        (dp, da.to_degrees())
    }

    /// One frame through estimation, the sequencer and the board.
    fn cycle(&mut self, posed: Posed) {
        let mut stamps = posed.stamps;
        stamps.end(Stage::WaitController);
        let now = self.now();
        let arrival = self.secs(posed.arrived.at);
        self.last_frame_at = Some(arrival);
        let dt = self.cycle_dt(now);
        let mut seen = Observations {
            contact_seen: Some(true),
            confidence: Some(1.0),
            ..self.observations(now)
        };
        let mut record = None;
        let joints = self.joints(&mut seen);
        stamps.end(Stage::ReadJoints);
        self.check_world(&mut seen);
        match (&posed.result, joints) {
            (Err(e), _) => seen.sensor_error = Some(e.clone()),
            (Ok(_), None) => {}
            (Ok(Err(_)), Some(_)) => {
                // No pose in this frame: hold the arm and let the supervisor count it.
                seen.contact_seen = Some(false);
                seen.confidence = None;
                self.hold();
            }
            (Ok(Ok(tactile)), Some(q)) => {
                let contact = self.p.arm.tip(q);
                let (pose, heading) = peg_pose_from_tactile(&self.p.peg, contact, tactile);
                let observation = self
                    .heading
                    .observe(pose, contact, heading, now, now - arrival);
                self.last_seen = Some(pose);
                seen.confidence = Some(tactile.confidence);
                if self.paused {
                    self.hold();
                } else if seen.workspace_violation.is_none() {
                    record = self.push(
                        &observation,
                        q,
                        dt,
                        tactile.confidence,
                        &mut seen,
                        &mut stamps,
                    );
                }
                // After the command: the supervisor reads it after the cycle.
                seen.target_error = Some(self.target_error(&pose));
            }
        }
        self.publish_cycle(&posed, arrival, record);
        self.supervise(&seen);
    }

    /// The sequencer's decision for `observation`, applied to the board.
    fn push(
        &mut self,
        observation: &PegObservation,
        q: JointPositions,
        dt: f64,
        confidence: f64,
        seen: &mut Observations,
        stamps: &mut Stamps,
    ) -> Option<CycleRecord> {
        let planning = |r: &Reorienter| (r.current_plan().is_some(), r.replans());
        let before = planning(&self.p.reorienter);
        let decision = self.p.reorienter.update(observation, dt);
        stamps.end(Stage::Decide);
        let after = planning(&self.p.reorienter);
        stamps.planned = (!before.0 && after.0) || after.1 != before.1;
        let mut latency = None;
        match &decision {
            Decision::Finished { .. } => {}
            Decision::NoPlan(message) => {
                self.hold();
                self.p.supervisor.stop(StopReason::NoPlan {
                    message: message.clone(),
                });
            }
            Decision::Push {
                end: PegEnd::Plus, ..
            } => {
                // One board, one pusher: the −x end's (the simulation has both).
                self.hold();
                self.p.supervisor.stop(StopReason::NoPlan {
                    message: "the plan pushes the +x end, and the real-time pipeline drives \
                              one pusher (the −x end's): plan with --strategy tangent on \
                              devices"
                        .into(),
                });
            }
            Decision::Push {
                direction,
                speed,
                command,
                ..
            } => {
                self.pushes.note(command);
                if let Some(truth) = &self.p.truth {
                    truth.set_holding(false);
                }
                match self.p.arm.drive_at(q, *direction, *speed, dt) {
                    Ok(()) => {
                        let l = stamps.arrived.elapsed().as_secs_f64();
                        stamps.end(Stage::Command);
                        self.latency.note(self.now(), l);
                        latency = Some(l);
                        if let Some(out) = &self.p.stage_times {
                            let _ = out.try_send(stamps.stage_times());
                        }
                    }
                    Err(DriveError::Refused(e)) => seen.workspace_violation = Some(e.to_string()),
                    Err(e @ DriveError::Board(_)) => seen.board_error = Some(e.to_string()),
                }
            }
        }
        // A new plan's record after the command (which it does not change), before the
        // cycle's records as ever.
        self.plans
            .publish_if_new(&self.p.reorienter, self.now(), &mut self.p.telemetry);
        CycleRecord::of_push(
            self.now(),
            observation,
            &decision,
            self.p.reorienter.gains(),
            confidence,
            latency,
        )
    }

    /// The cycle's records, after the board command (so that building them costs no
    /// latency): the frame and its pose at the frame's arrival, the cycle, the truth.
    fn publish_cycle(&mut self, posed: &Posed, arrival: f64, record: Option<CycleRecord>) {
        let frame = &posed.arrived.frame;
        let bus = &mut self.p.telemetry;
        bus.publish(&Telemetry::Frame(FrameRecord::of_frame(frame, arrival)));
        if let Ok(result) = &posed.result {
            bus.publish(&Telemetry::Pose(PoseRecord::of_result(
                arrival, frame.seq, result,
            )));
        }
        if let Some(record) = record {
            bus.publish(&Telemetry::Cycle(record));
        }
        self.publish_truth_and_status(self.now());
    }

    fn publish_truth_and_status(&mut self, now: f64) {
        if let Some(truth) = self.p.truth.as_ref().and_then(SharedTruth::snapshot) {
            self.p
                .telemetry
                .publish(&Telemetry::Truth(TruthRecord::of_peg(
                    truth.t,
                    &self.p.peg,
                    &truth.pose,
                    truth.tip,
                )));
        }
        if self
            .last_status_at
            .is_some_and(|t| now - t < STATUS_PERIOD_S)
        {
            return;
        }
        self.last_status_at = Some(now);
        let health = self.p.health.lock().map(|h| h.clone()).unwrap_or_default();
        let latency = self.latency.median_p99();
        let status = StatusRecord {
            t: now,
            scanner: format!(
                "{}: {}",
                self.p.scanner_label,
                health
                    .state
                    .map_or("ended".to_owned(), |s| format!("{s:?}").to_lowercase())
            ),
            board: format!(
                "{}: {}",
                self.p.board_label,
                format!("{:?}", self.p.arm.lifecycle()).to_lowercase()
            ),
            frames: health.stats.frames,
            scan_rate_hz: health.stats.achieved_rate_hz,
            latency_median_s: latency.map(|l| l.0),
            latency_p99_s: latency.map(|l| l.1),
            // No stage drops frames any more: each frame's cycle runs on the thread that
            // read it, so a slow cycle delays the next read (docs/runtime.md).
            dropped_frames: 0,
            lost_frames: health.stats.link.lost,
            paused: self.paused,
            telemetry_dropped: self.p.telemetry.dropped_total(),
        };
        self.p.telemetry.publish(&Telemetry::Status(status));
    }

    fn supervise(&mut self, seen: &Observations) {
        if self.p.supervisor.check(seen).is_some() {
            self.hold();
        }
    }

    /// The stop: the arm held, the last truth and status, the stop record; the summary with
    /// the peg where the stop found it (the truth, or what the loop last saw).
    fn finish(&mut self, reason: StopReason) -> RunSummary {
        self.hold();
        let now = self.now();
        self.last_status_at = None;
        self.publish_truth_and_status(now);
        self.p.telemetry.publish(&Telemetry::Stopped(StoppedRecord {
            t: now,
            reason: reason.clone(),
        }));
        let pose = self
            .p
            .truth
            .as_ref()
            .and_then(SharedTruth::snapshot)
            .map(|t| t.pose)
            .or(self.last_seen)
            .unwrap_or(self.p.start);
        let log = self
            .p
            .reorienter
            .outcomes()
            .iter()
            .map(|o| crate::runtime::step::PushReport::of(o, None))
            .collect();
        RunSummary::of_run(
            reason,
            (&self.p.start, &pose, &self.p.reorienter.target()),
            now,
            &self.pushes,
            log,
        )
    }
}
