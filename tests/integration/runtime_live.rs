//! The simulation on its own thread: the same result as in lockstep, paced runs obey the
//! operator, a stopped loop takes a new target, bad commands are refused with reasons, and
//! an emergency stop holds the arm until its reset, after which the run resumes.

use std::time::{Duration, Instant};

use reorient::control::Gains;
use reorient::geometry::Pose;
use reorient::plan::Strategy;
use reorient::runtime::live::{AfterStop, Pace, spawn};
use reorient::runtime::lockstep::PegSim;
use reorient::runtime::scenario::Scenario;
use reorient::telemetry::{LoopCommand, StopReason, Telemetry};

/// A push along the peg's axis: one translation, reached in about a second.
fn axial(advance_mm: f64) -> Scenario {
    let mut config = Scenario::default();
    config.reorient.strategy = Strategy::OneStep;
    config.target = Pose::new(
        config.start.position.x + advance_mm,
        config.start.position.y,
        0.0,
    );
    config
}

#[test]
fn a_threaded_run_equals_the_lockstep_run() {
    let lockstep = PegSim::new(axial(4.0)).unwrap().run();
    let live = spawn(
        PegSim::new(axial(4.0)).unwrap(),
        Pace::AsFastAsPossible,
        AfterStop::End,
    )
    .unwrap()
    .wait()
    .unwrap();
    assert!(lockstep.reached, "{lockstep:?}");
    assert_eq!(live, lockstep);
}

#[test]
fn a_paced_run_keeps_to_the_wall_clock_and_obeys_pause() {
    let mut sim = PegSim::new(axial(4.0)).unwrap();
    let telemetry = sim.telemetry.subscribe(1 << 16);
    let speed = 4.0;
    let t0 = Instant::now();
    let handle = spawn(sim, Pace::RealTime { speed }, AfterStop::End).unwrap();
    std::thread::sleep(Duration::from_millis(100));
    assert!(handle.send(LoopCommand::Pause));
    std::thread::sleep(Duration::from_millis(200));
    let paused_at = latest_truth(&telemetry.receiver);
    std::thread::sleep(Duration::from_millis(200));
    let still = latest_truth(&telemetry.receiver);
    assert!(handle.send(LoopCommand::Resume));
    let summary = handle.wait().unwrap();
    let wall = t0.elapsed().as_secs_f64();
    assert!(summary.reached, "{summary:?}");
    // While paused the peg stayed where it was (sim time went on).
    let (a, b) = (paused_at.unwrap(), still.unwrap());
    assert!(b.0 > a.0, "time runs on while paused");
    assert!((b.1[0] - a.1[0]).abs() < 1e-6 && (b.1[1] - a.1[1]).abs() < 1e-6);
    // The paced run took at least its simulated time over the speed, less its last control
    // period (the pacer sleeps before a period, not after the last one).
    let period = Scenario::default().control_dt;
    assert!(
        wall >= (summary.duration_s - period) / speed,
        "{wall} s of wall time for {} s at ×{speed}",
        summary.duration_s
    );
}

/// The latest true pose (time, pose) in the stream so far.
fn latest_truth(rx: &crossbeam_channel::Receiver<Telemetry>) -> Option<(f64, [f64; 3])> {
    rx.try_iter()
        .filter_map(|r| match r {
            Telemetry::Truth(t) => Some((t.t, t.pose)),
            _ => None,
        })
        .last()
}

#[test]
fn a_stopped_loop_takes_a_new_target_and_refuses_bad_commands() {
    let sim = PegSim::new(axial(3.0)).unwrap();
    let start = sim.pose();
    let mut sim = sim;
    let telemetry = sim.telemetry.subscribe(1 << 16);
    let handle = spawn(sim, Pace::AsFastAsPossible, AfterStop::AwaitCommands).unwrap();
    let first = wait_for_stop(&telemetry.receiver);
    assert!(
        matches!(first, StopReason::TargetReached { .. }),
        "{first:?}"
    );
    let nan = Gains {
        k_phi: -10.0,
        k_d: f64::NAN,
        k_i: None,
    };
    handle.send(LoopCommand::SetGains(nan));
    handle.send(LoopCommand::SetTarget(Pose::new(
        start.position.x + 6.0,
        start.position.y,
        0.0,
    )));
    let second = wait_for_stop(&telemetry.receiver);
    assert!(
        matches!(second, StopReason::TargetReached { .. }),
        "{second:?}"
    );
    handle.send(LoopCommand::Quit);
    let refusals = handle.refusals();
    assert!(
        refusals
            .iter()
            .any(|r| r.contains("SetGains") && r.contains("k_d")),
        "{refusals:?}"
    );
    let summary = handle.wait().unwrap();
    assert!(summary.final_error.x_mm.abs() < 1.0, "{summary:?}");
}

fn wait_for_stop(rx: &crossbeam_channel::Receiver<Telemetry>) -> StopReason {
    loop {
        match rx.recv_timeout(Duration::from_secs(60)) {
            Ok(Telemetry::Stopped(s)) => return s.reason,
            Ok(_) => {}
            Err(e) => panic!("no stop within a minute: {e}"),
        }
    }
}

#[test]
fn a_speed_that_is_not_positive_is_refused() {
    for speed in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let sim = PegSim::new(axial(3.0)).unwrap();
        assert!(spawn(sim, Pace::RealTime { speed }, AfterStop::End).is_err());
    }
}

