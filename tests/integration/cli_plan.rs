//! `reorient plan` from the outside: the JSON document, the computed push geometry, and
//! clear refusals.

use crate::common;

use common::{assert_refused, reorient_json};

#[test]
fn json_plans_end_on_the_target_with_the_computed_geometry() {
    let doc = reorient_json("plan --from 28,28,0 --to 31,26,25 --strategy tangent --json");
    let g = &doc["geometry"];
    // The peg centred on the pad, pushed at its end 38.1 mm from the centre: the centre of
    // pressure of the footprint on the pad is the pad's middle (x = 27.94), b = 38.04.
    assert!((g["b"].as_f64().unwrap() - (27.94 - (28.0 - 38.1))).abs() < 1e-6);
    let delta = g["delta"].as_f64().unwrap();
    assert!(
        delta > g["b"].as_f64().unwrap(),
        "δ {delta} lies beyond the centre of pressure"
    );
    let plans = doc["plans"].as_array().unwrap();
    assert!(!plans.is_empty());
    for p in plans {
        let last = p["steps"].as_array().unwrap().last().unwrap();
        let end = &last["end"];
        assert!((end["x"].as_f64().unwrap() - 31.0).abs() < 1e-6);
        assert!((end["y"].as_f64().unwrap() - 26.0).abs() < 1e-6);
        assert!((end["angle_deg"].as_f64().unwrap() - 25.0).abs() < 1e-6);
        for s in p["steps"].as_array().unwrap() {
            assert!(s["pushing_angle_deg"].is_number() && s["in_band"].is_boolean());
        }
    }
}

/// Walk a plan's steps from `start` (x, y, degrees) by plane geometry written here, apart
/// from the planner: an arc turns the peg's centre about its centre by its sweep and the
/// axis by the same angle, a translation moves the centre by its offset. Each step's
/// printed end must be where its segment takes the previous end (to 1e-6 mm and 1e-6°:
/// the JSON's f64s), and the last must be `target`.
fn check_plan_geometry(what: &str, plan: &serde_json::Value, start: [f64; 3], target: [f64; 3]) {
    let num = |v: &serde_json::Value| v.as_f64().unwrap_or_else(|| panic!("{what}: {v}"));
    let wrap = |deg: f64| (deg + 180.0).rem_euclid(360.0) - 180.0;
    let steps = plan["steps"].as_array().expect("steps");
    assert!(!steps.is_empty(), "{what}: no steps");
    let mut at = start;
    for (k, s) in steps.iter().enumerate() {
        let next = match s["kind"].as_str() {
            Some("arc") => {
                let (cx, cy) = (num(&s["centre"][0]), num(&s["centre"][1]));
                let sweep = num(&s["sweep_deg"]);
                let (sin, cos) = sweep.to_radians().sin_cos();
                let (rx, ry) = (at[0] - cx, at[1] - cy);
                [
                    cx + cos * rx - sin * ry,
                    cy + sin * rx + cos * ry,
                    at[2] + sweep,
                ]
            }
            Some("translation") => [
                at[0] + num(&s["offset"][0]),
                at[1] + num(&s["offset"][1]),
                at[2],
            ],
            other => panic!("{what}: step {k} of kind {other:?}"),
        };
        let end = &s["end"];
        let printed = [num(&end["x"]), num(&end["y"]), num(&end["angle_deg"])];
        assert!(
            (printed[0] - next[0]).abs() < 1e-6
                && (printed[1] - next[1]).abs() < 1e-6
                && wrap(printed[2] - next[2]).abs() < 1e-6,
            "{what}: step {k} ends at {printed:?}, its segment from {at:?} gives {next:?}"
        );
        at = printed;
    }
    assert!(
        (at[0] - target[0]).abs() < 1e-6
            && (at[1] - target[1]).abs() < 1e-6
            && wrap(at[2] - target[2]).abs() < 1e-6,
        "{what}: ends at {at:?}, not the target {target:?}"
    );
}

#[test]
fn every_strategy_answers_with_plans_that_reach_the_target() {
    let (start, target) = ([28.0, 28.0, 0.0], [30.0, 30.0, -20.0]);
    // The step counts of chapter 5: one push, two arcs (bisection and tangent arcs), the
    // peg 3-step's three.
    for (strategy, steps) in [("tangent", 2), ("bisect", 2), ("peg3", 3), ("one-step", 1)] {
        let doc = reorient_json(&format!(
            "plan --from 28,28,0 --to 30,30,-20 --strategy {strategy} --json"
        ));
        let plans = doc["plans"].as_array().expect("plans");
        assert!(!plans.is_empty(), "{strategy}: no plan");
        for (i, plan) in plans.iter().enumerate() {
            let what = format!("{strategy} plan {i}");
            assert_eq!(
                plan["steps"].as_array().map(Vec::len),
                Some(steps),
                "{what}"
            );
            check_plan_geometry(&what, plan, start, target);
        }
    }
    let doc =
        reorient_json("plan --from 28,28,0 --to 30,30,10 --via 29,29,5 --strategy bisect --json");
    let plans = doc["plans"].as_array().unwrap();
    assert_eq!(plans.len(), 1);
    check_plan_geometry("bisect via", &plans[0], start, [30.0, 30.0, 10.0]);
    // It passes through the waypoint: some step ends there.
    assert!(
        plans[0]["steps"].as_array().unwrap().iter().any(|s| {
            let e = &s["end"];
            (e["x"].as_f64().unwrap() - 29.0).abs() < 1e-6
                && (e["y"].as_f64().unwrap() - 29.0).abs() < 1e-6
                && (e["angle_deg"].as_f64().unwrap() - 5.0).abs() < 1e-6
        }),
        "the bisect plan does not pass through 29,29,5"
    );
}

#[test]
fn bad_input_is_refused_with_exit_code_2() {
    assert_refused("plan --from 28,28 --to 30,30,0", "X,Y,DEG");
    assert_refused("plan --from 28,28,nan --to 30,30,0", "not a finite number");
    assert_refused("plan --from 28,28,0 --to 30,30,0 --band 40:10", "band");
    assert_refused("plan --from 28,28,0 --to 30,30,0 --delta=-3", "--delta");
    assert_refused(
        "plan --from 28,28,0 --to 30,30,0 --radius-ratio 0",
        "radius ratio",
    );
    // The tangent arcs' radius rule on a strategy without one would do nothing.
    assert_refused(
        "plan --from 28,28,0 --to 30,30,0 --strategy one-step --radius-ratio 2",
        "--strategy tangent only",
    );
    assert_refused(
        "plan --from 28,28,0 --to 30,30,0 --strategy multi-push --min-distance",
        "--strategy tangent only",
    );
    // The peg placed so that its pushed end lies on the pad.
    assert_refused("plan --from 60,28,0 --to 60,30,0", "protrude");
    assert_refused("plan --from 200,200,0 --to 30,30,0", "not on the pad");
}
