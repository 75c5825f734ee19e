//! The dashboard's views on ratatui's TestBackend, fed the telemetry of a seeded lockstep
//! simulation: snapshots of the live, calibration, replay, help and too-small views, the
//! heat map's colours cell by cell, and what the keys ask of the loop.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Color;
use ratatui::widgets::Widget;

use reorient::plan::Strategy;
use reorient::runtime::lockstep::PegSim;
use reorient::scan::sim::SimConfig;
use reorient::tactile::calibration::file::CreepCalibration;
use reorient::tactile::calibration::{Calibration, SensorIdentity};
use reorient::telemetry::records::{FrameRecord, LineRecord, PoseSummary};
use reorient::telemetry::{LoopCommand, Telemetry};
use reorient::tui::heatmap::{
    AXIS, CENTROID, EDGE, HeatMap, OFF, ON, contact_colours, level_colour, raw_colours,
};
use reorient::tui::{App, Effect, View, draw};

/// The raw-level axial push the dashboard and live tests share.
fn sim() -> PegSim {
    crate::common::raw_axial_push_sim()
}

/// The records of `cycles` control periods of `sim`, with `command` obeyed first.
fn run(sim: &mut PegSim, cycles: usize) -> Vec<Telemetry> {
    let sub = sim.telemetry.subscribe(1 << 20);
    for _ in 0..cycles {
        if sim.cycle().is_some() {
            break;
        }
    }
    sub.receiver.try_iter().collect()
}

fn fed(records: Vec<Telemetry>) -> App {
    let mut app = App::live(false, "calibration.toml");
    for r in records {
        app.apply(r);
    }
    app
}

fn render(app: &App, width: u16, height: u16) -> Terminal<TestBackend> {
    let mut terminal = Terminal::new(TestBackend::new(width, height)).unwrap();
    terminal.draw(|f| draw(f, app)).unwrap();
    terminal
}

fn key(code: KeyCode) -> KeyEvent {
    KeyEvent::new(code, KeyModifiers::NONE)
}

fn text(terminal: &Terminal<TestBackend>) -> String {
    terminal.backend().to_string()
}

#[test]
fn the_live_view() {
    let app = fed(run(&mut sim(), 60));
    let shown = render(&app, 160, 48);
    let screen = text(&shown);
    assert!(screen.contains("φ "), "{screen}");
    assert!(screen.contains("segment 1/1"), "{screen}");
    insta::assert_snapshot!("live", screen);
}

#[test]
fn the_help_overlay_lists_every_key() {
    let mut app = fed(run(&mut sim(), 20));
    app.handle_key(key(KeyCode::Char('?')));
    assert!(app.help);
    let screen = text(&render(&app, 160, 48));
    for b in reorient::tui::keys::BINDINGS {
        assert!(screen.contains(b.what), "{} missing:\n{screen}", b.what);
    }
    insta::assert_snapshot!("help", screen);
    app.handle_key(key(KeyCode::Esc));
    assert!(!app.help);
}

#[test]
fn a_small_terminal_gets_a_message() {
    let app = fed(run(&mut sim(), 5));
    let screen = text(&render(&app, 80, 24));
    assert!(screen.contains("needs at least 132×44"), "{screen}");
    insta::assert_snapshot!("too_small", screen);
}

#[test]
fn the_calibration_view_steps_the_threshold_and_the_loop_applies_it() {
    let mut sim = sim();
    let mut app = fed(run(&mut sim, 10));
    app.handle_key(key(KeyCode::Char('c')));
    assert_eq!(app.view, View::Calibration);
    let effects = app.handle_key(key(KeyCode::Up));
    assert_eq!(effects, vec![Effect::Send(LoopCommand::SetThreshold(28))]);
    for effect in effects {
        if let Effect::Send(c) = effect {
            sim.command(c).unwrap();
        }
    }
    for r in run(&mut sim, 3) {
        app.apply(r);
    }
    assert_eq!(app.calibration.threshold, Some(28));
    let screen = text(&render(&app, 160, 48));
    assert!(screen.contains("threshold in force 28"), "{screen}");
    insta::assert_snapshot!("calibration", screen);
}

