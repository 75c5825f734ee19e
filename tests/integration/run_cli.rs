//! `reorient run --headless`: the closed loop from the command line — the summary's
//! keys and exit status, the settings file under the flags, the table scenario, and bad
//! input refused with exit status 2.

use crate::common;

use common::{assert_refused, reorient};
use serde_json::Value;

fn summary(args: &[&str]) -> (Value, Option<i32>) {
    let out = reorient(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    let json: Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{args:?}: {e}: {}", String::from_utf8_lossy(&out.stdout)));
    (json, out.status.code())
}

#[test]
fn a_reachable_target_is_reached_with_exit_status_0() {
    // 4 mm along the peg's axis from the centred start (27.94, 27.94, 0°).
    let (json, code) = summary(&[
        "run",
        "--headless",
        "--json",
        "--target",
        "31.94,27.94,0",
        "--strategy",
        "one-step",
        "--seed",
        "3",
    ]);
    assert_eq!(code, Some(0), "{json}");
    assert_eq!(json["reached"], true);
    assert_eq!(json["stop_reason"]["reason"], "target_reached");
    let e = &json["final_error"];
    let (x, y, a) = (
        e["x_mm"].as_f64().unwrap(),
        e["y_mm"].as_f64().unwrap(),
        e["angle_deg"].as_f64().unwrap(),
    );
    assert!(x.hypot(y) <= 1.0 && a.abs() <= 1.0, "{json}");
    for key in ["duration_s", "max_abs_theta_deg", "saturated_fraction"] {
        assert!(
            json[key].as_f64().is_some_and(f64::is_finite),
            "{key}: {json}"
        );
    }
}

#[test]
fn a_run_that_stops_short_says_why_with_exit_status_1() {
    // 45° in place: no arc within the band keeps the pushed end off the pad.
    let (json, code) = summary(&[
        "run",
        "--headless",
        "--json",
        "--target",
        "27.94,27.94,45",
        "--sensor",
        "ideal",
    ]);
    assert_eq!(code, Some(1), "{json}");
    assert_eq!(json["reached"], false);
    assert_eq!(json["stop_reason"]["reason"], "no_plan");
    assert!(
        json["stop_reason"]["message"]
            .as_str()
            .unwrap()
            .contains("plan")
    );
}

#[test]
fn the_settings_file_is_laid_under_the_flags() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("run.toml");
    std::fs::write(
        &file,
        "seed = 3\n[target]\nx_mm = 31.94\ny_mm = 27.94\nangle_deg = 0\n\
         [reorient]\nstrategy = \"one_step\"\n[supervisor]\ntime_limit_s = 0.2\n",
    )
    .unwrap();
    let path = file.to_str().unwrap();
    // The file's 0.2 s time limit stops the run...
    let (json, code) = summary(&["run", "--headless", "--json", "--config", path]);
    assert_eq!(code, Some(1));
    assert_eq!(json["stop_reason"]["reason"], "timeout", "{json}");
    // ...and the flag overrides it.
    let (json, code) = summary(&[
        "run",
        "--headless",
        "--json",
        "--config",
        path,
        "--time-limit",
        "60",
    ]);
    assert_eq!(code, Some(0), "{json}");
}

#[test]
fn the_table_scenario_reports_the_experiment() {
    let (json, code) = summary(&["run", "--headless", "--json", "--scenario", "table"]);
    // Experiment 1 of §4.5 (docs/runtime.md): with the integrator cleared until the loop
    // is unsaturated near the path, it converges, overshooting by 0.26 mm (the listings'
    // integrator: 5.1 mm).
    assert_eq!(code, Some(0), "{json}");
    assert_eq!(json["reached"], true, "{json}");
    let overshoot = json["d_overshoot_mm"].as_f64().unwrap();
    assert!(overshoot < 0.5, "{json}");
    assert!((json["max_abs_theta_deg"].as_f64().unwrap() - 30.0).abs() < 1e-6);
    let (arc, _) = summary(&[
        "run",
        "--headless",
        "--json",
        "--scenario",
        "table",
        "--path",
        "arc:200",
        "--gains",
        "-20,-0.08,-0.0007",
    ]);
    // Curvilinear experiment 3: overdamped, no overshoot.
    assert_eq!(arc["d_overshoot_mm"].as_f64().unwrap(), 0.0, "{arc}");
}

#[test]
fn bad_input_is_refused_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[reorient]\nspeed = 5\n").unwrap();
    let bad = bad.to_str().unwrap();
    for (args, needle) in [
        (vec!["run", "--headless", "--gains", "1,nan"], "finite"),
        (vec!["run", "--headless", "--target", "1,2"], "X,Y,DEG"),
        (vec!["run", "--headless", "--config", bad], "speed"),
        (
            vec!["run", "--headless", "--config", "/nonexistent.toml"],
            "cannot read",
        ),
        (vec!["run", "--headless", "--speed", "0"], "--speed"),
        (
            vec!["run", "--headless", "--time-limit", "-1"],
            "--time-limit",
        ),
        (
            vec![
                "run",
                "--headless",
                "--scenario",
                "table",
                "--target",
                "1,2,3",
            ],
            "peg scenario",
        ),
        (
            vec![
                "run",
                "--headless",
                "--scenario",
                "table",
                "--path",
                "arc:-5",
            ],
            "radius",
        ),
        (vec!["run", "--sensor", "ideal"], "--headless"),
        (
            vec!["run", "--headless", "--sensor", "usb"],
            "must be sim, ideal",
        ),
        (
            vec!["run", "--headless", "--board", "serial:"],
            "serial path is missing",
        ),
        (
            vec!["run", "--headless", "--board", "serial:/dev/x@12"],
            "baud",
        ),
        (
            vec!["run", "--headless", "--sensor", "emulated:melt=3"],
            "--sensor",
        ),
        (
            vec![
                "run",
                "--headless",
                "--sensor",
                "ideal",
                "--board",
                "emulated",
            ],
            "lockstep",
        ),
        (
            vec!["run", "--headless", "--board", "serial:/nonexistent/tty"],
            "a real sensor needs a real board",
        ),
        (
            vec![
                "run",
                "--headless",
                "--sensor",
                "serial:/nonexistent/a",
                "--board",
                "serial:/nonexistent/b",
            ],
            "/nonexistent/",
        ),
        (
            vec!["run", "--headless", "--real-time", "--speed", "2"],
            "--speed",
        ),
    ] {
        assert_refused(&args, needle);
    }
}

