//! Issue 8's campaign: in the peg world with tactile sensing, sensor noise and creep on
//! (`SimConfig::default()`), 20 seeded targets from `runtime::targets::seeded_target`
//! (rotations 10°–45° and displacements up to 10 mm that the pad allows), each strategy on
//! the same targets with the default settings. Every run must end reached or with a stated
//! reason, and a reached run within 1 mm and 1° of its target (the true pose, after the
//! arm has stopped).
//!
//! The success-rate floor for the default strategy (tangent arcs) is 16 of 20. Measured
//! with these settings: 18/20 on seeds 1–20 (the other two stop with "no plan" on a
//! replan about 1.3 mm from the target; docs/runtime.md, `cargo run --release --example
//! peg_campaign`); the floor leaves two runs for another floating-point platform. Arc bisection and the peg
//! 3-step have no feasible plan in this geometry (their turns need θ = 90°, docs); they
//! must still stop with a stated reason.

use reorient::geometry::Pose;

use reorient::plan::Strategy;
use reorient::runtime::lockstep::PegSim;
use reorient::runtime::scenario::seeded_target;
use reorient::runtime::scenario::{Scenario, Sensing};
use reorient::runtime::step::RunSummary;
use reorient::scan::sim::SimConfig;
use reorient::telemetry::StopReason;

const SEEDS: std::ops::RangeInclusive<u64> = 1..=20;

fn campaign_config() -> Scenario {
    Scenario {
        sensing: Sensing::Tactile(SimConfig::default()),
        ..Scenario::default()
    }
}

fn run(strategy: Strategy, target: Pose) -> RunSummary {
    let mut config = campaign_config();
    config.reorient.strategy = strategy;
    config.target = target;
    PegSim::new(config).expect("the simulation starts").run()
}

/// The invariants of every run; returns whether it was reached.
fn check(strategy: Strategy, seed: u64, target: &Pose, s: &RunSummary) -> bool {
    let stated = match &s.stop_reason {
        StopReason::TargetReached { .. } => true,
        StopReason::NoPlan { message } | StopReason::WorkspaceLimit { message } => {
            !message.is_empty()
        }
        StopReason::Timeout { .. } | StopReason::LostContact { .. } => true,
        other => panic!("{strategy:?} seed {seed}: unexpected stop {other:?}"),
    };
    assert!(stated, "{strategy:?} seed {seed}: no reason in {s:?}");
    assert_eq!(
        s.reached,
        matches!(s.stop_reason, StopReason::TargetReached { .. }),
        "{s:?}"
    );
    if s.reached {
        let e = s.final_error;
        assert!(
            e.x_mm.hypot(e.y_mm) <= 1.0 && e.angle_deg.abs() <= 1.0,
            "{strategy:?} seed {seed} target {target:?}: reached but {e:?}"
        );
    }
    s.reached
}

#[test]
fn every_strategy_reaches_or_states_why_on_twenty_seeded_targets() {
    let config = campaign_config();
    let targets: Vec<(u64, Pose)> = SEEDS
        .map(|seed| (seed, seeded_target(seed, &config).unwrap()))
        .collect();
    // The targets: deterministic, distinct, in issue 8's range, and pushed into the grasp
    // (a push never pulls the peg out; its far end is +x at the start).
    assert_eq!(seeded_target(7, &config).unwrap(), targets[6].1);
    for (seed, t) in &targets {
        let turn = (t.angle - config.start.angle).abs().to_degrees();
        let moved = (t.position - config.start.position).norm();
        assert!((10.0..=45.0).contains(&turn), "seed {seed}: {turn}°");
        assert!(moved <= 10.0, "seed {seed}: {moved} mm");
        assert!(
            t.position.x >= config.start.position.x,
            "seed {seed}: {t:?}"
        );
    }
    assert!(targets.windows(2).all(|w| w[0].1 != w[1].1));
    for strategy in [Strategy::Tangent, Strategy::Bisect, Strategy::Peg3] {
        let reached = targets
            .iter()
            .filter(|(seed, target)| check(strategy, *seed, target, &run(strategy, *target)))
            .count();
        eprintln!("{}: {reached}/{} reached", strategy.name(), targets.len());
        if strategy == Strategy::Tangent {
            assert!(
                reached >= 16,
                "tangent arcs reached {reached} of {} (measured 18)",
                targets.len()
            );
        }
    }
}
