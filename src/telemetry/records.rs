//! What the closed loop publishes and what it obeys: the records of the telemetry stream
//! (one [`Telemetry`] per stage output) and the operator's [`LoopCommand`]s.
//!
//! These are the contract between the loop and its observers — the dashboard draws them,
//! the recorder writes them (one channel per variant), replay reads them back — so they
//! are plain data in the units and frames of ARCHITECTURE.md: mm, radians, seconds on the
//! loop's clock, the pad frame S (origin at the outer corner of taxel (0, 0), x along
//! columns). Poses are `[x_mm, y_mm, angle_rad]` (the peg's centre and axis angle).

use serde::{Deserialize, Serialize};

use crate::plan::sequencer::Decision;

use crate::control::Gains;
use crate::estimate::PegObservation;
use crate::geometry::Pose;
use crate::geometry::Vec2;
use crate::plan::{Plan, Segment, Strategy};
use crate::scan::Frame;
use crate::tactile::calibration::CreepLaw;
use crate::tactile::{ContactPose, NoPose};
use crate::telemetry::StopReason;
use crate::world::peg::InGraspPeg;

/// One record of the telemetry stream.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Telemetry {
    Frame(FrameRecord),
    Pose(PoseRecord),
    Cycle(CycleRecord),
    Plan(PlanRecord),
    Truth(TruthRecord),
    Status(StatusRecord),
    Stopped(StoppedRecord),
    Transit(TransitRecord),
}

impl Telemetry {
    /// The record's time on the loop's clock (s).
    pub fn time(&self) -> f64 {
        match self {
            Telemetry::Frame(r) => r.t,
            Telemetry::Pose(r) => r.t,
            Telemetry::Cycle(r) => r.t,
            Telemetry::Plan(r) => r.t,
            Telemetry::Truth(r) => r.t,
            Telemetry::Status(r) => r.t,
            Telemetry::Stopped(r) => r.t,
            Telemetry::Transit(r) => r.t,
        }
    }
}

/// A tactile frame as the loop received it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameRecord {
    pub t: f64,
    /// The scanner's frame count.
    pub seq: u64,
    pub rows: u8,
    pub cols: u8,
    /// The comparator threshold in force.
    pub threshold: u8,
    /// One byte per taxel, row-major, pad row 0 first: 1 is contact — the device's bits,
    /// or the creep-compensated image when the loop compensates.
    pub bits: Vec<u8>,
    /// The raw 8-bit levels, row-major, when the device sent them.
    pub raw: Option<Vec<u8>>,
}

impl FrameRecord {
    /// The record of `frame`, received at `t`.
    pub fn of_frame(frame: &Frame, t: f64) -> Self {
        Self {
            t,
            seq: frame.seq,
            rows: frame.rows,
            cols: frame.cols,
            threshold: frame.threshold,
            bits: (0..frame.taxel_count())
                .map(|k| u8::from(frame.is_on(k)))
                .collect(),
            raw: frame.raw.clone(),
        }
    }

    /// Whether taxel (row, col) is in contact; false outside the frame.
    pub fn is_on(&self, row: usize, col: usize) -> bool {
        row < usize::from(self.rows)
            && col < usize::from(self.cols)
            && self.bits.get(row * usize::from(self.cols) + col) == Some(&1)
    }
}

/// A line x cos θ + y sin θ = ρ in the pad frame (mm, rad), as the Hough stage found it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LineRecord {
    pub rho_mm: f64,
    pub theta_rad: f64,
}

/// The pose stage's result for one frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseRecord {
    pub t: f64,
    /// The frame it came from.
    pub seq: u64,
    /// The pose, when the frame gave one.
    pub pose: Option<PoseSummary>,
    /// Why the frame gave none.
    pub no_pose: Option<String>,
}

/// The parts of a [`ContactPose`] observers show.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseSummary {
    pub centre_mm: [f64; 2],
    /// The fused axis angle (rad, unwrapped over time).
    pub angle_rad: f64,
    pub moments_angle_rad: f64,
    pub hough_angle_rad: Option<f64>,
    pub width_mm: Option<f64>,
    /// Which estimate was used: `moments`, `hough` or `edge_model`.
    pub source: String,
    pub confidence: f64,
    pub clipped: bool,
    pub area_mm2: f64,
    /// The peg's sides and visible ends, when Hough paired them.
    pub lines: Vec<LineRecord>,
    /// The chosen footprint's two long sides and its seen ends, when edges gave one: the
    /// edge lines of the estimate in use (the Hough pairing runs only when the model fit
    /// from the moments fails, so `lines` is often empty). Left out when empty, so that a
    /// recording made before the field existed reprocesses with it "not compared".
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub footprint_lines: Vec<LineRecord>,
}

