//! `reorient arm fk|ik|jacobian` end to end: one JSON document on stdout, numbers checked
//! against the closed forms of thesis §3.2.2 and eq. 3.2, and clear errors on bad input.

use crate::common;

fn reorient(args: &[&str]) -> std::process::Output {
    common::reorient_command()
        .args(args)
        .output()
        .expect("the reorient binary runs")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = reorient(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON document")
}

#[test]
fn fk_gives_the_closed_form_tip() {
    let v = json(&["arm", "fk", "--d", "120", "--theta", "30", "--json"]);
    let tip = v["tip_mm"].as_array().unwrap();
    let expected = [120.0 + 100.0 * 30f64.to_radians().cos(), 100.0 * 0.5];
    for (got, want) in tip.iter().zip(expected) {
        assert!((got.as_f64().unwrap() - want).abs() < 1e-9);
    }
    assert_eq!(v["within_limits"], true);
}

#[test]
fn ik_round_trips_through_fk() {
    let v = json(&["arm", "ik", "--tip", "180,-40", "--json"]);
    for s in v["solutions"].as_array().unwrap() {
        let d = s["d_mm"].as_f64().unwrap();
        let theta = s["theta_deg"].as_f64().unwrap().to_radians();
        assert!((d + 100.0 * theta.cos() - 180.0).abs() < 1e-9);
        assert!((100.0 * theta.sin() + 40.0).abs() < 1e-9);
    }
}

#[test]
fn jacobian_reports_eq_3_2_and_the_singularity() {
    let v = json(&["arm", "jacobian", "--theta", "40", "--json"]);
    let j = &v["jacobian_tool"];
    assert!((j[1][0].as_f64().unwrap() + 40f64.to_radians().sin()).abs() < 1e-12);
    assert!(
        (v["determinant_mm"].as_f64().unwrap() - 100.0 * 40f64.to_radians().cos()).abs() < 1e-9
    );
    let singular = json(&["arm", "jacobian", "--theta", "90", "--json"]);
    assert!(singular["inverse_jacobian_tool"].is_null());
    assert_eq!(singular["inside_singular_margin"], true);
}

#[test]
fn bad_input_names_the_flag() {
    let out = reorient(&["arm", "ik", "--tip", "0,150"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--tip"));
    let out = reorient(&["arm", "fk", "--d", "NaN", "--theta", "0"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
}