#[test]
fn creep_compensation_needs_raw_levels_and_a_valid_law() {
    use reorient::runtime::scenario::Sensing;
    use reorient::scan::sim::SimConfig;
    use reorient::tactile::calibration::CreepLaw;
    use reorient_sensor::protocol::FrameMode;
    let law = CreepLaw {
        coefficient: 3.8,
        time_constant_s: 10.0,
    };
    let compensate = |config: Scenario, law| {
        PegSim::new(config)
            .unwrap()
            .command(LoopCommand::SetCreepCompensation(Some(law)))
    };
    let ideal = compensate(axial(3.0), law).unwrap_err();
    assert!(ideal.contains("ideal"), "{ideal}");
    let tactile = |mode| Scenario {
        sensing: Sensing::Tactile(SimConfig::seeded(1)),
        frame_mode: mode,
        ..axial(3.0)
    };
    let bits = compensate(tactile(FrameMode::Bits), law).unwrap_err();
    assert!(bits.contains("raw levels"), "{bits}");
    let bad = CreepLaw {
        time_constant_s: 0.0,
        ..law
    };
    let refused = compensate(tactile(FrameMode::Raw), bad).unwrap_err();
    assert!(refused.contains("time_constant_s"), "{refused}");
    assert_eq!(compensate(tactile(FrameMode::Raw), law), Ok(()));
}

/// The true pose's position in the stream's latest truth record, waiting for one.
fn truth_now(rx: &crossbeam_channel::Receiver<Telemetry>) -> [f64; 3] {
    let t0 = Instant::now();
    loop {
        if let Some((_, pose)) = latest_truth(rx) {
            return pose;
        }
        assert!(t0.elapsed() < Duration::from_secs(10), "no truth record");
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn an_emergency_stop_holds_the_arm_until_its_reset_then_the_run_resumes() {
    let mut sim = PegSim::new(axial(4.0)).unwrap();
    let start = sim.pose();
    let telemetry = sim.telemetry.subscribe(1 << 16);
    let handle = spawn(sim, Pace::RealTime { speed: 2.0 }, AfterStop::AwaitCommands).unwrap();
    // A quarter of the way: the stop catches the push.
    std::thread::sleep(Duration::from_millis(150));
    assert!(handle.send(LoopCommand::EmergencyStop));
    assert_eq!(
        wait_for_stop(&telemetry.receiver),
        StopReason::EmergencyStop
    );
    std::thread::sleep(Duration::from_millis(100));
    let held = truth_now(&telemetry.receiver);
    assert!(
        held[0] < start.position.x + 3.0,
        "the stop came late: {held:?}"
    );
    // A new target is taken but not pursued while the stop is in force.
    let farther = Pose::new(start.position.x + 5.0, start.position.y, 0.0);
    assert!(handle.send(LoopCommand::SetTarget(farther)));
    std::thread::sleep(Duration::from_millis(300));
    let still = truth_now(&telemetry.receiver);
    assert!(
        (still[0] - held[0]).abs() < 1e-3 && (still[1] - held[1]).abs() < 1e-3,
        "the peg moved under the emergency stop: {held:?} → {still:?}"
    );
    // Scanning and the truth go on: records keep coming while stopped.
    assert!(
        telemetry
            .receiver
            .recv_timeout(Duration::from_secs(1))
            .is_ok()
    );
    // The reset lets the loop push again, to the target in force.
    assert!(handle.send(LoopCommand::ResetEmergencyStop));
    let after = wait_for_stop(&telemetry.receiver);
    assert!(
        matches!(after, StopReason::TargetReached { .. }),
        "{after:?}"
    );
    handle.send(LoopCommand::Quit);
    assert!(handle.refusals().is_empty(), "{:?}", handle.refusals());
    let summary = handle.wait().unwrap();
    // The run after the reset went to the farther target, within the supervisor's 1 mm.
    assert!(
        (summary.target.x_mm - farther.position.x).abs() < 1e-9,
        "{summary:?}"
    );
    assert!(summary.final_error.x_mm.abs() < 1.0, "{summary:?}");
}

#[test]
fn an_emergency_stop_replaces_a_reached_target_and_a_reset_needs_one() {
    let mut sim = PegSim::new(axial(3.0)).unwrap();
    let telemetry = sim.telemetry.subscribe(1 << 16);
    assert!(
        sim.command(LoopCommand::ResetEmergencyStop)
            .unwrap_err()
            .contains("no emergency stop")
    );
    let reached = sim.run();
    assert!(reached.reached, "{reached:?}");
    sim.command(LoopCommand::EmergencyStop).unwrap();
    assert_eq!(sim.stopped(), Some(StopReason::EmergencyStop));
    // The next monitoring period publishes it (once), as the recording's
    // /supervisor/stopped channel then holds it.
    sim.monitor();
    sim.monitor();
    let stops: Vec<StopReason> = telemetry
        .receiver
        .try_iter()
        .filter_map(|r| match r {
            Telemetry::Stopped(s) => Some(s.reason),
            _ => None,
        })
        .collect();
    assert!(
        matches!(stops[0], StopReason::TargetReached { .. }),
        "{stops:?}"
    );
    assert_eq!(stops[1..], [StopReason::EmergencyStop]);
    // A new target does not start a run under the stop; the reset does, at the target.
    sim.rearm();
    assert_eq!(sim.stopped(), Some(StopReason::EmergencyStop));
    sim.command(LoopCommand::ResetEmergencyStop).unwrap();
    assert_eq!(sim.stopped(), None);
    let again = sim.run();
    assert!(again.reached, "{again:?}");
}
