//! Time histories of φ, d and θ over a window the user widens and narrows (`+`/`-`),
//! ending at the latest cycle (live) or centred on the replay cursor, which is marked.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style};
use ratatui::symbols::Marker;
use ratatui::text::Span;
use ratatui::widgets::{Axis, Block, Borders, Chart, Dataset, GraphType};

use super::app::App;
use super::picture::HistoryPoint;

/// One chart's quantity: name, unit, colour and value of a history point.
struct Quantity {
    name: &'static str,
    unit: &'static str,
    colour: Color,
    value: fn(&HistoryPoint) -> f64,
}

const QUANTITIES: [Quantity; 3] = [
    Quantity {
        name: "φ",
        unit: "°",
        colour: Color::Green,
        value: |p| p.phi.to_degrees(),
    },
    Quantity {
        name: "d",
        unit: "mm",
        colour: Color::Cyan,
        value: |p| p.d,
    },
    Quantity {
        name: "θ",
        unit: "°",
        colour: Color::Yellow,
        value: |p| p.theta.to_degrees(),
    },
];

/// The window shown, `[from, to]` s: ending at the latest cycle (starting at the first
/// until there is a window's worth), or centred on the replay cursor.
pub fn window(app: &App) -> [f64; 2] {
    match &app.replay {
        Some(r) => [r.cursor - 0.5 * app.window_s, r.cursor + 0.5 * app.window_s],
        None => {
            let history = &app.charted().history;
            let first = history.front().map_or(0.0, |p| p.t);
            let end = history.back().map_or(0.0, |p| p.t);
            let from = (end - app.window_s).max(first);
            [from, from + app.window_s]
        }
    }
}

/// A line of Braille dots through `data` in `colour`: every plot's series.
pub fn line_dataset(data: &[(f64, f64)], colour: Color) -> Dataset<'_> {
    Dataset::default()
        .marker(Marker::Braille)
        .graph_type(GraphType::Line)
        .style(Style::default().fg(colour))
        .data(data)
}

/// The three charts, stacked in `area`.
pub fn draw_charts(frame: &mut Frame, area: Rect, app: &App) {
    let [from, to] = window(app);
    let points: Vec<&HistoryPoint> = app
        .charted()
        .history
        .iter()
        .filter(|p| p.t >= from && p.t <= to)
        .collect();
    let cursor = app.replay.as_ref().map(|r| r.cursor);
    let block = Block::bordered().title(" time histories (+ − change the window) ");
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let rows = Layout::vertical([Constraint::Ratio(1, 3); 3]).split(inner);
    for (i, (q, row)) in QUANTITIES.iter().zip(rows.iter()).enumerate() {
        let data: Vec<(f64, f64)> = points.iter().map(|p| (p.t, (q.value)(p))).collect();
        let time_labels = i + 1 == QUANTITIES.len();
        draw_chart(frame, *row, q, &data, ([from, to], time_labels), cursor);
    }
}

fn draw_chart(
    frame: &mut Frame,
    area: Rect,
    q: &Quantity,
    data: &[(f64, f64)],
    (x, time_labels): ([f64; 2], bool),
    cursor: Option<f64>,
) {
    let (lo, hi) = data
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.1), hi.max(p.1))
        });
    let (lo, hi) = if lo.is_finite() {
        let pad = (0.1 * (hi - lo)).max(0.5);
        (lo - pad, hi + pad)
    } else {
        (-1.0, 1.0)
    };
    let marker = cursor.map(|t| [(t, lo), (t, hi)]);
    let mut sets = vec![line_dataset(data, q.colour)];
    if let Some(m) = &marker {
        sets.push(line_dataset(m, Color::White));
    }
    let latest = data.last().map_or("–".into(), |p| format!("{:.2}", p.1));
    let title = format!(
        " {} {} ({}) — {:.0} s window ",
        q.name,
        latest,
        q.unit,
        x[1] - x[0]
    );
    let chart = Chart::new(sets)
        .block(Block::new().borders(Borders::TOP).title(title))
        .x_axis(Axis::default().bounds(x).labels(if time_labels {
            vec![
                Span::raw(format!("{:.1}", x[0].max(0.0))),
                Span::raw(format!("{:.1} s", x[1])),
            ]
        } else {
            Vec::new()
        }))
        .y_axis(
            Axis::default()
                .bounds([lo, hi])
                .labels([Span::raw(format!("{lo:.1}")), Span::raw(format!("{hi:.1}"))]),
        );
    frame.render_widget(chart, area);
}
