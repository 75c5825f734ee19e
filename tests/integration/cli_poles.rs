//! `reorient poles` reproduces every closed-loop pole printed in the thesis for
//! straight-line simulations 1–6 (§4.4) and curvilinear simulations 1–7 (§6.4), to the
//! printed digits, with the parameters of ARCHITECTURE.md: V0 = 10 mm/s, δ = 35 mm and,
//! for the curve, ρ = 200 mm.

use crate::common;

use common::{assert_refused, complex_list, reorient, reorient_json};

/// A simulation of the thesis: its label, gains `KPHI,KD,KI` and printed poles as
/// (real part, |imaginary part|) strings, written as printed (leading zero added).
type PrintedCase<'a> = (&'a str, &'a str, &'a [(&'a str, &'a str)]);

const LINE: [PrintedCase; 6] = [
    (
        "simulation 1",
        "-10.0,-0.07,-0.0007",
        &[("-0.0119", "0"), ("-0.0811", "0"), ("-2.0641", "0")],
    ),
    (
        "simulation 2",
        "-7.0,-0.07,-0.0007",
        &[("-0.0112", "0"), ("-0.1579", "0"), ("-1.1309", "0")],
    ),
    (
        "simulation 3",
        "-20.0,-0.07,-0.0007",
        &[
            ("-4.9756", "0"),
            ("-0.0194", "0.0052"),
            ("-0.0194", "0.0052"),
        ],
    ),
    (
        "simulation 4 (as 1)",
        "-10.0,-0.07,-0.0007",
        &[("-0.0119", "0"), ("-0.0811", "0"), ("-2.0641", "0")],
    ),
    (
        "simulation 5",
        "-1.0,-0.1,-0.001",
        &[("0.3622", "0.3897"), ("0.3622", "0.3897"), ("-0.0101", "0")],
    ),
    (
        "simulation 6",
        "-31.54,-0.7,-0.0007",
        &[
            ("-1.0052", "0.9902"),
            ("-1.0052", "0.9902"),
            ("-0.001", "0"),
        ],
    ),
];

const CURVE: [PrintedCase; 6] = [
    (
        "simulation 1",
        "-10.0,-0.1,-0.001",
        &[("-0.01", "0"), ("-0.1697", "0"), ("-1.6774", "0")],
    ),
    (
        "simulation 2",
        "-5.0,-0.1,-0.001",
        &[("-0.01", "0"), ("-0.2093", "0.4927"), ("-0.2093", "0.4927")],
    ),
    (
        "simulation 3",
        "-30.0,-0.1,-0.001",
        &[("-0.0104", "0"), ("-0.0365", "0"), ("-7.5245", "0")],
    ),
    (
        "simulation 4 (as 1)",
        "-10.0,-0.1,-0.001",
        &[("-0.01", "0"), ("-0.1697", "0"), ("-1.6774", "0")],
    ),
    (
        "simulation 5",
        "-10.0,-0.08,-0.0007",
        &[("-0.0086", "0"), ("-0.120", "0"), ("-1.9285", "0")],
    ),
    (
        "simulation 6",
        "-7.0,-0.08,-0.0007",
        &[("-0.0086", "0"), ("-0.2442", "0"), ("-0.9472", "0")],
    ),
];

/// The thesis's plant (V0 = 10 mm/s, δ = 35 mm; ρ = 200 mm on the curve: the line has no
/// radius, and `--rho` with it is refused).
fn poles_json(model: &str, gains: &str) -> serde_json::Value {
    let rho = if model == "curve" { " --rho 200" } else { "" };
    reorient_json(&format!(
        "poles --model {model} --v0 10 --delta 35{rho} --gains {gains} --json"
    ))
}

fn parse_printed(text: &str) -> (f64, i32) {
    let digits = text.split('.').nth(1).map_or(0, |d| d.len() as i32);
    (text.parse().expect("a printed number"), digits)
}

/// `x` rounded to `digits` decimals (cleaned of binary noise so that == works).
fn round_to(x: f64, digits: i32) -> f64 {
    let scale = 10f64.powi(digits);
    ((x * scale).round() / scale * 1e12).round() / 1e12
}

/// Each printed pole must match a distinct computed pole once both parts are rounded to
/// the printed digits.
fn check_table(model: &str, table: &[PrintedCase]) {
    for (label, gains, printed) in table {
        let report = poles_json(model, gains);
        assert_eq!(report["controllable"], true, "{model} {label}");
        assert_eq!(report["observable"], true, "{model} {label}");
        let mut unmatched = complex_list(&report["poles"]);
        assert_eq!(unmatched.len(), 3, "{model} {label}");
        for (re, im) in *printed {
            let (re_value, re_digits) = parse_printed(re);
            let (im_value, im_digits) = parse_printed(im);
            let found = unmatched.iter().position(|p| {
                round_to(p.0, re_digits) == re_value && round_to(p.1.abs(), im_digits) == im_value
            });
            match found {
                Some(i) => {
                    unmatched.remove(i);
                }
                None => panic!(
                    "{model} {label}: printed {re}±{im}i not in {:?}",
                    report["poles"]
                ),
            }
        }
    }
}

