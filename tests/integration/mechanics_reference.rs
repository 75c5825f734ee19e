//! The fixed-contact rotation centres against an independent reference: adaptive
//! quadrature and Brent root finding in Python/scipy (`scripts/reference_cor.py`, method
//! and accuracy in `scripts/reference_cor.md`), stored in `tests/data/cor_reference.json`.
//! The reference is accurate to better than 1e-12 relative in every record; the tolerance
//! asked of the solver is 1e-6 relative, and it is held to 1e-9 here.

use reorient::geometry::Vec2;
use reorient::mechanics::ContactRegion;
use reorient::mechanics::fixed_contact::{FixedContactTolerance, rotation_centre_fixed_contact};
use reorient::mechanics::locus::ThesisFrame;
use serde_json::Value;

/// Parse the reference's shape specs (rect:W,H, ellipse:A,B centred at the origin,
/// polygon:X,Y;...), independently of the CLI's parser.
fn region(spec: &str) -> ContactRegion {
    let (kind, rest) = spec.split_once(':').expect("spec kind");
    let nums = |t: &str| -> Vec<f64> { t.split(',').map(|v| v.trim().parse().unwrap()).collect() };
    match kind {
        "rect" => {
            let v = nums(rest);
            ContactRegion::rectangle(v[0], v[1], 1.0).unwrap()
        }
        "ellipse" => {
            let v = nums(rest);
            ContactRegion::ellipse(Vec2::new(0.0, 0.0), v[0], v[1], 0.0, 1.0).unwrap()
        }
        "polygon" => {
            let vertices: Vec<Vec2> = rest
                .split(';')
                .map(|p| {
                    let v = nums(p);
                    Vec2::new(v[0], v[1])
                })
                .collect();
            ContactRegion::polygon(&vertices, 1.0).unwrap()
        }
        other => panic!("unknown kind {other}"),
    }
}

fn reference() -> Value {
    let text = include_str!("data/cor_reference.json");
    serde_json::from_str(text).expect("reference JSON")
}

fn vec2(v: &Value) -> Vec2 {
    Vec2::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap())
}

/// The solver's centre in the thesis frame for a pushing angle (rad) from the pure
/// translation line.
fn thesis_centre(region: &ContactRegion, contact: Vec2, angle: f64) -> Vec2 {
    let frame = ThesisFrame::new(region, contact).unwrap();
    let s = rotation_centre_fixed_contact(
        region,
        contact,
        frame.direction(angle),
        FixedContactTolerance::default(),
    )
    .unwrap();
    frame.to_thesis(s.centre.point().expect("a finite centre"))
}

#[test]
fn every_reference_centre_is_matched_to_1e_9_relative() {
    let data = reference();
    let records = data["records"].as_array().unwrap();
    assert!(
        records.len() > 250,
        "the reference holds {} records",
        records.len()
    );
    let mut worst: (f64, String) = (0.0, String::new());
    for rec in records {
        let spec = rec["shape"].as_str().unwrap();
        let region = region(spec);
        let contact = vec2(&rec["contact"]);
        let angle = rec["angle_deg"].as_f64().unwrap();
        let expected = Vec2::new(rec["x"].as_f64().unwrap(), rec["y"].as_f64().unwrap());
        let got = thesis_centre(&region, contact, angle.to_radians());
        let rel = (got - expected).norm() / expected.norm();
        if rel > worst.0 {
            worst = (
                rel,
                format!("{spec} at {angle}°: got {got:?}, expected {expected:?}"),
            );
        }
    }
    println!(
        "worst relative error over {} records: {:.3e} ({})",
        records.len(),
        worst.0,
        worst.1
    );
    assert!(worst.0 < 1e-9, "worst {:.3e}: {}", worst.0, worst.1);
}

#[test]
fn thin_rod_pushed_perpendicularly_at_its_end_turns_about_root_two_l() {
    // A rod of length 2L = 2 (width w): centre at (√2 − 1)L beyond its middle, i.e. at √2
    // from the pushed end. The reference gives the exact value for each finite width.
    let data = reference();
    let mut previous_gap = f64::INFINITY;
    for rod in data["rod"].as_array().unwrap() {
        let w = rod["width"].as_f64().unwrap();
        let region = ContactRegion::rectangle(2.0, w, 1.0).unwrap();
        let c = thesis_centre(&region, Vec2::new(0.0, 0.5 * w), 90f64.to_radians());
        let r = c.norm();
        let expected = rod["r"].as_f64().unwrap();
        assert!(
            (r - expected).abs() < 1e-10 * expected,
            "w {w}: {r} vs {expected}"
        );
        let gap = r - 2f64.sqrt();
        // The gap closes like w² log(1/w): at w = 0.001 it is 2.9e-7.
        assert!(
            gap > 0.0 && gap < previous_gap && gap < 3e-5,
            "w {w}: gap {gap:e}"
        );
        previous_gap = gap;
    }
    assert!(previous_gap < 3e-7);
}

