//! The `--plot` figure of `reorient plan`: the pad, the peg at the start, after each step
//! and at the target, the path of its centre, and the centres of rotation.

use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::prelude::*;
use reorient::plan::{Plan, Segment};

use reorient::world::peg::InGraspPeg;

fn plot_err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("plotting failed: {e}")
}

/// Draw the first (best) plan.
pub fn write_svg(path: &Path, plans: &[Plan], width: f64, length: f64, side: f64) -> Result<()> {
    let root = SVGBackend::new(path, (800, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let Some(plan) = plans.first() else {
        root.present().map_err(plot_err)?;
        return Ok(());
    };
    let margin = 0.6 * length;
    let range = -margin..side + margin;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{}: {}", plan.strategy.name(), plan.branch),
            ("sans-serif", 16),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(40)
        .build_cartesian_2d(range.clone(), range)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc("x (mm)")
        .y_desc("y (mm)")
        .draw()
        .map_err(plot_err)?;
    let pad = [
        (0.0, 0.0),
        (side, 0.0),
        (side, side),
        (0.0, side),
        (0.0, 0.0),
    ];
    chart
        .draw_series(LineSeries::new(pad, BLACK.stroke_width(2)))
        .map_err(plot_err)?;
    let outline = |pose: &reorient::geometry::Pose, style: ShapeStyle| {
        let mut pts: Vec<(f64, f64)> = InGraspPeg {
            width_mm: width,
            length_mm: length,
            ..InGraspPeg::default()
        }
        .outline(pose)
        .iter()
        .map(|p| (p.x, p.y))
        .collect();
        pts.push(pts[0]);
        PathElement::new(pts, style)
    };
    chart
        .draw_series([outline(&plan.start, BLUE.stroke_width(2))])
        .map_err(plot_err)?;
    chart
        .draw_series([outline(&plan.target, RED.stroke_width(2))])
        .map_err(plot_err)?;
    for step in &plan.steps {
        let samples: Vec<(f64, f64)> = (0..=40)
            .map(|k| step.segment.pose_at(&step.start, k as f64 / 40.0).position)
            .map(|p| (p.x, p.y))
            .collect();
        chart
            .draw_series(LineSeries::new(samples, &MAGENTA))
            .map_err(plot_err)?;
        for k in 1..=3 {
            let pose = step.segment.pose_at(&step.start, k as f64 / 3.0);
            chart
                .draw_series([outline(&pose, BLACK.mix(0.3).stroke_width(1))])
                .map_err(plot_err)?;
        }
        if let Segment::Arc { centre, .. } = step.segment {
            chart
                .draw_series([Cross::new((centre.x, centre.y), 6, GREEN.stroke_width(2))])
                .map_err(plot_err)?;
        }
    }
    root.present().map_err(plot_err)?;
    Ok(())
}
