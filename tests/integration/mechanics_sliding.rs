//! The sliding-contact solver (eqs. 2.14–2.18): its solutions are checked against force
//! and moment balance computed by the brute-force midpoint sums of `common::brute_force`
//! (a separate code path), against the fixed-contact locus (the sliding locus is a subset
//! of it, thesis §2.2.2), and for the sticking/sliding split at the motion cone.

use crate::common;

use common::brute_force::{Sampled, midpoints};
use reorient::geometry::{Vec2, cross, unit};
use reorient::mechanics::fixed_contact::{FixedContactTolerance, rotation_centre_fixed_contact};
use reorient::mechanics::{
    CentreOfRotation, ConeEdge, ContactMode, ContactRegion, rotation_centre_sliding_contact,
};

fn square_cells(n: usize) -> Vec<(f64, f64, f64)> {
    let inside = |x: f64, y: f64| {
        if (0.0..=1.0).contains(&x) && (0.0..=1.0).contains(&y) {
            1.0
        } else {
            0.0
        }
    };
    midpoints(
        &Sampled {
            x_range: (0.0, 1.0),
            y_range: (0.0, 1.0),
            pressure: &inside,
        },
        n,
    )
}

/// Brute-force friction force (μ = 1) and moment about the contact for a rotation about
/// `c` with rate sign `sign`: f = −sgn(ω) Σ w k̂ × e, m = −sgn(ω) Σ w (x − x_c)·e.
fn brute_friction(cells: &[(f64, f64, f64)], c: Vec2, sign: f64, contact: Vec2) -> (Vec2, f64) {
    let (mut f, mut m) = (Vec2::zeros(), 0.0);
    for &(x, y, w) in cells {
        let p = Vec2::new(x, y);
        let d = p - c;
        let r = d.norm();
        if r == 0.0 {
            continue;
        }
        let e = d / r;
        f += Vec2::new(-e.y, e.x) * (-sign * w);
        m += -sign * w * (p - contact).dot(&e);
    }
    (f, m)
}

#[test]
fn sliding_solutions_balance_force_and_moment_on_the_cone_edge() {
    let square = ContactRegion::rectangle(1.0, 1.0, 1.0).unwrap();
    let cells = square_cells(600);
    let contact = Vec2::new(0.0, 0.0);
    let tol = FixedContactTolerance::default();
    let mut sliding_cases = 0;
    for mu in [0.2, 0.5] {
        for normal_deg in [45.0, 55.0] {
            let normal = unit(f64::to_radians(normal_deg));
            for push_deg in [-35.0, -10.0, 5.0, 80.0, 100.0, 125.0] {
                let push = unit(f64::to_radians(push_deg));
                if push.dot(&normal) <= 0.0 {
                    continue;
                }
                let s = rotation_centre_sliding_contact(&square, contact, normal, mu, push, tol)
                    .unwrap();
                let ContactMode::Sliding(edge) = s.mode else {
                    continue;
                };
                sliding_cases += 1;
                // On the cone edge: angle from the normal is ±atan μ.
                let angle = cross(normal, s.force).atan2(normal.dot(&s.force));
                let expected = match edge {
                    ConeEdge::Left => mu.atan(),
                    ConeEdge::Right => -mu.atan(),
                };
                assert!(
                    (angle - expected).abs() < 1e-9,
                    "mu {mu} push {push_deg}: angle {angle}"
                );
                let CentreOfRotation::Finite(c) = s.centre else {
                    panic!("finite expected")
                };
                // The object's contact velocity and ω: v = ω k̂ × (x_c − c).
                let sign = -cross(c - contact, s.contact_velocity).signum();
                let (f, m) = brute_friction(&cells, c, sign, contact);
                // Midpoint sums on 600² cells are good to ~1e-5 of the load here.
                assert!(
                    (s.force + f).norm() < 2e-5,
                    "force balance {:?} + {:?}",
                    s.force,
                    f
                );
                assert!(m.abs() < 2e-5, "moment balance {m}");
            }
        }
    }
    assert!(
        sliding_cases >= 6,
        "only {sliding_cases} sliding cases exercised"
    );
}

