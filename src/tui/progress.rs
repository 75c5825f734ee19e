//! Work before the first frame (the seeded target search takes seconds) on a thread of
//! its own, with a screen that says what is being done and for how long, so the terminal
//! is never blank; `q`, Ctrl-C or an ending signal gives up waiting.

use std::time::{Duration, Instant};

use crossbeam_channel::{bounded, select, tick};
use crossterm::event::{self, Event, KeyCode, KeyEventKind, KeyModifiers};
use ratatui::layout::{Constraint, Flex, Layout};
use ratatui::style::{Color, Style};
use ratatui::text::Line;
use ratatui::widgets::{Block, Paragraph, Wrap};

use super::event_loop::DashboardError;
use super::signals::CaughtSignals;

/// How often the progress screen is redrawn.
const REDRAW: Duration = Duration::from_millis(100);
const SPINNER: [char; 8] = ['⣾', '⣽', '⣻', '⢿', '⡿', '⣟', '⣯', '⣷'];

/// Run `work` on a thread while the terminal shows `what` with a spinner and the time
/// spent; its result. `Ok(None)` when the user gave up (q, Ctrl-C).
pub fn with_progress<T: Send + 'static>(
    what: &str,
    work: impl FnOnce() -> T + Send + 'static,
) -> Result<Option<T>, DashboardError> {
    let (done_tx, done) = bounded(1);
    std::thread::Builder::new()
        .name("dashboard-startup".into())
        .spawn(move || {
            let _ = done_tx.send(work());
        })
        .map_err(|e| DashboardError::Loop(format!("cannot start the start-up work: {e}")))?;
    let signals = CaughtSignals::catch()?;
    let mut terminal = ratatui::try_init()?;
    let started = Instant::now();
    let ticks = tick(REDRAW);
    let result = loop {
        select! {
            recv(done) -> result => break Ok(result.ok()),
            recv(signals.received) -> signal => {
                if let Ok(signal) = signal {
                    break Err(DashboardError::Signalled(signal));
                }
            }
            recv(ticks) -> _ => {
                if gave_up()? {
                    break Ok(None);
                }
                let spent = started.elapsed().as_secs_f64();
                terminal.draw(|frame| {
                    let spin = SPINNER[(spent / REDRAW.as_secs_f64()) as usize % SPINNER.len()];
                    let lines = vec![
                        Line::from(format!("{spin} {what} … {spent:.1} s")),
                        Line::from(""),
                        Line::from("the dashboard opens when it is done; q gives up"),
                    ];
                    let [area] = Layout::vertical([Constraint::Length(5)])
                        .flex(Flex::Center)
                        .areas(frame.area());
                    let [area] = Layout::horizontal([Constraint::Max(80)])
                        .flex(Flex::Center)
                        .areas(area);
                    frame.render_widget(
                        Paragraph::new(lines)
                            .style(Style::default().fg(Color::Yellow))
                            .wrap(Wrap { trim: true })
                            .block(Block::bordered().title(" reorient: starting ")),
                        area,
                    );
                })?;
            }
        }
    };
    ratatui::try_restore()?;
    result
}

/// Whether a key waiting asks to give up (q, Esc, Ctrl-C).
fn gave_up() -> Result<bool, DashboardError> {
    while event::poll(Duration::ZERO)? {
        if let Event::Key(key) = event::read()?
            && key.kind != KeyEventKind::Release
        {
            let ctrl_c =
                key.modifiers.contains(KeyModifiers::CONTROL) && key.code == KeyCode::Char('c');
            if ctrl_c || matches!(key.code, KeyCode::Char('q') | KeyCode::Esc) {
                return Ok(true);
            }
        }
    }
    Ok(false)
}
