//! The dashboard as a live instrument (issue 17), on ratatui's TestBackend fed the
//! telemetry of a seeded lockstep simulation: stops said in words with the next step,
//! every command acknowledged when the loop's records show it in force or refused with
//! the reason, stale notices cleared, the emergency stop's banner and reset key, the
//! continuous demonstration's countdown and next target.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::style::Color;

use reorient::plan::Strategy;
use reorient::plan::targets::{TargetSpec, seeded_target_in};
use reorient::runtime::lockstep::PegSim;
use reorient::telemetry::{LoopCommand, Telemetry};
use reorient::tui::demo::{COUNTDOWN_S, Demo};
use reorient::tui::notice::{INFO_LIFETIME_S, Tone};
use reorient::tui::{App, Effect, draw};

/// The raw-level axial push the dashboard and live tests share.
fn sim() -> PegSim {
    crate::common::raw_axial_push_sim()
}

/// The records of up to `cycles` control periods of `sim` (fewer if it stops).
fn run(sim: &mut PegSim, cycles: usize) -> Vec<Telemetry> {
    let sub = sim.telemetry.subscribe(1 << 20);
    for _ in 0..cycles {
        if sim.cycle().is_some() {
            break;
        }
    }
    sub.receiver.try_iter().collect()
}

fn feed(app: &mut App, records: Vec<Telemetry>) {
    for r in records {
        app.apply(r);
    }
}

fn screen(app: &App) -> String {
    let mut terminal = Terminal::new(TestBackend::new(160, 48)).unwrap();
    terminal.draw(|f| draw(f, app)).unwrap();
    terminal.backend().to_string()
}

fn key(code: KeyCode) -> KeyEvent {
    KeyEvent::new(code, KeyModifiers::NONE)
}

fn type_line(app: &mut App, start: char, line: &str) -> Vec<Effect> {
    app.handle_key(key(KeyCode::Char(start)));
    for c in line.chars() {
        app.handle_key(key(KeyCode::Char(c)));
    }
    app.handle_key(key(KeyCode::Enter))
}

#[test]
fn a_reached_target_is_said_in_words_with_what_to_do_next() {
    let mut sim = sim();
    let mut app = App::live(false, "calibration.toml");
    feed(&mut app, run(&mut sim, 3000));
    assert!(sim.stopped().is_some(), "the 4 mm push ends");
    let said = app.picture.stop_sentence().expect("a stop");
    // The run began with the first plan at the first cycle and ended with the stop.
    let stop = app.picture.stopped.as_ref().unwrap();
    let took = stop.t - app.picture.run_started.unwrap();
    assert!(
        said.starts_with(&format!("target reached in {took:.1} s — ")),
        "{said}"
    );
    assert!(said.contains("t: new target"), "{said}");
    let shown = screen(&app);
    assert!(shown.contains(" TARGET REACHED "), "{shown}");
    assert!(!shown.contains("target_reached"), "{shown}");
    insta::assert_snapshot!("stop_message", shown);
}

#[test]
fn a_typed_target_is_acknowledged_when_a_plan_carries_it() {
    let mut sim = sim();
    let mut app = App::live(false, "calibration.toml");
    feed(&mut app, run(&mut sim, 5));
    let effects = type_line(&mut app, 't', "30,28,5");
    let [Effect::Send(LoopCommand::SetTarget(_))] = &effects[..] else {
        panic!("{effects:?}");
    };
    let words = "30.0, 28.0 mm, 5.0°";
    assert_eq!(app.notices.current.as_ref().unwrap().tone, Tone::Info);
    assert!(
        app.notices
            .text()
            .unwrap()
            .starts_with(&format!("sent target {words}"))
    );
    let shown = screen(&app);
    assert!(
        shown.contains(&format!("asked    target {words} (waiting for a plan)")),
        "{shown}"
    );
    // The target line shows what is in force (the plan's), not what was typed.
    assert!(!shown.contains(&format!("target   {words}")), "{shown}");
    // The loop's plan for it (the planner allows few targets until multi-push plans
    // land, so the record is the simulation's first plan with the asked target).
    let mut plan = app.picture.plan.clone().unwrap();
    plan.t = app.picture.now + 0.01;
    plan.target = [30.0, 28.0, 5f64.to_radians()];
    let steps = plan.steps.len();
    app.apply(Telemetry::Plan(plan));
    let notice = app.notices.current.as_ref().unwrap();
    assert_eq!(notice.tone, Tone::Done, "{notice:?}");
    assert_eq!(
        notice.text,
        format!(
            "target {words} in force: one-step plan of {steps} step{}",
            if steps == 1 { "" } else { "s" }
        )
    );
    assert!(app.notices.pending.is_empty());
    let shown = screen(&app);
    assert!(shown.contains(&format!("target   {words}")), "{shown}");
    // The notice clears once stale.
    app.tick(INFO_LIFETIME_S + 0.1);
    assert!(app.notices.current.is_none());
}

