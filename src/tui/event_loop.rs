//! The event loop: an input thread (crossterm events), the telemetry receiver and a render
//! tick in one crossbeam `select!`. Every record is applied as it comes; the screen is
//! drawn on the tick — at most 30 times a second — and only when something changed, so
//! of a burst of frames only the latest is drawn. Nothing here blocks on the loop: the
//! telemetry bus drops the oldest records for a dashboard that falls behind, and the
//! status line shows how many.
//!
//! The terminal goes into raw mode on the alternate screen through `ratatui::try_init`,
//! whose panic hook restores it before the panic is reported; the normal and the error
//! paths restore it with `ratatui::restore`, and so does an ending signal (SIGTERM,
//! SIGHUP, SIGINT: [`super::signals`]), which ends the loop as `q` does.
//!
//! The loop is watched through a [`LoopLink`] and a telemetry subscription: the local
//! loop's handle and its bus ([`run_live`]), or a live server attached to over the
//! network ([`run_attached`]: [`crate::live::attach`], whose client thread publishes the
//! decoded records on a bus of its own). Everything else is the same.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, never, select, tick, unbounded};
use crossterm::event::{self, Event, KeyEventKind};
use ratatui::backend::Backend;
use ratatui::{DefaultTerminal, Terminal};

use super::app::{App, Effect};
use super::notice::Tone;
use super::signals::{CaughtSignals, signal_name};
use super::view::draw;
use super::words::command_words;
use crate::live::{AttachHandle, Link};
use crate::runtime::live::LiveHandle;
use crate::telemetry::{LoopCommand, Telemetry, TelemetrySubscriber};

/// The fastest redraw: 30 frames per second.
pub const FRAME_PERIOD: Duration = Duration::from_millis(33);
/// How often the input thread looks whether it should end.
const INPUT_POLL: Duration = Duration::from_millis(50);

/// Starts (`true`) or stops recording; answers what it did (e.g. the file) or why not.
/// At a start it is given the latched records ([`App::latched_records`]: the plan in
/// force), which a new recording writes first, as a ROS latched topic does, so that a
/// recording begun mid-run is complete for replay. The CLI wires it to the recorder.
pub type RecordToggle = Box<dyn FnMut(bool, &[Telemetry]) -> Result<String, String>>;

/// Why the dashboard ended with an error.
#[derive(Debug, thiserror::Error)]
pub enum DashboardError {
    #[error("terminal: {0}")]
    Terminal(#[from] std::io::Error),
    #[error("keyboard input: {0}")]
    Input(String),
    #[error("the simulation: {0}")]
    Loop(String),
    /// A signal ended the dashboard (the terminal was restored first).
    #[error("ended by {}", signal_name(*.0))]
    Signalled(i32),
}

/// A backend that cannot fail (ratatui's `TestBackend`).
impl From<std::convert::Infallible> for DashboardError {
    fn from(never: std::convert::Infallible) -> Self {
        match never {}
    }
}

/// How the dashboard commands the loop it watches.
pub trait LoopLink {
    /// Hand `command` to the loop; why not, when it was not sent.
    fn command(&self, command: &LoopCommand) -> Result<(), String>;
    /// The commands the loop refused since last asked, with the reason.
    fn refusals(&self) -> Vec<String>;
    /// The link in words for the status line, when the loop is not this process's.
    fn words(&self) -> Option<String> {
        None
    }
    /// What is said when the telemetry stream ends.
    fn ended(&self) -> String {
        "the loop has ended; q quits".into()
    }
}

impl LoopLink for LiveHandle {
    fn command(&self, command: &LoopCommand) -> Result<(), String> {
        if self.send(command.clone()) {
            Ok(())
        } else {
            Err("the loop has ended: the command was not sent".into())
        }
    }

    fn refusals(&self) -> Vec<String> {
        LiveHandle::refusals(self)
    }
}

/// A server attached to: its loop is another process's, so quitting the dashboard only
/// detaches (`Quit` is not sent), and the loop's refusals come back as its telemetry.
impl LoopLink for AttachHandle {
    fn command(&self, command: &LoopCommand) -> Result<(), String> {
        match command {
            LoopCommand::Quit => Ok(()),
            other => self.send(other),
        }
    }

    fn refusals(&self) -> Vec<String> {
        Vec::new()
    }

    fn words(&self) -> Option<String> {
        let c = self.counters();
        let records = c.records.load(Ordering::Relaxed);
        let ignored = c.ignored.load(Ordering::Relaxed);
        Some(match self.link() {
            Link::Attached { commands, .. } => format!(
                "attached {}{} · {records} records, {ignored} ignored",
                self.url(),
                if commands { "" } else { " (read-only)" }
            ),
            Link::Disconnected(why) => format!("disconnected: {why}"),
        })
    }

