//! `reorient place`: Bass–Gura and Ackermann gains that give back the requested poles.

use crate::common;

use common::{assert_refused, complex_list, reorient, reorient_json};

fn gains(report: &serde_json::Value, key: &str) -> Vec<f64> {
    let list = report[key].as_array().expect("a gain array");
    list.iter().map(|g| g.as_f64().expect("a gain")).collect()
}

#[test]
fn thesis_bass_gura_example() {
    // §4.3.1 with V0 = 10 mm/s, δ = 35 mm: s² + 2s + 2 gives k = (−31.5, −0.7) in closed
    // form (from the controllability matrix of eq. 4.2: −V0²/δ k_d = 2 and
    // −V0/δ k_φ + V0 k_d = 2); the thesis prints −31.54.
    let report = reorient_json("place --model line --v0 10 --delta 35 --poles=-1+1i,-1-1i --json");
    let k = gains(&report, "gains");
    assert!(
        (k[0] + 31.5).abs() < 1e-12 && (k[1] + 0.7).abs() < 1e-12,
        "{k:?}"
    );
    let ackermann = gains(&report, "ackermann");
    assert!(k.iter().zip(&ackermann).all(|(a, b)| (a - b).abs() < 1e-12));
    for (re, im) in complex_list(&report["achieved_poles"]) {
        assert!((re + 1.0).abs() < 1e-9 && (im.abs() - 1.0).abs() < 1e-9);
    }
}

#[test]
fn three_poles_place_the_integral_loop_and_round_trip_through_poles() {
    let requested = [(-1.0, 0.0), (-0.3, 0.2), (-0.3, -0.2)];
    let report =
        reorient_json("place --model curve --rho 240 --poles -1,-0.3+0.2i,-0.3-0.2i --json");
    let k = gains(&report, "gains");
    assert_eq!(k.len(), 3);
    // Feed the gains back to `reorient poles`, printed with full precision.
    let list = k
        .iter()
        .map(|g| format!("{g:?}"))
        .collect::<Vec<_>>()
        .join(",");
    let poles = reorient_json(&format!(
        "poles --model curve --rho 240 --gains {list} --json"
    ));
    for (re, im) in requested {
        let achieved = complex_list(&poles["poles"]);
        let nearest = achieved
            .iter()
            .map(|p| (p.0 - re).hypot(p.1 - im))
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-9, "{re}{im:+}i came back {nearest:e} away");
    }
}

#[test]
fn table_output_names_both_methods() {
    let output = reorient("place --model line --poles -1+1i,-1-1i");
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success());
    assert!(
        text.contains("Bass–Gura") && text.contains("Ackermann"),
        "{text}"
    );
    assert!(text.contains("--gains -31.5"), "{text}");
}

#[test]
fn bad_poles_are_refused_clearly() {
    assert_refused("place --model line --poles -1+1i,-2-1i", "conjugate");
    assert_refused("place --model line --poles -1+1i,-2", "conjugate");
    assert_refused("place --model line --poles -1,-2,-3,-4", "poles given");
    assert_refused("place --model line --poles -1", "poles given");
    assert_refused("place --model line --poles -1,NaN", "not a finite number");
    assert_refused("place --model line --poles -1,abc", "not a number");
    assert_refused("place --model line --delta 0 --poles -1,-2", "δ");
}