/// Taxels on in the latest frame.
fn area(app: &App) -> usize {
    let frame = app.picture.frame.as_ref().unwrap();
    frame.bits.iter().filter(|&&b| b == 1).count()
}

#[test]
fn a_hold_test_fits_the_creep_and_compensation_shrinks_the_patch_back() {
    let mut sim = sim();
    let mut app = fed(run(&mut sim, 5));
    app.view = View::Calibration;
    let start_area = area(&app);
    // h: the arm is paused and the hold recorded for 20 s of the simulation.
    let effects = app.handle_key(key(KeyCode::Char('h')));
    assert_eq!(effects, vec![Effect::Send(LoopCommand::Pause)]);
    sim.command(LoopCommand::Pause).unwrap();
    for r in run(&mut sim, 2000) {
        app.apply(r);
    }
    let crept_area = area(&app);
    assert!(crept_area > start_area, "{start_area} → {crept_area}");
    assert!(app.handle_key(key(KeyCode::Char('h'))).is_empty());
    // The fit runs on a thread of its own: the view says so meanwhile, and the answer
    // comes to the tick's poll.
    assert!(app.calibration.fitting.is_some());
    let t0 = std::time::Instant::now();
    while app.calibration.fitting.is_some() {
        assert!(app.calibration.poll_fit(), "the running fit shows its time");
        assert!(t0.elapsed().as_secs() < 600, "no fit within 10 minutes");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let fit = app.calibration.fitted().expect("a fit").clone();
    // The simulated array creeps by c = 3.8 over τ = 10 s from each taxel's load; the hold
    // started 50 ms after the load, so the fit sees nearly the same law.
    assert!((fit.law.coefficient - 3.8).abs() < 0.8, "{fit:?}");
    let effects = app.handle_key(key(KeyCode::Char('m')));
    let [Effect::Send(command @ LoopCommand::SetCreepCompensation(Some(_)))] = &effects[..] else {
        panic!("{effects:?}");
    };
    sim.command(command.clone()).unwrap();
    for r in run(&mut sim, 5) {
        app.apply(r);
    }
    let compensated = area(&app);
    assert!(
        compensated < crept_area && compensated.abs_diff(start_area) * 10 < start_area,
        "start {start_area}, crept {crept_area}, compensated {compensated}"
    );
    // m again: off, and the patch grows back.
    let effects = app.handle_key(key(KeyCode::Char('m')));
    assert_eq!(
        effects,
        vec![Effect::Send(LoopCommand::SetCreepCompensation(None))]
    );
    sim.command(LoopCommand::SetCreepCompensation(None))
        .unwrap();
    for r in run(&mut sim, 3) {
        app.apply(r);
    }
    assert!(area(&app) > compensated);
    // w: the calibration file holds the fitted law.
    let dir = tempfile::tempdir().unwrap();
    app.calibration_out.path = dir.path().join("c.toml").display().to_string();
    app.calibration.sensor = Some(SensorIdentity::from_hello(&SimConfig::seeded(3).hello()));
    let [Effect::SaveCalibration(cal)] = &app.handle_key(key(KeyCode::Char('w')))[..] else {
        panic!("no save");
    };
    let back = Calibration::from_toml(&cal.to_toml().unwrap()).unwrap();
    assert_eq!(back.creep.map(|c| c.coefficient), Some(fit.law.coefficient));
    assert_eq!(back.threshold.level, 27);
}

/// The notice shown now.
fn notice(app: &App) -> String {
    app.notices.text().unwrap_or_default().to_string()
}

#[test]
fn w_writes_the_sensors_hello_and_no_creep_without_a_fit_and_replaces_only_with_force() {
    let mut app = fed(run(&mut sim(), 5));
    app.view = View::Calibration;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("reorient/calibration.toml");
    app.calibration_out.path = path.display().to_string();
    // Before the sensor's Hello there is no identity to write: refused with the reason.
    assert!(app.handle_key(key(KeyCode::Char('w'))).is_empty());
    assert!(
        notice(&app).contains("has not said Hello"),
        "{}",
        notice(&app)
    );
    // The simulated sensor's Hello: firmware 1.0, boot 1 (the sensor crate's firmware).
    let hello = SimConfig::seeded(3).hello();
    app.calibration.sensor = Some(SensorIdentity::from_hello(&hello));
    let [Effect::SaveCalibration(cal)] = &app.handle_key(key(KeyCode::Char('w')))[..] else {
        panic!("no save: {}", notice(&app));
    };
    assert_eq!(cal.sensor.firmware, [1, 0]);
    assert_eq!(cal.sensor.boot_count, 1);
    assert_eq!(
        (cal.sensor.rows, cal.sensor.cols, cal.sensor.pitch_um),
        (44, 44, 1270)
    );
    assert_eq!(cal.threshold.level, 27, "the threshold in force");
    assert_eq!(cal.creep, None, "no hold test was fitted: no creep section");
    let text = cal.to_toml().unwrap();
    assert!(!text.contains("[creep]"), "{text}");
    // What the event loop does with the effect (the default location: its directory made).
    cal.write_atomically(&path, true).unwrap();
    // The file is there now: without --force, w says what it holds and writes nothing.
    assert!(app.handle_key(key(KeyCode::Char('w'))).is_empty());
    let refused = notice(&app);
    assert!(
        refused.contains(
            "exists (threshold 27 (fixed), no creep law; sensor 44×44 taxels at 1270 µm, \
             firmware 1.0, boot 1"
        ) && refused.contains("--force"),
        "{refused}"
    );
    // With --force, merged into the same sensor's file: its creep law is kept.
    app.calibration_out.force = true;
    let mut with_law = cal.clone();
    with_law.creep = Some(CreepCalibration {
        coefficient: 2.0,
        ..CreepCalibration::default()
    });
    with_law.threshold.level = 60;
    with_law.write_atomically(&path, false).unwrap();
    let [Effect::SaveCalibration(merged)] = &app.handle_key(key(KeyCode::Char('w')))[..] else {
        panic!("no save with --force: {}", notice(&app));
    };
    assert_eq!(merged.threshold.level, 27);
    assert_eq!(merged.creep.as_ref().map(|c| c.coefficient), Some(2.0));
    // A corrupt file is left untouched, even with --force.
    std::fs::write(&path, "threshold = ???").unwrap();
    assert!(app.handle_key(key(KeyCode::Char('w'))).is_empty());
    assert!(notice(&app).contains("left untouched"), "{}", notice(&app));
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "threshold = ???");
}