#[test]
fn a_target_no_plan_reaches_is_refused_with_the_planners_reason() {
    let mut sim = sim();
    let mut app = App::live(false, "calibration.toml");
    feed(&mut app, run(&mut sim, 5));
    let effects = type_line(&mut app, 't', "30,28,5");
    let [Effect::Send(command)] = &effects[..] else {
        panic!("{effects:?}");
    };
    sim.command(command.clone()).unwrap();
    feed(&mut app, run(&mut sim, 3));
    let notice = app.notices.current.clone().unwrap();
    assert_eq!(notice.tone, Tone::Refused, "{notice:?}");
    assert!(
        notice
            .text
            .starts_with("target 30.0, 28.0 mm, 5.0° refused: no plan reaches it ("),
        "{notice:?}"
    );
    let shown = screen(&app);
    assert!(shown.contains(" NO PLAN "), "{shown}");
    assert!(shown.contains("no plan reaches the target: "), "{shown}");
    assert!(!shown.contains("no_plan"), "{shown}");
}

#[test]
fn gains_are_acknowledged_from_the_cycles_and_a_refusal_says_why() {
    let mut sim = sim();
    let mut app = App::live(false, "calibration.toml");
    feed(&mut app, run(&mut sim, 5));
    let effects = type_line(&mut app, 'g', "-12,-0.2,-0.001");
    let [Effect::Send(command)] = &effects[..] else {
        panic!("{effects:?}");
    };
    sim.command(command.clone()).unwrap();
    feed(&mut app, run(&mut sim, 2));
    let notice = app.notices.current.clone().unwrap();
    assert_eq!(notice.tone, Tone::Done, "{notice:?}");
    assert_eq!(notice.text, "gains kφ -12 kd -0.2 ki -0.001 in force");
    // The loop's refusal is tied to the command and worded, not a Debug dump.
    type_line(&mut app, 'g', "-12,-0.2,-0.001");
    app.notices.refused(
        "SetGains(Gains { k_phi: -12.0, k_d: -0.2, k_i: Some(-0.001) }) refused: \
         the gains do not stabilise the loop",
    );
    let notice = app.notices.current.clone().unwrap();
    assert_eq!(notice.tone, Tone::Refused);
    assert_eq!(
        notice.text,
        "gains kφ -12 kd -0.2 ki -0.001 refused: the gains do not stabilise the loop"
    );
    let shown = screen(&app);
    assert!(!shown.contains("Gains {"), "{shown}");
    insta::assert_snapshot!("refusal", shown);
}

#[test]
fn a_command_the_loop_never_confirms_is_reported() {
    let mut app = App::live(false, "calibration.toml");
    feed(&mut app, run(&mut sim(), 5));
    app.tick(1.0);
    type_line(&mut app, 't', "30,28,5");
    // No record of the loop comes: the lockstep simulation is not stepped.
    assert!(!app.tick(3.0), "nothing changes before the deadline");
    assert!(app.tick(6.5));
    let notice = app.notices.current.clone().unwrap();
    assert_eq!(notice.tone, Tone::Warning);
    assert_eq!(
        notice.text,
        "no confirmation of target 30.0, 28.0 mm, 5.0° from the loop after 5 s"
    );
    assert!(app.notices.pending.is_empty());
}

