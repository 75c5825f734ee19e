//! One-step maneuvers (thesis §5.1): a single rotation about a fixed centre.
//!
//! Any change of pose with a change of orientation is one rotation, about the rigid
//! motion's fixed point C = (I − R)⁻¹ (p′ − R p); without one it is a translation. Pushing
//! can make it only if C lies on the start pose's locus line (or, for a translation, if it
//! runs along the pure translation line): the feasibility test is
//! [`super::Plan::is_feasible`] on the one plan returned.

use nalgebra::Matrix2;

use super::segment::Segment;
use super::{Plan, PlanError, PlanRequest, Strategy};
use crate::geometry::rotation;
use crate::geometry::{Pose, wrap_angle};

/// Turns smaller than this (rad, 0.25°) are planned as a translation: the centre of such
/// a turn lies so far along the locus that its pushing angle is below any usable band,
/// and the straight-line law tracks the push instead, leaving the small turn as error.
pub const TRANSLATION_TURN: f64 = 0.25 * std::f64::consts::PI / 180.0;

/// The single rotation (or translation) from `start` to `target`.
pub fn plan(start: &Pose, target: &Pose, request: &PlanRequest) -> Result<Vec<Plan>, PlanError> {
    let turn = wrap_angle(target.angle - start.angle);
    let g = request.geometry;
    let segment = if turn.abs() < TRANSLATION_TURN {
        Segment::Translation {
            offset: target.position - start.position,
        }
    } else {
        let r = rotation(turn);
        let fixed =
            (Matrix2::identity() - r)
                .try_inverse()
                .ok_or_else(|| PlanError::NoSolution {
                    strategy: Strategy::OneStep.name(),
                    why: "the rotation has no fixed point".into(),
                })?
                * (target.position - r * start.position);
        // Turn the way a push turns about that centre (its side of the locus).
        let locus_centre = start.to_world(g.locus_centre());
        let s = (fixed - locus_centre).dot(&start.direction_to_world(g.locus_direction()));
        let sense = if s == 0.0 { turn.signum() } else { s.signum() };
        let sweep = if turn * sense < 0.0 {
            turn + sense * std::f64::consts::TAU
        } else {
            turn
        };
        Segment::Arc {
            centre: fixed,
            sweep,
        }
    };
    Ok(vec![Plan {
        strategy: Strategy::OneStep,
        start: *start,
        target: *target,
        steps: vec![request.step(*start, segment, g)],
        branch: "single rotation".into(),
    }])
}
