//! The table world reproduces the character of the thesis's experiments (§4.5, §6.5):
//! with the gains of experiments 1 and 2 the response overshoots, with experiment 3's
//! larger k_φ it is overdamped; and the flange offset of §6.6 (the pushed corner ahead of
//! the encoder shaft) reduces the damping further. These runs keep the listings'
//! integrator (from t = 0, through saturation); `table_converge.rs` has the default one.

use reorient::control::Gains;
use reorient::runtime::table_sim::{
    LawDelta, THESIS_DELTA, TablePath, TableSimConfig, run_table_experiment,
};

fn gains(k_phi: f64, k_d: f64, k_i: f64) -> Gains {
    Gains {
        k_phi,
        k_d,
        k_i: Some(k_i),
    }
}

fn overshoot(path: TablePath, g: Gains, duration: f64, offset: f64) -> f64 {
    let config = TableSimConfig {
        path,
        gains: g,
        duration,
        block: reorient::world::block::TableBlock {
            flange_offset_mm: offset,
            ..Default::default()
        },
        // The listings' integrator: from t = 0, no anti-windup, and the thesis's δ (the
        // thesis's runs).
        integrator_zone: f64::INFINITY,
        law_delta: LawDelta::Mm(THESIS_DELTA),
        anti_windup: reorient::control::AntiWindup::Off,
        ..TableSimConfig::default()
    };
    let run = run_table_experiment(&config).unwrap();
    assert_eq!(run.stopped, None, "the run stopped early");
    run.d_overshoot()
}

#[test]
fn straight_line_experiments_1_2_overshoot_and_3_is_overdamped() {
    let line = TablePath::Line;
    let e1 = overshoot(line, gains(-10.0, -0.07, -0.0007), 30.0, 0.0);
    let e2 = overshoot(line, gains(-7.0, -0.07, -0.0007), 30.0, 0.0);
    let e3 = overshoot(line, gains(-20.0, -0.07, -0.0007), 30.0, 0.0);
    println!("line overshoot of d: exp1 {e1:.2} mm, exp2 {e2:.2} mm, exp3 {e3:.2} mm");
    assert!(e1 > 0.5 && e2 > e1, "exp1 {e1}, exp2 {e2}");
    assert_eq!(e3, 0.0);
    let e1_offset = overshoot(line, gains(-10.0, -0.07, -0.0007), 30.0, 8.0);
    assert!(e1_offset > e1, "offset {e1_offset} vs {e1}");
}

#[test]
fn curvilinear_experiments_1_2_overshoot_and_3_is_overdamped() {
    let arc = TablePath::Arc { rho: 200.0 };
    let e1 = overshoot(arc, gains(-10.0, -0.1, -0.001), 29.0, 0.0);
    let e2 = overshoot(arc, gains(-7.0, -0.08, -0.0007), 29.0, 0.0);
    let e3 = overshoot(arc, gains(-20.0, -0.08, -0.0007), 29.0, 0.0);
    println!("arc overshoot of d: exp1 {e1:.2} mm, exp2 {e2:.2} mm, exp3 {e3:.2} mm");
    assert!(e1 > 0.5 && e2 > 0.5, "exp1 {e1}, exp2 {e2}");
    assert_eq!(e3, 0.0);
}
