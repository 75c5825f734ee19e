//! The in-grasp peg reorientation in closed loop on the simulation, in lockstep on a
//! virtual clock: each control period the sequencer turns the observed peg into a push,
//! the cartesian velocity controller turns the push into LM628 velocity commands on the
//! simulated board, and the board's motion drives the world, whose peg the next
//! observation sees. The supervisor checks every cycle; every cycle is published as
//! telemetry.
//!
//! The peg is observed either ideally (its true pose and pure translation line) or, by
//! default in `reorient run`, through the tactile path: the simulated scanner renders the
//! peg's footprint with the array model (response curve, creep, gain spread, noise,
//! comparator), the pose estimator finds the peg's centre of pressure and axis in the
//! frame, and the pure translation line runs from the contact — the arm's tip, from its
//! encoders through the kinematics — to that centre of pressure.

use std::sync::{Arc, Mutex};

use crate::estimate::PegObservation;
use crate::estimate::{HeadingTracker, peg_pose_from_tactile};
use crate::geometry::Pose;
use crate::plan::sequencer::{Decision, Reorienter};
use crate::runtime::pushers::{Pushers, TransitStep};
use crate::runtime::scenario::{Scenario, Sensing};
use crate::runtime::step::{
    CommandEffect, PlanPublisher, PushCounts, PushReport, RunSummary, obey_operator,
};
use crate::runtime::supervisor::{Observations, Supervisor};
use crate::scan::clock::{Clock, VirtualClock};
use crate::scan::sim::{SimConfig, SimScanner};
use crate::scan::{ScanEvent, ScanSettings, Scanner};
use crate::tactile::calibration::onset::DEFAULT_TOUCHED_LEVEL;
use crate::tactile::calibration::{CreepCompensator, CreepLaw};
use crate::tactile::{ContactImage, PoseConfig, PoseEstimator};
use crate::telemetry::StopReason;
use crate::telemetry::bus::TelemetryBus;
use crate::telemetry::records::{
    CycleRecord, FrameRecord, LoopCommand, PoseRecord, StatusRecord, StoppedRecord, Telemetry,
    TruthRecord,
};
use crate::world::peg::InGraspPeg;
use crate::world::{SlidingWorld, WorldError};
use reorient_sensor::protocol::FrameMode;

/// Seconds between status records.
const STATUS_PERIOD_S: f64 = 0.1;

/// The tactile path: the scanner rendering the world's peg, and the pose estimator.
struct TactileChain {
    scanner: SimScanner<VirtualClock>,
    estimator: PoseEstimator,
    /// The peg's true pose, for the scanner's contact source.
    truth: Arc<Mutex<Pose>>,
    /// Notes every taxel's load onset from the raw levels from the start, so that
    /// compensation switched on later divides by the creep of each taxel's whole loaded
    /// time.
    compensator: CreepCompensator,
    /// Whether the loop thresholds the compensated levels instead of the device's bits.
    compensating: bool,
}

/// Why a simulation could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error("world: {0}")]
    World(#[from] WorldError),
    #[error("arm: {0}")]
    Arm(String),
    #[error("settings: {0}")]
    Config(String),
    #[error("scanner: {0}")]
    Scanner(String),
}

/// The running simulation.
pub struct PegSim {
    config: Scenario,
    world: SlidingWorld<InGraspPeg>,
    /// A pusher at each end; the loop drives the active one.
    pushers: Pushers,
    reorienter: Reorienter,
    supervisor: Supervisor,
    clock: VirtualClock,
    tactile: Option<TactileChain>,
    pub telemetry: TelemetryBus<Telemetry>,
    /// The arm is held; the loop keeps observing.
    paused: bool,
    plans: PlanPublisher,
    last_status_at: Option<f64>,
    stop_published: bool,
    run_started_at: f64,
    pushes: PushCounts,
    heading: HeadingTracker,
    /// The last pose the loop saw: where a transit's waypoints come from.
    last_seen: Option<crate::geometry::Pose>,
    /// The true pose when each of the sequencer's pushes ended.
    push_truths: Vec<Pose>,
    /// The true pose when the run began.
    run_start: Pose,
}

