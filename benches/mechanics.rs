//! Rotation-centre solvers: one fixed-contact centre, one sliding-contact solve, and a
//! whole 261-angle locus, for a square, an ellipse and a 44×44 pressure grid; and, in the
//! same run, the simplest correct method (dense-grid midpoint sums with bisection) as the
//! peer.

use criterion::{Criterion, criterion_group, criterion_main};
use reorient::geometry::{Vec2, rotation};
use reorient::mechanics::fixed_contact::{FixedContactTolerance, rotation_centre_fixed_contact};
use reorient::mechanics::locus::{LocusSpec, ThesisFrame, fixed_contact_locus};
use reorient::mechanics::{ContactRegion, PressureGrid, rotation_centre_sliding_contact};
use std::hint::black_box;

use reorient::testkit::brute_force;

struct Case {
    name: &'static str,
    region: ContactRegion,
    contact: Vec2,
}

fn cases() -> Vec<Case> {
    // The peg footprint (6.35 × 40 mm at 17°) rasterised on the pad, pushed at its end.
    let rot = rotation(17f64.to_radians());
    let centre = Vec2::new(28.0, 27.0);
    let peg: Vec<Vec2> = [
        (-20.0, -3.175),
        (20.0, -3.175),
        (20.0, 3.175),
        (-20.0, 3.175),
    ]
    .iter()
    .map(|&(x, y)| centre + rot * Vec2::new(x, y))
    .collect();
    let grid = PressureGrid::rasterise_polygon(44, 44, 1.27, Vec2::zeros(), &peg, 1.0).unwrap();
    vec![
        Case {
            name: "square",
            region: ContactRegion::rectangle(50.0, 50.0, 1.0).unwrap(),
            contact: Vec2::zeros(),
        },
        Case {
            name: "ellipse",
            region: ContactRegion::ellipse(Vec2::zeros(), 25.0, 12.5, 0.0, 1.0).unwrap(),
            contact: Vec2::new(0.0, -12.5),
        },
        Case {
            name: "grid44",
            region: ContactRegion::grid(grid).unwrap(),
            contact: centre + rot * Vec2::new(23.0, 0.0),
        },
    ]
}

fn bench(c: &mut Criterion) {
    let tol = FixedContactTolerance {
        relative: 1e-9,
        ..FixedContactTolerance::default()
    };
    for case in cases() {
        let frame = ThesisFrame::new(&case.region, case.contact).unwrap();
        let push = frame.direction(30f64.to_radians());
        c.bench_function(&format!("fixed_centre/{}", case.name), |b| {
            b.iter(|| {
                rotation_centre_fixed_contact(black_box(&case.region), case.contact, push, tol)
                    .unwrap()
            })
        });
        let normal = frame.direction(0.0);
        let slide_push = frame.direction(70f64.to_radians());
        c.bench_function(&format!("sliding_solve/{}", case.name), |b| {
            b.iter(|| {
                rotation_centre_sliding_contact(
                    black_box(&case.region),
                    case.contact,
                    normal,
                    0.3,
                    slide_push,
                    tol,
                )
                .unwrap()
            })
        });
        let spec = LocusSpec::sweep(
            5f64.to_radians(),
            135f64.to_radians(),
            0.5f64.to_radians(),
            (0.0, 0.8),
        )
        .unwrap();
        assert_eq!(spec.angles.len(), 261);
        c.bench_function(&format!("locus_261/{}", case.name), |b| {
            b.iter(|| {
                fixed_contact_locus(black_box(&case.region), case.contact, &spec, tol).unwrap()
            })
        });
    }

    // The peer: midpoint sums on a 400 × 400 grid over the square (about 1e-6 relative,
    // see tests/mechanics_reference.rs) and bisection to 1e-9 relative.
    let inside = |x: f64, y: f64| {
        if (0.0..=50.0).contains(&x) && (0.0..=50.0).contains(&y) {
            1.0
        } else {
            0.0
        }
    };
    let cells = brute_force::midpoints(
        &brute_force::Sampled {
            x_range: (0.0, 50.0),
            y_range: (0.0, 50.0),
            pressure: &inside,
        },
        400,
    );
    let th = (45.0f64 + 30.0).to_radians();
    let mut group = c.benchmark_group("peer");
    group.sample_size(10);
    group.bench_function("fixed_centre/square_midpoint_bisection", |b| {
        b.iter(|| {
            brute_force::rotation_centre(black_box(&cells), (0.0, 0.0), (th.cos(), th.sin()), 1e4)
                .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
