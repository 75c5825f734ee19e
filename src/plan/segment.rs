//! The pieces of a plan: rotations about fixed centres and pure translations, and what
//! each asks of the pusher.

use super::PlannedStep;
use crate::estimate::PathReference;
use crate::geometry::Pose;
use crate::geometry::{Vec2, cross, rotation};
use crate::mechanics::PushGeometry;

/// One motion of a plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Segment {
    /// Rotation by `sweep` (rad, counter-clockwise positive) about the fixed `centre`.
    Arc { centre: Vec2, sweep: f64 },
    /// Translation by `offset` (a push along the pure translation line).
    Translation { offset: Vec2 },
}

impl Segment {
    /// The pose after this segment, from `start`.
    pub fn apply(&self, start: &Pose) -> Pose {
        match *self {
            Segment::Arc { centre, sweep } => start.rotated_about(centre, sweep),
            Segment::Translation { offset } => start.translated(offset),
        }
    }

    /// The pose a fraction `t` ∈ [0, 1] of the way along.
    pub fn pose_at(&self, start: &Pose, t: f64) -> Pose {
        match *self {
            Segment::Arc { centre, sweep } => start.rotated_about(centre, sweep * t),
            Segment::Translation { offset } => start.translated(offset * t),
        }
    }

    /// How far the object-frame point `local` travels along this segment.
    pub fn path_length_of(&self, start: &Pose, local: Vec2) -> f64 {
        match *self {
            Segment::Arc { centre, sweep } => (start.to_world(local) - centre).norm() * sweep.abs(),
            Segment::Translation { offset } => offset.norm(),
        }
    }
}

/// What a segment asks of the pusher at the given contact geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushRequirement {
    /// The pushing angle θ from the pure translation line (rad); 0 for a translation.
    pub pushing_angle: f64,
    /// Signed offset s of the centre along the locus line (thesis frame y), or `None`
    /// for a translation.
    pub locus_offset: Option<f64>,
    /// Distance of the centre from the locus line: 0 when the centre is on the object's
    /// locus, as a push can only reach centres there (straight-line approximation).
    pub off_locus: f64,
    /// Radius of the contact point's path: the ρ of the curvilinear model (eq. 2.25);
    /// infinite for a translation.
    pub contact_radius: f64,
    /// Whether a push (never a pull) makes this motion: the turn's sense follows the side
    /// of the centre, and a translation runs along +pure translation line.
    pub pushable: bool,
}

/// The push that `segment` needs from `start` for an object with push geometry `geometry`.
pub fn push_requirement(
    segment: &Segment,
    start: &Pose,
    geometry: &PushGeometry,
) -> PushRequirement {
    let contact = start.to_world(geometry.contact);
    match *segment {
        Segment::Arc { centre, sweep } => {
            let locus_centre = start.to_world(geometry.locus_centre());
            let along = start.direction_to_world(geometry.locus_direction());
            let ptl = start.direction_to_world(geometry.ptl());
            let s = (centre - locus_centre).dot(&along);
            let off = (centre - locus_centre).dot(&ptl).abs();
            // θ > 0 (centre on the −y side, s < 0) turns the object clockwise.
            let pushable = s == 0.0 || sweep == 0.0 || s.signum() == sweep.signum();
            PushRequirement {
                pushing_angle: geometry.pushing_angle_for_offset(s, sweep),
                locus_offset: Some(s),
                off_locus: off,
                contact_radius: (contact - centre).norm(),
                pushable,
            }
        }
        Segment::Translation { offset } => {
            let ptl = start.direction_to_world(geometry.ptl());
            let along = offset.dot(&ptl);
            let across = cross(ptl, offset).abs();
            PushRequirement {
                pushing_angle: 0.0,
                locus_offset: None,
                off_locus: across,
                contact_radius: f64::INFINITY,
                pushable: along >= 0.0,
            }
        }
    }
}

/// The sweep from direction `from` to direction `to` about a centre, turning in the sense
/// `sense` (±1): in (0, 2π) for +1, in (−2π, 0) for −1, 0 for equal directions.
pub fn sweep_with_sense(from: Vec2, to: Vec2, sense: f64) -> f64 {
    let raw = cross(from, to).atan2(from.dot(&to));
    if raw == 0.0 {
        0.0
    } else if sense > 0.0 && raw < 0.0 {
        raw + std::f64::consts::TAU
    } else if sense < 0.0 && raw > 0.0 {
        raw - std::f64::consts::TAU
    } else {
        raw
    }
}

/// The point `p` turned by `sweep` about `centre`.
pub fn rotate_point(p: Vec2, centre: Vec2, sweep: f64) -> Vec2 {
    centre + rotation(sweep) * (p - centre)
}

/// Where the planned steps meet state estimation: the path the contact should follow is
/// the one a planned step moves it along.
impl PathReference {
    /// The path the contact follows during a planned step.
    pub fn of_step(step: &PlannedStep) -> Self {
        let contact = step.start.to_world(step.geometry.contact);
        match step.segment {
            Segment::Arc { centre, sweep } => {
                let r = contact - centre;
                PathReference::Arc {
                    centre,
                    rho: r.norm(),
                    start_angle: r.y.atan2(r.x),
                    sweep,
                }
            }
            Segment::Translation { offset } => PathReference::Line {
                origin: contact,
                direction: offset
                    .try_normalize(0.0)
                    .unwrap_or_else(|| step.start.direction_to_world(step.geometry.ptl())),
                length: offset.norm(),
            },
        }
    }
}
