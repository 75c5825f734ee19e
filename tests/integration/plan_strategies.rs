//! Reorientation plans (thesis ch. 5) checked from the outside: each plan is executed
//! here by composing plain rotations of two object points (not the planner's own pose
//! arithmetic), the tangent-arc branches are substituted into eqs. 5.1–5.8, and the
//! strategies' defining properties are checked: arc bisection puts the locus centre in
//! place first, the peg 3-step moves the centre of pressure only in its axial push.

use reorient::geometry::{Pose, wrap_angle};
use reorient::geometry::{Vec2, unit};
use reorient::mechanics::PushGeometry;
use reorient::plan::{
    PlanError, PlanLimits, PlanRequest, RadiusRule, Segment, Strategy, Workspace, plan, plan_via,
};

fn geometry() -> PushGeometry {
    // The in-grasp peg's end at the origin of its frame, the centre of pressure 28 mm along
    // the axis, δ = 33 mm.
    PushGeometry {
        contact: Vec2::new(-28.0, 0.0),
        ptl_angle: 0.0,
        cop_distance: 28.0,
        delta: 33.0,
    }
}

fn request(radius: RadiusRule) -> PlanRequest {
    PlanRequest {
        geometry: geometry(),
        far_contact: Some(Vec2::new(28.0, 0.0)),
        far_geometry: None,
        limits: PlanLimits {
            band: (1f64.to_radians(), 89f64.to_radians()),
            workspace: None,
            contact_keep_out: None,
        },
        radius,
    }
}

/// A tiny deterministic generator (xorshift) so the cases are reproducible.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// Where two object points end up after the plan's segments, by explicit rotations.
fn execute(segments: &[Segment], start: &Pose, points: [Vec2; 2]) -> [Vec2; 2] {
    let place = |local: Vec2| {
        let (s, c) = start.angle.sin_cos();
        start.position + Vec2::new(c * local.x - s * local.y, s * local.x + c * local.y)
    };
    let mut world = points.map(place);
    for seg in segments {
        for p in world.iter_mut() {
            *p = match *seg {
                Segment::Arc { centre, sweep } => {
                    let (s, c) = sweep.sin_cos();
                    let d = *p - centre;
                    centre + Vec2::new(c * d.x - s * d.y, s * d.x + c * d.y)
                }
                Segment::Translation { offset } => *p + offset,
            };
        }
    }
    world
}

fn lands_on_target(segments: &[Segment], start: &Pose, target: &Pose) -> f64 {
    let probes = [Vec2::new(-28.0, 0.0), Vec2::new(10.0, 3.0)];
    let got = execute(segments, start, probes);
    let want = execute(&[], target, probes);
    (got[0] - want[0]).norm().max((got[1] - want[1]).norm())
}

fn random_pair(rng: &mut Rng) -> (Pose, Pose) {
    let start = Pose::new(
        rng.range(20.0, 36.0),
        rng.range(20.0, 36.0),
        rng.range(-0.3, 0.3),
    );
    let target = Pose::new(
        start.position.x + rng.range(-10.0, 10.0),
        start.position.y + rng.range(-10.0, 10.0),
        start.angle + rng.range(-45f64, 45.0).to_radians(),
    );
    (start, target)
}

#[test]
fn every_strategy_lands_on_the_target() {
    let mut rng = Rng(0x5eed);
    let mut counted = [0usize; 3];
    for _ in 0..50 {
        let (start, target) = random_pair(&mut rng);
        for (i, strategy) in [Strategy::Bisect, Strategy::Tangent, Strategy::Peg3]
            .into_iter()
            .enumerate()
        {
            let plans = match plan(strategy, &start, &target, &request(RadiusRule::Ratio(1.0))) {
                Ok(p) => p,
                Err(PlanError::NoSolution { .. }) => continue,
                Err(e) => panic!("{e}"),
            };
            for p in plans {
                let segments: Vec<Segment> = p.steps.iter().map(|s| s.segment).collect();
                let miss = lands_on_target(&segments, &start, &target);
                assert!(miss < 1e-8, "{:?} {} misses by {miss}", strategy, p.branch);
                counted[i] += 1;
            }
        }
    }
    // Bisection and the peg 3-step always exist here; tangent arcs have branches too.
    assert!(
        counted.iter().all(|&c| c >= 40),
        "plans checked: {counted:?}"
    );
}