impl PoseRecord {
    /// The record of the pose stage's result for frame `seq` at `t`.
    pub fn of_result(t: f64, seq: u64, result: &Result<ContactPose, NoPose>) -> Self {
        match result {
            Ok(pose) => Self {
                t,
                seq,
                pose: Some(PoseSummary::of_pose(pose)),
                no_pose: None,
            },
            Err(why) => Self {
                t,
                seq,
                pose: None,
                no_pose: Some(why.to_string()),
            },
        }
    }
}

impl PoseSummary {
    pub fn of_pose(pose: &ContactPose) -> Self {
        let lines = pose
            .sides
            .iter()
            .flat_map(|s| s.sides.iter().chain(&s.ends))
            .map(|line| {
                // The fitted line runs through its centroid along `direction`; its normal
                // is the direction turned by +90°, and ρ the centroid's offset along it.
                let normal = line.fit.direction + std::f64::consts::FRAC_PI_2;
                let c = line.fit.centroid;
                LineRecord {
                    rho_mm: c.x * normal.cos() + c.y * normal.sin(),
                    theta_rad: normal,
                }
            })
            .collect();
        Self {
            footprint_lines: pose.footprint.as_ref().map_or(Vec::new(), footprint_lines),
            centre_mm: [pose.centre_of_pressure.x, pose.centre_of_pressure.y],
            angle_rad: pose.axis_angle,
            moments_angle_rad: pose.moments_angle,
            hough_angle_rad: pose.hough_angle,
            width_mm: pose.width,
            source: serde_json::to_value(pose.source)
                .ok()
                .and_then(|v| v.as_str().map(str::to_owned))
                .unwrap_or_default(),
            confidence: pose.confidence,
            clipped: pose.clipped,
            area_mm2: pose.area,
            lines,
        }
    }
}

/// A footprint's long sides (its centre line ± half the width along the normal) and its
/// seen ends (normal to the axis), as lines x cos θ + y sin θ = ρ.
fn footprint_lines(f: &crate::tactile::footprint::Footprint) -> Vec<LineRecord> {
    let line = |normal: Vec2, through: Vec2| LineRecord {
        rho_mm: normal.x * through.x + normal.y * through.y,
        theta_rad: normal.y.atan2(normal.x),
    };
    let (axis, normal) = (f.axis(), f.normal());
    let mid = f.centre_line_point(0.0);
    let mut lines = vec![
        line(normal, mid + normal * (f.width / 2.0)),
        line(normal, mid - normal * (f.width / 2.0)),
    ];
    lines.extend(
        [f.lo, f.hi]
            .into_iter()
            .flatten()
            .map(|t| line(axis, f.centre_line_point(t))),
    );
    lines
}

/// One control cycle: the states relative to the tracked segment and the command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleRecord {
    pub t: f64,
    /// The peg's pose as the loop sees it.
    pub pose: [f64; 3],
    /// The contact (the arm's tip from its encoders), mm.
    pub tip: [f64; 2],
    /// The end pushed (recordings made before there were two are of the −x end).
    #[serde(default)]
    pub end: crate::world::peg::PegEnd,
    /// φ (rad), d (mm), h (mm·s) of eqs. 6.5–6.7.
    pub phi: f64,
    pub d: f64,
    pub h: f64,
    /// The commanded pushing angle (rad) and whether it was saturated.
    pub theta: f64,
    pub saturated: bool,
    /// The segment being tracked (0-based), of how many, and how far along (0–1).
    pub segment: usize,
    pub segments: usize,
    pub progress: f64,
    /// Pushing speed V0 (mm/s).
    pub v0: f64,
    /// The gains in use (k_φ, k_d, k_i).
    pub gains: [f64; 3],
    /// The push direction (unit, pad frame).
    pub direction: [f64; 2],
    /// The frame's pose confidence.
    pub confidence: f64,
    /// From the frame's arrival to the board command (s), when measured.
    pub latency_s: Option<f64>,
}

