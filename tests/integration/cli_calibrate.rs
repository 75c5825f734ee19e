//! `reorient calibrate`: the creep hold on the simulated sensor writes a calibration file
//! whose law is the model's; the threshold sweep merges into it; `--json` is one
//! document; an existing file, a corrupt file, a comparator-only sensor for a raw-level
//! calibration and a recording with no contact are refused with clear messages.

use crate::common;

use common::{assert_refused, reorient};
use reorient::record::{Metadata, ScanRecorder};
use reorient::scan::procedure::next_frame;
use reorient::scan::sim::{SimConfig, SimScanner};
use reorient::scan::{ScanSettings, Scanner, VirtualClock};
use reorient::tactile::calibration::{Calibration, ThresholdMethod};
use reorient_sensor::protocol::FrameMode;

fn stdout(args: &[&str]) -> String {
    let out = reorient(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn creep_then_sweep_write_and_merge_one_calibration() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("sensor.toml");
    let path = file.to_str().unwrap();
    let json = stdout(&[
        "calibrate",
        "creep",
        "--duration",
        "300",
        "--out",
        path,
        "--json",
    ]);
    let doc: serde_json::Value = serde_json::from_str(json.trim()).unwrap();
    let c = doc["creep"]["coefficient"].as_f64().unwrap();
    let tau = doc["creep"]["time_constant_s"].as_f64().unwrap();
    // the sensor model's law: c = 3.8, τ = 10 s. docs/calibration.md: the raw-level fit is
    // within 0.1 % (a 300 s hold gives c = 3.8002, τ = 10.0075 s); a 0.05 % margin
    println!("calibrate creep --duration 300: c = {c:.4}, τ = {tau:.4} s");
    assert!((c / 3.8 - 1.0).abs() < 0.0015, "{c}");
    assert!((tau / 10.0 - 1.0).abs() < 0.0015, "{tau}");
    assert_eq!(doc["out"]["merged"], false);

    assert_refused(
        &["calibrate", "threshold", "--method", "sweep", "--out", path],
        "pass --force",
    );
    let text = stdout(&[
        "calibrate",
        "threshold",
        "--method",
        "sweep",
        "--out",
        path,
        "--force",
    ]);
    assert!(text.contains("merged into"), "{text}");
    let calibration = Calibration::from_toml(&std::fs::read_to_string(&file).unwrap()).unwrap();
    assert_eq!(calibration.threshold.method, ThresholdMethod::Sweep);
    let [from, to] = calibration.threshold.plateau.unwrap();
    assert!(from <= calibration.threshold.level && calibration.threshold.level <= to);
    // the creep section survived the merge
    assert_eq!(calibration.creep.map(|k| k.coefficient), Some(c));
    assert_eq!(
        (calibration.sensor.rows, calibration.sensor.pitch_um),
        (44, 1270)
    );
    assert_eq!(calibration.created.len(), "2026-01-01T00:00:00Z".len());
    assert!(calibration.created.ends_with('Z'));
    // what a run loads at start: the same file, shown as one JSON document
    let shown: serde_json::Value =
        serde_json::from_str(stdout(&["calibrate", "show", path, "--json"]).trim()).unwrap();
    assert_eq!(shown["creep"]["coefficient"].as_f64(), Some(c));
    assert_eq!(shown["threshold"]["method"], "sweep");
}

#[test]
fn fixed_and_otsu_print_one_json_document() {
    let doc: serde_json::Value = serde_json::from_str(
        stdout(&["calibrate", "threshold", "--method", "fixed:30", "--json"]).trim(),
    )
    .unwrap();
    assert_eq!(doc["threshold"]["level"], 30);
    let otsu: serde_json::Value = serde_json::from_str(
        stdout(&["calibrate", "threshold", "--method", "otsu", "--json"]).trim(),
    )
    .unwrap();
    let level = otsu["threshold"]["level"].as_u64().unwrap();
    assert!((5..75).contains(&level), "{level}");
}

#[test]
fn bad_input_is_refused_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let corrupt = dir.path().join("corrupt.toml");
    std::fs::write(&corrupt, "[creep]\ncoefficient = nan\n").unwrap();
    let corrupt = corrupt.to_str().unwrap();
    assert_refused(
        &[
            "calibrate",
            "threshold",
            "--method",
            "fixed:20",
            "--out",
            corrupt,
            "--force",
        ],
        "creep.coefficient",
    );
    assert_refused(&["calibrate", "show", corrupt], "creep.coefficient");
    // the corrupt file is left as it was
    assert!(std::fs::read_to_string(corrupt).unwrap().contains("nan"));
    assert_refused(
        &[
            "calibrate",
            "creep",
            "--sensor",
            "parallel:sim",
            "--duration",
            "5",
        ],
        "bit mode",
    );
    assert_refused(
        &["calibrate", "threshold", "--method", "fixed:300"],
        "fixed:L",
    );
    assert_refused(&["calibrate", "creep", "--duration=-3"], "--duration");

    // a raw recording with no contact
    let recording = dir.path().join("empty.mcap");
    let config = SimConfig::seeded(5);
    let mut sim =
        SimScanner::new(config, Box::new(|_t: f64| Vec::new()), VirtualClock::new()).unwrap();
    let hello = sim.configure().unwrap();
    sim.activate(ScanSettings {
        rate_hz: 1,
        mode: FrameMode::Raw,
        threshold: 27,
    })
    .unwrap();
    let mut writer = ScanRecorder::create(&recording, false, &hello, Metadata::new()).unwrap();
    for _ in 0..30 {
        let frame = next_frame(&mut sim).unwrap().unwrap();
        writer.write_frame(&frame).unwrap();
    }
    writer.finish().unwrap();
    let spec = format!("replay:{}", recording.display());
    assert_refused(
        &["calibrate", "creep", "--sensor", &spec],
        "touching the sensor",
    );
    assert_refused(
        &[
            "calibrate",
            "threshold",
            "--method",
            "otsu",
            "--sensor",
            &spec,
        ],
        "no contact",
    );
}

#[test]
fn a_comparator_only_hold_fits_the_law_from_areas() {
    let doc: serde_json::Value = serde_json::from_str(
        stdout(&[
            "calibrate",
            "creep",
            "--comparator",
            "--duration",
            "300",
            "--json",
        ])
        .trim(),
    )
    .unwrap();
    assert_eq!(doc["method"], "comparator areas");
    let c = doc["creep"]["coefficient"].as_f64().unwrap();
    let tau = doc["creep"]["time_constant_s"].as_f64().unwrap();
    // docs/calibration.md: over a 300 s hold c = 3.832 (+0.85 %), τ = 10.48 s (+4.8 %, the
    // onset sweep's bias); c within 1.5 % (the 0.85 % and a margin), τ 3–6 % high
    println!("calibrate creep --comparator --duration 300: c = {c:.4}, τ = {tau:.4} s");
    assert!((c / 3.8 - 1.0).abs() < 0.015, "{c}");
    assert!((0.03..0.06).contains(&(tau / 10.0 - 1.0)), "{tau}");
    assert_refused(
        &["calibrate", "creep", "--comparator", "--per-taxel"],
        "cannot be used with",
    );
}
