//! Figures of the table world's experiments (thesis §4.5 and §6.5: straight-line and
//! curvilinear experiments 1–3) into docs/figures/table-*.svg: the corner's path with the
//! block's outline every 2 s, and the φ, d and θ histories.
//!
//! Run: cargo run --release --example table_experiments

use plotters::prelude::*;
use reorient::control::Gains;
use reorient::geometry::Pose;
use reorient::runtime::table_sim::{TablePath, TableRun, TableSimConfig, run_table_experiment};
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
        let config = TableSimConfig {
            path,
            gains,
            duration,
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
