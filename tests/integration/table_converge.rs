//! Issue 16, item 5: the table testbed converges. Each of the thesis's six gain sets
//! (straight-line experiments 1–3 of §4.5, curvilinear experiments 1–3 of §6.5 on the
//! 240 mm arc) brings the block onto the path and keeps it there in the default run; the
//! law's δ there is the block's locus distance, checked against its closed form; the
//! linearised loops' poles for all six sets are those the thesis states; `run --scenario
//! table --record FILE` writes a recording that replay reads back; the peg scenario's
//! flags are refused.

use reorient::control::Gains;
use reorient::control::analysis::closed_loop_poles;
use reorient::plant::Plant;
use reorient::runtime::table_sim::{
    CONVERGENCE, TablePath, TableRun, TableSimConfig, locus_distance, run_table_experiment,
};
use reorient::world::block::TableBlock;

use super::common::{assert_refused, reorient, reorient_json};

fn gains(k_phi: f64, k_d: f64, k_i: f64) -> Gains {
    Gains {
        k_phi,
        k_d,
        k_i: Some(k_i),
    }
}

/// The thesis's gain sets, as docs/runtime.md's table lists them.
fn thesis_sets() -> [(&'static str, TablePath, Gains); 6] {
    let arc = TablePath::Arc { rho: 240.0 };
    [
        ("line 1", TablePath::Line, gains(-10.0, -0.07, -0.0007)),
        ("line 2", TablePath::Line, gains(-7.0, -0.07, -0.0007)),
        ("line 3", TablePath::Line, gains(-20.0, -0.07, -0.0007)),
        ("curve 1", arc, gains(-10.0, -0.1, -0.001)),
        ("curve 2", arc, gains(-7.0, -0.08, -0.0007)),
        ("curve 3", arc, gains(-20.0, -0.08, -0.0007)),
    ]
}

/// The closed form of the linearised closed loop's characteristic polynomial: the plant
/// φ̇ = −(V/δ) θ − (V/ρ²) d, ḋ = V φ + V θ (eqs. 2.23 / 2.28 as corrected, 1/ρ = 0 for
/// the line), ḣ = d (eq. 4.7), under θ = −k_φ φ − k_d d − k_i h (eqs. 4.6, 6.7; the
/// feed-forward shifts the equilibrium only). Expanding det(sI − (A − b k)) by hand:
/// s³ + (V k_d − V k_φ/δ) s² + (V k_i − V² k_d/δ + V² (1 − k_φ)/ρ²) s − V² k_i/δ.
fn characteristic(v: f64, delta: f64, inv_rho2: f64, g: Gains) -> [f64; 3] {
    let k_i = g.k_i.unwrap_or(0.0);
    [
        v * g.k_d - v * g.k_phi / delta,
        v * k_i - v * v * g.k_d / delta + v * v * (1.0 - g.k_phi) * inv_rho2,
        -v * v * k_i / delta,
    ]
}

/// The real roots of the monic cubic s³ + a s² + b s + c when all three are real, by the
/// trigonometric form of Cardano's solution, ascending. (Complex pairs are not needed:
/// every set here has three real poles; the function says so if not.)
fn real_cubic_roots([a, b, c]: [f64; 3]) -> Option<[f64; 3]> {
    let p = b - a * a / 3.0;
    let q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + c;
    if p >= 0.0 {
        return None;
    }
    let m = 2.0 * (-p / 3.0).sqrt();
    let arg = 3.0 * q / (p * m);
    if arg.abs() > 1.0 {
        return None;
    }
    let phi = arg.acos() / 3.0;
    let mut roots =
        [0, 1, 2].map(|k| m * (phi - 2.0 * std::f64::consts::PI * k as f64 / 3.0).cos() - a / 3.0);
    roots.sort_by(f64::total_cmp);
    Some(roots)
}

#[test]
fn the_linearised_loops_have_the_thesis_poles() {
    // (gains, V, ρ or line, the thesis's printed poles, the printed decimals of each).
    // Straight line: Simulations 1–3 (§4.4). Curvilinear: the gains of experiment 1 are
    // Simulation 1's, experiments 2 and 3 are Simulations 6 and 7; Simulation 5's gains
    // (−10, −0.08, −0.0007) are checked too. The printed curvilinear poles are those of
    // V = 10, ρ = 200 (Fig. 6.3's radius), not of the simulations' stated V and ρ
    // (ARCHITECTURE.md; with V = 20, ρ = 100 Simulation 1's fast pole would be −3.23).
    // Simulation 7's middle pole is printed −.047; the polynomial's is −0.0477
    // (tests/integration/cli_poles.rs), so it is compared at the printed two figures.
    type Case = (Gains, f64, Option<f64>, [f64; 3], [u32; 3]);
    let cases: [Case; 7] = [
        (
            gains(-10.0, -0.07, -0.0007),
            10.0,
            None,
            [-2.0641, -0.0811, -0.0119],
            [4; 3],
        ),
        (
            gains(-7.0, -0.07, -0.0007),
            10.0,
            None,
            [-1.1309, -0.1579, -0.0112],
            [4; 3],
        ),
        (
            gains(-10.0, -0.1, -0.001),
            10.0,
            Some(200.0),
            [-1.6774, -0.1697, -0.01],
            [4, 4, 2],
        ),
        (
            gains(-10.0, -0.08, -0.0007),
            10.0,
            Some(200.0),
            [-1.9285, -0.120, -0.0086],
            [4, 3, 4],
        ),
        (
            gains(-7.0, -0.08, -0.0007),
            10.0,
            Some(200.0),
            [-0.9472, -0.2442, -0.0086],
            [4; 3],
        ),
        (
            gains(-20.0, -0.08, -0.0007),
            10.0,
            Some(200.0),
            [-4.858, -0.047, -0.0086],
            [3, 2, 4],
        ),
        // Simulation 3's poles are a complex pair: checked through the library only.
        (
            gains(-20.0, -0.07, -0.0007),
            10.0,
            None,
            [-4.9756, f64::NAN, f64::NAN],
            [4, 0, 0],
        ),
    ];
    let delta = 35.0;
    for (g, v, rho, printed, decimals) in cases {
        let inv_rho2 = rho.map_or(0.0, |r| 1.0 / (r * r));
        let poly = characteristic(v, delta, inv_rho2, g);
        let plant = match rho {
            None => Plant::straight_line(v, delta).unwrap(),
            Some(r) => Plant::curvilinear(v, delta, r, [0.0, 0.0]).unwrap(),
        };
        let library = closed_loop_poles(&plant, &[g.k_phi, g.k_d, g.k_i.unwrap_or(0.0)]).unwrap();
        // The library's eigenvalues are roots of the closed form (to 1e-9 relative).
        for p in &library {
            let s = nalgebra::Complex::new(p.re, p.im);
            let value = s * s * s + s * s * poly[0] + s * poly[1] + poly[2];
            assert!(
                value.norm() < 1e-9 * (1.0 + s.norm().powi(3)),
                "{g:?}: library pole {p} is not a root of the closed form"
            );
        }
        let roots = match real_cubic_roots(poly) {
            Some(r) => r,
            None => {
                // A complex pair: the real pole against the thesis.
                let real = library.iter().find(|p| p.im.abs() < 1e-12).unwrap().re;
                assert!((real - printed[0]).abs() <= 0.5e-4 + 1e-5, "{g:?}: {real}");
                continue;
            }
        };
        for ((root, want), places) in roots.iter().zip(printed).zip(decimals) {
            // Half a unit of the last printed decimal, plus 10 % of it for the thesis's
            // own rounding of intermediate values.
            let tolerance = 0.55 * 10f64.powi(-(places as i32));
            assert!(
                (root - want).abs() <= tolerance,
                "{g:?} (V {v}, ρ {rho:?}): pole {root:.5}, the thesis prints {want} (± {tolerance})"
            );
        }
    }
}

fn run(path: TablePath, g: Gains) -> (TableSimConfig, TableRun) {
    let config = TableSimConfig {
        gains: g,
        ..TableSimConfig::for_path(path)
    };
    let run = run_table_experiment(&config).unwrap();
    (config, run)
}

fn assert_converges(name: &str, path: TablePath, g: Gains) {
    let (config, run) = run(path, g);
    assert_eq!(run.stopped, None, "{name}: stopped early");
    let last = run.samples.last().unwrap();
    let since = run.within_since(&CONVERGENCE);
    println!(
        "{name}: final d {:+.3} mm, φ − φ_ss {:+.3}°, within 1 mm and 1° since {since:?} s of {} s",
        last.true_d,
        run.heading_error(last).to_degrees(),
        config.duration
    );
    assert!(last.true_d.abs() <= 1.0, "{name}: final d {}", last.true_d);
    assert!(
        run.heading_error(last).abs() <= 1f64.to_radians(),
        "{name}: final heading error {}°",
        run.heading_error(last).to_degrees()
    );
    // Stays converged: every sample of the last 10 s within the bounds.
    let held_from = last.t - CONVERGENCE.hold_s;
    for s in run.samples.iter().filter(|s| s.t >= held_from) {
        assert!(
            s.true_d.abs() <= 1.0 && run.heading_error(s).abs() <= 1f64.to_radians(),
            "{name}: left the bounds at t = {} (d {}, φ err {}°)",
            s.t,
            s.true_d,
            run.heading_error(s).to_degrees()
        );
    }
    assert!(run.converged(&CONVERGENCE), "{name}");
}

#[test]
fn line_experiments_converge() {
    for (name, path, g) in &thesis_sets()[..3] {
        assert_converges(name, *path, *g);
    }
}

#[test]
fn curve_experiments_converge() {
    for (name, path, g) in &thesis_sets()[3..] {
        assert_converges(name, *path, *g);
    }
}

/// The uniform block's locus distance against the closed form of the locus's asymptote
/// (thesis §2.2; `mechanics::locus::Locus::asymptote`): as the pushing angle goes to 0 the
/// centre of rotation recedes along the line at b + σ²/b from the contact, b the
/// contact's distance from the centre of pressure along the pure translation line and σ²
/// the region's variance along it. For a square of side s pushed at a corner, b = s/√2
/// and σ² = s²/12 (a square's second moment is the same about every axis through its
/// centre): for s = 50 mm, 35.355 + 5.893 = 41.248 mm. The law's δ by default is this
/// (`LawDelta::Mechanics`), not the thesis's 35.
#[test]
fn the_blocks_locus_distance_is_the_asymptote_b_plus_sigma2_over_b() {
    for side in [50.0, 30.0, 80.0] {
        let block = TableBlock {
            side_mm: side,
            ..TableBlock::default()
        };
        let b = side / std::f64::consts::SQRT_2;
        let want = b + side * side / 12.0 / b;
        let delta = locus_distance(&block).unwrap();
        println!(
            "side {side} mm: δ {delta:.6} mm, b + σ²/b {want:.6} mm, relative {:.1e}",
            (delta - want) / want
        );
        // The extrapolated small-angle quotient: O(h⁴) at h = 1° and the twist solver's
        // tolerance; measured −4.8e-10 relative for all three sides, claimed to 1e-9.
        assert!(
            (delta - want).abs() <= 1e-9 * want,
            "side {side}: δ {delta} mm, the closed form {want} mm"
        );
    }
    let delta = TableSimConfig::default().law_delta_mm().unwrap();
    // 35.355 + 5.893 = 41.2479 to the four decimals printed above.
    assert!((delta - 41.2479).abs() < 0.5e-4, "default law δ {delta}");
}

/// A run on an arc longer than the rig's link can follow is refused before it starts,
/// with the reason: 200 s on the 240 mm arc sweeps more than the circle, ±260 mm about the
/// rails' best line, past the 250 mm link's reach within ±60°.
#[test]
fn an_arc_beyond_the_arms_reach_is_refused_with_the_reason() {
    let config = TableSimConfig {
        duration: 200.0,
        ..TableSimConfig::for_path(TablePath::Arc { rho: 240.0 })
    };
    let error = run_table_experiment(&config).unwrap_err();
    assert!(error.contains("link reaches"), "{error}");
    assert!(error.contains("260 mm across"), "{error}");
}

#[test]
fn the_default_run_converges_and_its_recording_replays() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("table.mcap");
    let file_arg = file.to_string_lossy().into_owned();
    let summary = reorient_json(&[
        "run",
        "--headless",
        "--scenario",
        "table",
        "--json",
        "--record",
        &file_arg,
    ]);
    assert_eq!(summary["reached"], true, "{summary}");
    assert!(file.exists(), "--record wrote no file");
    let replay = reorient_json(&["replay", &file_arg, "--headless", "--json"]);
    let records = &replay["records"];
    assert!(records["cycle"].as_u64().unwrap_or(0) > 100, "{replay}");
    assert_eq!(records["cycle"], records["truth"], "{replay}");
    assert_eq!(records["plan"], 1, "{replay}");
    assert!(replay["stop"].is_string(), "{replay}");
    assert!(
        replay["metadata"]["config"]["scenario"]
            .as_str()
            .is_some_and(|s| s.contains("table")),
        "{replay}"
    );
    // An existing file is not overwritten without --force.
    let again = reorient(&[
        "run",
        "--headless",
        "--scenario",
        "table",
        "--record",
        &file_arg,
    ]);
    assert_eq!(again.status.code(), Some(2));
}