#[test]
fn a_damaged_recording_says_so_on_the_replay_line() {
    let mut app = App::replay(run(&mut sim(), 20));
    app.replay.as_mut().unwrap().damage =
        Some("chunk at byte 59499: its CRC does not match".into());
    let shown = render(&app, 160, 48);
    let screen = text(&shown);
    let line = screen
        .lines()
        .find(|l| l.contains("DAMAGED: chunk at byte 59499: its CRC does not match"))
        .unwrap_or_else(|| panic!("{screen}"));
    assert!(line.contains("replay paused"), "{line}");
    // In red, as a refusal is.
    let buffer = shown.backend().buffer();
    let row = (0..buffer.area.height)
        .find(|&y| {
            (0..buffer.area.width)
                .map(|x| buffer[(x, y)].symbol())
                .collect::<String>()
                .contains("DAMAGED")
        })
        .unwrap();
    assert_eq!(buffer[(0, row)].fg, Color::Red);
}

#[test]
fn the_replay_view_shares_its_cursor() {
    let records = run(&mut sim(), 80);
    let mut app = App::replay(records.clone());
    for _ in 0..5 {
        app.handle_key(key(KeyCode::Right));
    }
    let replay = app.replay.as_ref().unwrap();
    assert!((replay.cursor - 0.5).abs() < 1e-9, "{}", replay.cursor);
    // The picture at the cursor is the records up to it, applied afresh.
    let mut expected = reorient::tui::picture::LoopPicture::default();
    for r in records.iter().filter(|r| r.time() <= replay.cursor) {
        expected.apply(r.clone());
    }
    assert_eq!(replay.at_cursor, expected);
    let screen = text(&render(&app, 160, 48));
    assert!(screen.contains("replay paused at 0.50 s"), "{screen}");
    insta::assert_snapshot!("replay", screen);
    // Back two steps gives the same as going there directly.
    app.handle_key(key(KeyCode::Left));
    app.handle_key(key(KeyCode::Left));
    let mut direct = App::replay(records);
    for _ in 0..3 {
        direct.handle_key(key(KeyCode::Right));
    }
    assert_eq!(
        app.replay.as_ref().unwrap().at_cursor,
        direct.replay.as_ref().unwrap().at_cursor
    );
}

