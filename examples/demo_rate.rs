//! How many reorientations the dashboard's continuous demonstration completes in a given
//! wall-clock time (issue 17: ≥ 10 in 60 s is the goal).
//!
//! The very dashboard `reorient` opens — the scenario of `reorient dashboard --seed SEED`,
//! the simulation paced at real time on its thread, the dashboard's event loop with its
//! demonstration countdown, drawing every change — runs headless on ratatui's
//! `TestBackend` (160×48) for the time asked, then `q` is pressed. It prints each run's end
//! and the tally.
//!
//! ```text
//! cargo run --release --example demo_rate -- [SECONDS (60)] [SEED (0)]
//! ```

use std::time::{Duration, Instant};

use crossbeam_channel::unbounded;
use crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;
use ratatui::backend::TestBackend;

use reorient::runtime::live::{AfterStop, Pace, spawn};
use reorient::runtime::lockstep::PegSim;
use reorient::telemetry::LoopCommand;
use reorient::tui::demo::{Demo, dashboard_scenario};
use reorient::tui::{App, event_loop};

/// What `reorient dashboard` subscribes with (cli/dashboard.rs: a second of records).
const TELEMETRY_CAPACITY: usize = 1024;

fn main() -> Result<(), String> {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = match args.next() {
        Some(s) => s
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite() && *v > 0.0)
            .ok_or(format!("SECONDS: {s:?} is not a positive number"))?,
        None => 60.0,
    };
    let seed: u64 = match args.next() {
        Some(s) => s
            .parse()
            .map_err(|e| format!("SEED: {s:?} is not a whole number ({e})"))?,
        None => 0,
    };
    let config = dashboard_scenario(seed).map_err(|e| e.to_string())?;
    let start = config.start;
    let mut sim = PegSim::new(config).map_err(|e| e.to_string())?;
    let telemetry = sim.telemetry.subscribe(TELEMETRY_CAPACITY);
    let handle = spawn(sim, Pace::RealTime { speed: 1.0 }, AfterStop::AwaitCommands)?;
    let mut app = App::live(false, "calibration.toml");
    app.demo = Demo::new(seed.wrapping_add(1), start, true);
    let (keys, input) = unbounded();
    let quitter = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_secs_f64(seconds));
        let q = KeyEvent::new(KeyCode::Char('q'), KeyModifiers::NONE);
        let _ = keys.send(Ok(Event::Key(q)));
    });
    let Ok(mut terminal) = Terminal::new(TestBackend::new(160, 48));
    let began = Instant::now();
    let app = event_loop::drive(&mut terminal, app, &handle, &telemetry, &input)
        .map_err(|e| e.to_string())?;
    let wall = began.elapsed().as_secs_f64();
    let _ = quitter.join();
    handle.send(LoopCommand::Quit);
    handle.wait()?;
    for (k, run) in app.demo.log.iter().enumerate() {
        println!("run {:>2}: {}", k + 1, run);
    }
    let t = &app.demo.tally;
    // Paced at real time, the figure depends on the build only if the loop fell behind
    // the wall clock: the loop's clock says whether it kept up.
    println!(
        "the loop's clock reached {:.1} s in {wall:.1} s of wall time",
        app.picture.now
    );
    println!(
        "in {wall:.1} s of the default dashboard (seed {seed}, countdown {:.1} s): {} \
         reorientations reached their target, {} ended otherwise ({} without a plan, {} \
         missed, {} other); {} demonstration targets sent; telemetry lost {}",
        app.demo.countdown_s,
        t.reached,
        t.ended() - t.reached,
        t.no_plan,
        t.missed,
        t.other,
        t.sent,
        app.telemetry_dropped
    );
    Ok(())
}