impl PegSim {
    pub fn new(config: Scenario) -> Result<Self, SimError> {
        if !(config.control_dt.is_finite()
            && config.control_dt > 0.0
            && config.physics_substeps > 0
            && config.contact_slack_mm.is_finite()
            && config.contact_slack_mm >= 0.0)
        {
            return Err(SimError::Config(
                "the control period and substeps must be positive, the contact slack finite and ≥ 0"
                    .into(),
            ));
        }
        let world = SlidingWorld::new(config.peg, config.start)?;
        let world_start = config.start;
        // Each arm homed with its link along its end's pure translation line: the −x
        // pusher's tip on its end, the +x pusher's parked behind its own.
        let pushers = Pushers::new(
            config.cartesian,
            &config.peg,
            &config.start,
            config.reorient.multi_push.transit,
        )
        .map_err(SimError::Arm)?;
        let clock = VirtualClock::new();
        let tactile = match &config.sensing {
            Sensing::Ideal => None,
            Sensing::Tactile(sim) => Some(tactile_chain(&config, sim, clock.clone())?),
        };
        Ok(Self {
            reorienter: Reorienter::new(config.reorient.clone(), config.peg, config.target),
            supervisor: Supervisor::new(config.supervisor),
            config,
            world,
            pushers,
            clock,
            tactile,
            telemetry: TelemetryBus::new(),
            paused: false,
            plans: PlanPublisher::default(),
            last_status_at: None,
            stop_published: false,
            run_started_at: 0.0,
            pushes: PushCounts::default(),
            heading: HeadingTracker::default(),
            last_seen: None,
            push_truths: Vec::new(),
            run_start: world_start,
        })
    }

    /// The virtual time (s).
    pub fn now(&self) -> f64 {
        self.clock.now_s()
    }

    /// The control period (s).
    pub fn control_dt(&self) -> f64 {
        self.config.control_dt
    }

    /// The peg's true pose.
    pub fn pose(&self) -> Pose {
        self.world.pose
    }

    /// What the loop sees: the contact from the arm's encoders; the peg's pose and the
    /// pure translation line from the world (ideal) or from the tactile frame. `Ok(None)`:
    /// a frame without a pose.
    fn observe(&mut self) -> Result<Option<(PegObservation, f64)>, String> {
        let contact = self.pushers.measured_tip();
        let peg = self.config.peg.at_end(self.pushers.active());
        let (pose, heading, confidence) = match self.tactile.as_mut() {
            None => {
                let heading = peg
                    .ptl_heading(&self.world.pose)
                    .map_err(|e| e.to_string())?;
                (self.world.pose, heading, 1.0)
            }
            Some(chain) => {
                if let Ok(mut truth) = chain.truth.lock() {
                    *truth = self.world.pose;
                }
                let frame = next_frame(&mut chain.scanner)?;
                let now = self.clock.now_s();
                let mut record = FrameRecord::of_frame(&frame, now);
                if let Some(raw) = &frame.raw {
                    let on = chain.compensator.thresholded(now, raw, frame.threshold);
                    if chain.compensating {
                        record.bits = on.iter().map(|&b| u8::from(b)).collect();
                    }
                }
                // The levels go to the pose (its grey-level fit, as `Frame::contact_image`
                // gives them) unless creep compensation rewrote the bits from them.
                let image = if chain.compensating {
                    ContactImage::from_bits(record.bits.iter().map(|&b| b == 1).collect())
                } else {
                    frame.contact_image()
                }
                .map_err(|e| e.to_string())?;
                self.telemetry.publish(&Telemetry::Frame(record));
                let result = chain.estimator.estimate(&image);
                self.telemetry
                    .publish(&Telemetry::Pose(PoseRecord::of_result(
                        now, frame.seq, &result,
                    )));
                let Ok(seen) = result else {
                    return Ok(None);
                };
                let (pose, heading) = peg_pose_from_tactile(&peg, contact, &seen);
                (pose, heading, seen.confidence)
            }
        };
        let now = self.now();
        let observation = self.heading.observe(pose, contact, heading, now, 0.0);
        self.last_seen = Some(pose);
        Ok(Some((observation, confidence)))
    }