#[test]
fn s_asks_for_the_strategy_after_the_one_in_force_and_shows_it_asked() {
    let mut sim = sim();
    let mut app = App::live(false, "calibration.toml");
    feed(&mut app, run(&mut sim, 5));
    // In force: one-step (the last of the cycle); s asks for multi-push (the first), s
    // again tangent arcs.
    assert_eq!(
        app.handle_key(key(KeyCode::Char('s'))),
        vec![Effect::Send(LoopCommand::SetStrategy(Strategy::MultiPush))]
    );
    assert_eq!(
        app.handle_key(key(KeyCode::Char('s'))),
        vec![Effect::Send(LoopCommand::SetStrategy(Strategy::Tangent))]
    );
    let shown = screen(&app);
    assert!(shown.contains("strategy one-step"), "{shown}");
    assert!(
        shown.contains("asked    strategy tangent-arcs (from the next plan)"),
        "{shown}"
    );
}

#[test]
fn the_emergency_stop_shows_a_red_banner_and_r_asks_for_the_reset() {
    let mut sim = sim();
    let mut app = App::live(false, "calibration.toml");
    feed(&mut app, run(&mut sim, 5));
    assert_eq!(
        app.handle_key(key(KeyCode::Char('R'))),
        Vec::<Effect>::new(),
        "no stop to reset"
    );
    assert_eq!(app.notices.text(), Some("no emergency stop to reset"));
    let effects = app.handle_key(key(KeyCode::Char('e')));
    assert_eq!(effects, vec![Effect::Send(LoopCommand::EmergencyStop)]);
    sim.command(LoopCommand::EmergencyStop).unwrap();
    // The loop publishes the stop on its next period, and keeps monitoring.
    let sub = sim.telemetry.subscribe(1 << 16);
    sim.cycle();
    for _ in 0..10 {
        sim.monitor();
    }
    feed(&mut app, sub.receiver.try_iter().collect());
    let stop_t = app.picture.emergency_stop().expect("the stop").t;
    assert_eq!(app.notices.current.as_ref().unwrap().tone, Tone::Done);
    let mut terminal = Terminal::new(TestBackend::new(160, 48)).unwrap();
    terminal.draw(|f| draw(f, &app)).unwrap();
    let shown = terminal.backend().to_string();
    assert!(shown.contains(" EMERGENCY STOP — R resets "), "{shown}");
    assert!(
        shown.contains(&format!(
            "EMERGENCY STOP at {stop_t:.2} s on the loop's clock"
        )),
        "{shown}"
    );
    assert!(
        shown.contains("Press R to reset the emergency stop (the run resumes)."),
        "{shown}"
    );
    // The banner is red; the status badge says so.
    let buffer = terminal.backend().buffer();
    let banner_row = (0..48)
        .find(|&y| {
            (0..160)
                .map(|x| buffer[(x, y)].symbol())
                .collect::<String>()
                .contains("EMERGENCY STOP at")
        })
        .unwrap();
    assert_eq!(buffer[(5, banner_row)].bg, Color::Red);
    assert!(
        shown.contains(" EMERGENCY STOP  EMERGENCY STOP: the arm is held"),
        "{shown}"
    );
    insta::assert_snapshot!("emergency_stop", shown);
    // R asks for the reset; the loop clears the stop and pushes again: the banner goes
    // and the reset is acknowledged from the loop's records.
    let effects = app.handle_key(key(KeyCode::Char('R')));
    assert_eq!(effects, vec![Effect::Send(LoopCommand::ResetEmergencyStop)]);
    sim.command(LoopCommand::ResetEmergencyStop).unwrap();
    let cycles_before = app.picture.history.len();
    feed(&mut app, run(&mut sim, 20));
    assert!(app.picture.emergency_stop().is_none());
    assert!(
        app.picture.history.len() > cycles_before,
        "no push after the reset: {:?} {:?}",
        sim.stopped(),
        app.picture.plan
    );
    let notice = app.notices.current.clone().unwrap();
    assert_eq!(notice.tone, Tone::Done, "{notice:?}");
    assert_eq!(
        notice.text,
        "emergency stop cleared: the arm moves again toward the target"
    );
    let shown = screen(&app);
    assert!(!shown.contains("EMERGENCY STOP at"), "{shown}");
    assert!(shown.contains(" running "), "{shown}");
}

