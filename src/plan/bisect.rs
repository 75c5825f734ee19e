//! Arc bisection (thesis §5.2.1, Fig. 5.2): first move the locus centre L to its target
//! position by a rotation about the point where the perpendicular bisector of L_A L_B
//! meets the start pose's locus line, then turn about L to the target orientation.
//!
//! With Δ = L_A − L_B and n_A the locus line's direction, the centre L_A + s n_A is
//! equidistant from L_A and L_B when s = −|Δ|²/(2 Δ·n_A); the bisector is parallel to the
//! locus line when Δ·n_A = 0 and there is no such centre. The second rotation is about
//! the locus centre itself (the r₂ = 0 case of tangent arcs), i.e. a push across the
//! pure translation line.

use super::segment::{Segment, sweep_with_sense};
use super::{Plan, PlanError, PlanRequest, Strategy};
use crate::geometry::{Pose, wrap_angle};

pub fn plan(start: &Pose, target: &Pose, request: &PlanRequest) -> Result<Vec<Plan>, PlanError> {
    let g = request.geometry;
    let la = start.to_world(g.locus_centre());
    let lb = target.to_world(g.locus_centre());
    let na = start.direction_to_world(g.locus_direction());
    let delta = la - lb;
    let mut steps = Vec::new();
    let mut pose = *start;
    if delta.norm() > 1e-12 * g.delta {
        let along = delta.dot(&na);
        if along.abs() <= 1e-12 * delta.norm() {
            return Err(PlanError::NoSolution {
                strategy: Strategy::Bisect.name(),
                why: "the perpendicular bisector of the locus centre's move is parallel to the \
                      locus line"
                    .into(),
            });
        }
        let s = -delta.norm_squared() / (2.0 * along);
        let centre = la + na * s;
        let sweep = sweep_with_sense(la - centre, lb - centre, s.signum());
        let step = request.step(pose, Segment::Arc { centre, sweep }, g);
        pose = step.end;
        steps.push(step);
    }
    let turn = wrap_angle(target.angle - pose.angle);
    if turn != 0.0 {
        let centre = pose.to_world(g.locus_centre());
        steps.push(request.step(
            pose,
            Segment::Arc {
                centre,
                sweep: turn,
            },
            g,
        ));
    }
    Ok(vec![Plan {
        strategy: Strategy::Bisect,
        start: *start,
        target: *target,
        steps,
        branch: "bisector then locus centre".into(),
    }])
}
