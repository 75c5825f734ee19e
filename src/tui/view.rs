//! The layout of each view, and the message a too-small terminal gets instead.
//!
//! ```text
//! ┌ raw levels ┐┌ contact + pose ┐┌ states / calibration ┐   24 rows: 22 of half-blocks
//! └────────────┘└────────────────┘└──────────────────────┘
//! ┌ φ, d, θ charts / histogram ──┐┌ top-down / hold plot ┐   the rest
//! status line · message or typed line · footer (the view's keys)
//! ```

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Wrap};

use super::app::{App, Editor, View};
use super::banner::{BANNER_H, emergency_banner};
use super::calibration_view::{calibration_lines, draw_histogram, draw_trace};
use super::charts::draw_charts;
use super::heatmap::{HeatMap, Mark, contact_picture, edge_lines, raw_colours};
use super::help::{draw_help, footer};
use super::notice::Tone;
use super::states::states_panel;
use super::status::status_lines;
use super::topdown::top_down;
use crate::telemetry::records::PoseSummary;

/// The smallest terminal the dashboard draws in.
pub const MIN_WIDTH: u16 = 132;
pub const MIN_HEIGHT: u16 = 44;
/// A heat map panel: 44 columns × 22 rows inside a border.
const HEATMAP_W: u16 = 46;
const HEATMAP_H: u16 = 24;

/// Draw the dashboard.
pub fn draw(frame: &mut Frame, app: &App) {
    let area = frame.area();
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        draw_too_small(frame, area);
        return;
    }
    let banner = emergency_banner(app);
    let banner_h = if banner.is_some() { BANNER_H } else { 0 };
    let [top, banner_area, middle, status, message, keys] = Layout::vertical([
        Constraint::Length(HEATMAP_H),
        Constraint::Length(banner_h),
        Constraint::Min(8),
        Constraint::Length(2),
        Constraint::Length(1),
        Constraint::Length(3),
    ])
    .areas(area);
    if let Some(banner) = banner {
        frame.render_widget(banner, banner_area);
    }
    let [raw, contact, side] = Layout::horizontal([
        Constraint::Length(HEATMAP_W),
        Constraint::Length(HEATMAP_W),
        Constraint::Min(20),
    ])
    .areas(top);
    draw_images(frame, raw, contact, app);
    let [left, right] =
        Layout::horizontal([Constraint::Percentage(55), Constraint::Percentage(45)]).areas(middle);
    match app.view {
        View::Live | View::Replay => {
            frame.render_widget(states_panel(app), side);
            draw_charts(frame, left, app);
            frame.render_widget(top_down(app), right);
        }
        View::Calibration => {
            frame.render_widget(
                Paragraph::new(calibration_lines(app))
                    .block(Block::bordered().title(" calibration: threshold and creep "))
                    .wrap(Wrap { trim: true }),
                side,
            );
            draw_histogram(frame, left, &app.calibration);
            draw_trace(frame, right, &app.calibration);
        }
    }
    frame.render_widget(Paragraph::new(status_lines(app)), status);
    frame.render_widget(message_line(app), message);
    frame.render_widget(footer(app.view), keys);
    if app.help {
        draw_help(frame, area);
    }
}

/// The raw heat map and the contact image with the pose over it, and its legend.
fn draw_images(frame: &mut Frame, raw: Rect, contact: Rect, app: &App) {
    let shown = app.shown();
    let pose = shown.frame.as_ref().and_then(|record| {
        shown
            .pose
            .as_ref()
            .filter(|p| p.seq == record.seq)
            .and_then(|p| p.pose.as_ref())
    });
    let raw_block = Block::bordered().title(" raw levels ");
    let contact_block = Block::bordered()
        .title(" contact image and pose ")
        .title_bottom(contact_legend(pose, app.plain));
    let (raw_inner, contact_inner) = (raw_block.inner(raw), contact_block.inner(contact));
    frame.render_widget(raw_block, raw);
    frame.render_widget(contact_block, contact);
    let Some(record) = &shown.frame else {
        frame.render_widget(Paragraph::new("no frame yet"), raw_inner);
        return;
    };
    let plain = app.plain;
    match raw_colours(record) {
        Some(image) => frame.render_widget(
            HeatMap {
                image: &image,
                plain,
            },
            raw_inner,
        ),
        None => frame.render_widget(
            Paragraph::new("the device sends bits only (no raw levels)"),
            raw_inner,
        ),
    }
    let peg_centre = shown.cycle.as_ref().map(|c| [c.pose[0], c.pose[1]]);
    let image = contact_picture(record, pose, peg_centre);
    frame.render_widget(
        HeatMap {
            image: &image,
            plain,
        },
        contact_inner,
    );
}

/// The contact image's legend: each overlay in its colour (or its glyph when colours are
/// off), the edges named by where they come from.
fn contact_legend(pose: Option<&PoseSummary>, plain: bool) -> Line<'static> {
    let edges = pose.map_or("edges", |p| edge_lines(p).1);
    let items = [
        (Mark::Centroid, "centroid"),
        (Mark::Axis, "axis"),
        (Mark::Edge, edges),
        (Mark::PegCentre, "peg est."),
    ];
    let mut spans = vec![Span::raw(" ")];
    for (mark, name) in items {
        let (glyph, style) = if plain {
            (mark.glyph(), Style::default())
        } else {
            ("■", Style::default().fg(mark.colour()))
        };
        spans.push(Span::styled(glyph, style));
        spans.push(Span::raw(format!("{name} ")));
    }
    Line::from(spans)
}

/// The line being typed, else the replay's cursor, else the latest notice.
fn message_line(app: &App) -> Paragraph<'static> {
    let text = match (&app.editor, &app.replay) {
        (Some(Editor::Target(s)), _) => {
            format!("target X,Y,DEG (mm, mm, °), Enter sends, Esc cancels: {s}▏")
        }
        (Some(Editor::Gains(s)), _) => {
            format!("gains KPHI,KD[,KI], Enter sends, Esc cancels: {s}▏")
        }
        (None, Some(r)) => {
            let (a, b) = r.span();
            let line = format!(
                "replay {} at {:.2} s of {:.2}–{:.2} s, speed ×{}",
                if r.playing { "playing" } else { "paused" },
                r.cursor,
                a,
                b,
                r.speed()
            );
            if let Some(damage) = &r.damage {
                // The recording is damaged: said on the replay's own line, in red.
                return Paragraph::new(Line::from(format!("{line} │ DAMAGED: {damage}")))
                    .style(Style::default().fg(Color::Red));
            }
            line
        }
        (None, None) => {
            let Some(notice) = &app.notices.current else {
                return Paragraph::new("");
            };
            let colour = match notice.tone {
                Tone::Info => Color::Yellow,
                Tone::Done => Color::Green,
                Tone::Refused => Color::Red,
                Tone::Warning => Color::LightRed,
            };
            return Paragraph::new(Line::from(notice.line(app.notices.clock_s)))
                .style(Style::default().fg(colour));
        }
    };
    Paragraph::new(Line::from(text)).style(Style::default().fg(Color::Yellow))
}

fn draw_too_small(frame: &mut Frame, area: Rect) {
    let text = format!(
        "The terminal is {}×{}; the dashboard needs at least {MIN_WIDTH}×{MIN_HEIGHT}.\nEnlarge the window, or press q to quit.",
        area.width, area.height
    );
    frame.render_widget(Paragraph::new(text).wrap(Wrap { trim: true }), area);
}
