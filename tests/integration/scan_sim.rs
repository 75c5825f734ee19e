//! The `sim` backend: frames of the default peg scene at 2 kHz on a virtual clock, checked
//! taxel by taxel against the footprint's geometry; determinism by seed; raw mode; the
//! threshold; the lifecycle's refusals; the runner thread and its channel.

use reorient::scan::runner::{RunEnd, RunOptions, spawn};
use reorient::scan::sim::{SimConfig, SimScanner, default_scene};
use reorient::scan::{
    Clock, Frame, LifecycleState, ScanError, ScanEvent, ScanSettings, Scanner, VirtualClock,
};
use reorient_sensor::array::{ArrayParams, Polygon, TaxelLayout};
use reorient_sensor::emulator::scene::{PEG_LENGTH_MM, PEG_WIDTH_MM};
use reorient_sensor::protocol::FrameMode;

fn ideal_sim(clock: VirtualClock) -> SimScanner<VirtualClock> {
    let config = SimConfig {
        array: ArrayParams::ideal(),
        ..SimConfig::default()
    };
    SimScanner::new(config, Box::new(default_scene(config.layout)), clock).unwrap()
}

fn frames(scanner: &mut impl Scanner, n: usize) -> Vec<Frame> {
    let mut out = Vec::new();
    while out.len() < n {
        if let Some(ScanEvent::Frame(f)) = scanner.next_event().unwrap() {
            out.push(f);
        }
    }
    out
}

fn started(mut scanner: impl Scanner, settings: ScanSettings) -> impl Scanner {
    let hello = scanner.configure().unwrap();
    assert_eq!((hello.rows, hello.cols, hello.pitch_um), (44, 44, 1270));
    scanner.activate(settings).unwrap();
    scanner
}

#[test]
fn frames_come_at_2khz_and_show_the_peg_footprint() {
    let clock = VirtualClock::new();
    let settings = ScanSettings {
        rate_hz: 2000,
        ..ScanSettings::default()
    };
    let mut sim = started(ideal_sim(clock.clone()), settings);
    let got = frames(&mut sim, 400);
    for (k, f) in got.iter().enumerate() {
        assert_eq!(f.seq, k as u64);
        // 500 µs apart exactly, on the device's and the (virtual) host's clock
        assert_eq!(f.device_time_s, (k * 500) as f64 / 1e6);
        assert!((f.host_time_s - k as f64 * 500e-6).abs() < 1e-12);
        assert_eq!(f.threshold, 27);
    }
    assert!((clock.now_s() - 399.0 * 500e-6).abs() < 1e-12);
    assert!((sim.stats().achieved_rate_hz - 2000.0).abs() < 1e-6);

    // the footprint from geometry alone: fully covered taxels on, untouched ones off
    let layout = TaxelLayout::default();
    let centre = [layout.pad().x1 / 2.0, layout.pad().y1 / 2.0];
    let peg = Polygon::rectangle(centre, PEG_LENGTH_MM, PEG_WIDTH_MM, 30f64.to_radians()).unwrap();
    let coverage = layout.coverage(&peg);
    let full = layout.taxel_area_mm2() - 1e-9;
    let touched: Vec<(u8, u8)> = coverage.iter().map(|t| (t.row, t.col)).collect();
    let on = got[0].on_taxels();
    for t in coverage.iter().filter(|t| t.area_mm2 >= full) {
        assert!(
            on.contains(&(t.row, t.col)),
            "covered ({}, {}) off",
            t.row,
            t.col
        );
    }
    for taxel in &on {
        assert!(touched.contains(taxel), "untouched {taxel:?} on");
    }
    let fully = coverage.iter().filter(|t| t.area_mm2 >= full).count();
    assert!(
        on.len() > fully && on.len() < touched.len(),
        "{} on",
        on.len()
    );
    // no creep, no noise: every frame alike
    assert!(got.iter().all(|f| f.same_image(&got[0])));
}

#[test]
fn the_same_seed_gives_the_same_frames_and_another_seed_others() {
    let run = |seed| {
        let config = SimConfig::seeded(seed);
        let sim = SimScanner::new(
            config,
            Box::new(default_scene(config.layout)),
            VirtualClock::new(),
        )
        .unwrap();
        let settings = ScanSettings {
            mode: FrameMode::Raw,
            ..ScanSettings::default()
        };
        frames(&mut started(sim, settings), 20)
    };
    let (a, b, c) = (run(7), run(7), run(8));
    assert_eq!(a, b);
    assert_ne!(a, c);
    // raw frames: the bit image is level ≥ threshold
    for f in &a {
        let raw = f.raw.as_ref().unwrap();
        for (k, &level) in raw.iter().enumerate() {
            assert_eq!(f.is_on(k), level >= f.threshold);
        }
    }
}

#[test]
fn the_threshold_takes_effect_from_the_next_frame() {
    let mut sim = started(ideal_sim(VirtualClock::new()), ScanSettings::default());
    assert!(frames(&mut sim, 1)[0].on_count() > 100);
    // a fully covered taxel at 10 psi reads 75: nothing reaches 76
    sim.set_threshold(76).unwrap();
    let f = &frames(&mut sim, 1)[0];
    assert_eq!((f.threshold, f.on_count()), (76, 0));
    sim.set_threshold(75).unwrap();
    assert!(frames(&mut sim, 1)[0].on_count() > 0);
}