    /// One control period; the reason to stop, if any.
    pub fn cycle(&mut self) -> Option<StopReason> {
        if let Some(reason) = self.supervisor.stopped().cloned() {
            // A stop by the operator's command (an emergency stop, a quit) is published
            // here, on the first cycle after it: observers see every stop.
            self.publish_stop_once(&reason);
            return Some(reason);
        }
        let reason = self.control_period();
        self.publish_truth_and_status();
        if let Some(reason) = &reason {
            self.publish_stop_once(reason);
        }
        reason
    }

    fn publish_stop_once(&mut self, reason: &StopReason) {
        if !self.stop_published {
            self.stop_published = true;
            self.telemetry.publish(&Telemetry::Stopped(StoppedRecord {
                t: self.now(),
                reason: reason.clone(),
            }));
        }
    }

    /// One control period while stopped: the scanner, the pose estimator and the
    /// telemetry go on (frames, poses, truth, status), the arm stays held and the world
    /// runs with it held, so that every view, the threshold, the hold test and a recording
    /// keep working after a stop (the loop never goes dead).
    pub fn monitor(&mut self) {
        // A stop that came while stopped (the emergency stop replacing a target reached)
        // is published as every other stop is.
        if let Some(reason) = self.supervisor.stopped().cloned() {
            self.publish_stop_once(&reason);
        }
        // A sensor that fails while stopped changes nothing of the stop; the status
        // record says the scanner's state.
        let _ = self.observe();
        self.stop_axes();
        let dt = self.config.control_dt;
        // The world cannot fail with the arm held and the peg not pushed.
        let _ = self.physics(dt, true);
        self.publish_truth_and_status();
    }

    fn control_period(&mut self) -> Option<StopReason> {
        let dt = self.config.control_dt;
        let mut seen = Observations {
            now: self.now(),
            last_frame_at: Some(self.now()),
            contact_seen: Some(true),
            confidence: Some(1.0),
            ..Observations::default()
        };
        let (observation, confidence) = match self.observe() {
            Ok(Some(seen_now)) => seen_now,
            Ok(None) => {
                // No pose in this frame: hold the arm for the period and let the
                // supervisor count it.
                seen.contact_seen = Some(false);
                seen.confidence = None;
                return self.hold(dt, seen);
            }
            Err(e) => {
                seen.sensor_error = Some(e);
                return self.supervise(&seen);
            }
        };
        seen.confidence = Some(confidence);
        if self.paused {
            return self.hold(dt, seen);
        }
        if self.pushers.transit().is_some() {
            return self.transit_period(dt, seen);
        }
        if self.reorienter.config().strategy != crate::plan::Strategy::MultiPush {
            // The thesis's strategies stop as soon as the true pose is within the
            // tolerances, as they always have; multi-push stops where its plan ends, on
            // what it sees, and the truth is judged then (below).
            let (dp, da) = self.world.pose.error_to(&self.reorienter.target());
            seen.target_error = Some((dp, da.to_degrees()));
        }
        let decision = self.reorienter.update(&observation, dt);
        let ended = self.reorienter.outcomes().len();
        self.push_truths.truncate(ended);
        while self.push_truths.len() < ended {
            self.push_truths.push(self.world.pose);
        }
        self.publish_plan_if_new();
        match decision.clone() {
            Decision::Finished { .. } => {
                // The sequencer stops on what it sees; the supervisor judges the true pose.
                let (dp, da) = self.world.pose.error_to(&self.reorienter.target());
                seen.target_error = Some((dp, da.to_degrees()));
                seen.finished = true;
                return self.supervise(&seen);
            }
            Decision::NoPlan(message) => {
                self.stop_axes();
                return Some(self.supervisor.stop(StopReason::NoPlan { message }).clone());
            }
            Decision::Push { end, .. } if end != self.pushers.active() => {
                // The other end's pusher takes over: a transit from what the loop sees.
                let motion = self
                    .pushers
                    .begin_transit(&self.config.peg, &observation.pose, end);
                self.pushes.transits += 1;
                self.publish_transit(&motion);
                return self.transit_period(dt, seen);
            }
            Decision::Push {
                direction,
                speed,
                command,
                ..
            } => {
                self.pushes.note(&command);
                if let Err(e) = self.pushers.drive(direction, speed, dt) {
                    seen.board_error = Some(e.to_string());
                    return self.supervise(&seen);
                }
                let record = CycleRecord::of_push(
                    self.now(),
                    &observation,
                    &decision,
                    self.reorienter.gains(),
                    confidence,
                    None,
                );
                if let Some(record) = record {
                    self.telemetry.publish(&Telemetry::Cycle(record));
                }
            }
        }
        if let Err(e) = self.physics(dt, false) {
            seen.workspace_violation = Some(e.to_string());
        }
        self.supervise(&seen)
    }

