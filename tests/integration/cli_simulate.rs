//! `reorient simulate`: histories as a table, CSV or one JSON document, and the SVG plot.

use crate::common;

use common::{assert_refused, number, reorient, reorient_json};

const LINE_1: &str = "simulate line --gains -10,-0.07,-0.0007";

#[test]
fn json_holds_every_sample_in_the_documented_units() {
    let report = reorient_json(&format!("{LINE_1} --t 30 --dt 0.5 --json"));
    let samples = report["samples"].as_array().expect("samples");
    assert_eq!(samples.len(), 61);
    let first = &samples[0];
    assert_eq!(first["t"], 0.0);
    assert!((number(first, "phi_deg") - 20.0).abs() < 1e-12);
    assert_eq!(
        (number(first, "d"), number(first, "x"), number(first, "y")),
        (20.0, 0.0, 20.0)
    );
    // The first input saturates at +30° (θ = 10 · 0.349 + 0.07 · 20 = 4.9 rad).
    assert!((number(first, "theta_deg") - 30.0).abs() < 1e-9);
    // On the line the contact point's y is d.
    assert!(samples.iter().all(|s| s["y"] == s["d"]));
    assert_eq!(report["outline"].as_array().unwrap().len(), 4);
}

#[test]
fn curve_settles_near_the_feed_forward_values() {
    // Curvilinear simulation 1 (ρ = 100 mm, V0 = 20 mm/s, φ0 = 20°, d0 = 40 mm) after
    // 300 s: φ → −asin(δ/ρ) = −20.49°, θ → +20.49° (eqs. 6.5, 6.6 linearize this to ∓δ/ρ
    // = ∓20.05°), and the contact point sits on the circle of radius ρ + d.
    let report = reorient_json(
        "simulate curve --gains -10,-0.1,-0.001 --v0 20 --rho 100 --d0 40 --centre 5,-7 --t 300 --json",
    );
    assert!((number(&report, "theta_ss_deg") - 0.35f64.to_degrees()).abs() < 1e-12);
    let last = report["samples"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .clone();
    let steady = 0.35f64.asin().to_degrees();
    assert!((number(&last, "phi_deg") + steady).abs() < 0.2, "{last}");
    assert!((number(&last, "theta_deg") - steady).abs() < 0.2, "{last}");
    let (x, y, d) = (number(&last, "x"), number(&last, "y"), number(&last, "d"));
    assert!(((x - 5.0).hypot(y + 7.0) - (100.0 + d)).abs() < 1e-9);
}

#[test]
fn csv_and_table() {
    let output = reorient(&format!("{LINE_1} --t 2 --dt 0.5 --csv"));
    assert!(output.status.success());
    let text = String::from_utf8_lossy(&output.stdout);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "t,phi_deg,d,h,theta_deg,integrating,x,y,heading_deg"
    );
    assert_eq!(lines.len(), 1 + 5);
    let table = reorient(&format!("{LINE_1} --t 2 --dt 0.5"));
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(
        text.contains("t (s)") && text.contains("saturation ±30.0°"),
        "{text}"
    );
}

#[test]
fn plot_draws_outlines_and_histories() {
    let dir = std::env::temp_dir().join(format!("reorient-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("line1.svg");
    let output = reorient(&format!(
        "{LINE_1} --outlines 10 --plot {} --json",
        file.display()
    ));
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice::<serde_json::Value>(&output.stdout)
        .expect("--plot keeps stdout one JSON document");
    let svg = std::fs::read_to_string(&file).unwrap();
    assert!(svg.contains("<svg"));
    for caption in ["trajectory", "state φ", "state d", "input θ"] {
        assert!(svg.contains(caption), "missing {caption}");
    }
    // 121 samples at the default 0.25 s, one outline every 12 samples: 11 outlines, each
    // a closed polyline, besides the path, the contact track and the three histories.
    assert!(svg.matches("<polyline").count() >= 11 + 5);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn any_outline_can_be_drawn() {
    let report = reorient_json(&format!(
        "{LINE_1} --outline 0,0;30,-10;60,0;30,10;10,5 --t 1 --json"
    ));
    assert_eq!(report["outline"].as_array().unwrap().len(), 5);
}

#[test]
fn bad_input_is_refused_clearly() {
    let line = "simulate line --gains -10,-0.07";
    assert_refused("simulate line --gains NaN,-0.07", "not a finite number");
    assert_refused(&format!("{line} --dt 0"), "control step");
    assert_refused(&format!("{line} --t -1"), "duration");
    assert_refused(&format!("{line} --substeps 0"), "integration steps");
    assert_refused(&format!("{line} --sat-deg 0"), "saturation");
    assert_refused(&format!("{line} --dead-band -1"), "dead band");
    assert_refused(&format!("{line} --delta 0"), "δ");
    assert_refused(&format!("{line} --v0 0"), "V0");
    assert_refused("simulate curve --gains -10,-0.07 --rho 0", "ρ");
    assert_refused(&format!("{line} --outline 0,0;1,1"), "outline");
    assert_refused(&format!("{line} --side 0"), "side of the square");
    assert_refused(&format!("{line} --t 1e9 --dt 0.001"), "at most");
    assert_refused(&format!("{line} --substeps 100000000000"), "at most");
    assert_refused(
        "simulate curve --gains -10,-0.07 --rho 200 --d0 -250",
        "centre of the desired arc",
    );
    assert_refused(&format!("{line} --json --csv"), "cannot be used with");
}
