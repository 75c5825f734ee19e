//! The real-time pipeline (threads, wall clock) against the lockstep simulation: the same
//! tactile run — seed 7, the peg pushed 4 mm along its axis, the run of
//! `tests/runtime_peg_sim.rs` — over the sim backends in real time and over the sensor and
//! board emulators on ptys, each compared with the lockstep result; and the faults over
//! the emulators (the sensor hanging up, the board rebooting) and a lost contact, each a
//! safe stop with its reason and the telemetry published up to it intact.
//!
//! Real time cannot be put on a virtual clock, so these runs take about a second each;
//! every wait is the run's own end, bounded by the supervisor's time limit.

use reorient::geometry::Pose;

use reorient::plan::Strategy;
use reorient::runtime::lockstep::PegSim;
use reorient::runtime::pipeline::world::PhysicsOptions;
use reorient::runtime::pipeline::{
    BoardBackend, Pipeline, PipelineConfig, PipelineError, SensorBackend, spawn_pipeline,
};
use reorient::runtime::scenario::{Scenario, Sensing};
use reorient::runtime::step::RunSummary;
use reorient::scan::sim::SimConfig;
use reorient::telemetry::{StopReason, Telemetry};
use reorient_sensor::emulator::FaultSpec;

const SEED: u64 = 7;

/// The lockstep run every real-time run is compared with.
fn axial_push() -> Scenario {
    let mut config = Scenario {
        sensing: Sensing::Tactile(SimConfig::seeded(SEED)),
        ..Scenario::default()
    };
    config.reorient.strategy = Strategy::OneStep;
    config.target = Pose::new(config.start.position.x + 4.0, config.start.position.y, 0.0);
    // A run that goes wrong ends in seconds, not minutes.
    config.supervisor.time_limit_s = 5.0;
    config
}

fn emulated_sensor(faults: &str) -> SensorBackend {
    SensorBackend::EmulatedSerial {
        array: SimConfig::seeded(SEED),
        faults: FaultSpec::parse(faults).unwrap(),
    }
}

fn emulated_board(faults: &str) -> BoardBackend {
    BoardBackend::EmulatedSerial {
        faults: FaultSpec::parse(faults).unwrap(),
    }
}

/// Run the pipeline to its stop; the summary and every record published.
fn run(config: PipelineConfig) -> (RunSummary, Vec<Telemetry>) {
    let mut pipeline = Pipeline::new(config).expect("settings");
    let sub = pipeline.telemetry.subscribe(1 << 18);
    let summary = pipeline
        .start()
        .expect("devices")
        .wait()
        .expect("a clean end");
    let records: Vec<Telemetry> = sub.receiver.try_iter().collect();
    assert_eq!(sub.dropped(), 0, "the test's subscriber is large enough");
    (summary, records)
}

/// The pose error to the target as (x, y, angle°).
fn error(s: &RunSummary) -> [f64; 3] {
    [
        s.final_error.x_mm,
        s.final_error.y_mm,
        s.final_error.angle_deg,
    ]
}

/// Latencies of the cycles that commanded the board (s).
fn latencies(records: &[Telemetry]) -> Vec<f64> {
    records
        .iter()
        .filter_map(|r| match r {
            Telemetry::Cycle(c) => c.latency_s,
            _ => None,
        })
        .collect()
}

/// The stream ends with exactly one stop, the summary's, and every stage published.
fn check_stream(records: &[Telemetry], summary: &RunSummary) -> usize {
    let stops: Vec<_> = records
        .iter()
        .filter_map(|r| match r {
            Telemetry::Stopped(s) => Some(s),
            _ => None,
        })
        .collect();
    assert_eq!(stops.len(), 1);
    assert!(matches!(records.last(), Some(Telemetry::Stopped(_))));
    assert_eq!(stops[0].reason, summary.stop_reason);
    let count = |f: fn(&Telemetry) -> bool| records.iter().filter(|r| f(r)).count();
    let frames = count(|r| matches!(r, Telemetry::Frame(_)));
    let poses = count(|r| matches!(r, Telemetry::Pose(_)));
    assert_eq!(frames, poses, "one pose record per frame");
    assert!(count(|r| matches!(r, Telemetry::Status(_))) >= 1);
    assert!(count(|r| matches!(r, Telemetry::Truth(_))) >= 1);
    count(|r| matches!(r, Telemetry::Cycle(_)))
}

