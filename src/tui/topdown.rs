//! The top-down view of the pad: its outline, the planned arcs (each step's peg-centre
//! path), the contact's path, the peg's outline at intervals (faint) and now (bright), and
//! the target pose (a cross with its axis), the two pushers (P pushing, p waiting) and a
//! transit's path between them; under them all, while a target is typed or moved, the
//! reachable centres at its angle ([`super::reach_shading`]): faint green cells, or `·`
//! with colours off. Pad row 0 is at the top, as in the heat maps.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::canvas::{Canvas, Context, Line as CanvasLine, Points};
use ratatui::widgets::{Block, Widget};

use super::app::App;
use crate::plan::reach::ReachMap;
use crate::tactile::image::PAD_SIZE_MM;

/// The view's extent beyond the pad (mm): the peg protrudes 10 mm each side, and the
/// waiting pusher parks 12 mm beyond its end.
const MARGIN_MM: f64 = 28.0;

/// The pushers' colour, and a transit's.
const PUSHER: Color = Color::Red;
const TRANSIT: Color = Color::Yellow;

/// A pad point on the canvas (y flipped so that row 0 is at the top).
fn at(p: [f64; 2]) -> (f64, f64) {
    (p[0], -p[1])
}

fn segment(ctx: &mut Context, a: [f64; 2], b: [f64; 2], color: Color) {
    let ((x1, y1), (x2, y2)) = (at(a), at(b));
    ctx.draw(&CanvasLine {
        x1,
        y1,
        x2,
        y2,
        color,
    });
}

fn polyline(ctx: &mut Context, points: &[[f64; 2]], closed: bool, color: Color) {
    for w in points.windows(2) {
        segment(ctx, w[0], w[1], color);
    }
    if closed && let (Some(first), Some(last)) = (points.first(), points.last()) {
        segment(ctx, *last, *first, color);
    }
}

/// The estimated peg's colour.
const ESTIMATE: Color = Color::Cyan;

/// The reachable cells' background, and their glyph with colours off.
pub const REACHABLE: Color = Color::Rgb(0, 55, 25);
pub const REACHABLE_GLYPH: &str = "·";

/// The overlays' legend: colours, or with colours off the letters drawn at the points;
/// the reachable shading's entry while it is drawn.
fn legend(plain: bool, shading: bool) -> Line<'static> {
    let mut spans = vec![Span::raw(" ")];
    if shading {
        if plain {
            spans.push(Span::raw(format!("{REACHABLE_GLYPH} reach  ")));
        } else {
            spans.push(Span::styled("■ ", Style::default().fg(REACHABLE)));
            spans.push(Span::raw("reach  "));
        }
    }
    let items = [
        (Color::Blue, "plan"),
        (Color::Green, "contact path"),
        (ESTIMATE, "E peg est."),
        (Color::Magenta, "T target"),
        (PUSHER, "P/p pusher"),
        (TRANSIT, "transit"),
    ];
    for (colour, name) in items {
        if !plain {
            spans.push(Span::styled("■ ", Style::default().fg(colour)));
        }
        spans.push(Span::raw(format!("{name}  ")));
    }
    Line::from(spans)
}

/// The view: the canvas, and the reachable shading under what it drew — a background
/// tint that keeps the canvas's glyphs, or with colours off `·` in the cells it left blank.
pub fn top_down(app: &App) -> impl Widget + '_ {
    TopDown {
        shading: app.reach_shown(),
        plain: app.plain,
        canvas: canvas(app),
    }
}

struct TopDown<'a, C: Widget> {
    shading: Option<&'a ReachMap>,
    plain: bool,
    canvas: C,
}

impl<C: Widget> Widget for TopDown<'_, C> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        self.canvas.render(area, buf);
        if let Some(map) = self.shading {
            shade(map, Block::bordered().inner(area), self.plain, buf);
        }
    }
}

/// The pad extent of the view, x then y (mm), as the canvas's bounds give it.
fn view_extent() -> ([f64; 2], [f64; 2]) {
    let side = PAD_SIZE_MM;
    (
        [-MARGIN_MM, side + MARGIN_MM],
        [-MARGIN_MM, side + MARGIN_MM],
    )
}

