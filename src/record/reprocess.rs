//! Re-running the pipeline on a recording and comparing with what was recorded.
//!
//! - Pose: every recorded frame goes through a fresh [`PoseEstimator`] (the default
//!   [`PoseConfig`], as the loop uses it; frames in order, so the axis unwraps as it did
//!   live), and the result is compared, field by field, with the pose record of that
//!   frame.
//! - State: each control cycle's φ, d and progress are recomputed from the recorded
//!   contact (the tip), the heading of the pure translation line (tip → the centre of
//!   pressure of that frame's pose record with tactile sensing; from the world's truth
//!   with ideal sensing, where the loop read it from the world) and the path of the plan
//!   step being tracked, rebuilt from the plan record and the peg's contact point in the
//!   `config` metadata. With tactile sensing the pose the loop saw is recomputed too.
//!   A cycle without what that needs (no plan yet, no pose or truth at its time, no peg
//!   in the metadata) is counted as skipped.
//!
//! The control law itself is not re-run: its plant (δ from the locus fit) and its
//! integral state are not in the recording.
//!
//! A recording made by the same version reproduces exactly; numbers are compared with a
//! tolerance of [`TOLERANCE`] (relative, and absolute near 0) to allow nothing but the
//! last bit of a JSON round trip.

use serde::Serialize;
use serde_json::Value;

use super::reader::Session;
use crate::estimate::{Observation, PathReference, path_state, peg_pose_from_axis};
use crate::geometry::Vec2;
use crate::geometry::wrap_angle;
use crate::tactile::{ContactImage, PoseConfig, PoseEstimator};
use crate::telemetry::Telemetry;
use crate::telemetry::records::{
    CycleRecord, PlanRecord, PoseRecord, StepRecord, TruthRecord, pose_of_array,
};
use crate::world::SlidingBody;
use crate::world::peg::{InGraspPeg, PegContact};

/// Numbers closer than this (relative, or absolute below 1) are equal.
pub const TOLERANCE: f64 = 1e-9;

/// One difference between the recording and the re-run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Difference {
    /// The record's time (s).
    pub t: f64,
    /// `pose` or `state`.
    pub stage: &'static str,
    /// The field, as a JSON path into the record (`$.pose.angle_rad`).
    pub field: String,
    pub recorded: Value,
    pub reprocessed: Value,
}

/// What a re-run compared and found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReprocessReport {
    pub frames: u64,
    pub poses_compared: u64,
    /// Frames whose pose was never recorded (a `scan` recording has none): re-estimated,
    /// not compared — what was not recorded is no difference.
    pub poses_not_recorded: u64,
    pub cycles_compared: u64,
    pub cycles_skipped: u64,
    pub tolerance: f64,
    pub differences: Vec<Difference>,
}

/// The peg of a recording's `config` metadata (`peg`: width, length, grip, contact).
pub fn peg_from_session(session: &Session) -> Option<InGraspPeg> {
    let peg = session.metadata.json("config")?.get("peg")?.clone();
    let contact = match peg.get("contact")?.as_str()? {
        "end" => PegContact::End,
        "corner+1" => PegContact::Corner(1),
        "corner-1" => PegContact::Corner(-1),
        _ => return None,
    };
    Some(InGraspPeg {
        width_mm: peg.get("width_mm")?.as_f64()?,
        length_mm: peg.get("length_mm")?.as_f64()?,
        grip_load_n: peg.get("grip_load_n")?.as_f64()?,
        contact,
        ..InGraspPeg::default()
    })
}

/// Whether the recording's loop saw the peg through the tactile path (`config.sensing`).
pub fn tactile_sensing(session: &Session) -> bool {
    session
        .metadata
        .json("config")
        .and_then(|c| {
            c.get("sensing")
                .and_then(Value::as_str)
                .map(|s| s == "tactile")
        })
        .unwrap_or(false)
}

