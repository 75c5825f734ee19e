//! The emergency stop's banner: red, across the dashboard, with when it happened, what it
//! stopped and the key that resets it. It stays while the stop is in force; the views
//! above and below keep updating (scanning and estimation go on).

use ratatui::style::{Color, Modifier, Style};
use ratatui::text::Line;
use ratatui::widgets::{Block, Paragraph, Wrap};

use super::app::App;

/// The banner's height in rows (a border and three lines: the first wraps at 132 columns).
pub const BANNER_H: u16 = 5;

/// The banner, when an emergency stop is in force.
pub fn emergency_banner(app: &App) -> Option<Paragraph<'static>> {
    let shown = app.shown();
    let stop = shown.emergency_stop()?;
    let board = shown
        .status
        .as_ref()
        .map_or("the board's state not reported yet".into(), |s| {
            format!("board {}", s.board)
        });
    let ago = (shown.now - stop.t).max(0.0);
    let style = Style::default()
        .fg(Color::White)
        .bg(Color::Red)
        .add_modifier(Modifier::BOLD);
    let lines = vec![
        Line::from(format!(
            "EMERGENCY STOP at {:.2} s on the loop's clock ({ago:.1} s ago): every arm axis \
             — the prismatic and revolute axes of both pushers (−x and +x) — commanded to \
             zero velocity and held; {board}.",
            stop.t
        )),
        Line::from(
            "The arms stay held until the stop is reset; scanning and estimation go on. \
             Press R to reset the emergency stop (the run resumes).",
        ),
    ];
    Some(
        Paragraph::new(lines)
            .style(style)
            .wrap(Wrap { trim: true })
            .block(
                Block::bordered()
                    .title(" EMERGENCY STOP — R resets ")
                    .style(style),
            ),
    )
}