/// Compare a real-time run with the lockstep one: both reach the target and stop within
/// 0.5 mm and 0.5° of each other.
fn compare_with_lockstep(name: &str, summary: &RunSummary, records: &[Telemetry]) {
    let lockstep = PegSim::new(axial_push()).unwrap().run();
    let (a, b) = (error(&lockstep), error(summary));
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let l = latencies(records);
    let (median, p99) = reorient::runtime::pipeline::latency::median_p99(l.clone()).unwrap();
    eprintln!(
        "{name}: lockstep error {a:.3?} in {:.3} s; real time {b:.3?} in {:.3} s; \
         difference {d:.3?} (mm, mm, °); {} cycles, latency median {:.3} ms, p99 {:.3} ms",
        lockstep.duration_s,
        summary.duration_s,
        l.len(),
        median * 1e3,
        p99 * 1e3
    );
    assert!(
        lockstep.reached && summary.reached,
        "{lockstep:?} / {summary:?}"
    );
    assert!(d[0].hypot(d[1]) <= 0.5 && d[2].abs() <= 0.5, "{d:?}");
    let cycles = check_stream(records, summary);
    assert_eq!(
        cycles,
        l.len(),
        "every cycle that commanded the board is timed"
    );
    assert!(cycles > 50, "{cycles} cycles");
}

#[test]
fn the_sim_backends_in_real_time_reach_what_the_lockstep_run_reaches() {
    let config = PipelineConfig::of_sim(
        &axial_push(),
        SensorBackend::Sim(SimConfig::seeded(SEED)),
        BoardBackend::Sim,
    );
    let (summary, records) = run(config);
    compare_with_lockstep("sim backends", &summary, &records);
}

#[test]
fn the_emulators_on_ptys_reach_what_the_lockstep_run_reaches() {
    let config = PipelineConfig::of_sim(
        &axial_push(),
        emulated_sensor("none"),
        emulated_board("none"),
    );
    let (summary, records) = run(config);
    compare_with_lockstep("emulators", &summary, &records);
}

/// A faulted run: a safe stop for the expected reason, before the target, with the cycles
/// up to the fault published.
fn faulted(config: PipelineConfig, expected: fn(&StopReason) -> bool) -> RunSummary {
    let (summary, records) = run(config);
    eprintln!(
        "{:?} after {:.3} s",
        summary.stop_reason, summary.duration_s
    );
    assert!(
        !summary.reached && expected(&summary.stop_reason),
        "{summary:?}"
    );
    let cycles = check_stream(&records, &summary);
    assert!(
        cycles > 10,
        "the run pushed before the fault: {cycles} cycles"
    );
    summary
}

#[test]
fn the_sensor_hanging_up_mid_run_stops_the_arm_with_the_reason() {
    let config = PipelineConfig::of_sim(
        &axial_push(),
        emulated_sensor("hangup=0.4"),
        emulated_board("none"),
    );
    let summary = faulted(
        config,
        |r| matches!(r, StopReason::SensorError { message } if message.contains("hung up")),
    );
    // Not long after the fault: the hang-up is read at once, not waited out.
    assert!(summary.duration_s < 0.7, "{summary:?}");
}

#[test]
fn the_board_rebooting_mid_run_stops_the_arm_with_the_reason() {
    let config = PipelineConfig::of_sim(
        &axial_push(),
        emulated_sensor("none"),
        emulated_board("reboot=0.4"),
    );
    faulted(
        config,
        |r| matches!(r, StopReason::BoardError { message } if message.contains("Rebooted")),
    );
}

#[test]
fn a_peg_released_from_the_grasp_is_lost_contact() {
    let mut config = PipelineConfig::of_sim(
        &axial_push(),
        SensorBackend::Sim(SimConfig::seeded(SEED)),
        BoardBackend::Sim,
    );
    config.physics = PhysicsOptions {
        release_at_s: Some(0.4),
        ..PhysicsOptions::default()
    };
    let summary = faulted(config, |r| {
        matches!(r, StopReason::LostContact { frames: 3 })
    });
    // Three empty frames at 100 Hz after the release.
    assert!(
        summary.duration_s > 0.4 && summary.duration_s < 0.6,
        "{summary:?}"
    );
}

#[test]
fn bad_backends_are_refused_by_name_without_a_panic() {
    let sim = axial_push();
    let mixed = PipelineConfig::of_sim(
        &sim,
        SensorBackend::Serial {
            path: "/dev/null".into(),
            baud: 115_200,
        },
        BoardBackend::Sim,
    );
    assert!(matches!(
        Pipeline::new(mixed),
        Err(PipelineError::Config(_))
    ));
    let missing = PipelineConfig::of_sim(
        &sim,
        SensorBackend::Serial {
            path: "/nonexistent/tactile".into(),
            baud: 115_200,
        },
        BoardBackend::Serial {
            path: "/nonexistent/board".into(),
            baud: 115_200,
        },
    );
    let err = spawn_pipeline(missing).err().expect("refused");
    assert!(err.to_string().contains("/nonexistent/board"), "{err}");
    let mut nan = PipelineConfig::of_sim(
        &sim,
        SensorBackend::Sim(SimConfig::seeded(1)),
        BoardBackend::Sim,
    );
    nan.control_dt = f64::NAN;
    assert!(Pipeline::new(nan).is_err());
}