/// The path the contact follows in a recorded plan step: `contact_local` is the contact
/// in the peg's frame (as [`PathReference::of_step`] places it).
pub fn path_of_step(step: &StepRecord, contact_local: Vec2) -> Option<PathReference> {
    let start = pose_of_array(step.start);
    let contact = start.to_world(contact_local);
    match (step.kind.as_str(), step.centre) {
        ("arc", Some([x, y])) => {
            let centre = Vec2::new(x, y);
            let r = contact - centre;
            Some(PathReference::Arc {
                centre,
                rho: r.norm(),
                start_angle: r.y.atan2(r.x),
                sweep: step.sweep_rad,
            })
        }
        ("translation", _) => {
            let offset = Vec2::new(step.end[0] - step.start[0], step.end[1] - step.start[1]);
            Some(PathReference::Line {
                origin: contact,
                direction: offset.try_normalize(0.0)?,
                length: offset.norm(),
            })
        }
        _ => None,
    }
}

/// Re-run the pose and state estimation on `session` and compare.
pub fn reprocess(session: &Session) -> ReprocessReport {
    let mut report = ReprocessReport {
        frames: 0,
        poses_compared: 0,
        poses_not_recorded: 0,
        cycles_compared: 0,
        cycles_skipped: 0,
        tolerance: TOLERANCE,
        differences: Vec::new(),
    };
    let mut estimator = PoseEstimator::new(PoseConfig::default());
    let recorded_poses: Vec<&PoseRecord> = session
        .records
        .iter()
        .filter_map(|r| match r {
            Telemetry::Pose(p) => Some(p),
            _ => None,
        })
        .collect();
    let peg = peg_from_session(session);
    let tactile = tactile_sensing(session);
    let mut plan: Option<&PlanRecord> = None;
    let mut truth: Option<&TruthRecord> = None;
    let mut pose: Option<&PoseRecord> = None;
    for record in &session.records {
        match record {
            Telemetry::Frame(frame) => {
                report.frames += 1;
                let bits = frame.bits.iter().map(|&b| b != 0).collect();
                let result = match ContactImage::from_bits(bits) {
                    Ok(image) => estimator.estimate(&image),
                    Err(e) => {
                        report.differences.push(Difference {
                            t: frame.t,
                            stage: "pose",
                            field: "$".into(),
                            recorded: Value::Null,
                            reprocessed: Value::String(e.to_string()),
                        });
                        continue;
                    }
                };
                let again = PoseRecord::of_result(frame.t, frame.seq, &result);
                let recorded = recorded_poses
                    .iter()
                    .find(|p| p.seq == frame.seq && p.t == frame.t);
                match recorded {
                    Some(recorded) => {
                        report.poses_compared += 1;
                        compare(&mut report, frame.t, "pose", Some(*recorded), &again);
                    }
                    None => report.poses_not_recorded += 1,
                }
            }
            Telemetry::Plan(p) => plan = Some(p),
            Telemetry::Truth(t) => truth = Some(t),
            Telemetry::Pose(p) => pose = Some(p),
            Telemetry::Cycle(cycle) => {
                let heading = match (tactile, pose, truth, peg) {
                    (true, Some(p), _, _) if p.t == cycle.t => p.pose.as_ref().map(|s| {
                        let d = Vec2::new(s.centre_mm[0], s.centre_mm[1])
                            - Vec2::new(cycle.tip[0], cycle.tip[1]);
                        d.y.atan2(d.x)
                    }),
                    (false, _, Some(t), Some(peg)) if t.t == cycle.t => {
                        peg.ptl_heading(&pose_of_array(t.pose)).ok()
                    }
                    _ => None,
                };
                let again = match (heading, plan, peg) {
                    (Some(h), Some(plan), Some(peg)) => {
                        let seen = tactile.then_some(pose).flatten();
                        restate(cycle, h, plan, &peg, seen)
                    }
                    _ => None,
                };
                match again {
                    Some(again) => {
                        report.cycles_compared += 1;
                        compare(&mut report, cycle.t, "state", Some(cycle), &again);
                    }
                    None => report.cycles_skipped += 1,
                }
            }
            _ => {}
        }
    }
    report
}

