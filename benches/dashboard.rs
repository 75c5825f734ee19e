//! One full render of the dashboard's live view (160×48 cells, on ratatui's TestBackend)
//! after 2 s of a seeded tactile simulation: heat maps, states, charts of 200 cycles,
//! top-down view, status and footer; and the top-down view's reachable shading, one map
//! at one target angle over the whole pad on its 0.5 mm grid (what the dashboard's worker
//! thread computes each time the angle or the estimate changes), against the render tick
//! (33 ms): report the ratio.

use criterion::{Criterion, criterion_group, criterion_main};
use ratatui::Terminal;
use ratatui::backend::TestBackend;

use reorient::geometry::Pose;

use reorient::plan::Strategy;
use reorient::runtime::lockstep::PegSim;
use reorient::runtime::scenario::{Scenario, Sensing};
use reorient::scan::sim::SimConfig;
use reorient::tui::reach_shading::{MapKey, ReachSettings, shading_map};
use reorient::tui::{App, draw};
use reorient_sensor::protocol::FrameMode;
use std::hint::black_box;

fn live_app() -> App {
    let mut config = Scenario {
        sensing: Sensing::Tactile(SimConfig::seeded(3)),
        frame_mode: FrameMode::Raw,
        ..Scenario::default()
    };
    config.reorient.strategy = Strategy::OneStep;
    config.target = Pose::new(config.start.position.x + 10.0, config.start.position.y, 0.0);
    let mut sim = PegSim::new(config).expect("the simulation starts");
    let telemetry = sim.telemetry.subscribe(1 << 20);
    for _ in 0..200 {
        if sim.cycle().is_some() {
            break;
        }
    }
    let mut app = App::live(false, "calibration.toml");
    for record in telemetry.receiver.try_iter() {
        app.apply(record);
    }
    app
}

fn render(c: &mut Criterion) {
    let app = live_app();
    let mut terminal = Terminal::new(TestBackend::new(160, 48)).expect("a test terminal");
    c.bench_function("dashboard live view, one full render 160x48", |b| {
        b.iter(|| {
            // A cleared buffer each time, so every cell is drawn and diffed.
            terminal.clear().expect("clear");
            terminal.draw(|f| draw(f, &app)).expect("draw");
        })
    });
}

fn reach_shading(c: &mut Criterion) {
    let config = Scenario::default();
    let settings = ReachSettings::of(&config.reorient, &config.peg);
    let key = MapKey {
        start: config.start,
        angle: 10f64.to_radians(),
    };
    let mut group = c.benchmark_group("dashboard");
    group.sample_size(10);
    group.bench_function("reach_shading_one_angle_0p5mm", |b| {
        b.iter(|| black_box(shading_map(&settings, &key)))
    });
    group.finish();
}

criterion_group!(benches, render, reach_shading);
criterion_main!(benches);