#[test]
fn typed_targets_and_gains_become_commands_and_bad_input_says_why() {
    let mut app = fed(run(&mut sim(), 5));
    let type_line = |app: &mut App, start: char, line: &str| {
        app.handle_key(key(KeyCode::Char(start)));
        for c in line.chars() {
            app.handle_key(key(KeyCode::Char(c)));
        }
        app.handle_key(key(KeyCode::Enter))
    };
    let effects = type_line(&mut app, 't', "30,28,5");
    let [Effect::Send(LoopCommand::SetTarget(p))] = &effects[..] else {
        panic!("{effects:?}");
    };
    assert_eq!((p.position.x, p.position.y), (30.0, 28.0));
    assert!((p.angle - 5f64.to_radians()).abs() < 1e-12);
    assert!(type_line(&mut app, 't', "30,28").is_empty());
    assert!(app.notices.text().unwrap().contains("three numbers"));
    let effects = type_line(&mut app, 'g', "-10,-0.1,-0.001");
    assert!(matches!(&effects[..], [Effect::Send(LoopCommand::SetGains(g))] if g.k_phi == -10.0));
    // The arrow keys move the target from the plan's, Enter sends it.
    app.handle_key(key(KeyCode::Right));
    app.handle_key(key(KeyCode::Right));
    app.handle_key(key(KeyCode::Char(',')));
    let plan_target = app.picture.plan.as_ref().unwrap().target;
    let [Effect::Send(LoopCommand::SetTarget(p))] = &app.handle_key(key(KeyCode::Enter))[..] else {
        panic!("no target");
    };
    assert!((p.position.x - (plan_target[0] + 1.0)).abs() < 1e-12);
    assert!((p.angle - (plan_target[2] + 1f64.to_radians())).abs() < 1e-12);
}

#[test]
fn pause_freeze_strategy_recording_and_quit() {
    let mut app = fed(run(&mut sim(), 5));
    assert_eq!(
        app.handle_key(key(KeyCode::Char(' '))),
        vec![Effect::Send(LoopCommand::Pause)]
    );
    // s: the strategy after the one in force (one-step, the last of the cycle): the
    // first, multi-push.
    assert_eq!(
        app.handle_key(key(KeyCode::Char('s'))),
        vec![Effect::Send(LoopCommand::SetStrategy(Strategy::MultiPush))]
    );
    assert_eq!(
        app.handle_key(key(KeyCode::Char('e'))),
        vec![Effect::Send(LoopCommand::EmergencyStop)]
    );
    // Recording without a recorder says so; with one it asks for it.
    assert!(app.handle_key(key(KeyCode::Char('r'))).is_empty());
    assert!(app.notices.text().unwrap().contains("unavailable"));
    let mut with = App::live(true, "x.toml");
    assert_eq!(
        with.handle_key(key(KeyCode::Char('r'))),
        vec![Effect::Record(true)]
    );
    with.recording_result(true, Ok("session.mcap".into()));
    assert_eq!(
        with.handle_key(key(KeyCode::Char('r'))),
        vec![Effect::Record(false)]
    );
    // Frozen: records keep being applied, the shown picture stays.
    app.handle_key(key(KeyCode::Char('f')));
    let frozen_records = app.shown().records;
    for r in run(&mut sim(), 3) {
        app.apply(r);
    }
    assert_eq!(app.shown().records, frozen_records);
    assert!(app.picture.records > frozen_records);
    assert_eq!(
        app.handle_key(key(KeyCode::Char('q'))),
        vec![Effect::Send(LoopCommand::Quit), Effect::Quit]
    );
}

