//! The in-grasp peg in closed loop on the simulation (virtual clock, lockstep): reachable
//! targets are reached, runs are deterministic, and an unreachable target or a push into
//! the grasp ends in a safe stop with a stated reason.

use reorient::control::Gains;
use reorient::geometry::Pose;
use reorient::plan::Strategy;
use reorient::runtime::lockstep::PegSim;
use reorient::runtime::scenario::{Scenario, Sensing};
use reorient::runtime::step::RunSummary;
use reorient::scan::sim::SimConfig;
use reorient::telemetry::StopReason;
use reorient::telemetry::{LoopCommand, Telemetry};

/// A target one arc away: a turn by `sweep_deg` about the locus point that a push at
/// `theta_deg` turns about (straight-line locus), on the `side` (±1) of the line.
fn one_arc_target(config: &Scenario, side: f64, sweep_deg: f64, theta_deg: f64) -> Pose {
    let g = config
        .peg
        .push_geometry(&config.start, config.reorient.band, None)
        .unwrap();
    let l = config.start.to_world(g.locus_centre());
    let n = config.start.direction_to_world(g.locus_direction());
    let centre = l + n * (side * g.delta / f64::to_radians(theta_deg).tan());
    config
        .start
        .rotated_about(centre, f64::to_radians(sweep_deg))
}

fn tight(mut config: Scenario) -> Scenario {
    config.reorient.strategy = Strategy::OneStep;
    config.reorient.position_tolerance = 0.2;
    config.reorient.angle_tolerance = 0.2f64.to_radians();
    config.supervisor.position_tolerance_mm = 0.2;
    config.supervisor.angle_tolerance_deg = 0.2;
    // These single arcs end with the pushed end 1–3 mm from the jaw by construction; the
    // campaign's 3 mm planning margin (tests/runtime_campaign.rs) would refuse the replan
    // that the 0.2 mm tolerance needs.
    config.reorient.grasp_margin = 0.0;
    // The arcs here are at 20°–25°: fit δ over the thesis's band, where the straight
    // line holds the exact centres best (the default 2°–80° fit leaves 0.2 mm at 25°).
    config.reorient.band = (2f64.to_radians(), 30f64.to_radians());
    config
}

#[test]
fn reachable_arcs_are_tracked_to_the_target() {
    for (side, sweep, theta) in [(-1.0, -3.0, 20.0), (1.0, 3.0, 20.0), (-1.0, -4.0, 25.0)] {
        let mut config = tight(Scenario::default());
        config.target = one_arc_target(&config, side, sweep, theta);
        let summary = PegSim::new(config).unwrap().run();
        assert!(summary.reached, "{summary:?}");
        let e = summary.final_error;
        assert!(
            e.x_mm.hypot(e.y_mm) < 0.2 && e.angle_deg.abs() < 0.2,
            "{summary:?}"
        );
        // The law never needed more than the arc's own pushing angle, plus a little.
        assert!(summary.max_abs_theta_deg < theta + 1.0 && summary.saturated_fraction == 0.0);
    }
}

#[test]
fn two_runs_with_the_same_settings_publish_identical_telemetry() {
    let run = || {
        let mut config = tight(Scenario::default());
        config.target = one_arc_target(&config, -1.0, -3.0, 20.0);
        let mut sim = PegSim::new(config).unwrap();
        let sub = sim.telemetry.subscribe(1 << 16);
        let summary = sim.run();
        (summary, sub.receiver.try_iter().collect::<Vec<Telemetry>>())
    };
    let (a, ta) = run();
    let (b, tb) = run();
    assert_eq!(a, b);
    assert!(ta.len() > 50);
    assert_eq!(ta, tb);
}

/// A 4 mm push along the axis seen through the seeded tactile path: its summary and
/// every record it published.
fn tactile_axial_push(seed: u64) -> (RunSummary, Vec<Telemetry>) {
    let mut config = Scenario {
        sensing: Sensing::Tactile(SimConfig::seeded(seed)),
        ..Scenario::default()
    };
    config.reorient.strategy = Strategy::OneStep;
    config.target = Pose::new(config.start.position.x + 4.0, config.start.position.y, 0.0);
    let mut sim = PegSim::new(config).unwrap();
    let sub = sim.telemetry.subscribe(1 << 18);
    let summary = sim.run();
    (summary, sub.receiver.try_iter().collect())
}

#[test]
fn two_tactile_runs_with_the_same_seed_publish_identical_telemetry() {
    // Noise, gain spread and creep on: the seed fixes them; frames and poses included.
    let run = tactile_axial_push;
    let (a, ta) = run(9);
    let (b, tb) = run(9);
    assert!(a.reached, "{a:?}");
    assert!(ta.iter().any(|r| matches!(r, Telemetry::Frame(_))));
    assert_eq!((a, ta.len()), (b, tb.len()));
    assert!(ta == tb, "same seed, different telemetry");
    // Another seed: other noise, so other frames.
    let (_, tc) = run(10);
    let frames = |t: &[Telemetry]| -> Vec<Vec<u8>> {
        t.iter()
            .filter_map(|r| match r {
                Telemetry::Frame(f) => f.raw.clone().or(Some(f.bits.clone())),
                _ => None,
            })
            .collect()
    };
    assert_ne!(frames(&ta), frames(&tc));
}

