//! The top-down view's reachable shading (issue 16, item 3) on ratatui's TestBackend: the
//! reachable centres for the target angle being typed, drawn under the overlays (`·` with
//! colours off, a green tint with them on), a target outside refused at once with the
//! nearest reachable target offered, and Enter taking it.

use std::time::Duration;

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;
use ratatui::backend::TestBackend;

use reorient::geometry::Pose;
use reorient::plan::nearest::pushes_at;
use reorient::runtime::lockstep::PegSim;
use reorient::runtime::scenario::{Scenario, Sensing};
use reorient::scan::sim::SimConfig;
use reorient::telemetry::LoopCommand;
use reorient::tui::reach_shading::{ReachSettings, ReachShading};
use reorient::tui::topdown::REACHABLE;
use reorient::tui::{App, Effect, draw};
use reorient_sensor::protocol::FrameMode;

/// The dashboard after five cycles of a seeded tactile multi-push run (the estimate a
/// fraction of a millimetre from the default start), with the shading on.
fn app(plain: bool) -> App {
    let mut config = Scenario {
        sensing: Sensing::Tactile(SimConfig::seeded(3)),
        frame_mode: FrameMode::Raw,
        ..Scenario::default()
    };
    config.target = Pose::new(30.44, 27.94, 25f64.to_radians());
    let settings = ReachSettings::of(&config.reorient, &config.peg);
    let mut sim = PegSim::new(config).unwrap();
    let sub = sim.telemetry.subscribe(1 << 20);
    for _ in 0..5 {
        if sim.cycle().is_some() {
            break;
        }
    }
    let mut app = App::live(false, "calibration.toml");
    for r in sub.receiver.try_iter() {
        app.apply(r);
    }
    app.plain = plain;
    app.reach = Some(ReachShading::new(settings));
    app
}

fn key(code: KeyCode) -> KeyEvent {
    KeyEvent::new(code, KeyModifiers::NONE)
}

fn render(app: &App) -> Terminal<TestBackend> {
    let mut terminal = Terminal::new(TestBackend::new(160, 48)).unwrap();
    terminal.draw(|f| draw(f, app)).unwrap();
    terminal
}

/// Type `t` and `line` (no Enter), and wait for the worker's map of its angle.
fn type_target(app: &mut App, line: &str) {
    app.handle_key(key(KeyCode::Char('t')));
    for c in line.chars() {
        app.handle_key(key(KeyCode::Char(c)));
    }
    app.tick(0.0);
    let shading = app.reach.as_mut().unwrap();
    assert!(shading.wait(Duration::from_secs(300)), "the map is made");
}

#[test]
fn the_reachable_centres_are_shaded_and_a_target_outside_is_refused_with_an_offer() {
    let mut app = app(true);
    // 33, 28 mm at 25°: out of reach from the start (`reorient reach --angle 25` by hand:
    // the reachable centres on the start's row end near x = 30.4 mm).
    type_target(&mut app, "33,28,25");
    let screen = render(&app).backend().to_string();
    assert!(screen.contains("· reach "), "{screen}");
    assert!(screen.matches('·').count() > 1, "{screen}");
    insta::assert_snapshot!("reach_shading", screen);

    // Enter: refused at once, nothing sent, the nearest reachable target offered.
    assert_eq!(app.handle_key(key(KeyCode::Enter)), Vec::<Effect>::new());
    let notice = app.notices.text().unwrap_or_default();
    assert!(
        notice.contains("not reachable from here: nearest reachable")
            && notice.contains("Enter takes it"),
        "{notice}"
    );
    let shading = app.reach.as_ref().unwrap();
    let offer = shading.offer.expect("an offer");
    let map = app
        .reach_shown()
        .expect("the shading stays for the offer's angle");
    assert!(
        pushes_at(map, offer.position, offer.angle).is_some(),
        "the offer {offer:?} is a reachable centre of the map"
    );
    assert!((offer.angle - 25f64.to_radians()).abs() < 1e-12);
    let words = format!(
        "nearest reachable {:.1}, {:.1} mm, 25°",
        offer.position.x, offer.position.y
    );
    assert!(notice.contains(&words), "{notice} / {words}");
    println!("refused 33,28,25: {notice}");
    insta::assert_snapshot!("reach_refusal", render(&app).backend().to_string());

    // Enter takes the offer, acknowledged as every command is.
    let effects = app.handle_key(key(KeyCode::Enter));
    assert_eq!(effects, vec![Effect::Send(LoopCommand::SetTarget(offer))]);
    assert!(app.reach.as_ref().unwrap().offer.is_none());
    let notice = app.notices.text().unwrap_or_default();
    assert!(notice.contains("target"), "{notice}");
}

#[test]
fn with_colours_the_reachable_cells_are_tinted_and_keep_their_glyphs() {
    let mut app = app(false);
    type_target(&mut app, "33,28,25");
    let terminal = render(&app);
    let buffer = terminal.backend().buffer();
    let tinted: Vec<_> = buffer
        .content()
        .iter()
        .filter(|c| c.bg == REACHABLE)
        .collect();
    assert!(!tinted.is_empty());
    // The tint is under the overlays: no `·` is drawn with colours on.
    assert!(tinted.iter().all(|c| c.symbol() != "·"));
    // A reachable target is sent at once.
    let map = app.reach_shown().expect("the map").clone();
    app.handle_key(key(KeyCode::Esc));
    let r = map.region;
    let k = map.angles[0]
        .pushes
        .iter()
        .position(Option::is_some)
        .expect("something is reachable");
    let p = r.point(k % r.columns(), k / r.columns());
    let line = format!("{},{},25", p.x, p.y);
    app.handle_key(key(KeyCode::Char('t')));
    for c in line.chars() {
        app.handle_key(key(KeyCode::Char(c)));
    }
    let effects = app.handle_key(key(KeyCode::Enter));
    assert!(
        matches!(&effects[..], [Effect::Send(LoopCommand::SetTarget(t))] if (t.position - p).norm() < 1e-9),
        "{effects:?}"
    );
}