/// A 44×44 frame with raw level `(r + 3c) % 256` and the bits of a horizontal band.
fn synthetic_frame() -> FrameRecord {
    let raw: Vec<u8> = (0..44 * 44)
        .map(|k| ((k / 44 + 3 * (k % 44)) % 256) as u8)
        .collect();
    let bits = (0..44 * 44)
        .map(|k| u8::from((20..24).contains(&(k / 44))))
        .collect();
    FrameRecord {
        t: 0.0,
        seq: 0,
        rows: 44,
        cols: 44,
        threshold: 27,
        bits,
        raw: Some(raw),
    }
}

fn render_image(image: &reorient::tui::heatmap::TaxelImage) -> Buffer {
    let area = Rect::new(0, 0, 44, 22);
    let mut buf = Buffer::empty(area);
    HeatMap {
        image,
        plain: false,
    }
    .render(area, &mut buf);
    buf
}

#[test]
fn heat_map_cells_carry_two_taxel_rows_in_their_colours() {
    let frame = synthetic_frame();
    let raw = frame.raw.clone().unwrap();
    let buf = render_image(&raw_colours(&frame).unwrap());
    for cell_row in 0..22u16 {
        for col in 0..44u16 {
            let cell = &buf[(col, cell_row)];
            let level = |r: u16| raw[usize::from(r) * 44 + usize::from(col)];
            assert_eq!(cell.symbol(), "▀");
            assert_eq!(
                cell.fg,
                level_colour(level(2 * cell_row)),
                "({col}, {cell_row})"
            );
            assert_eq!(cell.bg, level_colour(level(2 * cell_row + 1)));
        }
    }
    // The ramp's ends and a stop.
    assert_eq!(level_colour(0), Color::Rgb(0, 0, 4));
    assert_eq!(level_colour(64), Color::Rgb(87, 16, 110));
    assert_eq!(level_colour(255), Color::Rgb(252, 255, 164));
    assert_eq!(level_colour(32), Color::Rgb(44, 8, 57));
}

#[test]
fn the_contact_image_draws_centroid_axis_and_edges_over_the_bits() {
    let frame = synthetic_frame();
    let pitch = 1.27;
    // The band's centre (27.94, 27.94), axis along x; an edge line y = 25.4 (ρ = 25.4,
    // normal at 90°) and a vertical line x = 10.795 (column 8's centre).
    let pose = PoseSummary {
        centre_mm: [22.5 * pitch, 22.0 * pitch],
        angle_rad: 0.0,
        moments_angle_rad: 0.0,
        hough_angle_rad: Some(0.0),
        width_mm: Some(4.0 * pitch),
        source: "hough".into(),
        confidence: 1.0,
        clipped: true,
        area_mm2: 0.0,
        lines: vec![
            LineRecord {
                rho_mm: 20.5 * pitch,
                theta_rad: std::f64::consts::FRAC_PI_2,
            },
            LineRecord {
                rho_mm: 8.5 * pitch,
                theta_rad: 0.0,
            },
        ],
        footprint_lines: Vec::new(),
    };
    let buf = render_image(&contact_colours(&frame, Some(&pose)));
    let upper = |c: u16, r: u16| buf[(c, r / 2)].fg;
    let lower = |c: u16, r: u16| buf[(c, r / 2)].bg;
    let at = |c: u16, r: u16| {
        if r.is_multiple_of(2) {
            upper(c, r)
        } else {
            lower(c, r)
        }
    };
    assert_eq!(at(22, 22), CENTROID);
    assert_eq!(at(0, 22), AXIS); // taxel row 22 is the axis, across the pad
    assert_eq!(at(43, 22), AXIS);
    assert_eq!(at(30, 20), EDGE); // taxel row 20: the horizontal edge
    assert_eq!(at(8, 5), EDGE); // column 8: the vertical edge
    assert_eq!(at(30, 21), ON);
    assert_eq!(at(30, 10), OFF);
    assert_eq!(at(8, 22), AXIS, "the axis is drawn over the edges");
}