#[test]
fn an_unreachable_target_stops_with_the_reason() {
    let mut config = Scenario::default();
    // 45° in place: beyond any arc within ±30° that keeps the pushed end off the pad.
    config.target = Pose::new(
        config.start.position.x,
        config.start.position.y,
        45f64.to_radians(),
    );
    let summary = PegSim::new(config).unwrap().run();
    assert!(!summary.reached);
    assert!(
        matches!(summary.stop_reason, StopReason::NoPlan { .. }),
        "{summary:?}"
    );
}

#[test]
fn a_start_with_the_pushed_end_in_the_grasp_is_refused() {
    let mut config = Scenario::default();
    config.start = Pose::new(config.start.position.x + 15.0, config.start.position.y, 0.0);
    assert!(PegSim::new(config).is_err());
}

#[test]
fn the_tactile_loop_pushes_the_peg_to_a_target_along_its_axis() {
    // The full sensing path: the array model (creep, spread, noise) renders the peg, the
    // pose estimator reads the frame, the arm's encoders place the contact.
    for (seed, advance) in [(7, 4.0), (11, 6.0)] {
        let mut config = Scenario {
            sensing: Sensing::Tactile(SimConfig::seeded(seed)),
            ..Scenario::default()
        };
        config.reorient.strategy = Strategy::OneStep;
        config.target = Pose::new(
            config.start.position.x + advance,
            config.start.position.y,
            0.0,
        );
        let summary = PegSim::new(config).unwrap().run();
        assert!(summary.reached, "{summary:?}");
        let e = summary.final_error;
        assert!(
            e.x_mm.hypot(e.y_mm) <= 1.0 && e.angle_deg.abs() <= 1.0,
            "{summary:?}"
        );
    }
}

/// Counts of each kind of record, in the order of `Telemetry`'s variants.
fn kinds(records: &[Telemetry]) -> [usize; 8] {
    let mut n = [0; 8];
    for r in records {
        n[match r {
            Telemetry::Frame(_) => 0,
            Telemetry::Pose(_) => 1,
            Telemetry::Cycle(_) => 2,
            Telemetry::Plan(_) => 3,
            Telemetry::Truth(_) => 4,
            Telemetry::Status(_) => 5,
            Telemetry::Stopped(_) => 6,
            Telemetry::Transit(_) => 7,
        }] += 1;
    }
    n
}

#[test]
fn a_tactile_run_publishes_every_stage_and_one_stop() {
    let (summary, records) = tactile_axial_push(7);
    let [
        frames,
        poses,
        cycles,
        plans,
        truths,
        status,
        stops,
        _transits,
    ] = kinds(&records);
    assert_eq!(stops, 1, "{summary:?}");
    assert_eq!(frames, poses, "one pose record per frame");
    assert!(
        cycles > 50 && frames >= cycles,
        "{frames} frames, {cycles} cycles"
    );
    assert!(plans >= 1 && truths >= cycles && status >= 1);
    // Time never runs backwards in the stream.
    assert!(records.windows(2).all(|w| w[0].time() <= w[1].time()));
    let Some(Telemetry::Stopped(last)) = records.last() else {
        panic!("the stream ends with the stop");
    };
    assert_eq!(last.reason, summary.stop_reason);
}

#[test]
fn pause_holds_the_peg_and_resume_goes_on() {
    let mut config = tight(Scenario::default());
    config.target = one_arc_target(&config, -1.0, -3.0, 20.0);
    let mut sim = PegSim::new(config).unwrap();
    for _ in 0..50 {
        assert!(sim.cycle().is_none());
    }
    sim.command(LoopCommand::Pause).unwrap();
    // Let the axes come to rest, then the peg must not move.
    for _ in 0..30 {
        let r = sim.cycle();
        assert!(r.is_none(), "{r:?}");
    }
    let held = sim.pose();
    for _ in 0..100 {
        assert!(sim.cycle().is_none(), "a pause is no stop");
    }
    let after = sim.pose();
    assert!(
        (after.position - held.position).norm() < 1e-6 && (after.angle - held.angle).abs() < 1e-9,
        "the peg moved while paused: {held:?} → {after:?}"
    );
    sim.command(LoopCommand::Resume).unwrap();
    assert!(sim.run().reached);
}

#[test]
fn operator_commands_are_checked_and_stops_are_stated() {
    let mut config = Scenario::default();
    config.target = one_arc_target(&config, -1.0, -3.0, 20.0);
    let mut sim = PegSim::new(config.clone()).unwrap();
    let nan = Gains {
        k_phi: f64::NAN,
        k_d: -0.1,
        k_i: None,
    };
    assert!(sim.command(LoopCommand::SetGains(nan)).is_err());
    assert!(
        sim.command(LoopCommand::SetTarget(Pose::new(f64::NAN, 0.0, 0.0)))
            .is_err()
    );
    assert!(
        sim.command(LoopCommand::SetThreshold(40)).is_err(),
        "ideal sensing has no threshold"
    );
    for _ in 0..20 {
        sim.cycle();
    }
    sim.command(LoopCommand::EmergencyStop).unwrap();
    assert_eq!(sim.cycle(), Some(StopReason::EmergencyStop));
    let mut sim = PegSim::new(config).unwrap();
    sim.command(LoopCommand::Quit).unwrap();
    assert_eq!(sim.run().stop_reason, StopReason::OperatorQuit);
}
