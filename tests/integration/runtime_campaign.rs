//! Issue 16's campaign in small: in the peg world with tactile sensing, the array model's
//! noise and creep on (`SimConfig::seeded(seed)`), targets drawn with no filter by
//! `runtime::scenario::seeded_target` (the rotation uniform in ±30°, the centre uniform
//! within 5 mm), the default sequencer (multi-push, a pusher at each end). Every run must
//! end reached or with a stated reason, a reached run within 1 mm and 1° of its target (the
//! true pose), and every target the planner calls reachable from the start must be reached
//! (issue 16: ≥ 99 % of them).
//!
//! The floor is set from the measured rate: seeds 1–12 reach 11 of 12 (seed 10, −28° with
//! the centre moved 4.3 mm, stops with "no plan"; `cargo run --release --example
//! peg_campaign -- 12` prints it, and the full 200 of docs/runtime.md); the floor of 10
//! leaves one run for another floating-point platform. The thesis's strategies (−x end
//! only) must still stop with a stated reason on the first targets.

use reorient::geometry::Pose;

use reorient::plan::Strategy;
use reorient::plan::sequencer::multi_push_plan;
use reorient::runtime::lockstep::PegSim;
use reorient::runtime::scenario::seeded_target;
use reorient::runtime::scenario::{Scenario, Sensing};
use reorient::runtime::step::RunSummary;
use reorient::scan::sim::SimConfig;
use reorient::telemetry::StopReason;
use reorient::world::peg::PegEnd;

const SEEDS: std::ops::RangeInclusive<u64> = 1..=12;

fn run(strategy: Strategy, seed: u64, target: Pose) -> RunSummary {
    let config = Scenario {
        sensing: Sensing::Tactile(SimConfig::seeded(seed)),
        target,
        ..Scenario::default()
    };
    let mut config = config;
    config.reorient.strategy = strategy;
    PegSim::new(config).expect("the simulation starts").run()
}

/// The invariants of every run; returns whether it was reached.
fn check(strategy: Strategy, seed: u64, target: &Pose, s: &RunSummary) -> bool {
    let stated = match &s.stop_reason {
        StopReason::TargetReached { .. } => true,
        StopReason::NoPlan { message } | StopReason::WorkspaceLimit { message } => {
            !message.is_empty()
        }
        StopReason::Timeout { .. }
        | StopReason::LostContact { .. }
        | StopReason::TargetMissed { .. } => true,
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
fn unfiltered_seeded_targets_are_reached_or_say_why() {
    let config = Scenario::default();
    let targets: Vec<(u64, Pose)> = SEEDS
        .map(|seed| (seed, seeded_target(seed, &config).expect("a valid range")))
        .collect();
    // Deterministic, distinct, in issue 16's range.
    assert_eq!(seeded_target(7, &config).unwrap(), targets[6].1);
    assert!(targets.windows(2).all(|w| w[0].1 != w[1].1));
    for (seed, t) in &targets {
        let (moved, turn) = config.start.error_to(t);
        assert!(
            turn.abs() <= 30f64.to_radians() && moved <= 5.0,
            "seed {seed}: {t:?}"
        );
    }
    let (mut reached, mut plannable) = (0, 0);
    for (seed, target) in &targets {
        let reachable = multi_push_plan(
            &config.reorient,
            &config.peg,
            &config.start,
            target,
            PegEnd::Minus,
            true,
        )
        .is_ok();
        let summary = run(Strategy::MultiPush, *seed, *target);
        let ok = check(Strategy::MultiPush, *seed, target, &summary);
        eprintln!(
            "seed {seed}: planner {}, {}",
            if reachable {
                "reachable"
            } else {
                "unreachable"
            },
            summary.stop_reason
        );
        assert!(
            ok || !reachable,
            "seed {seed}: the planner reached {target:?} from the start, the loop did not: {}",
            summary.stop_reason
        );
        reached += usize::from(ok);
        plannable += usize::from(reachable);
    }
    eprintln!(
        "multi-push: {reached}/{} reached, {plannable} plannable",
        targets.len()
    );
    assert!(
        reached >= 10,
        "multi-push reached {reached} of {} (measured 11)",
        targets.len()
    );
    for strategy in [Strategy::Tangent, Strategy::Bisect, Strategy::Peg3] {
        for (seed, target) in &targets[..3] {
            check(strategy, *seed, target, &run(strategy, *seed, *target));
        }
    }
}
