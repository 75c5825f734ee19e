//! The controller thread: state estimation from each frame's [`ContactPose`] and the arm's
//! joints (the shared [`crate::estimate`] logic of the lockstep simulation), the
//! sequencer, the supervisor, and the board through the cartesian controller. It owns the
//! telemetry bus, so the stream is published from one thread in the loop's order.
//!
//! One cycle per frame that reaches it. Between frames it wakes every control period: if
//! no frame came for [`HOLD_AFTER_PERIODS`] periods the arm is held (a late frame must not
//! leave the arm pushing blind), the board is read (which feeds its watchdog and shows a
//! board that stopped answering), and the supervisor judges the silence.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, Sender, never, select};

use super::latency::{LatencyWindow, Stage, StageTimes, Stamps};
use super::stages::{Arrived, Posed, ScannerHealth};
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
use crate::telemetry::StopReason;
use crate::telemetry::bus::{TelemetryBus, TelemetrySubscriber};
use crate::telemetry::records::{
    CycleRecord, FrameRecord, LoopCommand, PoseRecord, StatusRecord, StoppedRecord, Telemetry,
    TruthRecord,
};
use crate::world::peg::InGraspPeg;
use crate::world::peg::PegEnd;

/// Control periods without a frame after which the arm is held.
pub const HOLD_AFTER_PERIODS: f64 = 2.5;

/// Seconds between status records; latencies are summarised over this window.
const STATUS_PERIOD_S: f64 = 0.1;
const LATENCY_WINDOW_S: f64 = 1.0;

/// The board as the pipeline holds it.
pub type PipelineArm = ArmRig<Box<dyn Board + Send>>;

/// What the controller thread is given.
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
    /// The scanner → pose channel, read here only for its drop count.
    pub scan_drops: TelemetrySubscriber<Arrived>,
    pub thresholds: Sender<u8>,
    pub refusals: Sender<String>,
    /// Where each commanding cycle's stage times go, if anyone asked
    /// ([`super::Pipeline::time_stages`]); a full channel loses them, never waits.
    pub stage_times: Option<Sender<StageTimes>>,
}

/// The controller's channels in.
pub struct ControllerInputs {
    pub posed: TelemetrySubscriber<Posed>,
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
    pose_drops: TelemetrySubscriber<Posed>,
}

/// Run the loop until the supervisor stops it; the run's summary.
pub fn run_controller(parts: ControllerParts, inputs: ControllerInputs) -> RunSummary {
    let mut c = Controller {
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
        pose_drops: inputs.posed.clone(),
    };
    let tick = Duration::from_secs_f64(c.p.control_dt);
    let posed = inputs.posed.receiver;
    let mut faults = inputs.sensor_faults;
    let mut commands = inputs.commands;
    loop {
        if let Some(reason) = c.p.supervisor.stopped().cloned() {
            return c.finish(reason);
        }
        select! {
            recv(commands) -> command => match command {
                Ok(command) => c.obey(command),
                // The handle is gone: nobody can stop the run any more, so end it.
                Err(_) => {
                    commands = never();
                    c.obey(LoopCommand::Quit);
                }
            },
            recv(posed) -> frame => match frame {
                Ok(frame) => c.cycle(&frame),
                // The scanner sends its fault before it lets go of the frames, so a fault
                // that ended the pose stage is already waiting: report it, not its echo.
                Err(_) => c.sensor_fault(
                    faults
                        .try_recv()
                        .unwrap_or_else(|_| "the pose stage ended".into()),
                ),
            },
            recv(faults) -> fault => match fault {
                Ok(fault) => c.sensor_fault(fault),
                Err(_) => faults = never(),
            },
            default(tick) => c.idle(),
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
    fn cycle(&mut self, posed: &Posed) {
        let mut stamps = posed.stamps;
        stamps.end(Stage::ToController);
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
                seen.target_error = Some(self.target_error(&pose));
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
            }
        }
        self.publish_cycle(posed, arrival, record);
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
        let decision = self.p.reorienter.update(observation, dt);
        stamps.end(Stage::Decide);
        self.plans
            .publish_if_new(&self.p.reorienter, self.now(), &mut self.p.telemetry);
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
            dropped_frames: self.p.scan_drops.dropped() + self.pose_drops.dropped(),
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
