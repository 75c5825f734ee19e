//! The `--plot` figure of `reorient reach`: one panel per target angle, its reachable
//! peg centres shaded by the number of pushes (1 light, 3 dark), the start's centre marked.

use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::prelude::*;
use reorient::geometry::wrap_angle;
use reorient::plan::reach::ReachMap;

fn plot_err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("plotting failed: {e}")
}

pub fn write_svg(path: &Path, map: &ReachMap) -> Result<()> {
    let n = map.angles.len().max(1);
    let cols = (n as f64).sqrt().ceil() as usize;
    let rows = n.div_ceil(cols);
    let panel = 260u32;
    let root =
        SVGBackend::new(path, (panel * cols as u32, panel * rows as u32 + 30)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let (title, body) = root.split_vertically(30);
    title
        .draw_text(
            &format!(
                "reachable centres from ({:.2}, {:.2}, {:.1}°): 1, 2, 3 pushes light to dark",
                map.start.position.x,
                map.start.position.y,
                wrap_angle(map.start.angle).to_degrees()
            ),
            &("sans-serif", 16).into_text_style(&title),
            (10, 8),
        )
        .map_err(plot_err)?;
    let r = &map.region;
    let grid_cols = r.columns();
    let shade = [
        RGBColor(150, 190, 255),
        RGBColor(60, 120, 220),
        RGBColor(10, 40, 120),
    ];
    for (a, area) in map.angles.iter().zip(body.split_evenly((rows, cols))) {
        let mut chart = ChartBuilder::on(&area)
            .caption(
                format!(
                    "{:.1}°: {:.0}%",
                    wrap_angle(a.angle).to_degrees(),
                    100.0 * a.fraction()
                ),
                ("sans-serif", 13),
            )
            .margin(6)
            .x_label_area_size(18)
            .y_label_area_size(28)
            .build_cartesian_2d(r.min.x..r.max.x, r.min.y..r.max.y)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_labels(4)
            .y_labels(4)
            .label_style(("sans-serif", 9))
            .draw()
            .map_err(plot_err)?;
        let half = 0.5 * r.step;
        chart
            .draw_series(a.pushes.iter().enumerate().filter_map(|(idx, p)| {
                let n = (*p)?;
                let q = r.point(idx % grid_cols, idx / grid_cols);
                Some(Rectangle::new(
                    [(q.x - half, q.y - half), (q.x + half, q.y + half)],
                    shade[(n as usize).clamp(1, 3) - 1].filled(),
                ))
            }))
            .map_err(plot_err)?;
        let s = map.start.position;
        chart
            .draw_series([Cross::new((s.x, s.y), 5, RED.stroke_width(2))])
            .map_err(plot_err)?;
    }
    root.present().map_err(plot_err)?;
    Ok(())
}
