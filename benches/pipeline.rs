//! The real-time pipeline's loop latency, from a frame's arrival at the scanner thread to
//! the board command written for it, on the sim backends and on the sensor and board
//! emulators on ptys. The run is the tactile axial push of `tests/runtime_pipeline.rs`
//! (seed 7, 4 mm), repeated as often as criterion asks for cycles.
//!
//! One criterion iteration is one control cycle and its measured time that cycle's
//! latency (`iter_custom`), so criterion's estimate is the mean latency; the median and
//! 99th percentile over every cycle measured are printed per backend. (How many times
//! faster than real time the virtual-clock simulation runs is `benches/runtime.rs`.)

use std::collections::VecDeque;
use std::time::Duration;

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use reorient::geometry::Pose;
use reorient::plan::Strategy;
use reorient::runtime::pipeline::latency::median_p99;
use reorient::runtime::pipeline::{BoardBackend, Pipeline, PipelineConfig, SensorBackend};
use reorient::runtime::scenario::Scenario;
use reorient::scan::sim::SimConfig;
use reorient::telemetry::Telemetry;
use reorient_sensor::emulator::FaultSpec;

fn axial_push() -> Scenario {
    let mut config = Scenario::default();
    config.reorient.strategy = Strategy::OneStep;
    config.target = Pose::new(config.start.position.x + 4.0, config.start.position.y, 0.0);
    config
}

/// One run's cycle latencies (s).
fn run_latencies(sensor: &SensorBackend, board: &BoardBackend) -> Vec<f64> {
    let config = PipelineConfig::of_sim(&axial_push(), sensor.clone(), board.clone());
    let Ok(mut pipeline) = Pipeline::new(config) else {
        return Vec::new();
    };
    let sub = pipeline.telemetry.subscribe(1 << 16);
    let Ok(handle) = pipeline.start() else {
        return Vec::new();
    };
    let _ = handle.wait();
    sub.receiver
        .try_iter()
        .filter_map(|r| match r {
            Telemetry::Cycle(c) => c.latency_s,
            _ => None,
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("pipeline_latency");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(1));
    let backends = [
        (
            "sim_backends",
            SensorBackend::Sim(SimConfig::seeded(7)),
            BoardBackend::Sim,
        ),
        (
            "emulators_on_ptys",
            SensorBackend::EmulatedSerial {
                array: SimConfig::seeded(7),
                faults: FaultSpec::default(),
            },
            BoardBackend::EmulatedSerial {
                faults: FaultSpec::default(),
            },
        ),
    ];
    for (name, sensor, board) in backends {
        let mut all = Vec::new();
        let mut spare = VecDeque::new();
        group.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    while spare.is_empty() {
                        let run = run_latencies(&sensor, &board);
                        if run.is_empty() {
                            // A run that never commanded the board: nothing to time.
                            return total;
                        }
                        all.extend_from_slice(&run);
                        spare.extend(run);
                    }
                    if let Some(l) = spare.pop_front() {
                        total += Duration::from_secs_f64(l);
                    }
                }
                total
            })
        });
        match median_p99(all.clone()) {
            Some((median, p99)) => eprintln!(
                "{name}: frame arrival → board command over {} cycles: median {:.3} ms, p99 {:.3} ms",
                all.len(),
                median * 1e3,
                p99 * 1e3
            ),
            None => eprintln!("{name}: no cycle commanded the board"),
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
