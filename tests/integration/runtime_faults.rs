//! Faults in the lockstep simulation end in a safe stop with a stated reason: a target
//! off the pad, a loop whose gains have the wrong sign, a push that carries the peg's end
//! into the grasp. (Faults over the serial links — a sensor
//! hung up, a board rebooting — are in tests/runtime_pipeline.rs.)

use reorient::control::Gains;
use reorient::geometry::Pose;
use reorient::plan::Strategy;
use reorient::plan::sequencer::GainDesign;
use reorient::runtime::lockstep::PegSim;
use reorient::runtime::scenario::{Scenario, Sensing};
use reorient::scan::sim::SimConfig;
use reorient::telemetry::{StopReason, Telemetry};

#[test]
fn a_target_off_the_pad_is_refused_before_any_push() {
    for target in [
        Pose::new(80.0, 27.94, 0.0),
        Pose::new(27.94, -5.0, 0.0),
        Pose::new(27.94, 27.94, 170f64.to_radians()),
    ] {
        let mut config = Scenario {
            target,
            ..Scenario::default()
        };
        config.reorient.strategy = Strategy::OneStep;
        let start = config.start;
        let mut sim = PegSim::new(config).unwrap();
        let summary = sim.run();
        assert!(
            matches!(summary.stop_reason, StopReason::NoPlan { .. }),
            "{target:?}: {summary:?}"
        );
        // Nothing moved.
        assert!((sim.pose().position - start.position).norm() < 1e-9);
    }
}

#[test]
fn wrong_sign_gains_end_in_a_stated_safe_stop() {
    // The loop diverges and saturates; the sequencer gives up after its replans (no plan
    // from where the peg ended up), or the world refuses the push (the pusher at the
    // grasp, the peg off the pad), or the frames lose the contact: a stop in every case.
    let mut config = Scenario {
        sensing: Sensing::Tactile(SimConfig::seeded(5)),
        ..Scenario::default()
    };
    config.reorient.strategy = Strategy::OneStep;
    // A straight push 6 mm along the axis, tracked with destabilising gains.
    config.target = Pose::new(
        config.start.position.x + 6.0,
        config.start.position.y + 0.5,
        0.0,
    );
    config.reorient.gains = GainDesign::Fixed(Gains {
        k_phi: 40.0,
        k_d: 2.0,
        k_i: None,
    });
    let mut sim = PegSim::new(config).unwrap();
    let sub = sim.telemetry.subscribe(1 << 18);
    let summary = sim.run();
    assert!(!summary.reached, "{summary:?}");
    assert!(
        matches!(
            summary.stop_reason,
            StopReason::WorkspaceLimit { .. }
                | StopReason::LostContact { .. }
                | StopReason::NoPlan { .. }
        ),
        "{summary:?}"
    );
    // The stream is intact up to the stop, which it states.
    let records: Vec<Telemetry> = sub.receiver.try_iter().collect();
    assert!(
        records
            .iter()
            .filter(|r| matches!(r, Telemetry::Cycle(_)))
            .count()
            > 5
    );
    match records.last() {
        Some(Telemetry::Stopped(s)) => assert_eq!(s.reason, summary.stop_reason),
        other => panic!("the stream must end with the stop, not {other:?}"),
    }
}

#[test]
fn a_push_that_carries_the_end_into_the_grasp_is_stopped_by_the_world() {
    // The planner keeps the pushed end a margin outside the jaw; with the margin removed
    // and a target 0.01 mm short of the pad's edge, the tactile estimate's error (seed 1)
    // lets the sequencer push the end onto the pad: the world refuses the step and the
    // run stops with the reason, the stream ending with it.
    let mut config = Scenario {
        sensing: Sensing::Tactile(SimConfig::seeded(1)),
        ..Scenario::default()
    };
    config.reorient.strategy = Strategy::OneStep;
    config.reorient.grasp_margin = 0.0;
    config.reorient.position_tolerance = 0.05;
    config.supervisor.position_tolerance_mm = 0.05;
    config.target = Pose::new(
        config.start.position.x + 10.15,
        config.start.position.y,
        0.0,
    );
    let mut sim = PegSim::new(config).unwrap();
    let sub = sim.telemetry.subscribe(1 << 18);
    let summary = sim.run();
    match &summary.stop_reason {
        StopReason::WorkspaceLimit { message } => assert!(message.contains("grasp"), "{message}"),
        other => panic!("expected the world's refusal, got {other:?}"),
    }
    let records: Vec<Telemetry> = sub.receiver.try_iter().collect();
    assert!(
        matches!(records.last(), Some(Telemetry::Stopped(s)) if s.reason == summary.stop_reason)
    );
}