/// The cycle record with its states (and, given the pose record, the pose the loop saw)
/// recomputed; `None` when the plan has no such step.
fn restate(
    cycle: &CycleRecord,
    heading: f64,
    plan: &PlanRecord,
    peg: &InGraspPeg,
    seen: Option<&PoseRecord>,
) -> Option<CycleRecord> {
    let step = plan.steps.get(cycle.segment)?;
    // The pushed end's peg: its contact and which way its axis points.
    let peg = &peg.at_end(cycle.end);
    let path = path_of_step(step, peg.contact_local())?;
    let contact = Vec2::new(cycle.tip[0], cycle.tip[1]);
    let state = path_state(
        &path,
        &Observation {
            contact,
            heading,
            heading_age: 0.0,
            heading_rate: 0.0,
        },
    );
    let mut again = cycle.clone();
    again.phi = state.phi;
    again.d = state.d;
    again.progress = state.progress;
    if let Some(summary) = seen.and_then(|p| p.pose.as_ref()) {
        // As the loop places the peg (estimate::peg_pose_from_tactile).
        let cop = Vec2::new(summary.centre_mm[0], summary.centre_mm[1]);
        let (pose, _) = peg_pose_from_axis(peg, contact, cop, summary.angle_rad);
        again.pose = [pose.position.x, pose.position.y, pose.angle];
    }
    Some(again)
}

fn compare<T: Serialize>(
    report: &mut ReprocessReport,
    t: f64,
    stage: &'static str,
    recorded: Option<&T>,
    again: &T,
) {
    let again = serde_json::to_value(again).unwrap_or(Value::Null);
    match recorded.map(serde_json::to_value) {
        Some(Ok(recorded)) => diff(&mut report.differences, t, stage, "$", &recorded, &again),
        _ => report.differences.push(Difference {
            t,
            stage,
            field: "$".into(),
            recorded: Value::Null,
            reprocessed: again,
        }),
    }
}

/// Every leaf where `a` and `b` differ (angles compared modulo 2π where the field is one).
fn diff(out: &mut Vec<Difference>, t: f64, stage: &'static str, at: &str, a: &Value, b: &Value) {
    let push = |out: &mut Vec<Difference>| {
        out.push(Difference {
            t,
            stage,
            field: at.to_owned(),
            recorded: a.clone(),
            reprocessed: b.clone(),
        })
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, va) in x {
                let vb = y.get(k).unwrap_or(&Value::Null);
                diff(out, t, stage, &format!("{at}.{k}"), va, vb);
            }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            for (k, (va, vb)) in x.iter().zip(y).enumerate() {
                diff(out, t, stage, &format!("{at}[{k}]"), va, vb);
            }
        }
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (
                x.as_f64().unwrap_or(f64::NAN),
                y.as_f64().unwrap_or(f64::NAN),
            );
            let close = |x: f64, y: f64| (x - y).abs() <= TOLERANCE * x.abs().max(y.abs()).max(1.0);
            let angle = at.ends_with("phi") || at == "$.pose[2]";
            if !(close(x, y) || angle && wrap_angle(x - y).abs() <= TOLERANCE) {
                push(out);
            }
        }
        _ if a != b => push(out),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn differences_name_the_field_and_ignore_the_last_bit() {
        let mut out = Vec::new();
        let a = json!({"t": 1.0, "pose": [1.0, 2.0, 3.0], "source": "moments", "lines": []});
        let b = json!({"t": 1.0 + 1e-13, "pose": [1.0, 2.5, 3.0], "source": "hough", "lines": [1]});
        diff(&mut out, 1.0, "pose", "$", &a, &b);
        let fields: Vec<&str> = out.iter().map(|d| d.field.as_str()).collect();
        assert_eq!(fields, ["$.lines", "$.pose[1]", "$.source"]);
    }

    #[test]
    fn a_translation_step_is_a_line_from_the_contact() {
        let step = StepRecord {
            kind: "translation".into(),
            start: [10.0, 5.0, 0.0],
            end: [14.0, 5.0, 0.0],
            centre: None,
            sweep_rad: 0.0,
            pushing_angle_rad: 0.0,
            path: vec![],
        };
        let Some(PathReference::Line {
            origin,
            direction,
            length,
        }) = path_of_step(&step, Vec2::new(-38.1, 0.0))
        else {
            panic!("a line");
        };
        assert!((origin - Vec2::new(-28.1, 5.0)).norm() < 1e-12);
        assert!((direction - Vec2::new(1.0, 0.0)).norm() < 1e-12 && (length - 4.0).abs() < 1e-12);
    }
}