impl CycleRecord {
    /// The record of the cycle at `t` that decided `decision` from `seen` with `gains`;
    /// `None` when the decision was no push.
    pub fn of_push(
        t: f64,
        seen: &PegObservation,
        decision: &Decision,
        gains: Option<Gains>,
        confidence: f64,
        latency_s: Option<f64>,
    ) -> Option<Self> {
        let Decision::Push {
            end,
            direction,
            speed,
            state,
            command,
            h,
            segment,
            segments,
        } = decision
        else {
            return None;
        };
        let tip = seen.estimator.contact;
        Some(Self {
            t,
            pose: pose_array(&seen.pose),
            tip: [tip.x, tip.y],
            end: *end,
            phi: state.phi,
            d: state.d,
            h: *h,
            theta: command.theta,
            saturated: command.saturated,
            segment: *segment,
            segments: *segments,
            progress: state.progress,
            v0: *speed,
            gains: gains.map_or([f64::NAN; 3], |g| [g.k_phi, g.k_d, g.k_i.unwrap_or(0.0)]),
            direction: [direction.x, direction.y],
            confidence,
            latency_s,
        })
    }
}

/// One step of a plan, for drawing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// `arc` or `translation`.
    pub kind: String,
    pub start: [f64; 3],
    pub end: [f64; 3],
    /// The rotation centre (arcs).
    pub centre: Option<[f64; 2]>,
    /// The rotation (rad, counter-clockwise positive; 0 for a translation).
    pub sweep_rad: f64,
    /// The pushing angle the step needs (rad).
    pub pushing_angle_rad: f64,
    /// The peg centre's path, sampled.
    pub path: Vec<[f64; 2]>,
}

/// A new plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanRecord {
    pub t: f64,
    pub strategy: String,
    pub branch: String,
    pub target: [f64; 3],
    pub steps: Vec<StepRecord>,
}

/// Points sampled along each step's peg-centre path.
const PATH_SAMPLES: usize = 16;

impl PlanRecord {
    pub fn of_plan(t: f64, plan: &Plan) -> Self {
        let steps = plan
            .steps
            .iter()
            .map(|step| {
                let (kind, centre, sweep) = match step.segment {
                    Segment::Arc { centre, sweep } => ("arc", Some([centre.x, centre.y]), sweep),
                    Segment::Translation { .. } => ("translation", None, 0.0),
                };
                StepRecord {
                    kind: kind.into(),
                    start: pose_array(&step.start),
                    end: pose_array(&step.end),
                    centre,
                    sweep_rad: sweep,
                    pushing_angle_rad: step.push.pushing_angle,
                    path: (0..=PATH_SAMPLES)
                        .map(|k| {
                            let p = step
                                .segment
                                .pose_at(&step.start, k as f64 / PATH_SAMPLES as f64);
                            [p.position.x, p.position.y]
                        })
                        .collect(),
                }
            })
            .collect();
        Self {
            t,
            strategy: plan.strategy.name().into(),
            branch: plan.branch.clone(),
            target: pose_array(&plan.target),
            steps,
        }
    }
}

/// The simulated world's truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthRecord {
    pub t: f64,
    pub pose: [f64; 3],
    /// The pusher's true position (mm): the active one's.
    pub tip: [f64; 2],
    /// The other pusher's true position (rigs with a pusher at each end; recordings made
    /// before them have none).
    #[serde(default)]
    pub idle_tip: Option<[f64; 2]>,
    /// The peg's outline (its corners, counter-clockwise, pad frame).
    pub outline: Vec<[f64; 2]>,
}

impl TruthRecord {
    /// The truth at `t`: `peg` at `pose`, the pusher's tip at `tip`.
    pub fn of_peg(t: f64, peg: &InGraspPeg, pose: &Pose, tip: Vec2) -> Self {
        Self {
            t,
            pose: pose_array(pose),
            tip: [tip.x, tip.y],
            idle_tip: None,
            outline: peg.outline(pose).iter().map(|p| [p.x, p.y]).collect(),
        }
    }
}

/// Where a transit between the ends is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TransitPhase {
    /// The pusher that pushed backs off to its park point.
    Retract,
    /// The other pusher travels to its approach point.
    Travel,
    /// It approaches its end's contact.
    Approach,
    /// It is at its end: the loop pushes with it from now on.
    Arrived,
}

