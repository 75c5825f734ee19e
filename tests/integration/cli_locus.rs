//! `reorient locus` from the outside: JSON shape, table, plot, and clear errors with exit
//! code 2 for bad input.

use crate::common;

use common::{assert_refused, reorient};
use serde_json::Value;

#[test]
fn json_output_has_the_documented_fields() {
    let out = reorient(&[
        "locus",
        "--shape",
        "rect:50,50",
        "--contact",
        "0,0",
        "--angles",
        "0:90:15",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).expect("one JSON document on stdout");
    let b = doc["b"].as_f64().unwrap();
    assert!((b - 50.0 / 2f64.sqrt()).abs() < 1e-9);
    // δ over the default band 0°..45° (points at 15°, 30°, 45°), near b + σ²/b = 0.825·side.
    let delta = doc["delta"].as_f64().unwrap();
    assert!((delta / 50.0 - 0.825).abs() < 0.01, "δ {delta}");
    let points = doc["points"].as_array().unwrap();
    assert_eq!(points.len(), 7);
    assert_eq!(points[0]["translation"], true);
    assert!(points[0]["r"].is_null());
    for p in &points[1..] {
        assert_eq!(p["translation"], false);
        let (r, x, y) = (
            p["r"].as_f64().unwrap(),
            p["x"].as_f64().unwrap(),
            p["y"].as_f64().unwrap(),
        );
        assert!((x.hypot(y) - r).abs() < 1e-9 * r);
        // Positive angles turn clockwise about a centre below the pure translation line.
        assert!(y <= 1e-9 * r);
        assert!(p["angle_deg"].is_number());
    }
}

#[test]
fn sliding_json_adds_force_and_cone_edge() {
    let out = reorient(&[
        "locus",
        "--shape",
        "rect:1,1",
        "--contact",
        "0,0",
        "--angles",
        "60:80:20",
        "--sliding",
        "--mu",
        "0.3",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    for p in doc["points"].as_array().unwrap() {
        assert_eq!(p["mode"], "sliding");
        assert_eq!(p["cone_edge"], "left");
        assert!(p["contact_force"].as_f64().unwrap() > 0.0);
    }
}

#[test]
fn table_and_plot_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let plot = dir.path().join("locus.svg");
    let out = reorient(&[
        "locus",
        "--shape",
        "ellipse:2,1",
        "--contact",
        "0,-1",
        "--angles",
        "5:175:5",
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("b + σ²/b"));
    assert!(table.lines().count() > 30);
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("radius of rotation"));
}

#[test]
fn appendix_convention_shifts_angles_by_the_pure_translation_line() {
    let out = reorient(&[
        "locus",
        "--shape",
        "rect:2,1",
        "--contact",
        "0,0",
        "--angles",
        "40:40:1",
        "--angle-from",
        "shape",
        "--json",
    ]);
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let p = &doc["points"][0];
    let ptl = 0.5f64.atan().to_degrees();
    assert!((p["angle_deg"].as_f64().unwrap() - (40.0 - ptl)).abs() < 1e-9);
    assert!((p["input_angle_deg"].as_f64().unwrap() - 40.0).abs() < 1e-9);
}

#[test]
fn a_pressure_image_on_the_pad_is_a_grid_shape() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("patch.pgm");
    // A plain PGM: a 5 × 30 taxel block of level 200.
    let mut text = String::from("P2\n44 44\n255\n");
    for r in 0..44 {
        let row: Vec<String> = (0..44)
            .map(|c| {
                if (20..25).contains(&r) && (10..40).contains(&c) {
                    "200"
                } else {
                    "0"
                }
                .to_string()
            })
            .collect();
        text.push_str(&row.join(" "));
        text.push('\n');
    }
    std::fs::write(&path, text).unwrap();
    let shape = format!("grid:{}", path.display());
    let out = reorient(&[
        "locus",
        "--shape",
        &shape,
        "--contact",
        "55.88,28.575",
        "--angles",
        "10:10:1",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    // The block spans x in [12.7, 50.8]: b is 55.88 − 31.75.
    assert!((doc["b"].as_f64().unwrap() - (55.88 - 31.75)).abs() < 1e-9);
}

#[test]
fn bad_input_is_a_clear_error_with_exit_code_2() {
    let base = ["locus", "--contact", "0,0", "--shape"];
    let with = |shape: &'static str| -> Vec<&'static str> {
        let mut v = base.to_vec();
        v.push(shape);
        v
    };
    assert_refused(&with("polygon:0,0;1,1;1,0;0,1"), "not simple");
    assert_refused(&with("polygon:0,0;1,1;2,2"), "degenerate");
    assert_refused(&with("polygon:0,0;1,0"), "at least 3");
    assert_refused(&with("rect:1,-1"), "positive");
    assert_refused(&with("ellipse:0,1"), "semi-axes");
    assert_refused(&with("hexagon:1"), "unknown kind");
    assert_refused(&with("grid:/nonexistent/pressure.png"), "cannot open");
    assert_refused(
        &["locus", "--shape", "rect:2,2", "--contact", "0.5,0.7"],
        "strictly inside",
    );
    assert_refused(
        &[
            "locus",
            "--shape",
            "rect:2,2",
            "--contact",
            "0,0",
            "--angles",
            "NaN:5:1",
        ],
        "not a finite number",
    );
    assert_refused(
        &[
            "locus",
            "--shape",
            "rect:2,2",
            "--contact",
            "0,0",
            "--angles",
            "0:10:0",
        ],
        "step",
    );
    assert_refused(
        &["locus", "--shape", "rect:2,2", "--contact", "0,nan"],
        "--contact",
    );
    let dir = tempfile::tempdir().unwrap();
    let corrupt = dir.path().join("corrupt.png");
    std::fs::write(&corrupt, b"\x89PNG\r\n\x1a\nthis is not a png").unwrap();
    let shape = format!("grid:{}", corrupt.display());
    assert_refused(
        &["locus", "--shape", &shape, "--contact", "0,0"],
        "not a readable",
    );
    let small = dir.path().join("small.pgm");
    std::fs::write(&small, "P2\n2 2\n255\n0 1\n1 0\n").unwrap();
    let shape = format!("grid:{}", small.display());
    assert_refused(&["locus", "--shape", &shape, "--contact", "0,0"], "44×44");
}