    /// One control period of a transit: the moving pusher driven toward its waypoint, the
    /// world run (the peg stays put until the arriving pusher touches it).
    fn transit_period(&mut self, dt: f64, mut seen: Observations) -> Option<StopReason> {
        let speed = self.config.reorient.v0;
        match self.pushers.drive_transit(&mut self.world, speed, dt) {
            Ok(Some(TransitStep::Phase(motion) | TransitStep::Arrived(motion))) => {
                self.publish_transit(&motion);
            }
            Ok(None) => {}
            Err(e) => {
                seen.board_error = Some(e.to_string());
                return self.supervise(&seen);
            }
        }
        // Holding: the leaving pusher may back off its end without losing anything.
        if let Err(e) = self.physics(dt, true) {
            seen.workspace_violation = Some(e.to_string());
        }
        self.supervise(&seen)
    }

    fn publish_transit(&mut self, motion: &crate::runtime::pushers::TransitMotion) {
        let record = motion.record(self.now());
        self.telemetry.publish(&Telemetry::Transit(record));
    }

    /// Hold the arm for the period: the world still runs (the axes decelerate).
    fn hold(&mut self, dt: f64, mut seen: Observations) -> Option<StopReason> {
        self.stop_axes();
        if let Err(e) = self.physics(dt, true) {
            seen.workspace_violation = Some(e.to_string());
        }
        self.supervise(&seen)
    }

    fn publish_plan_if_new(&mut self) {
        self.plans
            .publish_if_new(&self.reorienter, self.clock.now_s(), &mut self.telemetry);
    }

    /// The world's truth every cycle; the loop's health every 100 ms.
    fn publish_truth_and_status(&mut self) {
        let now = self.now();
        let pose = self.world.pose;
        let active = self.pushers.active();
        let idle = self.pushers.true_tip(active.other());
        let truth = TruthRecord {
            idle_tip: Some([idle.x, idle.y]),
            ..TruthRecord::of_peg(now, &self.config.peg, &pose, self.pushers.true_tip(active))
        };
        self.telemetry.publish(&Telemetry::Truth(truth));
        if self
            .last_status_at
            .is_some_and(|t| now - t < STATUS_PERIOD_S)
        {
            return;
        }
        self.last_status_at = Some(now);
        let (scanner, frames) = match &self.tactile {
            Some(chain) => (
                format!("sim: {:?}", chain.scanner.state()).to_lowercase(),
                chain.scanner.stats().frames,
            ),
            None => ("ideal (no scanner)".to_owned(), self.pushes.cycles),
        };
        let status = StatusRecord {
            t: now,
            scanner,
            board: format!("sim: {}", self.pushers.lifecycle()),
            frames,
            scan_rate_hz: 1.0 / self.config.control_dt,
            latency_median_s: None,
            latency_p99_s: None,
            dropped_frames: 0,
            lost_frames: 0,
            paused: self.paused,
            telemetry_dropped: 0,
        };
        self.telemetry.publish(&Telemetry::Status(status));
    }

