//! The shapes of the thesis's appendix 1 (5 rectangles, 6 triangles, 5 ellipses) at their
//! tabulated angle ranges and 0.5° steps all solve, and the straight-line fit of each
//! locus over 0.5°–45° from the pure translation line matches the independent
//! reference's fit (`tests/data/cor_reference.json`, "appendix1").
//!
//! Appendix 1 measures the pushing angle from the shape's x axis (contact at the origin,
//! rectangles [0,W]×[0,H], triangles (0,0),(B,0),(A,C), ellipses touching the origin at
//! their lowest point). Rectangle #1's range is missing from its table; the 5°–135° of
//! Fig. 2.3 (50°–180° from the x axis) is used.

use reorient::geometry::Vec2;
use reorient::mechanics::ContactRegion;
use reorient::mechanics::fixed_contact::FixedContactTolerance;
use reorient::mechanics::locus::{LocusSpec, ThesisFrame, fixed_contact_locus};

struct Shape {
    spec: &'static str,
    region: ContactRegion,
    contact: Vec2,
    /// The tabulated range (degrees from the shape's x axis).
    range: (f64, f64),
}

fn shapes() -> Vec<Shape> {
    let rect = |spec, w, h, range| Shape {
        spec,
        region: ContactRegion::rectangle(w, h, 1.0).unwrap(),
        contact: Vec2::zeros(),
        range,
    };
    let tri = |spec, a: f64, b: f64, c: f64, range| Shape {
        spec,
        region: ContactRegion::polygon(
            &[Vec2::new(0.0, 0.0), Vec2::new(b, 0.0), Vec2::new(a, c)],
            1.0,
        )
        .unwrap(),
        contact: Vec2::zeros(),
        range,
    };
    let ell = |spec, a: f64, b: f64| Shape {
        spec,
        region: ContactRegion::ellipse(Vec2::zeros(), a, b, 0.0, 1.0).unwrap(),
        contact: Vec2::new(0.0, -b),
        range: (180.0, 100.0),
    };
    vec![
        rect("rect:1,1", 1.0, 1.0, (50.0, 180.0)),
        rect("rect:2,1", 2.0, 1.0, (40.0, 180.0)),
        rect("rect:1,2", 1.0, 2.0, (70.0, 180.0)),
        rect("rect:8,1", 8.0, 1.0, (20.0, 180.0)),
        rect("rect:1,8", 1.0, 8.0, (90.0, 180.0)),
        tri(
            "polygon:0,0;1,0;0.5,0.866025",
            0.5,
            1.0,
            0.866025,
            (180.0, 40.0),
        ),
        tri("polygon:0,0;1,0;0.5,2", 0.5, 1.0, 2.0, (180.0, 70.0)),
        tri("polygon:0,0;2,0;1,0.5", 1.0, 2.0, 0.5, (180.0, 20.0)),
        tri("polygon:0,0;2,0;0.5,1", 0.5, 2.0, 1.0, (180.0, 30.0)),
        tri("polygon:0,0;2,0;0,1", 0.0, 2.0, 1.0, (180.0, 35.0)),
        tri("polygon:0,0;1,0;0,1", 0.0, 1.0, 1.0, (180.0, 60.0)),
        ell("ellipse:0.5,0.5", 0.5, 0.5),
        ell("ellipse:1,0.5", 1.0, 0.5),
        ell("ellipse:0.5,1", 0.5, 1.0),
        ell("ellipse:0.5,2", 0.5, 2.0),
        ell("ellipse:2,0.5", 2.0, 0.5),
    ]
}

#[test]
fn every_appendix_1_shape_solves_over_its_tabulated_range() {
    let tol = FixedContactTolerance::default();
    let mut solved = 0;
    for shape in shapes() {
        let frame = ThesisFrame::new(&shape.region, shape.contact).unwrap();
        let offset = frame.axis_angle.to_degrees();
        let step = if shape.range.1 > shape.range.0 {
            0.5
        } else {
            -0.5
        };
        let spec = LocusSpec::sweep(
            (shape.range.0 - offset).to_radians(),
            (shape.range.1 - offset).to_radians(),
            f64::to_radians(step),
            (0.0, std::f64::consts::FRAC_PI_4),
        )
        .unwrap();
        let expected = ((shape.range.1 - shape.range.0) / step).round() as usize + 1;
        assert_eq!(spec.angles.len(), expected, "{}", shape.spec);
        let locus = fixed_contact_locus(&shape.region, shape.contact, &spec, tol)
            .unwrap_or_else(|e| panic!("{}: {e}", shape.spec));
        for p in &locus.points {
            let c = p
                .centre
                .unwrap_or_else(|| panic!("{} at {}: translation", shape.spec, p.angle));
            assert!(c.iter().all(|v| v.is_finite()));
        }
        solved += locus.points.len();
    }
    assert!(solved > 3000, "{solved} centres");
}

#[test]
fn locus_line_fits_match_the_reference_delta() {
    let text = include_str!("data/cor_reference.json");
    let data: serde_json::Value = serde_json::from_str(text).unwrap();
    let table = data["appendix1"].as_array().unwrap();
    let tol = FixedContactTolerance::default();
    for shape in shapes() {
        let row = table
            .iter()
            .find(|r| r["shape"] == shape.spec)
            .unwrap_or_else(|| panic!("{} missing from the reference", shape.spec));
        let band = (0.5f64.to_radians(), 45f64.to_radians());
        let spec = LocusSpec::sweep(band.0, band.1, 0.5f64.to_radians(), band).unwrap();
        let locus = fixed_contact_locus(&shape.region, shape.contact, &spec, tol).unwrap();
        let fit = locus.fit.unwrap();
        let delta = row["delta"].as_f64().unwrap();
        let deviation = row["max_deviation"].as_f64().unwrap();
        assert!(
            (fit.delta - delta).abs() < 1e-8 * delta,
            "{}: δ {} vs {delta}",
            shape.spec,
            fit.delta
        );
        assert!(
            (fit.max_deviation - deviation).abs() < 1e-7 * delta,
            "{}: deviation",
            shape.spec
        );
    }
}