#[test]
fn under_no_color_the_overlays_are_distinct_glyphs_with_a_legend() {
    let mut app = App::live(false, "calibration.toml");
    feed(&mut app, run(&mut sim(), 20));
    app.plain = true;
    let shown = screen(&app);
    let contact: String = shown
        .lines()
        .take(24)
        .map(|l| l.chars().skip(47).take(44).collect::<String>())
        .collect();
    for glyph in ["@", ":", "#", "+"] {
        assert!(contact.contains(glyph), "no {glyph} in\n{contact}");
    }
    assert!(
        shown.contains("@centroid :axis #grey fit edges +peg est."),
        "{shown}"
    );
    assert!(!shown.contains('▀'), "half blocks need colours:\n{shown}");
}

#[test]
fn the_live_poses_edge_lines_are_drawn_in_cyan() {
    use reorient::tui::heatmap::{EDGE, contact_colours, edge_lines};
    let app = {
        let mut app = App::live(false, "calibration.toml");
        feed(&mut app, run(&mut sim(), 20));
        app
    };
    let frame = app.picture.frame.clone().unwrap();
    let pose = app.picture.pose.clone().unwrap().pose.unwrap();
    // The live loop's pose on raw frames: the footprint fitted to the grey levels, whose
    // sides are the edge lines drawn.
    assert_eq!(pose.source, "grey");
    let (lines, name) = edge_lines(&pose);
    assert_eq!(name, "grey fit edges");
    assert!(lines.len() >= 2, "{lines:?}");
    let image = contact_colours(&frame, Some(&pose));
    // Each side's taxels along it: a quarter of the pad's width of cyan at least.
    let pitch = 1.27;
    for side in &lines[..2] {
        let (s, c) = side.theta_rad.sin_cos();
        let cyan = (0..44 * 4)
            .filter(|&k| {
                let t = (k as f64 / 4.0 - 22.0) * pitch;
                let (x, y) = (side.rho_mm * c - t * s, side.rho_mm * s + t * c);
                let (col, row) = ((x / pitch).floor(), (y / pitch).floor());
                (0.0..44.0).contains(&col)
                    && (0.0..44.0).contains(&row)
                    && image.colours[row as usize * 44 + col as usize] == EDGE
            })
            .count();
        assert!(cyan >= 44, "{cyan} of {side:?}");
    }
}

#[test]
fn the_demonstration_counts_down_on_screen_then_sends_the_next_seeded_target() {
    let mut sim = sim();
    let start = sim.pose();
    let mut app = App::live(false, "calibration.toml");
    app.demo = Demo::new(4, start, true);
    feed(&mut app, run(&mut sim, 3000));
    assert!(app.picture.stopped.is_some(), "the 4 mm push ends");
    // The tick that sees the stop starts the countdown; 1.2 s later it shows 1.8 s left.
    app.tick(10.0);
    assert!(app.demo_tick(10.0).1.is_empty());
    app.tick(11.2);
    assert!(app.demo_tick(11.2).1.is_empty());
    let shown = screen(&app);
    let left = COUNTDOWN_S - 1.2;
    assert!(
        shown.contains(&format!(
            "off; next demo target in {left:.1} s — n: now, t: your own target"
        )),
        "{shown}"
    );
    assert!(shown.contains("demo: 1 of 1 reached"), "{shown}");
    insta::assert_snapshot!("demo_countdown", shown);
    // When it runs out, seed 4's target (drawn about the start, unfiltered) is sent.
    let (_, effects) = app.demo_tick(10.0 + COUNTDOWN_S);
    let target = seeded_target_in(4, &start, &TargetSpec::default()).unwrap();
    assert_eq!(effects, vec![Effect::Send(LoopCommand::SetTarget(target))]);
    // The loop takes it as a new run (what runtime::live does with a target after a
    // stop): the stop clears and the new target is acknowledged or refused in words.
    sim.rearm();
    sim.command(LoopCommand::SetTarget(target)).unwrap();
    feed(&mut app, run(&mut sim, 5));
    // Running, or a stop of its own (a second stop record).
    assert!(
        app.picture.stopped.is_none() || app.picture.stops == 2,
        "{:?}",
        app.picture.stopped
    );
    app.demo_tick(20.0);
    assert_eq!(
        app.demo.tally.ended(),
        1 + u32::from(app.picture.stopped.is_some())
    );
    let notice = app.notices.current.clone().unwrap();
    assert!(
        notice.text.contains("in force") || notice.text.contains("no plan reaches it"),
        "{notice:?}"
    );
    assert_eq!(app.demo.next_seed, 5);
}
