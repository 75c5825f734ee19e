//! Figures of the table world's experiments (thesis §4.5 and §6.5: straight-line and
//! curvilinear experiments 1–3) into docs/figures/table-*.svg: the corner's path with the
//! block's outline every 2 s, and the φ, d and θ histories.
//!
//! And docs/figures/table-converge.svg: the listings' integrator against the default one
//! (line experiment 1), the law's δ of 35 mm against the block's locus distance of
//! 41.25 mm (curve experiment 1), and the three curve sets in the default run; and
//! docs/runtime.md's convergence table of the six gain sets in the default run.
//!
//! Run: cargo run --release --example table_experiments

use plotters::prelude::*;
use reorient::control::Gains;
use reorient::geometry::Pose;
use reorient::runtime::table_sim::{
    CONVERGENCE, LawDelta, THESIS_DELTA, TablePath, TableRun, TableSimConfig, run_table_experiment,
};
use reorient::world::block::TableBlock;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let g = |k_phi, k_d, k_i| Gains {
        k_phi,
        k_d,
        k_i: Some(k_i),
    };
    let cases = [
        (
            "table-line-exp1",
            TablePath::Line,
            g(-10.0, -0.07, -0.0007),
            30.0,
        ),
        (
            "table-line-exp2",
            TablePath::Line,
            g(-7.0, -0.07, -0.0007),
            30.0,
        ),
        (
            "table-line-exp3",
            TablePath::Line,
            g(-20.0, -0.07, -0.0007),
            30.0,
        ),
        (
            "table-curve-exp1",
            TablePath::Arc { rho: 200.0 },
            g(-10.0, -0.1, -0.001),
            29.0,
        ),
        (
            "table-curve-exp2",
            TablePath::Arc { rho: 200.0 },
            g(-7.0, -0.08, -0.0007),
            29.0,
        ),
        (
            "table-curve-exp3",
            TablePath::Arc { rho: 200.0 },
            g(-20.0, -0.08, -0.0007),
            29.0,
        ),
    ];
    std::fs::create_dir_all("docs/figures")?;
    for (name, path, gains, duration) in cases {
        // The listings' integrator (from t = 0, through saturation), as in the thesis's
        // runs; `reorient run --scenario table` uses the default one.
        let config = TableSimConfig {
            path,
            gains,
            duration,
            integrator_zone: f64::INFINITY,
            anti_windup: reorient::control::AntiWindup::Off,
            law_delta: LawDelta::Mm(THESIS_DELTA),
            ..TableSimConfig::default()
        };
        let run = run_table_experiment(&config)?;
        let file = format!("docs/figures/{name}.svg");
        draw(&file, &run, &config, name)?;
        println!(
            "{file}: d overshoot {:.2} mm, saturated {:.0} %",
            run.d_overshoot(),
            100.0 * run.saturated_fraction(config.saturation)
        );
    }
    convergence_table()?;
    compare(
        "docs/figures/table-converge.svg",
        g(-10.0, -0.07, -0.0007),
        g(-10.0, -0.1, -0.001),
    )?;
    Ok(())
}

