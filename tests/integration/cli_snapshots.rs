//! Snapshots of what a user reads: `reorient --help`, each subcommand's `--help`, and a
//! sample of each computing subcommand's `--json` output (insta; `cargo insta review` after
//! an intended change). A change to any of them is a change of the command line's contract.

use crate::common::reorient;

/// Every subcommand, and the nested ones.
const HELP: &[&str] = &[
    "",
    "run",
    "replay",
    "scan",
    "plan",
    "pose",
    "locus",
    "poles",
    "place",
    "simulate",
    "arm",
    "arm fk",
    "arm ik",
    "arm jacobian",
    "decode",
    "emulate",
    "calibrate",
    "dashboard",
];

#[test]
fn help_texts() {
    for command in HELP {
        let line = format!("{command} --help");
        let out = reorient(line.as_str());
        assert!(out.status.success(), "`{line}` failed");
        let name = if command.is_empty() {
            "help".to_owned()
        } else {
            format!("help_{}", command.replace(' ', "_"))
        };
        insta::assert_snapshot!(name, String::from_utf8_lossy(&out.stdout));
    }
}

/// One `--json` sample per computing subcommand, on inputs that do not depend on the
/// machine (fixtures, closed forms, a seeded lockstep simulation).
const JSON: &[(&str, &str)] = &[
    (
        "json_poles",
        "poles --model curve --v0 10 --delta 35 --rho 200 --gains=-10,-0.1,-0.001 --json",
    ),
    (
        "json_place",
        "place --model line --v0 10 --delta 35 --poles=-1+1i,-1-1i --json",
    ),
    (
        "json_locus",
        "locus --shape rect:50,50 --contact -25,-25 --angles 0:40:10 --json",
    ),
    ("json_arm_fk", "arm fk --d 120 --theta 20 --json"),
    (
        "json_plan",
        "plan --from 27.94,27.94,0 --to 31.94,27.94,0 --strategy one-step --json",
    ),
    (
        "json_replay",
        "replay fixtures/peg-arc.mcap --headless --json",
    ),
    (
        "json_run_ideal",
        "run --headless --json --seed 2 --sensor ideal",
    ),
];

#[test]
fn json_samples() {
    // Paths relative to the package root, where cargo runs the tests, so that the replay's
    // `file` field is the same on every machine.
    for (name, line) in JSON {
        let out = reorient(*line);
        let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
        let value: serde_json::Value = serde_json::from_str(&stdout)
            .unwrap_or_else(|e| panic!("`{line}`: not one JSON document ({e}): {stdout}"));
        let pretty = serde_json::to_string_pretty(&value).expect("a JSON value prints");
        insta::assert_snapshot!(*name, pretty);
    }
}
