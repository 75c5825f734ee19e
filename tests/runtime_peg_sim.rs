//! The in-grasp peg in closed loop on the simulation (virtual clock, lockstep): reachable
//! targets are reached, runs are deterministic, and an unreachable target or a push into
//! the grasp ends in a safe stop with a stated reason.

use reorient::plan::{Pose, Strategy};
use reorient::runtime::StopReason;
use reorient::runtime::peg_sim::{CycleRecord, PegSim, PegSimConfig, Sensing};
use reorient::scan::sim::SimConfig;

/// A target one arc away: a turn by `sweep_deg` about the locus point that a push at
/// `theta_deg` turns about (straight-line locus), on the `side` (±1) of the line.
fn one_arc_target(config: &PegSimConfig, side: f64, sweep_deg: f64, theta_deg: f64) -> Pose {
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

fn tight(mut config: PegSimConfig) -> PegSimConfig {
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
        let mut config = tight(PegSimConfig::default());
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
        let mut config = tight(PegSimConfig::default());
        config.target = one_arc_target(&config, -1.0, -3.0, 20.0);
        let mut sim = PegSim::new(config).unwrap();
        let sub = sim.telemetry.subscribe(1 << 16);
        let summary = sim.run();
        (
            summary,
            sub.receiver.try_iter().collect::<Vec<CycleRecord>>(),
        )
    };
    let (a, ta) = run();
    let (b, tb) = run();
    assert_eq!(a, b);
    assert!(ta.len() > 50);
    assert_eq!(ta, tb);
}

#[test]
fn an_unreachable_target_stops_with_the_reason() {
    let mut config = PegSimConfig::default();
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
    let mut config = PegSimConfig::default();
    config.start = Pose::new(config.start.position.x + 15.0, config.start.position.y, 0.0);
    assert!(PegSim::new(config).is_err());
}

#[test]
fn the_tactile_loop_pushes_the_peg_to_a_target_along_its_axis() {
    // The full sensing path: the array model (creep, spread, noise) renders the peg, the
    // pose estimator reads the frame, the arm's encoders place the contact.
    for (seed, advance) in [(7, 4.0), (11, 6.0)] {
        let mut config = PegSimConfig {
            sensing: Sensing::Tactile(SimConfig::seeded(seed)),
            ..PegSimConfig::default()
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