/// The thesis's six gain sets in the default run (`reorient run --headless --scenario
/// table [--path arc:240] --gains ...`), as docs/runtime.md's convergence table.
fn thesis_sets() -> [(&'static str, TablePath, Gains); 6] {
    let g = |k_phi, k_d, k_i| Gains {
        k_phi,
        k_d,
        k_i: Some(k_i),
    };
    let arc = TablePath::Arc { rho: 240.0 };
    [
        ("line 1", TablePath::Line, g(-10.0, -0.07, -0.0007)),
        ("line 2", TablePath::Line, g(-7.0, -0.07, -0.0007)),
        ("line 3", TablePath::Line, g(-20.0, -0.07, -0.0007)),
        ("curve 1", arc, g(-10.0, -0.1, -0.001)),
        ("curve 2", arc, g(-7.0, -0.08, -0.0007)),
        ("curve 3", arc, g(-20.0, -0.08, -0.0007)),
    ]
}

/// Print docs/runtime.md's convergence table: for each set, since when the block is
/// within 1 mm and 1° of the path, the final d and heading error, the overshoot of d.
fn convergence_table() -> Result<(), Box<dyn std::error::Error>> {
    println!(
        "| experiment | gains | run | within 1 mm and 1° from | final d | final φ − φ_ss | overshoot of d |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (name, path, gains) in thesis_sets() {
        let config = TableSimConfig {
            gains,
            ..TableSimConfig::for_path(path)
        };
        let run = run_table_experiment(&config)?;
        let last = run.samples.last().ok_or("no samples")?;
        let since = run
            .within_since(&CONVERGENCE)
            .map_or("never".to_string(), |t| format!("{t:.1} s"));
        let converged = if run.converged(&CONVERGENCE) {
            ""
        } else {
            " (not converged)"
        };
        println!(
            "| {name} | {}, {}, {} | {:.0} s | {since}{converged} | {:+.3} mm | {:+.3}° | {:.2} mm |",
            gains.k_phi,
            gains.k_d,
            gains.k_i.unwrap_or(0.0),
            config.duration,
            last.true_d,
            run.heading_error(last).to_degrees(),
            run.d_overshoot()
        );
    }
    Ok(())
}

/// Why the default table run differs from the thesis's: left, line experiment 1 with the
/// listings' integrator (from t = 0, through saturation: h winds up, d overshoots by
/// 5 mm and creeps back at the slow integral pole) and with the default one (h cleared
/// until the loop is unsaturated within 3 mm of the path); middle, curve experiment 1 on
/// the 240 mm arc with the law's δ = 35 mm (the thesis's) and the block's locus distance
/// by the mechanics (41.25 mm, the default): with 35 mm the feed-forward misses the
/// steady state and only the slow integral closes the offset; right, the three curve sets
/// in the default run: experiment 3 (k_φ = −20) is overdamped, its slow mode
/// (−0.047 /s for δ = 41.25, ρ = 240) bringing it within 1 mm only at 79 s.
fn compare(
    file: &str,
    line_gains: Gains,
    arc_gains: Gains,
) -> Result<(), Box<dyn std::error::Error>> {
    let line = |zone: f64, windup| TableSimConfig {
        gains: line_gains,
        integrator_zone: zone,
        anti_windup: windup,
        ..TableSimConfig::for_path(TablePath::Line)
    };
    let arc = |gains: Gains, delta: LawDelta| TableSimConfig {
        gains,
        law_delta: delta,
        ..TableSimConfig::for_path(TablePath::Arc { rho: 240.0 })
    };
    let mechanics = TableSimConfig::default().law_delta_mm()?;
    let curves: Vec<(String, TableSimConfig)> = thesis_sets()[3..]
        .iter()
        .map(|(name, _, gains)| {
            (
                format!(
                    "{name}: {}, {}, {}",
                    gains.k_phi,
                    gains.k_d,
                    gains.k_i.unwrap_or(0.0)
                ),
                arc(*gains, LawDelta::Mechanics),
            )
        })
        .collect();
    let panels: [(&str, Vec<(String, TableSimConfig)>); 3] = [
        (
            "line 1: d (mm) — the integrator",
            vec![
                (
                    "listings' integrator (from t = 0)".into(),
                    line(f64::INFINITY, reorient::control::AntiWindup::Off),
                ),
                (
                    "default (cleared until unsaturated, |d| ≤ 3 mm)".into(),
                    TableSimConfig {
                        gains: line_gains,
                        ..TableSimConfig::for_path(TablePath::Line)
                    },
                ),
            ],
        ),
        (
            "curve 1, ρ = 240 mm: d (mm) — the law's δ",
            vec![
                (
                    "law δ = 35 mm (thesis)".into(),
                    arc(arc_gains, LawDelta::Mm(THESIS_DELTA)),
                ),
                (
                    format!("law δ = {mechanics:.2} mm (block's locus, default)"),
                    arc(arc_gains, LawDelta::Mechanics),
                ),
            ],
        ),
        ("curves 1–3, ρ = 240 mm: d (mm) — default run", curves),
    ];
    let root = SVGBackend::new(file, (1650, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(
        "table testbed: why the thesis's gains behave differently here",
        ("sans-serif", 18),
    )?;
    let areas = root.split_evenly((1, 3));
    for (area, (caption, runs)) in areas.iter().zip(panels) {
        let mut curves = Vec::new();
        for (label, config) in runs {
            let run = run_table_experiment(&config)?;
            let points: Vec<(f64, f64)> = run.samples.iter().map(|s| (s.t, s.true_d)).collect();
            println!(
                "{file}: {caption}: {label}: final d {:+.3} mm, within 1 mm and 1° since {:?} s{}",
                run.samples.last().map_or(f64::NAN, |s| s.true_d),
                run.within_since(&CONVERGENCE),
                run.stopped
                    .as_ref()
                    .map_or(String::new(), |s| format!(" (stopped: {s})"))
            );
            curves.push((label, points));
        }
        let t_max = curves
            .iter()
            .flat_map(|(_, p)| p.iter().map(|q| q.0))
            .fold(1.0, f64::max);
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 15))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(40)
            .build_cartesian_2d(0.0..t_max, -8.0..60.0)?;
        chart.configure_mesh().x_desc("t (s)").draw()?;
        for (k, (label, points)) in curves.into_iter().enumerate() {
            let colour = [RED, BLUE, GREEN][k % 3];
            chart
                .draw_series(LineSeries::new(points, &colour))?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
        }
        for band in [-1.0, 1.0] {
            chart.draw_series(LineSeries::new(
                [(0.0, band), (t_max, band)],
                BLACK.mix(0.3),
            ))?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

fn draw(
    file: &str,
    run: &TableRun,
    config: &TableSimConfig,
    name: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(file, (1200, 900)).into_drawing_area();
    root.fill(&WHITE)?;
    let g = config.gains;
    let title = format!(
        "{name}: gains {}, {}, {} (exact mechanics, 50 mm block)",
        g.k_phi,
        g.k_d,
        g.k_i.unwrap_or(0.0)
    );
    let root = root.titled(&title, ("sans-serif", 18))?;
    let panels = root.split_evenly((2, 2));
    let xs: Vec<f64> = run.samples.iter().map(|s| s.contact[0]).collect();
    let ys: Vec<f64> = run.samples.iter().map(|s| s.contact[1]).collect();
    let (x0, x1) = (
        xs.iter().cloned().fold(f64::INFINITY, f64::min) - 60.0,
        xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max) + 60.0,
    );
    let (y0, y1) = (
        ys.iter().cloned().fold(f64::INFINITY, f64::min) - 60.0,
        ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max) + 60.0,
    );
    let mut chart = ChartBuilder::on(&panels[0])
        .caption("corner path and block (every 2 s)", ("sans-serif", 15))
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(40)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc("x (mm)")
        .y_desc("y (mm)")
        .draw()?;
    chart.draw_series(LineSeries::new(
        xs.iter().zip(&ys).map(|(x, y)| (*x, *y)),
        &BLUE,
    ))?;
    let block = TableBlock::default();
    let every = (2.0 / config.control_dt).round() as usize;
    for s in run.samples.iter().step_by(every.max(1)) {
        let pose = Pose::new(s.pose[0], s.pose[1], s.pose[2]);
        let mut pts: Vec<(f64, f64)> = block.outline(&pose).iter().map(|p| (p.x, p.y)).collect();
        pts.push(pts[0]);
        chart.draw_series([PathElement::new(pts, BLACK.mix(0.5))])?;
    }
    let t: Vec<f64> = run.samples.iter().map(|s| s.t).collect();
    let series = [
        (
            "φ (deg)",
            run.samples
                .iter()
                .map(|s| s.phi.to_degrees())
                .collect::<Vec<_>>(),
        ),
        ("d (mm)", run.samples.iter().map(|s| s.d).collect()),
        (
            "θ (deg)",
            run.samples.iter().map(|s| s.theta.to_degrees()).collect(),
        ),
    ];
    for (panel, (label, values)) in panels[1..].iter().zip(series) {
        let lo = values.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let pad = 0.05 * (hi - lo).max(1e-6);
        let mut chart = ChartBuilder::on(panel)
            .caption(label, ("sans-serif", 15))
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(40)
            .build_cartesian_2d(
                0.0..t.last().copied().unwrap_or(1.0),
                (lo - pad)..(hi + pad),
            )?;
        chart.configure_mesh().x_desc("t (s)").draw()?;
        chart.draw_series(LineSeries::new(t.iter().cloned().zip(values), &BLUE))?;
    }
    root.present()?;
    Ok(())
}
