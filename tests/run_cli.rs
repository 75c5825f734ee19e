//! `reorient run --headless`: the closed loop from the command line — the summary's
//! keys and exit status, the settings file under the flags, the table scenario, and bad
//! input refused with exit status 2.

mod common;

use common::cli::{fails_with, reorient};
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
    let (json, _) = summary(&["run", "--headless", "--json", "--scenario", "table"]);
    // Experiment 1 of §4.5 (docs/runtime.md): d overshoots by about 1 mm.
    let overshoot = json["d_overshoot_mm"].as_f64().unwrap();
    assert!((0.5..2.0).contains(&overshoot), "{json}");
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
        (vec!["run"], "--headless"),
    ] {
        fails_with(&args, needle);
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