impl TransitPhase {
    pub fn name(self) -> &'static str {
        match self {
            TransitPhase::Retract => "retract",
            TransitPhase::Travel => "travel",
            TransitPhase::Approach => "approach",
            TransitPhase::Arrived => "arrived",
        }
    }
}

/// A phase of a transit began: the push is being handed from one end's pusher to the
/// other's (published at each phase; the waypoints come from the estimated pose).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransitRecord {
    pub t: f64,
    pub from: crate::world::peg::PegEnd,
    pub to: crate::world::peg::PegEnd,
    pub phase: TransitPhase,
    /// Where the leaving pusher parks (mm, pad frame).
    pub park: [f64; 2],
    /// Where the arriving pusher starts its approach.
    pub approach: [f64; 2],
    /// The arriving end's contact as estimated.
    pub contact: [f64; 2],
}

/// The loop's health, published about every 100 ms.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StatusRecord {
    pub t: f64,
    /// The scanner's backend and lifecycle state, e.g. `sim: active`.
    pub scanner: String,
    /// The board's backend and lifecycle state.
    pub board: String,
    pub frames: u64,
    /// Frames per second achieved over the last second.
    pub scan_rate_hz: f64,
    /// Loop latency over the last second (s): median and 99th percentile.
    pub latency_median_s: Option<f64>,
    pub latency_p99_s: Option<f64>,
    /// Frames the loop dropped to keep up (a newer one was waiting). Both runners cycle
    /// every frame they read — in the real-time pipeline a slow cycle delays the next read
    /// instead (docs/runtime.md) — so it is 0 today; the link's own losses are
    /// `lost_frames`. Kept so that recordings keep one schema.
    pub dropped_frames: u64,
    /// Frames lost on the link (damaged or missing).
    pub lost_frames: u64,
    pub paused: bool,
    /// Telemetry records observers lost by falling behind.
    pub telemetry_dropped: u64,
}

/// The loop stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoppedRecord {
    pub t: f64,
    pub reason: StopReason,
}

/// What the operator can ask of the running loop.
#[derive(Debug, Clone, PartialEq)]
pub enum LoopCommand {
    /// Stop the arm where it is and keep observing.
    Pause,
    Resume,
    /// Reorient to this pose next (replans from where the peg is).
    SetTarget(Pose),
    SetStrategy(Strategy),
    SetGains(Gains),
    /// The comparator threshold, sent to the scanner.
    SetThreshold(u8),
    /// Compensate the sensor's creep with this law (appendix 2.2), or stop compensating
    /// (`None`): the loop thresholds each taxel's raw level divided by the law's factor
    /// for its time since load, and publishes those bits as the frame's contact image.
    /// Needs raw levels.
    SetCreepCompensation(Option<CreepLaw>),
    /// Stop the arm now and end the run with [`StopReason::EmergencyStop`].
    EmergencyStop,
    /// Clear an emergency stop so that the arm may move again (the operator's explicit
    /// reset; a loop that cannot clear one refuses it).
    ResetEmergencyStop,
    /// End the run.
    Quit,
}

/// A pose as `[x_mm, y_mm, angle_rad]`.
pub fn pose_array(pose: &Pose) -> [f64; 3] {
    [pose.position.x, pose.position.y, pose.angle]
}

/// The pose of `[x_mm, y_mm, angle_rad]`.
pub fn pose_of_array(a: [f64; 3]) -> Pose {
    Pose::new(a[0], a[1], a[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_round_trip_through_json_with_their_kind() {
        let record = Telemetry::Stopped(StoppedRecord {
            t: 1.5,
            reason: StopReason::LostContact { frames: 3 },
        });
        let text = serde_json::to_string(&record).unwrap();
        assert!(text.contains(r#""kind":"stopped""#), "{text}");
        assert!(text.contains(r#""reason":"lost_contact""#), "{text}");
        let back: Telemetry = serde_json::from_str(&text).unwrap();
        assert_eq!(back, record);
        assert_eq!(back.time(), 1.5);
    }

    #[test]
    fn frame_records_index_row_major() {
        let mut bits = vec![0u8; 6];
        bits[4] = 1; // row 1, col 1 of 2 × 3
        let r = FrameRecord {
            t: 0.0,
            seq: 0,
            rows: 2,
            cols: 3,
            threshold: 27,
            bits,
            raw: None,
        };
        assert!(r.is_on(1, 1));
        assert!(!r.is_on(0, 1) && !r.is_on(1, 3) && !r.is_on(2, 0));
    }
}
