//! The peg-in-gripper three-step (thesis §5.4, Fig. 5.4): rotate about the centre of
//! pressure until the pure translation line passes through the target centre of
//! pressure, push axially until the centres coincide, rotate back to the target
//! orientation. It moves the centre of pressure least, at the price of pushing at two
//! places: the rotations push the end across the axis (a centre of pressure that the
//! straight-line locus reaches only as δ → b, which the step's `off_locus` reports), and
//! the axial push may have to be at the far end when the peg must move out.

use super::segment::Segment;
use super::{Plan, PlanError, PlanRequest, Strategy};
use crate::geometry::{Pose, wrap_angle};
use crate::mechanics::PushGeometry;

pub fn plan(start: &Pose, target: &Pose, request: &PlanRequest) -> Result<Vec<Plan>, PlanError> {
    let g = request.geometry;
    let cop_a = start.to_world(g.centre_of_pressure());
    let cop_b = target.to_world(g.centre_of_pressure());
    let travel = cop_b - cop_a;
    let single = |label: &str| Plan {
        strategy: Strategy::Peg3,
        start: *start,
        target: *target,
        steps: vec![request.step(
            *start,
            Segment::Arc {
                centre: cop_a,
                sweep: wrap_angle(target.angle - start.angle),
            },
            g,
        )],
        branch: label.into(),
    };
    if travel.norm() <= 1e-12 * g.delta {
        return Ok(vec![single("rotation about the centre of pressure")]);
    }
    let heading = travel.y.atan2(travel.x);
    let ptl_a = start.angle + g.ptl_angle;
    let mut plans = Vec::new();
    // Push at the contact end (the axis must point along the travel), or at the far end
    // (the axis points against it).
    let far = request.far_contact.map(|far| far_end_geometry(&g, far));
    for (label, push_geometry, aim) in [
        ("axial push at the contact end", Some(g), heading),
        (
            "axial push at the far end",
            far,
            heading + std::f64::consts::PI,
        ),
    ] {
        let Some(axial) = push_geometry else { continue };
        let sweep1 = wrap_angle(aim - ptl_a);
        let first = request.step(
            *start,
            Segment::Arc {
                centre: cop_a,
                sweep: sweep1,
            },
            g,
        );
        let second = request.step(first.end, Segment::Translation { offset: travel }, axial);
        let sweep3 = wrap_angle(target.angle - second.end.angle);
        let third = request.step(
            second.end,
            Segment::Arc {
                centre: cop_b,
                sweep: sweep3,
            },
            g,
        );
        plans.push(Plan {
            strategy: Strategy::Peg3,
            start: *start,
            target: *target,
            steps: vec![first, second, third],
            branch: label.into(),
        });
    }
    Ok(plans)
}

/// The push geometry at the far end: the pure translation line reversed, the centre of
/// pressure the same point, the locus as far beyond it as at the contact end.
fn far_end_geometry(g: &PushGeometry, far: crate::geometry::Vec2) -> PushGeometry {
    let cop = g.centre_of_pressure();
    let to_cop = cop - far;
    let b = to_cop.norm();
    PushGeometry {
        contact: far,
        ptl_angle: to_cop.y.atan2(to_cop.x),
        cop_distance: b,
        delta: b + (g.delta - g.cop_distance),
    }
}