    /// Obey the operator. Errors (a gain that is not finite, a threshold the scanner
    /// refuses) change nothing.
    pub fn command(&mut self, command: LoopCommand) -> Result<(), String> {
        match command {
            LoopCommand::ResetEmergencyStop => return self.reset_emergency_stop(),
            LoopCommand::EmergencyStop
                if self.supervisor.stopped() != Some(&StopReason::EmergencyStop) =>
            {
                // A new stop (over a run or over an earlier stop): published afresh.
                self.stop_published = false;
            }
            _ => {}
        }
        let effect = obey_operator(
            command,
            &mut self.reorienter,
            &mut self.supervisor,
            &mut self.paused,
        )?;
        match effect {
            CommandEffect::Nothing => {}
            CommandEffect::StopAxes => self.stop_axes(),
            CommandEffect::Threshold(level) => match self.tactile.as_mut() {
                Some(chain) => chain
                    .scanner
                    .set_threshold(level)
                    .map_err(|e| e.to_string())?,
                None => return Err("ideal sensing has no threshold".into()),
            },
            CommandEffect::CreepCompensation(law) => {
                let Some(chain) = self.tactile.as_mut() else {
                    return Err("ideal sensing has no creep to compensate".into());
                };
                if self.config.frame_mode != FrameMode::Raw {
                    return Err("creep compensation needs raw levels (frame mode raw)".into());
                }
                match law {
                    Some(law) => {
                        law.validate().map_err(|e| e.to_string())?;
                        chain.compensator.set_law(law);
                        chain.compensating = true;
                    }
                    None => chain.compensating = false,
                }
            }
        }
        Ok(())
    }

    /// Why the run stopped, if it has.
    pub fn stopped(&self) -> Option<StopReason> {
        self.supervisor.stopped().cloned()
    }

    /// Whether the arm is held by the operator.
    pub fn is_paused(&self) -> bool {
        self.paused
    }

    /// Run the board and the world for `dt`: the world follows the tip's true net push
    /// ([`NetPush`]); `holding`: the axes are stopping.
    fn physics(&mut self, dt: f64, holding: bool) -> Result<(), WorldError> {
        let h = dt / self.config.physics_substeps as f64;
        for _ in 0..self.config.physics_substeps {
            let stepped =
                self.pushers
                    .advance(&mut self.world, h, holding, self.config.contact_slack_mm);
            self.clock.advance(h);
            stepped?;
        }
        Ok(())
    }

    /// The true pose's error to the target, for reports.
    pub fn target(&self) -> Pose {
        self.reorienter.target()
    }

    fn stop_axes(&mut self) {
        self.pushers.stop();
    }

    fn supervise(&mut self, seen: &Observations) -> Option<StopReason> {
        let reason = self.supervisor.check(seen).cloned();
        if reason.is_some() {
            self.stop_axes();
        }
        reason
    }

    /// Run until the supervisor stops the loop.
    pub fn run(&mut self) -> RunSummary {
        while self.cycle().is_none() {}
        self.summary()
    }

    /// Start a new run from where the peg is after a stop (not after an emergency stop,
    /// which only [`PegSim::reset_emergency_stop`] clears).
    pub fn rearm(&mut self) {
        if matches!(self.supervisor.stopped(), Some(StopReason::EmergencyStop)) {
            return;
        }
        self.begin_run();
    }