#[test]
fn without_a_target_the_seed_picks_one_and_the_same_seed_repeats_the_run() {
    let a = reorient(&["run", "--headless", "--json", "--seed", "2"]);
    let b = reorient(&["run", "--headless", "--json", "--seed", "2"]);
    assert_eq!(
        a.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&a.stderr)
    );
    assert_eq!(a.stdout, b.stdout, "same seed, same run");
    let (json, _) = summary(&["run", "--headless", "--json", "--seed", "2"]);
    assert_eq!(json["reached"], true, "{json}");
    let c = reorient(&["run", "--headless", "--json", "--seed", "3"]);
    assert_ne!(a.stdout, c.stdout, "another seed, another target");
}

#[test]
fn the_same_seed_over_the_emulators_on_ptys_ends_like_the_simulation() {
    // The sensor and board emulators served on pseudo-terminals in the process, read
    // through the serial scanner and board, in real time; against the lockstep run, both
    // with tangent arcs at the −x end (the pipeline drives one pusher) to the default
    // scenario's target.
    let (lockstep, _) = summary(&[
        "run",
        "--headless",
        "--json",
        "--seed",
        "2",
        "--target",
        "32.94,26.94,12",
        "--strategy",
        "tangent",
    ]);
    let (serial, code) = summary(&[
        "run",
        "--headless",
        "--json",
        "--seed",
        "2",
        "--target",
        "32.94,26.94,12",
        "--strategy",
        "tangent",
        "--sensor",
        "emulated",
        "--board",
        "emulated",
    ]);
    assert_eq!(code, Some(0), "{serial}");
    assert_eq!(serial["reached"], lockstep["reached"]);
    // Stated tolerance: the final errors agree within 0.5 mm and 0.5° (timing jitter of
    // the real-time threads and the links; tests/runtime_pipeline.rs measures 0.08 mm).
    for (key, tol) in [("x_mm", 0.5), ("y_mm", 0.5), ("angle_deg", 0.5)] {
        let a = lockstep["final_error"][key].as_f64().unwrap();
        let b = serial["final_error"][key].as_f64().unwrap();
        assert!((a - b).abs() <= tol, "{key}: {a} vs {b}");
    }
}

#[test]
fn a_sensor_hung_up_mid_run_is_a_stated_stop() {
    let (json, code) = summary(&[
        "run",
        "--headless",
        "--json",
        "--seed",
        "2",
        "--target",
        "32.94,26.94,12",
        "--strategy",
        "tangent",
        "--sensor",
        "emulated:hangup=0.4",
        "--board",
        "emulated",
    ]);
    assert_eq!(code, Some(1), "{json}");
    assert_eq!(json["stop_reason"]["reason"], "sensor_error", "{json}");
}

#[test]
fn a_recorded_run_replays_and_reprocesses_without_differences() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("run.mcap");
    let path = file.to_str().unwrap();
    let (_, code) = summary(&[
        "run",
        "--headless",
        "--json",
        "--seed",
        "2",
        "--record",
        path,
    ]);
    assert_eq!(code, Some(0));
    // Never overwritten without --force...
    assert_refused(
        &["run", "--headless", "--seed", "2", "--record", path],
        "--force",
    );
    let (_, code) = summary(&[
        "run",
        "--headless",
        "--json",
        "--seed",
        "2",
        "--record",
        path,
        "--force",
    ]);
    assert_eq!(code, Some(0));
    // ...and what was recorded, re-run through the pose and state estimators, agrees.
    let out = reorient(&["replay", path, "--reprocess", "--json"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    let text = report.to_string();
    assert!(text.contains("differences"), "{text}");
    assert!(
        report["differences"].as_array().is_some_and(Vec::is_empty),
        "{text}"
    );
}

/// A device that fails as the run starts (a link that hangs up at once) is valid input
/// that stopped short: exit 1 with the stop reason, and with --json the summary document
/// (issue 20: it exited 2 with nothing on stdout).
#[test]
fn a_device_failing_at_start_up_is_a_stop_with_its_summary() {
    let out = common::reorient("run --headless --json --sensor emulated:hangup=0");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let doc: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("one JSON document on stdout");
    assert_eq!(doc["reached"], false);
    assert_eq!(doc["stop_reason"]["reason"], "sensor_error");
    assert!(
        doc["stop_reason"]["message"]
            .as_str()
            .is_some_and(|m| m.contains("hung up")),
        "{doc}"
    );
    assert_eq!(doc["duration_s"], 0.0);
}