/// `--law-delta thesis` reproduces the thesis's law on the arc: curve 1 ends about
/// 1.6 mm off after the default 100 s (docs/runtime.md), exit 1; a bad δ is refused
/// naming it; the flag is refused in the peg scenario.
#[test]
fn the_thesis_delta_is_selectable_and_misses_the_arc() {
    let out = reorient(&[
        "run",
        "--headless",
        "--scenario",
        "table",
        "--path",
        "arc:240",
        "--gains",
        "-10,-0.1,-0.001",
        "--law-delta",
        "thesis",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("before converging"), "{text}");
    for bad in ["0", "-3", "nan", "huge"] {
        let args = [
            "run",
            "--headless",
            "--scenario",
            "table",
            "--law-delta",
            bad,
        ];
        assert_refused(&args, "--law-delta");
    }
    assert_refused(&["run", "--headless", "--law-delta", "35"], "--law-delta");
}

#[test]
fn peg_flags_are_refused_with_their_name() {
    for (flag, value) in [
        ("--sensor", "emulated:hangup=0.4"),
        ("--board", "emulated"),
        ("--seed", "3"),
        ("--target", "30,28,0"),
    ] {
        let args = ["run", "--headless", "--scenario", "table", flag, value];
        assert_refused(&args, flag);
    }
    assert_refused(
        &["run", "--headless", "--scenario", "table", "--real-time"],
        "--real-time",
    );
    assert_refused(
        &[
            "run",
            "--headless",
            "--scenario",
            "table",
            "--path",
            "arc:nan",
        ],
        "nan",
    );
}