    /// Clear the emergency stop in force: the run goes on where the stop caught it — the
    /// sequencer's plan and a pusher's transit as they were, the peg held meanwhile — or
    /// toward a target given while stopped (which the sequencer plans afresh). Refused
    /// when no emergency stop is in force.
    pub fn reset_emergency_stop(&mut self) -> Result<(), String> {
        if self.supervisor.stopped() != Some(&StopReason::EmergencyStop) {
            return Err("no emergency stop is in force".into());
        }
        // The run's counts and its start stay: it is the same run, resumed.
        self.supervisor.rearm(self.now());
        self.stop_published = false;
        Ok(())
    }

    /// The supervisor re-armed and the run's counts cleared, from now and here.
    fn begin_run(&mut self) {
        self.supervisor.rearm(self.now());
        self.stop_published = false;
        self.paused = false;
        self.pushes = PushCounts::default();
        self.run_started_at = self.now();
        self.run_start = self.world.pose;
        self.push_truths.clear();
    }

    /// The run so far: how it ended (or `Timeout` at the current time if it has not).
    pub fn summary(&self) -> RunSummary {
        let duration = self.now() - self.run_started_at;
        let reason = self
            .supervisor
            .stopped()
            .cloned()
            .unwrap_or(StopReason::Timeout { after_s: duration });
        let log = self
            .reorienter
            .outcomes()
            .iter()
            .enumerate()
            .map(|(k, o)| PushReport::of(o, self.push_truths.get(k)))
            .collect();
        RunSummary::of_run(
            reason,
            (&self.run_start, &self.world.pose, &self.reorienter.target()),
            duration,
            &self.pushes,
            log,
        )
    }
}

/// The scanner on the simulation's clock, rendering the world's peg.
fn tactile_chain(
    config: &Scenario,
    sim: &SimConfig,
    clock: VirtualClock,
) -> Result<TactileChain, SimError> {
    let truth = Arc::new(Mutex::new(config.start));
    let shared = truth.clone();
    let peg = config.peg;
    let source = move |_t: f64| {
        let pose = shared.lock().map(|p| *p).ok();
        pose.and_then(|p| peg.sensor_regions(&p).ok())
            .unwrap_or_default()
    };
    let mut scanner = SimScanner::new(*sim, Box::new(source), clock)
        .map_err(|e| SimError::Scanner(e.to_string()))?;
    let rate = (1.0 / config.control_dt).round();
    if !(1.0..=f64::from(u16::MAX)).contains(&rate) {
        return Err(SimError::Config(format!(
            "a control period of {} s is no frame rate",
            config.control_dt
        )));
    }
    scanner
        .configure()
        .map_err(|e| SimError::Scanner(e.to_string()))?;
    scanner
        .activate(ScanSettings {
            rate_hz: rate as u16,
            threshold: config.threshold,
            mode: config.frame_mode,
        })
        .map_err(|e| SimError::Scanner(e.to_string()))?;
    let layout = sim.layout;
    let taxels = usize::from(layout.rows) * usize::from(layout.cols);
    Ok(TactileChain {
        scanner,
        estimator: PoseEstimator::new(PoseConfig::default()),
        truth,
        compensator: CreepCompensator::new(CreepLaw::NONE, taxels, DEFAULT_TOUCHED_LEVEL),
        compensating: false,
    })
}

/// The next frame, skipping the scanner's other events.
fn next_frame(scanner: &mut SimScanner<VirtualClock>) -> Result<crate::scan::Frame, String> {
    for _ in 0..64 {
        match scanner.next_event().map_err(|e| e.to_string())? {
            Some(ScanEvent::Frame(frame)) => return Ok(frame),
            Some(ScanEvent::Error(e)) => return Err(e.to_string()),
            Some(ScanEvent::Disconnected { reason }) => return Err(reason),
            Some(_) => {}
            None => return Err("the scanner ended".into()),
        }
    }
    Err("no frame among the scanner's events".into())
}
