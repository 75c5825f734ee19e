//! The help overlay (every key, by view) and the footer (the current view's keys).

use ratatui::Frame;
use ratatui::layout::{Constraint, Flex, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph, Wrap};

use super::app::View;
use super::keys::{Binding, bindings_of, sections};

/// The footer: every key of `view`, `key what` separated by gaps.
pub fn footer(view: View) -> Paragraph<'static> {
    let key = Style::default()
        .fg(Color::Cyan)
        .add_modifier(Modifier::BOLD);
    let spans: Vec<Span> = bindings_of(view.keys())
        .flat_map(|b| {
            [
                Span::styled(b.label, key),
                Span::raw(format!(" {}  ", b.what)),
            ]
        })
        .collect();
    Paragraph::new(Line::from(spans)).wrap(Wrap { trim: false })
}

/// The lines of some sections of the key table.
fn section_lines(sections: &[(&'static str, Vec<&'static Binding>)]) -> Vec<Line<'static>> {
    let mut lines = Vec::new();
    for (name, bindings) in sections {
        lines.push(Line::styled(
            *name,
            Style::default().add_modifier(Modifier::BOLD),
        ));
        for b in bindings {
            lines.push(Line::from(format!(" {:<12} {}", b.label, b.what)));
        }
        lines.push(Line::from(""));
    }
    lines
}

/// The help overlay, centred over `area`: every key, in two columns of sections.
pub fn draw_help(frame: &mut Frame, area: Rect) {
    let all = sections();
    let (left, right) = all.split_at(2);
    let (left, right) = (section_lines(left), section_lines(right));
    let height = (left.len().max(right.len()) as u16 + 4).min(area.height);
    let [popup] = Layout::vertical([Constraint::Length(height)])
        .flex(Flex::Center)
        .areas(area);
    let [popup] = Layout::horizontal([Constraint::Length(120.min(area.width))])
        .flex(Flex::Center)
        .areas(popup);
    frame.render_widget(Clear, popup);
    let block = Block::bordered()
        .title(" help: every key — ? or Esc closes; any other key acts and closes it ");
    let inner = block.inner(popup);
    frame.render_widget(block, popup);
    let [a, b] = Layout::horizontal([Constraint::Percentage(50); 2]).areas(inner);
    frame.render_widget(Paragraph::new(left), a);
    frame.render_widget(Paragraph::new(right), b);
}