    fn ended(&self) -> String {
        match self.link() {
            Link::Disconnected(why) => format!("disconnected: {why}; q quits"),
            Link::Attached { .. } => "the stream has ended; q quits".into(),
        }
    }
}

/// The loop being watched.
struct Watched<'a> {
    link: &'a dyn LoopLink,
    telemetry: &'a TelemetrySubscriber<Telemetry>,
}

/// Run the dashboard on a live loop until the user quits; the loop is told to quit and
/// waited for. The terminal is restored whatever happens.
pub fn run_live(
    app: App,
    handle: LiveHandle,
    telemetry: TelemetrySubscriber<Telemetry>,
    recorder: Option<RecordToggle>,
) -> Result<(), DashboardError> {
    let watched = Watched {
        link: &handle,
        telemetry: &telemetry,
    };
    let result = with_terminal(|terminal| run(terminal, app, Some(watched), recorder));
    handle.send(LoopCommand::Quit);
    let ended = handle.wait().map(|_| ()).map_err(DashboardError::Loop);
    result.and(ended)
}

/// Run the dashboard on a live server attached to (`reorient dashboard --attach`) until
/// the user quits; then detach (the server's loop goes on). The terminal is restored
/// whatever happens.
pub fn run_attached(
    mut app: App,
    handle: AttachHandle,
    telemetry: TelemetrySubscriber<Telemetry>,
) -> Result<(), DashboardError> {
    app.link = handle.words();
    let watched = Watched {
        link: &handle,
        telemetry: &telemetry,
    };
    let result = with_terminal(|terminal| run(terminal, app, Some(watched), None));
    drop(handle);
    result
}

/// The dashboard's event loop on `handle`'s loop, drawn on any ratatui backend with the
/// keys read from `input` instead of a terminal, until a key quits (the loop is not told
/// to quit: the caller owns it). What a headless harness drives at real time — the
/// continuous demonstration's rate (`examples/demo_rate.rs`) — with the very loop
/// `reorient dashboard` runs. Returns the dashboard as it ended.
pub fn drive<B>(
    terminal: &mut Terminal<B>,
    mut app: App,
    handle: &LiveHandle,
    telemetry: &TelemetrySubscriber<Telemetry>,
    input: &Receiver<Result<Event, String>>,
) -> Result<App, DashboardError>
where
    B: Backend,
    DashboardError: From<B::Error>,
{
    let watched = Watched {
        link: handle,
        telemetry,
    };
    select_loop(
        terminal,
        &mut app,
        Some(&watched),
        &mut None,
        input,
        &never(),
    )?;
    Ok(app)
}

/// Run the dashboard's replay view over `records` (sorted by time) until the user quits.
/// `damage`: what the reader could not recover, shown on the replay's line.
pub fn run_replay(records: Vec<Telemetry>, damage: Option<String>) -> Result<(), DashboardError> {
    let mut app = App::replay(records);
    if let Some(r) = &mut app.replay {
        r.damage = damage;
    }
    with_terminal(|terminal| run(terminal, app, None, None))
}

fn with_terminal(
    body: impl FnOnce(&mut DefaultTerminal) -> Result<(), DashboardError>,
) -> Result<(), DashboardError> {
    let mut terminal = ratatui::try_init()?;
    let result = body(&mut terminal);
    ratatui::try_restore()?;
    result
}

/// The input thread: crossterm events until told to stop (or the loop has gone).
type InputThread = (Receiver<Result<Event, String>>, JoinHandle<()>);

fn spawn_input(stop: Arc<AtomicBool>) -> Result<InputThread, DashboardError> {
    let (tx, rx) = unbounded();
    let body = move || {
        while !stop.load(Ordering::Relaxed) {
            let next = match event::poll(INPUT_POLL) {
                Ok(false) => continue,
                Ok(true) => event::read().map_err(|e| e.to_string()),
                Err(e) => Err(e.to_string()),
            };
            let failed = next.is_err();
            if tx.send(next).is_err() || failed {
                return;
            }
        }
    };
    let join = std::thread::Builder::new()
        .name("dashboard-input".into())
        .spawn(body)
        .map_err(|e| DashboardError::Input(format!("cannot start the input thread: {e}")))?;
    Ok((rx, join))
}

fn run(
    terminal: &mut DefaultTerminal,
    mut app: App,
    watched: Option<Watched>,
    mut recorder: Option<RecordToggle>,
) -> Result<(), DashboardError> {
    let stop = Arc::new(AtomicBool::new(false));
    let signals = CaughtSignals::catch()?;
    let (input, input_thread) = spawn_input(stop.clone())?;
    let result = select_loop(
        terminal,
        &mut app,
        watched.as_ref(),
        &mut recorder,
        &input,
        &signals.received,
    );
    stop.store(true, Ordering::Relaxed);
    let _ = input_thread.join();
    result
}