#[test]
fn straight_line_simulations_1_to_6() {
    check_table("line", &LINE);
}

#[test]
fn curvilinear_simulations_1_to_6() {
    check_table("curve", &CURVE);
}

#[test]
fn curvilinear_simulation_7_is_printed_truncated() {
    // Printed −.0086, −.047, −4.858. The middle pole is −0.04770: rounding gives −0.048,
    // truncation the printed −0.047 (docs/thesis-errata.md); the others round as printed.
    let report = poles_json("curve", "-20.0,-0.08,-0.0007");
    let poles = complex_list(&report["poles"]);
    assert!(poles.iter().all(|p| p.1 == 0.0));
    assert_eq!(round_to(poles[0].0, 3), -4.858);
    assert_eq!(round_to((poles[1].0 * 1e3).trunc() / 1e3, 3), -0.047);
    assert_eq!(round_to(poles[1].0, 3), -0.048);
    assert_eq!(round_to(poles[2].0, 4), -0.0086);
}

#[test]
fn two_gains_give_the_second_order_loop() {
    // Eq. 4.5 with the Bass–Gura example's gains: s² + 2s + 2 → −1 ± i (to the −31.54
    // printed in the thesis: −1.0057 ± 0.9943i).
    let report = poles_json("line", "-31.5,-0.7");
    assert_eq!(report["order"], 2);
    for (re, im) in complex_list(&report["poles"]) {
        assert!(
            (re + 1.0).abs() < 1e-12 && (im.abs() - 1.0).abs() < 1e-12,
            "{re}{im:+}i"
        );
    }
    let open = complex_list(&report["open_loop_poles"]);
    assert_eq!(open, vec![(0.0, 0.0), (0.0, 0.0)]);
}

#[test]
fn table_output_is_readable() {
    let output = reorient("poles --model curve --gains -5,-0.1,-0.001");
    assert!(output.status.success());
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(
        text.contains("closed-loop poles: -0.209300-0.492680i, -0.209300+0.492680i, -0.009971"),
        "{text}"
    );
    assert!(text.contains("controllable: yes"));
}

#[test]
fn sampled_loop_with_dt() {
    // Simulation 3 sampled at the 0.5 s of §4.4: a z-plane pole at −1.512, outside the unit
    // circle (tests/plant_control.rs checks the discretization against RK4).
    let report = poles_json("line", "-20,-0.07,-0.0007 --dt 0.5");
    let sampled = &report["sampled"];
    assert_eq!(sampled["stable"], false);
    assert!((sampled["spectral_radius"].as_f64().unwrap() - 1.512).abs() < 1e-3);
    assert_eq!(
        poles_json("line", "-20,-0.07,-0.0007 --dt 0.23")["sampled"]["stable"],
        true
    );
    assert_eq!(
        poles_json("line", "-20,-0.07,-0.0007")["sampled"],
        serde_json::Value::Null
    );
    let text = String::from_utf8_lossy(
        &reorient("poles --model line --gains -20,-0.07,-0.0007 --dt 0.5").stdout,
    )
    .into_owned();
    assert!(
        text.contains("open-loop poles:   0.000000, 0.000000, 0.000000"),
        "{text}"
    );
    assert!(
        text.contains("largest |z| = 1.5120: the sampled loop is UNSTABLE"),
        "{text}"
    );
}

#[test]
fn bad_input_is_refused_clearly() {
    assert_refused("poles --model line --gains -10,-1 --dt 0", "sampling step");
    assert_refused(
        "poles --model line --gains -10,-1 --dt NaN",
        "not a finite number",
    );
    assert_refused("poles --model line --gains -10,NaN", "not a finite number");
    assert_refused(
        "poles --model line --gains -10,-0.07,inf",
        "not a finite number",
    );
    assert_refused("poles --model line --gains -10", "2 (k_φ, k_d) or 3");
    assert_refused("poles --model line --delta 0 --gains -10,-1", "δ");
    assert_refused("poles --model line --v0 0 --gains -10,-1", "V0");
    assert_refused("poles --model curve --rho 0 --gains -10,-1", "ρ");
    assert_refused("poles --model curve --rho -5 --gains -10,-1", "ρ");
}