#[test]
fn the_locus_approaches_x_equals_b_plus_sigma2_over_b() {
    let data = reference();
    for shape in data["shapes"].as_array().unwrap() {
        let spec = shape["shape"].as_str().unwrap();
        if spec.starts_with("rect:2,0.0") {
            continue; // the rods' asymptote is far from the band of interest
        }
        let region = region(spec);
        let contact = vec2(&shape["contact"]);
        let frame = ThesisFrame::new(&region, contact).unwrap();
        let sigma2 = region.variance_along(frame.direction(0.0));
        let asymptote = frame.b + sigma2 / frame.b;
        // Closed forms for b and σ² agree with the reference's.
        assert!((frame.b - shape["b"].as_f64().unwrap()).abs() < 1e-12);
        assert!((sigma2 - shape["sigma2"].as_f64().unwrap()).abs() < 1e-12);
        // The gap x − (b + σ²/b) shrinks like θ (like θ² for symmetric shapes): at 0.001°
        // the reference finds at most 2e-6 relative.
        for (angle_deg, tol) in [(0.01, 3e-5), (0.001, 3e-6)] {
            let c = thesis_centre(&region, contact, f64::to_radians(angle_deg));
            let gap = (c.x - asymptote).abs() / asymptote;
            assert!(
                gap < tol,
                "{spec} at {angle_deg}°: x {} vs {asymptote} (gap {gap:e})",
                c.x
            );
        }
    }
}

#[test]
fn symmetric_shapes_have_mirror_symmetric_loci() {
    let shapes = [
        ("rect:1,1", Vec2::new(0.0, 0.0)),
        ("ellipse:2,0.5", Vec2::new(0.0, -0.5)),
        ("polygon:0,0;1,0;0,1", Vec2::new(0.0, 0.0)),
    ];
    for (spec, contact) in shapes {
        let region = region(spec);
        for angle_deg in [0.3, 1.0, 10.0, 45.0, 89.0, 120.0, 170.0] {
            let a = thesis_centre(&region, contact, f64::to_radians(angle_deg));
            let b = thesis_centre(&region, contact, f64::to_radians(-angle_deg));
            let mirrored = Vec2::new(b.x, -b.y);
            assert!(
                (a - mirrored).norm() < 1e-11 * a.norm(),
                "{spec} at ±{angle_deg}°: {a:?} vs {mirrored:?}"
            );
        }
    }
}

#[test]
fn centres_do_not_depend_on_pressure_scale_and_friction_scales_linearly_with_mu() {
    let square = ContactRegion::rectangle(50.0, 50.0, 1.0).unwrap();
    let heavier = square.scaled_pressure(37.5).unwrap();
    let contact = Vec2::new(0.0, 0.0);
    for angle_deg in [2.0, 30.0, 100.0] {
        let a = thesis_centre(&square, contact, f64::to_radians(angle_deg));
        let b = thesis_centre(&heavier, contact, f64::to_radians(angle_deg));
        assert!((a - b).norm() < 1e-12 * a.norm(), "{a:?} vs {b:?}");
    }
    // Friction (eqs. 2.8, 2.9) is linear in μ; its moment about the contact vanishes at
    // the solution whatever μ is.
    use reorient::mechanics::friction::friction_load_rotation;
    let frame = ThesisFrame::new(&square, contact).unwrap();
    let s = rotation_centre_fixed_contact(
        &square,
        contact,
        frame.direction(0.4),
        FixedContactTolerance::default(),
    )
    .unwrap();
    let c = s.centre.point().unwrap();
    for mu in [0.1, 0.35, 1.0, 2.5] {
        let load = friction_load_rotation(&square, c, s.omega_per_speed, mu, contact);
        assert!((load.force - s.friction.force * mu).norm() < 1e-12 * square.load());
        assert!(load.moment.abs() < 1e-9 * square.load() * square.size() * mu);
    }
}
