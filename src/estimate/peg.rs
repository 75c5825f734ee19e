//! State estimation's front end, shared by the lockstep simulation and the real-time
//! pipeline: from a tactile frame's [`ContactPose`] and the contact (the arm's tip from its
//! encoders), the peg's pose and pure translation line as the sequencer's
//! [`PegObservation`].
//!
//! The pose estimator gives the peg's centre of pressure and its axis up to a half turn;
//! the contact fixes both: the axis points from the pushed end towards the centre of
//! pressure (for the −x end; away from it for the +x end), and the peg's centre lies half a
//! length along it from the contact. The pure
//! translation line runs from the contact to the centre of pressure.

use crate::estimate::Observation;
use crate::geometry::{Pose, wrap_angle};
use crate::geometry::{Vec2, unit};
use crate::tactile::ContactPose;
use crate::world::SlidingBody;
use crate::world::peg::InGraspPeg;

/// What the peg is seen to be doing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PegObservation {
    /// The peg's pose (centre, axis angle) in the pad frame.
    pub pose: Pose,
    /// The contact point and pure-translation-line heading for the state estimator.
    pub estimator: Observation,
}

/// The peg's pose and the heading of its pure translation line (rad), from the tactile
/// estimate `seen` and the `contact`.
pub fn peg_pose_from_tactile(peg: &InGraspPeg, contact: Vec2, seen: &ContactPose) -> (Pose, f64) {
    peg_pose_from_axis(peg, contact, seen.centre_of_pressure, seen.axis_angle)
}

/// As [`peg_pose_from_tactile`], from the footprint's centre of pressure and axis angle
/// (rad, up to a half turn) alone — what a recording's pose record keeps.
pub fn peg_pose_from_axis(
    peg: &InGraspPeg,
    contact: Vec2,
    centre_of_pressure: Vec2,
    axis_angle: f64,
) -> (Pose, f64) {
    let to_centre = centre_of_pressure - contact;
    let mut inward = unit(axis_angle);
    if inward.dot(&to_centre) < 0.0 {
        inward = -inward;
    }
    // The peg's +x axis points inward from the −x end and outward from the +x end; the
    // centre lies the contact's x back along it (the pushed end's contact, `peg.end`).
    let local_x = peg.contact_local().x;
    let axis = if local_x < 0.0 { inward } else { -inward };
    let centre = contact - local_x * axis;
    let pose = Pose {
        position: centre,
        angle: axis.y.atan2(axis.x),
    };
    (pose, to_centre.y.atan2(to_centre.x))
}

/// The heading's rate of change from consecutive observations, for carrying the scan delay
/// forward (the state estimator's `heading_rate`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct HeadingTracker {
    last: Option<(f64, f64)>,
}

impl HeadingTracker {
    /// The observation of the peg at `pose` with its line at `heading`, seen at `now` (s)
    /// from a frame `age` seconds old when the contact was read.
    pub fn observe(
        &mut self,
        pose: Pose,
        contact: Vec2,
        heading: f64,
        now: f64,
        age: f64,
    ) -> PegObservation {
        let rate = match self.last {
            Some((t, h)) if now > t => wrap_angle(heading - h) / (now - t),
            _ => 0.0,
        };
        self.last = Some((now, heading));
        PegObservation {
            pose,
            estimator: Observation {
                contact,
                heading,
                heading_age: age,
                heading_rate: rate,
            },
        }
    }
}