#[test]
fn tangent_arc_branches_satisfy_equations_5_1_to_5_8() {
    let mut rng = Rng(42);
    let g = geometry();
    let mut checked = 0;
    for k in [1.0, 0.5, 2.0] {
        for _ in 0..30 {
            let (start, target) = random_pair(&mut rng);
            let Ok(plans) = plan(
                Strategy::Tangent,
                &start,
                &target,
                &request(RadiusRule::Ratio(k)),
            ) else {
                continue;
            };
            for p in plans {
                let [first, second] = [p.steps[0], p.steps[1]];
                let (Segment::Arc { centre: c1, .. }, Segment::Arc { centre: c2, .. }) =
                    (first.segment, second.segment)
                else {
                    panic!("two arcs expected");
                };
                let la = start.to_world(g.locus_centre());
                let lb = target.to_world(g.locus_centre());
                let l1 = unit(start.angle + g.ptl_angle);
                let l2 = unit(target.angle + g.ptl_angle);
                let d = first.end.to_world(g.locus_centre());
                let (r1, r2) = ((la - c1).norm(), (lb - c2).norm());
                let scale = 100.0;
                // 5.1, 5.2: the centres lie on the locus lines (perpendicular to the ptl).
                assert!((c1 - la).dot(&l1).abs() < 1e-9 * scale);
                assert!((c2 - lb).dot(&l2).abs() < 1e-9 * scale);
                // 5.3–5.6: L_A, D on circle 1; L_B, D on circle 2.
                assert!(((d - c1).norm() - r1).abs() < 1e-9 * scale);
                assert!(((d - c2).norm() - r2).abs() < 1e-9 * scale);
                // 5.7: tangency, external or internal.
                let gap = (c1 - c2).norm();
                let external = (gap - (r1 + r2)).abs() < 1e-8 * scale;
                let internal = (gap - (r1 - r2).abs()).abs() < 1e-8 * scale;
                assert!(
                    external || internal,
                    "{}: |C1C2| {gap} vs r1 {r1}, r2 {r2}",
                    p.branch
                );
                // 5.8: r1 = k r2.
                assert!((r1 - k * r2).abs() < 1e-8 * scale, "{}", p.branch);
                // Both arcs turn the way a push turns about their centres.
                assert!(first.push.pushable && second.push.pushable);
                checked += 1;
            }
        }
    }
    assert!(checked > 60, "{checked} branches checked");
}

