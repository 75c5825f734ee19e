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

#[test]
fn every_strategy_answers() {
    for strategy in ["tangent", "bisect", "peg3", "one-step"] {
        let doc = reorient_json(&format!(
            "plan --from 28,28,0 --to 30,30,-20 --strategy {strategy} --json"
        ));
        assert!(
            doc["plans"].as_array().is_some_and(|p| !p.is_empty()),
            "{strategy}"
        );
    }
    let doc =
        reorient_json("plan --from 28,28,0 --to 30,30,10 --via 29,29,5 --strategy bisect --json");
    assert_eq!(doc["plans"].as_array().unwrap().len(), 1);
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
    // The peg placed so that its pushed end lies on the pad.
    assert_refused("plan --from 60,28,0 --to 60,30,0", "protrude");
    assert_refused("plan --from 200,200,0 --to 30,30,0", "not on the pad");
}