#[test]
fn the_lifecycle_refuses_out_of_order_calls_and_bad_settings() {
    let mut sim = ideal_sim(VirtualClock::new());
    assert!(matches!(
        sim.activate(ScanSettings::default()),
        Err(ScanError::Lifecycle { .. })
    ));
    assert!(sim.next_event().is_err());
    sim.configure().unwrap();
    assert!(sim.configure().is_err());
    let zero = ScanSettings {
        rate_hz: 0,
        ..ScanSettings::default()
    };
    assert!(matches!(sim.activate(zero), Err(ScanError::Setting(_))));
    sim.activate(ScanSettings::default()).unwrap();
    assert_eq!(sim.state(), LifecycleState::Active);
    sim.deactivate().unwrap();
    assert_eq!(sim.state(), LifecycleState::Inactive);
    // the Hello of configure is the first event, then no frames while inactive
    assert!(matches!(
        sim.next_event(),
        Ok(Some(ScanEvent::Connected { reboot: false, .. }))
    ));
    assert!(sim.next_event().is_err());
}

#[test]
fn a_layout_other_than_44x44_is_refused_at_configure() {
    let layout = TaxelLayout {
        rows: 32,
        cols: 32,
        ..TaxelLayout::default()
    };
    let config = SimConfig {
        layout,
        ..SimConfig::default()
    };
    let mut sim =
        SimScanner::new(config, Box::new(default_scene(layout)), VirtualClock::new()).unwrap();
    let err = sim.configure().unwrap_err();
    assert!(
        matches!(
            err,
            ScanError::Dimensions {
                rows: 32,
                cols: 32,
                ..
            }
        ),
        "{err}"
    );
    assert_eq!(sim.state(), LifecycleState::Unconfigured);
}

#[test]
fn the_runner_thread_delivers_events_on_a_channel() {
    let options = RunOptions {
        settings: ScanSettings {
            rate_hz: 1000,
            ..ScanSettings::default()
        },
        capacity: 4096,
        max_frames: Some(1500),
    };
    let run = spawn(ideal_sim(VirtualClock::new()), options);
    let outcome = run.wait_keeping_events().unwrap();
    assert_eq!(outcome.0.end, RunEnd::FrameLimit);
    assert_eq!(outcome.0.dropped_events, 0);
    let events = outcome.1;
    assert!(matches!(events[0], ScanEvent::Connected { .. }));
    let seqs: Vec<u64> = events
        .iter()
        .filter_map(|e| match e {
            ScanEvent::Frame(f) => Some(f.seq),
            _ => None,
        })
        .collect();
    assert_eq!(seqs, (0..1500).collect::<Vec<_>>());
    // one Stats event per second of (virtual) time
    let stats = events
        .iter()
        .filter(|e| matches!(e, ScanEvent::Stats(_)))
        .count();
    assert_eq!(stats, 1);
}

#[test]
fn a_reader_that_falls_behind_loses_the_oldest_events_not_the_newest() {
    let options = RunOptions {
        settings: ScanSettings::default(),
        capacity: 10,
        max_frames: Some(500),
    };
    let (outcome, events) = spawn(ideal_sim(VirtualClock::new()), options)
        .wait_keeping_events()
        .unwrap();
    assert_eq!(events.len(), 10);
    assert!(outcome.dropped_events > 480, "{}", outcome.dropped_events);
    let last = events.iter().rev().find_map(|e| match e {
        ScanEvent::Frame(f) => Some(f.seq),
        _ => None,
    });
    assert_eq!(last, Some(499));
}

#[test]
fn caller_supplied_contacts_are_rendered_taxel_for_taxel() {
    use reorient_sensor::array::{ContactRegion, TEN_PSI_KPA, load_for_pressure_n};
    // the caller (the world, later) moves a block 10 rows × 25 columns on exact taxel
    // boundaries, one column to the right every 10 ms
    let p = TaxelLayout::default().pitch_mm;
    let block = move |t_s: f64| {
        let shift = (t_s / 0.01).round();
        let (x0, x1) = ((5.0 + shift) * p, (30.0 + shift) * p);
        let (y0, y1) = (10.0 * p, 20.0 * p);
        let polygon = Polygon::new(vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]).unwrap();
        let load = load_for_pressure_n(TEN_PSI_KPA, polygon.area());
        vec![ContactRegion::new(polygon, load).unwrap()]
    };
    let config = SimConfig {
        array: ArrayParams::ideal(),
        ..SimConfig::default()
    };
    let sim = SimScanner::new(config, Box::new(block), VirtualClock::new()).unwrap();
    let got = frames(&mut started(sim, ScanSettings::default()), 5);
    for (k, f) in got.iter().enumerate() {
        let shift = k as u8;
        let expected: Vec<(u8, u8)> = (10..20)
            .flat_map(|r| (5 + shift..30 + shift).map(move |c| (r, c)))
            .collect();
        assert_eq!(f.on_taxels(), expected, "frame {k}");
    }
}
