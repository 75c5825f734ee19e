//! What the loop looks like to the dashboard: the latest record of each kind, and the
//! histories the plots need, with every telemetry record applied in order.

use std::collections::VecDeque;

use super::words::{stop_badge, stop_sentence};
use crate::telemetry::Telemetry;
use crate::telemetry::records::{
    CycleRecord, FrameRecord, PlanRecord, PoseRecord, StatusRecord, StoppedRecord, TransitPhase,
    TransitRecord, TruthRecord,
};

/// Seconds of history kept for the time-history charts (their widest window).
pub const HISTORY_S: f64 = 600.0;
/// Seconds between the peg outlines kept for the top-down view, and how many are kept.
pub const OUTLINE_INTERVAL_S: f64 = 1.0;
pub const OUTLINES_KEPT: usize = 12;
/// The contact path keeps a point when the contact has moved this far (mm).
pub const PATH_STEP_MM: f64 = 0.2;

/// One control cycle's states, for the charts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HistoryPoint {
    pub t: f64,
    pub phi: f64,
    pub d: f64,
    pub theta: f64,
    pub saturated: bool,
}

/// The loop as the records so far describe it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoopPicture {
    pub frame: Option<FrameRecord>,
    pub pose: Option<PoseRecord>,
    pub cycle: Option<CycleRecord>,
    pub plan: Option<PlanRecord>,
    pub truth: Option<TruthRecord>,
    pub status: Option<StatusRecord>,
    /// The transit between the ends under way (cleared when the pusher arrives).
    pub transit: Option<TransitRecord>,
    /// The stop, while the loop is stopped (cleared when it runs again).
    pub stopped: Option<StoppedRecord>,
    pub history: VecDeque<HistoryPoint>,
    /// The contact's path (the arm's tip), thinned to [`PATH_STEP_MM`].
    pub contact_path: Vec<[f64; 2]>,
    /// The true peg outline every [`OUTLINE_INTERVAL_S`], the latest [`OUTLINES_KEPT`].
    pub outlines: VecDeque<(f64, Vec<[f64; 2]>)>,
    /// Records applied, and frames among them.
    pub records: u64,
    pub frames: u64,
    /// Stop records so far (two stops may carry the same time: a new target refused at
    /// once).
    pub stops: u64,
    /// The latest record's time (s).
    pub now: f64,
    /// When the current run began: the first plan, or the first plan after a stop (s).
    pub run_started: Option<f64>,
    /// The latest stop's time, kept after the stop clears (s).
    pub last_stop_t: Option<f64>,
}

impl LoopPicture {
    /// Apply one record.
    pub fn apply(&mut self, record: Telemetry) {
        self.records += 1;
        self.now = self.now.max(record.time());
        match record {
            Telemetry::Frame(r) => {
                self.frames += 1;
                self.frame = Some(r);
            }
            Telemetry::Pose(r) => self.pose = Some(r),
            Telemetry::Cycle(r) => self.apply_cycle(r),
            Telemetry::Plan(r) => {
                let new_run = match (self.run_started, self.last_stop_t) {
                    (None, _) => true,
                    (Some(began), Some(stop)) => began < stop && r.t >= stop,
                    (Some(_), None) => false,
                };
                if new_run {
                    self.run_started = Some(r.t);
                }
                self.clear_stop_before(r.t);
                self.plan = Some(r);
            }
            Telemetry::Truth(r) => self.apply_truth(r),
            Telemetry::Status(r) => self.status = Some(r),
            Telemetry::Stopped(r) => {
                self.stops += 1;
                self.last_stop_t = Some(r.t);
                self.stopped = Some(r);
            }
            Telemetry::Transit(r) => {
                self.clear_stop_before(r.t);
                self.transit = (r.phase != TransitPhase::Arrived).then_some(r);
            }
        }
    }

    /// A record of the loop moving again (a cycle, a plan, a transit) after the stop
    /// shown: the stop is over (a new target, a reset emergency stop).
    fn clear_stop_before(&mut self, t: f64) {
        if self.stopped.as_ref().is_some_and(|s| t > s.t) {
            self.stopped = None;
        }
    }

    fn apply_cycle(&mut self, r: CycleRecord) {
        self.clear_stop_before(r.t);
        self.history.push_back(HistoryPoint {
            t: r.t,
            phi: r.phi,
            d: r.d,
            theta: r.theta,
            saturated: r.saturated,
        });
        while self.history.front().is_some_and(|p| r.t - p.t > HISTORY_S) {
            self.history.pop_front();
        }
        let moved = self
            .contact_path
            .last()
            .is_none_or(|p| (p[0] - r.tip[0]).hypot(p[1] - r.tip[1]) >= PATH_STEP_MM);
        if moved {
            self.contact_path.push(r.tip);
        }
        self.cycle = Some(r);
    }

    fn apply_truth(&mut self, r: TruthRecord) {
        let due = self
            .outlines
            .back()
            .is_none_or(|(t, _)| r.t - t >= OUTLINE_INTERVAL_S);
        if due {
            self.outlines.push_back((r.t, r.outline.clone()));
            if self.outlines.len() > OUTLINES_KEPT {
                self.outlines.pop_front();
            }
        }
        self.truth = Some(r);
    }

    /// The loop's state in a few words: the stop's badge, paused, running, or waiting.
    pub fn run_state(&self) -> String {
        if let Some(s) = &self.stopped {
            return stop_badge(&s.reason).into();
        }
        match &self.status {
            Some(s) if s.paused => "paused".into(),
            Some(_) => "running".into(),
            None => "waiting for the loop".into(),
        }
    }

    /// The stop as a sentence with what to do next, while stopped.
    pub fn stop_sentence(&self) -> Option<String> {
        let s = self.stopped.as_ref()?;
        let took = self
            .run_started
            .map(|began| s.t - began)
            .filter(|d| *d >= 0.0);
        Some(stop_sentence(&s.reason, took))
    }

    /// The emergency stop in force, if one is: its record.
    pub fn emergency_stop(&self) -> Option<&StoppedRecord> {
        self.stopped
            .as_ref()
            .filter(|s| s.reason == crate::telemetry::StopReason::EmergencyStop)
    }
}
