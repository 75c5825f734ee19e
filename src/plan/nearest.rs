//! The nearest reachable target to one the planner cannot reach: what `reorient plan`,
//! `reorient run` and the dashboard offer instead of a bare "no plan".
//!
//! The search is the reachability map ([`super::reach`]) about the start, at the target's
//! angle and the angles [`NEAREST_ANGLE_STEP`] apart within [`NEAREST_ANGLE_SPAN`] of it, on
//! the [`NEAREST_STEP_MM`] grid within [`NEAREST_HALF_WIDTH_MM`] of the start's centre, and
//! the nearest of its reachable grid targets by [`ReachMap::nearest`]'s metric. What the map
//! calls reachable the planner reaches (reach.rs), so the offered target is one the planner
//! plans to, with the request's margin when it has one.

use super::PlanError;
use super::multi_push::MultiPushRequest;
use super::reach::{NearestTarget, ReachMap, ReachRegion, reach};
use crate::geometry::{Pose, Vec2, wrap_angle};

/// The search square's half-side about the start's centre (mm): the seeded targets move
/// the centre by at most 5 mm, and the pad's axial room at each end is ≈ 7 mm
/// (docs/planning.md), so 10 mm holds everything the planner reaches.
pub const NEAREST_HALF_WIDTH_MM: f64 = 10.0;
/// The search grid's spacing (mm): the reach map's default.
pub const NEAREST_STEP_MM: f64 = 0.5;
/// The angles searched: the target's, and every [`NEAREST_ANGLE_STEP`] within this of it
/// (rad).
pub const NEAREST_ANGLE_SPAN: f64 = 5.0 * std::f64::consts::PI / 180.0;
pub const NEAREST_ANGLE_STEP: f64 = std::f64::consts::PI / 180.0;

/// The reachable grid target nearest `target` from `start` under `request`, in the metric
/// √(|Δp|² + (ℓ·Δφ)²), ℓ = `lever` (mm/rad, the peg's half-length); `None` when nothing
/// within [`NEAREST_HALF_WIDTH_MM`] and [`NEAREST_ANGLE_SPAN`] is reachable.
pub fn nearest_reachable(
    start: &Pose,
    target: &Pose,
    request: &MultiPushRequest,
    lever: f64,
) -> Result<Option<NearestTarget>, PlanError> {
    if !(target.position.iter().all(|v| v.is_finite()) && target.angle.is_finite()) {
        return Err(PlanError::NonFinitePose("target"));
    }
    if !(lever.is_finite() && lever >= 0.0) {
        return Err(PlanError::BadConfig(format!(
            "the lever of the angle in the distance must be finite and ≥ 0 mm/rad, got {lever}"
        )));
    }
    let steps = (NEAREST_ANGLE_SPAN / NEAREST_ANGLE_STEP).round() as i32;
    let angles: Vec<f64> = (-steps..=steps)
        .map(|k| target.angle + f64::from(k) * NEAREST_ANGLE_STEP)
        .collect();
    let region = ReachRegion::around(start.position, NEAREST_HALF_WIDTH_MM, NEAREST_STEP_MM);
    Ok(reach(start, &angles, &region, request)?.nearest(target, lever))
}

/// The fewest pushes the map gives the grid point nearest `p` at the map's angle nearest
/// `angle`; `None` when that point is unreachable or outside the map's region (by more
/// than half a step), or the map has no angles.
pub fn pushes_at(map: &ReachMap, p: Vec2, angle: f64) -> Option<u8> {
    let a = map.angles.iter().min_by(|a, b| {
        wrap_angle(a.angle - angle)
            .abs()
            .total_cmp(&wrap_angle(b.angle - angle).abs())
    })?;
    let r = &map.region;
    let index = |v: f64, lo: f64, n: usize| {
        let k = ((v - lo) / r.step).round();
        (k >= 0.0 && k < n as f64).then_some(k as usize)
    };
    let i = index(p.x, r.min.x, r.columns())?;
    let j = index(p.y, r.min.y, r.rows())?;
    a.pushes.get(j * r.columns() + i).copied().flatten()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::pad::pad_side;
    use crate::plan::multi_push::MultiPushConfig;
    use crate::world::peg::InGraspPeg;

    fn request(start: &Pose) -> MultiPushRequest {
        let band = (2f64.to_radians(), 80f64.to_radians());
        MultiPushRequest::for_peg(
            &InGraspPeg::default(),
            start,
            band,
            3.0,
            MultiPushConfig::default(),
        )
        .expect("both ends protrude at the centred start")
    }

    #[test]
    fn the_offered_target_is_in_the_map_and_no_map_point_is_nearer() {
        let side = pad_side();
        let start = Pose::new(0.5 * side, 0.5 * side, 0.0);
        // 25° with the centre 4.5 mm along the axis: beyond the end's axial room at that
        // angle (docs/planning.md), found out of reach with `reorient reach`.
        let target = Pose::new(start.position.x + 4.5, start.position.y, 25f64.to_radians());
        let req = request(&start);
        let lever = 38.1;
        let offered = nearest_reachable(&start, &target, &req, lever)
            .expect("valid input")
            .expect("something within 10 mm and 5° is reachable");
        // The same map, made separately, and a brute-force nearest over it.
        let angles: Vec<f64> = (-5..=5)
            .map(|k| target.angle + f64::from(k).to_radians())
            .collect();
        let region = ReachRegion::around(start.position, 10.0, 0.5);
        let map = reach(&start, &angles, &region, &req).expect("valid input");
        assert_eq!(
            pushes_at(&map, offered.pose.position, offered.pose.angle),
            Some(offered.pushes),
            "the offered target is a reachable point of the map"
        );
        let cols = region.columns();
        let mut best = f64::INFINITY;
        for a in &map.angles {
            for (idx, p) in a.pushes.iter().enumerate() {
                if p.is_some() {
                    let q = region.point(idx % cols, idx / cols);
                    let da = lever * (a.angle - target.angle);
                    best = best.min(((q - target.position).norm_squared() + da * da).sqrt());
                }
            }
        }
        assert!(
            (offered.distance - best).abs() <= 1e-12,
            "{offered:?} vs {best}"
        );
        // The target itself is not in the map (else the offer would be the target).
        assert!(offered.distance > 0.0);
    }

    #[test]
    fn points_off_the_grid_or_outside_it_are_not_reachable() {
        let side = pad_side();
        let start = Pose::new(0.5 * side, 0.5 * side, 0.0);
        let region = ReachRegion::around(start.position, 2.0, 0.5);
        let map = reach(&start, &[0.0], &region, &request(&start)).expect("valid input");
        // 3 mm out of a 2 mm half-side square.
        assert_eq!(
            pushes_at(&map, start.position + Vec2::new(3.0, 0.0), 0.0),
            None
        );
        assert_eq!(
            pushes_at(
                &ReachMap {
                    angles: vec![],
                    ..map
                },
                start.position,
                0.0
            ),
            None
        );
    }

    #[test]
    fn a_non_finite_target_is_refused() {
        let side = pad_side();
        let start = Pose::new(0.5 * side, 0.5 * side, 0.0);
        let target = Pose::new(f64::NAN, 1.0, 0.0);
        assert_eq!(
            nearest_reachable(&start, &target, &request(&start), 38.1),
            Err(PlanError::NonFinitePose("target"))
        );
    }
}
