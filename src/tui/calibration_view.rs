//! The calibration view's widgets: the threshold and creep panel, the raw-level histogram
//! with the threshold marked, and the live plot of the patch area and the loaded level.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Bar, BarChart, BarGroup, Block, Chart, Paragraph};

use super::app::App;
use super::calibration::{BIN_LEVELS, CalibrationState};
use super::charts::line_dataset;

/// The panel's lines: threshold, Otsu, hold test, fit, compensation, file.
pub fn calibration_lines(app: &App) -> Vec<Line<'static>> {
    let c = &app.calibration;
    let level = |l: Option<u8>| l.map_or("–".to_owned(), |l| l.to_string());
    let mut lines = vec![
        Line::from(format!("threshold in force {}", level(c.threshold))),
        Line::from(format!("threshold asked    {}", level(c.requested))),
        Line::from(match &c.otsu {
            Some(Ok(l)) => format!("Otsu's suggestion  {l}  (o applies)"),
            Some(Err(why)) => format!("Otsu: {why}"),
            None => "Otsu: no frames yet".into(),
        }),
        Line::from(""),
    ];
    match (&c.hold, c.trace.back()) {
        (Some(h), last) => lines.push(Line::styled(
            format!(
                "HOLD TEST {:.1} s, {} frames, {} taxels loaded (h stops and fits)",
                last.map_or(0.0, |p| p.t - h.started_at),
                h.recorder.frames(),
                h.recorder.loaded_taxels()
            ),
            Style::default().fg(Color::Yellow),
        )),
        (None, _) => lines.push(Line::from("hold test: h starts (pauses the arm)")),
    }
    lines.extend(fit_lines(c));
    lines.push(Line::from(format!(
        "compensation {}  (m)",
        if c.compensating { "ON" } else { "off" }
    )));
    lines.push(Line::from(""));
    lines.push(Line::from(format!(
        "file {}  (w writes)",
        app.calibration_out.path
    )));
    if let Some(saved) = &c.saved {
        lines.push(Line::from(match saved {
            Ok(what) => format!("saved: {what}"),
            Err(why) => format!("not saved: {why}"),
        }));
    }
    lines
}

fn fit_lines(c: &CalibrationState) -> Vec<Line<'static>> {
    if let Some(f) = &c.fitting {
        // A spinner and the time so far: the fit gives no fraction done.
        const SPIN: [char; 4] = ['|', '/', '-', '\\'];
        let so_far = f.began.elapsed().as_secs_f64();
        let spin = SPIN[(so_far * 8.0) as usize % SPIN.len()];
        return vec![Line::from(format!(
            "{spin} fitting the creep law in the background: {} taxels, {} samples, \
             {so_far:.1} s so far",
            f.taxels, f.samples
        ))];
    }
    match &c.fit {
        Some(Ok(fit)) => vec![
            Line::from(format!(
                "fit x = x0·(1 + {:.2}·log10(1 + t/{:.2} s))",
                fit.law.coefficient, fit.law.time_constant_s
            )),
            Line::from(format!(
                "    rms {:.2} levels, {} taxels, {:.0} s",
                fit.residual_rms, fit.taxels_used, fit.span_s
            )),
        ],
        Some(Err(why)) => vec![Line::from(format!("no fit: {why}"))],
        None => vec![Line::from("no fit yet")],
    }
}

/// The raw-level histogram of the latest frame (log counts), the threshold's bin in red.
pub fn draw_histogram(frame: &mut Frame, area: Rect, c: &CalibrationState) {
    let title = format!(
        " raw levels (bins of {BIN_LEVELS}, log count) — threshold {} in red ",
        c.threshold.map_or("–".into(), |l| l.to_string())
    );
    let block = Block::bordered().title(title);
    let Some(bins) = &c.histogram else {
        frame.render_widget(
            Paragraph::new("no raw levels in the frames").block(block),
            area,
        );
        return;
    };
    let marked = c.threshold.map(|l| usize::from(l) / BIN_LEVELS);
    let bars: Vec<Bar> = bins
        .iter()
        .enumerate()
        .map(|(i, &n)| {
            let height = ((n as f64 + 1.0).log10() * 100.0).round() as u64;
            let colour = if Some(i) == marked {
                Color::Red
            } else {
                Color::Cyan
            };
            Bar::default()
                .value(height)
                .text_value(String::new())
                .label(Line::from(if i % 4 == 0 {
                    format!("{}", i * BIN_LEVELS)
                } else {
                    String::new()
                }))
                .style(Style::default().fg(colour))
        })
        .collect();
    let inner_width = area.width.saturating_sub(2) as usize;
    let bar_width = (inner_width / bins.len().max(1)).clamp(1, 3) as u16;
    let chart = BarChart::default()
        .block(block)
        .data(BarGroup::default().bars(&bars))
        .bar_width(bar_width)
        .bar_gap(0);
    frame.render_widget(chart, area);
}

/// The patch area (taxels on) and the loaded taxels' mean level against time, each scaled
/// to its own range, the hold test's span marked.
pub fn draw_trace(frame: &mut Frame, area: Rect, c: &CalibrationState) {
    let area_pts: Vec<(f64, f64)> = c.trace.iter().map(|p| (p.t, p.area as f64)).collect();
    let level_pts: Vec<(f64, f64)> = c
        .trace
        .iter()
        .filter(|p| p.mean_level.is_finite())
        .map(|p| (p.t, p.mean_level))
        .collect();
    let t0 = c.trace.front().map_or(0.0, |p| p.t);
    let t1 = c.trace.back().map_or(1.0, |p| p.t).max(t0 + 1.0);
    let top = area_pts
        .iter()
        .chain(&level_pts)
        .map(|p| p.1)
        .fold(1.0, f64::max)
        * 1.1;
    let area_now = c.trace.back().map_or(0, |p| p.area);
    let level_now = c.trace.back().map_or(f64::NAN, |p| p.mean_level);
    let hold = c
        .hold
        .as_ref()
        .map(|h| h.started_at)
        .map(|s| (s, t1))
        .or(c.last_hold);
    let hold_pts: Vec<(f64, f64)> = hold.map_or(Vec::new(), |(a, b)| {
        vec![(a, 0.0), (a, top), (b, top), (b, 0.0)]
    });
    let mut sets = vec![
        line_dataset(&area_pts, Color::Green).name(format!("area {area_now} taxels")),
        line_dataset(&level_pts, Color::Magenta).name(format!("mean level {level_now:.1}")),
    ];
    if !hold_pts.is_empty() {
        sets.push(line_dataset(&hold_pts, Color::Yellow).name("hold"));
    }
    let chart = Chart::new(sets)
        .block(Block::bordered().title(" patch area and loaded level, live "))
        .x_axis(Axis::default().bounds([t0, t1]).labels([
            Span::raw(format!("{t0:.0}")),
            Span::raw(format!("{t1:.0} s")),
        ]))
        .y_axis(
            Axis::default()
                .bounds([0.0, top])
                .labels([Span::raw("0"), Span::raw(format!("{top:.0}"))]),
        );
    frame.render_widget(chart, area);
}