/// Mark the cells of `inner` (the canvas's inside) that hold a reachable grid centre of
/// `map`'s first angle: a cell covers a (width/columns) × (height/rows) mm patch of the
/// view, pad y growing downwards.
fn shade(map: &ReachMap, inner: Rect, plain: bool, buf: &mut Buffer) {
    let Some(angle) = map.angles.first() else {
        return;
    };
    if inner.width == 0 || inner.height == 0 {
        return;
    }
    let (xs, ys) = view_extent();
    let w = (xs[1] - xs[0]) / f64::from(inner.width);
    let h = (ys[1] - ys[0]) / f64::from(inner.height);
    let r = &map.region;
    let (cols, rows) = (r.columns(), r.rows());
    // The grid indices k with lo ≤ origin + k·step < hi.
    let span = |lo: f64, hi: f64, origin: f64, n: usize| {
        let first = ((lo - origin) / r.step).ceil().max(0.0);
        let past = ((hi - origin) / r.step).ceil().min(n as f64);
        (first as usize)..(past.max(first) as usize)
    };
    for cy in 0..inner.height {
        let y0 = ys[0] + f64::from(cy) * h;
        let js = span(y0, y0 + h, r.min.y, rows);
        for cx in 0..inner.width {
            let x0 = xs[0] + f64::from(cx) * w;
            let is = span(x0, x0 + w, r.min.x, cols);
            let reachable = js.clone().any(|j| {
                is.clone()
                    .any(|i| angle.pushes.get(j * cols + i).is_some_and(|p| p.is_some()))
            });
            if !reachable {
                continue;
            }
            let cell = &mut buf[(inner.x + cx, inner.y + cy)];
            if plain {
                if cell.symbol() == " " {
                    cell.set_symbol(REACHABLE_GLYPH);
                }
            } else {
                cell.set_bg(REACHABLE);
            }
        }
    }
}

/// The view's canvas.
fn canvas(app: &App) -> Canvas<'_, impl Fn(&mut Context<'_>) + '_> {
    let side = PAD_SIZE_MM;
    Canvas::default()
        .block(
            Block::bordered()
                .title(" top-down: pad, true peg (white), earlier (grey) ")
                .title_bottom(legend(app.plain, app.reach_shown().is_some())),
        )
        .marker(Marker::Braille)
        .x_bounds([-MARGIN_MM, side + MARGIN_MM])
        .y_bounds([-(side + MARGIN_MM), MARGIN_MM])
        .paint(move |ctx| {
            let shown = app.shown();
            let pad = [[0.0, 0.0], [side, 0.0], [side, side], [0.0, side]];
            polyline(ctx, &pad, true, Color::DarkGray);
            if let Some(plan) = &shown.plan {
                for step in &plan.steps {
                    polyline(ctx, &step.path, false, Color::Blue);
                }
            }
            for (_, outline) in &shown.outlines {
                polyline(ctx, outline, true, Color::Rgb(90, 90, 90));
            }
            if let Some(truth) = &shown.truth {
                polyline(ctx, &truth.outline, true, Color::White);
            }
            if let Some(truth) = &shown.truth {
                let (x, y) = at(truth.tip);
                ctx.print(x, y, Span::styled("P", Style::default().fg(PUSHER)));
                if let Some(idle) = truth.idle_tip {
                    let (x, y) = at(idle);
                    ctx.print(x, y, Span::styled("p", Style::default().fg(PUSHER)));
                }
            }
            // The arriving pusher's approach, and where the leaving one parks.
            if let Some(t) = &shown.transit {
                segment(ctx, t.approach, t.contact, TRANSIT);
                ctx.draw(&Points {
                    coords: &[at(t.park), at(t.approach)],
                    color: TRANSIT,
                });
            }
            let path: Vec<(f64, f64)> = shown.contact_path.iter().map(|p| at(*p)).collect();
            ctx.draw(&Points {
                coords: &path,
                color: Color::Green,
            });
            // The estimated peg centre and axis, beside the true outline.
            if let Some(c) = &shown.cycle {
                let (s, co) = c.pose[2].sin_cos();
                let half = 12.0;
                segment(
                    ctx,
                    [c.pose[0] - half * co, c.pose[1] - half * s],
                    [c.pose[0] + half * co, c.pose[1] + half * s],
                    ESTIMATE,
                );
                let (x, y) = at([c.pose[0], c.pose[1]]);
                ctx.print(x, y, Span::styled("E", Style::default().fg(ESTIMATE)));
            }
            if let Some(t) = app.target() {
                let (x, y) = at([t[0], t[1]]);
                ctx.print(x, y, Span::styled("T", Style::default().fg(Color::Magenta)));
                let (s, c) = t[2].sin_cos();
                let half = 8.0;
                let a = [t[0] - half * c, t[1] - half * s];
                let b = [t[0] + half * c, t[1] + half * s];
                segment(ctx, a, b, Color::Magenta);
                segment(
                    ctx,
                    [t[0] + 1.5 * s, t[1] - 1.5 * c],
                    [t[0] - 1.5 * s, t[1] + 1.5 * c],
                    Color::Magenta,
                );
            }
        })
}