#[test]
fn sliding_centres_lie_on_the_fixed_contact_locus() {
    let region = ContactRegion::polygon(
        &[(0.0, 0.0), (4.0, 0.0), (4.0, 3.0), (2.0, 1.0), (0.0, 3.0)].map(|(x, y)| Vec2::new(x, y)),
        1.0,
    )
    .unwrap();
    let contact = Vec2::new(0.0, 0.0);
    let tol = FixedContactTolerance::default();
    let normal = unit(0.6);
    for push_deg in [-20.0, 10.0, 70.0, 110.0] {
        let push = unit(f64::to_radians(push_deg));
        let s = rotation_centre_sliding_contact(&region, contact, normal, 0.3, push, tol).unwrap();
        let fixed =
            rotation_centre_fixed_contact(&region, contact, s.contact_velocity, tol).unwrap();
        match (s.centre, fixed.centre) {
            (CentreOfRotation::Finite(a), CentreOfRotation::Finite(b)) => {
                assert!(
                    (a - b).norm() < 1e-8 * (a - contact).norm(),
                    "{push_deg}: {a:?} vs {b:?}"
                )
            }
            (a, b) => assert_eq!(a, b),
        }
    }
}

#[test]
fn pushes_inside_the_motion_cone_stick_and_outside_slide() {
    let square = ContactRegion::rectangle(1.0, 1.0, 1.0).unwrap();
    let contact = Vec2::new(0.0, 0.0);
    let normal = unit(std::f64::consts::FRAC_PI_4);
    let tol = FixedContactTolerance::default();
    let mu = 0.3;
    // The motion cone's edges: the contact velocities of the two cone-edge solutions.
    let left = rotation_centre_sliding_contact(
        &square,
        contact,
        normal,
        mu,
        unit(std::f64::consts::FRAC_PI_4 + 1.48),
        tol,
    )
    .unwrap();
    let right = rotation_centre_sliding_contact(
        &square,
        contact,
        normal,
        mu,
        unit(std::f64::consts::FRAC_PI_4 - 1.48),
        tol,
    )
    .unwrap();
    assert_eq!(left.mode, ContactMode::Sliding(ConeEdge::Left));
    assert_eq!(right.mode, ContactMode::Sliding(ConeEdge::Right));
    let from_normal = |v: Vec2| cross(normal, v).atan2(normal.dot(&v));
    let (hi, lo) = (
        from_normal(left.contact_velocity),
        from_normal(right.contact_velocity),
    );
    assert!(hi > 0.0 && lo < 0.0, "cone edges at {lo} and {hi}");
    for k in 1..10 {
        let inside = lo + (hi - lo) * k as f64 / 10.0;
        let s = rotation_centre_sliding_contact(
            &square,
            contact,
            normal,
            mu,
            unit(std::f64::consts::FRAC_PI_4 + inside),
            tol,
        )
        .unwrap();
        assert_eq!(
            s.mode,
            ContactMode::Sticking,
            "velocity {inside} rad from the normal"
        );
    }
    for outside in [hi + 0.05, lo - 0.05] {
        let s = rotation_centre_sliding_contact(
            &square,
            contact,
            normal,
            mu,
            unit(std::f64::consts::FRAC_PI_4 + outside),
            tol,
        )
        .unwrap();
        assert!(
            matches!(s.mode, ContactMode::Sliding(_)),
            "velocity {outside} rad from the normal"
        );
    }
    // A frictionless pusher along the diagonal normal translates the square along it.
    let s = rotation_centre_sliding_contact(&square, contact, normal, 0.0, unit(1.2), tol).unwrap();
    assert_eq!(s.centre, CentreOfRotation::Translation);
    assert!((s.force - normal * square.load()).norm() < 1e-12);
}

#[test]
fn bad_sliding_inputs_are_refused() {
    let square = ContactRegion::rectangle(1.0, 1.0, 1.0).unwrap();
    let tol = FixedContactTolerance::default();
    let o = Vec2::new(0.0, 0.0);
    let n = unit(0.7);
    assert!(rotation_centre_sliding_contact(&square, o, n, f64::NAN, unit(0.7), tol).is_err());
    assert!(rotation_centre_sliding_contact(&square, o, n, -1.0, unit(0.7), tol).is_err());
    assert!(
        rotation_centre_sliding_contact(&square, o, Vec2::zeros(), 0.3, unit(0.7), tol).is_err()
    );
    assert!(rotation_centre_sliding_contact(&square, o, n, 0.3, unit(0.7 + 2.0), tol).is_err());
    assert!(
        rotation_centre_sliding_contact(&square, o, n, 0.3, Vec2::new(f64::NAN, 1.0), tol).is_err()
    );
}