#[test]
fn arc_bisection_places_the_locus_centre_then_turns_about_it() {
    let mut rng = Rng(7);
    let g = geometry();
    for _ in 0..30 {
        let (start, target) = random_pair(&mut rng);
        let plans = plan(
            Strategy::Bisect,
            &start,
            &target,
            &request(RadiusRule::Ratio(1.0)),
        )
        .unwrap();
        let p = &plans[0];
        let lb = target.to_world(g.locus_centre());
        assert!((p.steps[0].end.to_world(g.locus_centre()) - lb).norm() < 1e-9);
        let Segment::Arc { centre, .. } = p.steps[1].segment else {
            panic!()
        };
        assert!((centre - lb).norm() < 1e-9);
        assert!(p.steps[0].push.off_locus < 1e-9);
        // The second turn is about the locus centre: a push across the line, θ = ±90°.
        assert!((p.steps[1].push.pushing_angle.abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }
}

fn one_step(start: &Pose, target: &Pose) -> Vec<reorient::plan::Plan> {
    plan(
        Strategy::OneStep,
        start,
        target,
        &request(RadiusRule::Ratio(1.0)),
    )
    .unwrap()
}

#[test]
fn one_step_is_feasible_exactly_when_the_centre_is_on_the_locus() {
    let g = geometry();
    let start = Pose::new(30.0, 28.0, 0.2);
    let la = start.to_world(g.locus_centre());
    let along = start.direction_to_world(g.locus_direction());
    let on_locus = la + along * -90.0;
    let target = start.rotated_about(on_locus, -0.3);
    let plans = one_step(&start, &target);
    let tol = 1e-9 * g.delta;
    assert!(plans[0].is_feasible(tol), "{:?}", plans[0].steps[0].push);
    let theta = plans[0].steps[0].push.pushing_angle;
    assert!((theta - (33f64 / 90.0).atan()).abs() < 1e-9, "θ {theta}");
    let off = on_locus + start.direction_to_world(g.ptl()) * 5.0;
    let target = start.rotated_about(off, -0.3);
    let plans = one_step(&start, &target);
    assert!(!plans[0].is_feasible(tol));
    assert!((plans[0].steps[0].push.off_locus - 5.0).abs() < 1e-9);
}

#[test]
fn peg_three_step_moves_the_centre_of_pressure_only_in_the_axial_push() {
    let mut rng = Rng(99);
    let g = geometry();
    for _ in 0..30 {
        let (start, target) = random_pair(&mut rng);
        for p in plan(
            Strategy::Peg3,
            &start,
            &target,
            &request(RadiusRule::Ratio(1.0)),
        )
        .unwrap()
        {
            let cop = |pose: &Pose| pose.to_world(g.centre_of_pressure());
            assert!((cop(&p.steps[0].end) - cop(&start)).norm() < 1e-9);
            assert!((cop(&p.steps[1].end) - cop(&target)).norm() < 1e-9);
            assert!((cop(&p.end()) - cop(&target)).norm() < 1e-9);
            assert!(matches!(p.steps[1].segment, Segment::Translation { .. }));
            // The axial push runs along its end's pure translation line.
            assert!(p.steps[1].push.pushable && p.steps[1].push.off_locus < 1e-9);
        }
    }
}

#[test]
fn minimum_distance_is_no_longer_than_equal_radii() {
    let mut rng = Rng(3);
    for _ in 0..10 {
        let (start, target) = random_pair(&mut rng);
        let Ok(equal) = plan(
            Strategy::Tangent,
            &start,
            &target,
            &request(RadiusRule::Ratio(1.0)),
        ) else {
            continue;
        };
        let best = plan(
            Strategy::Tangent,
            &start,
            &target,
            &request(RadiusRule::MinimumDistance),
        )
        .unwrap();
        let pushable_equal = equal
            .iter()
            .filter(|p| p.steps.iter().all(|s| s.push.pushable))
            .map(|p| p.locus_centre_travel())
            .fold(f64::INFINITY, f64::min);
        assert!(best[0].locus_centre_travel() <= pushable_equal + 1e-9);
    }
}

#[test]
fn band_and_workspace_are_checked_per_step() {
    let start = Pose::new(28.0, 28.0, 0.0);
    let target = Pose::new(30.0, 25.0, 0.5);
    let mut req = request(RadiusRule::Ratio(1.0));
    req.limits.band = (2f64.to_radians(), 30f64.to_radians());
    let bisect = plan(Strategy::Bisect, &start, &target, &req).unwrap();
    // The turn about the locus centre needs θ = 90°: outside a ±30° band.
    assert!(!bisect[0].steps[1].in_band);
    req.limits.workspace = Some(Workspace {
        min: Vec2::new(0.0, 0.0),
        max: Vec2::new(29.0, 55.88),
    });
    let plans = plan(Strategy::Peg3, &start, &target, &req).unwrap();
    assert!(
        plans
            .iter()
            .all(|p| p.steps.iter().any(|s| !s.in_workspace))
    );
}

#[test]
fn waypoints_are_passed_in_order() {
    let start = Pose::new(26.0, 28.0, 0.0);
    let via = [Pose::new(29.0, 30.0, 0.3), Pose::new(27.0, 26.0, -0.2)];
    let target = Pose::new(30.0, 27.0, 0.4);
    let p = plan_via(
        Strategy::Bisect,
        &start,
        &via,
        &target,
        &request(RadiusRule::Ratio(1.0)),
    )
    .unwrap();
    let segments: Vec<Segment> = p.steps.iter().map(|s| s.segment).collect();
    assert!(lands_on_target(&segments, &start, &target) < 1e-8);
    let mut passed = 0;
    for w in &via {
        if p.steps.iter().any(|s| {
            let (dp, da) = s.end.error_to(w);
            dp < 1e-8 && da.abs() < 1e-8
        }) {
            passed += 1;
        }
    }
    assert_eq!(passed, 2);
}

#[test]
fn bad_requests_are_refused() {
    let ok = Pose::new(28.0, 28.0, 0.0);
    let bad = Pose::new(f64::NAN, 28.0, 0.0);
    let req = request(RadiusRule::Ratio(1.0));
    assert_eq!(
        plan(Strategy::Tangent, &bad, &ok, &req),
        Err(PlanError::NonFinitePose("start"))
    );
    let mut r = req;
    r.geometry.delta = 0.0;
    assert!(matches!(
        plan(Strategy::Bisect, &ok, &ok, &r),
        Err(PlanError::BadGeometry(_))
    ));
    let mut r = req;
    r.limits.band = (0.5, 0.2);
    assert!(matches!(
        plan(Strategy::Bisect, &ok, &ok, &r),
        Err(PlanError::BadBand(..))
    ));
    let r = request(RadiusRule::Ratio(-1.0));
    assert!(matches!(
        plan(Strategy::Tangent, &ok, &ok, &r),
        Err(PlanError::BadRadiusRatio(_))
    ));
    assert!((wrap_angle(7.0) - (7.0 - std::f64::consts::TAU)).abs() < 1e-12);
}
