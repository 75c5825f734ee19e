//! The status line: scanner and board, scan rate, loop latency, dropped and lost frames,
//! telemetry this dashboard lost, the recording, and the run state with the stop reason.

use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};

use super::app::{App, Recording};

/// The status lines: the run state (with the stop reason), the recording and the
/// dashboard's own state; then the loop's health.
pub fn status_lines(app: &App) -> Vec<Line<'static>> {
    let shown = app.shown();
    let mut parts: Vec<String> = Vec::new();
    let mut ours: Vec<String> = Vec::new();
    match &shown.status {
        Some(s) => {
            parts.push(format!("scanner {}", s.scanner));
            parts.push(format!("board {}", s.board));
            parts.push(format!("{:.0} frames/s", s.scan_rate_hz));
            let latency = shown
                .cycle
                .as_ref()
                .and_then(|c| c.latency_s)
                .or(s.latency_median_s);
            parts.push(match (latency, s.latency_p99_s) {
                (Some(m), Some(p)) => format!("latency {:.1} ms (p99 {:.1})", m * 1e3, p * 1e3),
                (Some(m), None) => format!("latency {:.1} ms", m * 1e3),
                // PegSim's lockstep loop runs on a virtual clock and measures none; the
                // real-time pipeline fills these in.
                _ => "latency not measured by this loop".into(),
            });
            parts.push(format!(
                "frames dropped {} lost {}",
                s.dropped_frames, s.lost_frames
            ));
        }
        None => parts.push("no status yet".into()),
    }
    ours.extend(app.link.clone());
    ours.push(format!("telemetry lost {}", app.telemetry_dropped));
    ours.push(match &app.recording {
        Recording::Unavailable => "rec unavailable".into(),
        Recording::Off => "rec off".into(),
        Recording::On(what) => format!("REC {what}"),
    });
    if app.frozen.is_some() {
        ours.push("FROZEN".into());
    }
    let state = shown.run_state();
    let colour = if shown.stopped.is_some() {
        Color::Red
    } else if state == "paused" {
        Color::Yellow
    } else {
        Color::Green
    };
    let said = app.stop_words().unwrap_or_default();
    ours.extend(app.demo_words());
    ours.extend(parts);
    vec![
        Line::from(vec![
            Span::styled(
                format!(" {state} "),
                Style::default()
                    .fg(Color::Black)
                    .bg(colour)
                    .add_modifier(Modifier::BOLD),
            ),
            Span::styled(
                format!(" {said}"),
                Style::default().add_modifier(Modifier::BOLD),
            ),
        ]),
        Line::from(format!(" {}", ours.join(" │ "))),
    ]
}