fn select_loop<B>(
    terminal: &mut Terminal<B>,
    app: &mut App,
    watched: Option<&Watched>,
    recorder: &mut Option<RecordToggle>,
    input: &Receiver<Result<Event, String>>,
    signals: &Receiver<i32>,
) -> Result<(), DashboardError>
where
    B: Backend,
    DashboardError: From<B::Error>,
{
    let mut telemetry = watched.map_or_else(never, |w| w.telemetry.receiver.clone());
    let ticks = tick(FRAME_PERIOD);
    let mut dirty = true;
    let mut last_tick = Instant::now();
    let started = last_tick;
    loop {
        select! {
            recv(signals) -> signal => {
                if let Ok(signal) = signal {
                    return Err(DashboardError::Signalled(signal));
                }
            }
            recv(input) -> event => {
                match event.map_err(|_| DashboardError::Input("the input thread ended".into()))? {
                    Ok(Event::Key(key)) if key.kind != KeyEventKind::Release => {
                        let effects = app.handle_key(key);
                        if carry_out(app, effects, watched, recorder) {
                            return Ok(());
                        }
                    }
                    Ok(_) => {}
                    Err(why) => return Err(DashboardError::Input(why)),
                }
                dirty = true;
            }
            recv(telemetry) -> record => {
                match record {
                    Ok(record) => {
                        app.apply(record);
                        // Apply what else is waiting now; the screen shows the latest.
                        for record in telemetry.try_iter().take(10_000) {
                            app.apply(record);
                        }
                    }
                    Err(_) => {
                        let words = watched.map_or_else(
                            || "the loop has ended; q quits".to_owned(),
                            |w| w.link.ended(),
                        );
                        app.say(Tone::Warning, words);
                        app.link = watched.and_then(|w| w.link.words());
                        telemetry = never();
                    }
                }
                dirty = true;
            }
            recv(ticks) -> _ => {
                let now = Instant::now();
                let clock_s = (now - started).as_secs_f64();
                dirty |= app.tick(clock_s);
                dirty |= app.calibration.poll_fit();
                if watched.is_some() {
                    // The demonstration's countdown and its next target.
                    let (changed, effects) = app.demo_tick(clock_s);
                    dirty |= changed || !effects.is_empty();
                    if carry_out(app, effects, watched, recorder) {
                        return Ok(());
                    }
                }
                dirty |= on_tick(app, watched, now - last_tick);
                last_tick = now;
                if dirty {
                    terminal.draw(|frame| draw(frame, app))?;
                    dirty = false;
                }
            }
        }
    }
}

/// The tick's bookkeeping: refusals, the dropped count, replay playback. Whether anything
/// changed.
fn on_tick(app: &mut App, watched: Option<&Watched>, wall: Duration) -> bool {
    let mut changed = false;
    if let Some(w) = watched {
        for refusal in w.link.refusals() {
            app.notices.refused(&refusal);
            changed = true;
        }
        let words = w.link.words();
        changed |= words != app.link;
        app.link = words;
        let dropped = w.telemetry.dropped();
        changed |= dropped != app.telemetry_dropped;
        app.telemetry_dropped = dropped;
    }
    if let Some(replay) = &mut app.replay {
        changed |= replay.advance(wall.as_secs_f64());
    }
    changed
}

/// Carry out the app's effects; whether to quit.
fn carry_out(
    app: &mut App,
    effects: Vec<Effect>,
    watched: Option<&Watched>,
    recorder: &mut Option<RecordToggle>,
) -> bool {
    for effect in effects {
        match effect {
            Effect::Send(command) => {
                if let Some(w) = watched
                    && let Err(why) = w.link.command(&command)
                {
                    // Not sent: no confirmation is to be waited for.
                    app.notices.withdraw(&command);
                    app.say(
                        Tone::Refused,
                        format!("{} refused: {why}", command_words(&command)),
                    );
                }
            }
            Effect::Record(on) => match recorder {
                Some(toggle) => {
                    let result = toggle(on, &app.latched_records());
                    app.recording_result(on, result);
                }
                None => app.say(Tone::Refused, "recording is unavailable"),
            },
            Effect::SaveCalibration(calibration) => {
                let path = app.calibration_out.path.clone();
                let result = calibration
                    .write_atomically(std::path::Path::new(&path), app.calibration_out.make_dir)
                    .map(|()| format!("{path}: {}", calibration.summary()))
                    .map_err(|e| e.to_string());
                match &result {
                    Ok(what) => app.say(Tone::Done, format!("calibration written to {what}")),
                    Err(why) => app.say(Tone::Refused, format!("calibration not written: {why}")),
                }
                app.calibration.saved = Some(result);
            }
            Effect::Quit => return true,
        }
    }
    false
}
