//! The real-time pipeline's loop latency, from a frame's arrival at the scanner thread to
//! the board command written for it, on the sim backends and on the sensor and board
//! emulators on ptys. The run is the tactile axial push of `tests/runtime_pipeline.rs`
//! (seed 7, 4 mm), repeated as often as criterion asks for cycles.
//!
//! One criterion iteration is one control cycle and its measured time that cycle's
//! latency (`iter_custom`), so criterion's estimate is the mean latency. After it, per
//! backend, [`REPORT_RUNS`] more runs give the report: the median and 99th percentile of
//! the latency, the same of each stage of the path ([`Stage`]), and the process's CPU time
//! (user + system, `getrusage`) per control cycle, with the load average at the time.
//! (How many times faster than real time the virtual-clock simulation runs is
//! `benches/runtime.rs`.)

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use reorient::geometry::Pose;
use reorient::plan::Strategy;
use reorient::runtime::pipeline::latency::{Stage, StageTimes, median_p99};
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

/// Runs measured for the report after criterion's, per backend (~65 cycles each).
const REPORT_RUNS: usize = 10;

/// One run: the latencies (s) of the cycles that commanded the board, their stage times,
/// and the number of frames the loop handled.
struct Run {
    latencies: Vec<f64>,
    stages: Vec<StageTimes>,
    frames: usize,
    /// CPU time (s) of each of the pipeline's threads still running when the loop stopped
    /// (the controller thread has ended by then), by thread name.
    threads: Vec<(String, f64)>,
}

fn run(sensor: &SensorBackend, board: &BoardBackend) -> Option<Run> {
    let config = PipelineConfig::of_sim(&axial_push(), sensor.clone(), board.clone());
    let mut pipeline = Pipeline::new(config).ok()?;
    let sub = pipeline.telemetry.subscribe(1 << 16);
    let stages = pipeline.time_stages(1 << 12);
    let handle = pipeline.start().ok()?;
    // Seldom enough that the waiting costs no CPU worth counting.
    while !handle.is_finished() {
        std::thread::sleep(Duration::from_millis(20));
    }
    let threads = pipeline_thread_cpu();
    let _ = handle.wait();
    let mut latencies = Vec::new();
    let mut frames = 0;
    for record in sub.receiver.try_iter() {
        match record {
            Telemetry::Cycle(c) => latencies.extend(c.latency_s),
            Telemetry::Frame(_) => frames += 1,
            _ => {}
        }
    }
    Some(Run {
        latencies,
        stages: stages.try_iter().collect(),
        frames,
        threads,
    })
}

/// The CPU time (s) of each running thread of this process named `reorient-…`, from the
/// first field of `/proc/self/task/*/schedstat` (ns on a CPU).
fn pipeline_thread_cpu() -> Vec<(String, f64)> {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else {
        return Vec::new();
    };
    let mut threads = Vec::new();
    for task in tasks.flatten() {
        let read = |file: &str| std::fs::read_to_string(task.path().join(file)).ok();
        let (Some(comm), Some(stat)) = (read("comm"), read("schedstat")) else {
            continue;
        };
        let name = comm.trim().to_owned();
        let ns = stat
            .split_whitespace()
            .next()
            .and_then(|v| v.parse::<f64>().ok());
        if let (true, Some(ns)) = (name.starts_with("reorient-"), ns) {
            threads.push((name, ns * 1e-9));
        }
    }
    threads
}

/// One run's cycle latencies (s).
fn run_latencies(sensor: &SensorBackend, board: &BoardBackend) -> Vec<f64> {
    run(sensor, board).map_or_else(Vec::new, |r| r.latencies)
}

/// The process's CPU time so far (user + system, s).
fn process_cpu_s() -> f64 {
    // SAFETY: getrusage writes one `rusage` into the zeroed struct it is given.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) } != 0 {
        return f64::NAN;
    }
    let s = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    s(usage.ru_utime) + s(usage.ru_stime)
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

/// [`REPORT_RUNS`] runs on `sensor` and `board`: latency, stages and CPU, printed.
fn report(name: &str, sensor: &SensorBackend, board: &BoardBackend) {
    let (cpu0, wall0) = (process_cpu_s(), Instant::now());
    let runs: Vec<Run> = (0..REPORT_RUNS)
        .filter_map(|_| run(sensor, board))
        .collect();
    let (cpu, wall) = (process_cpu_s() - cpu0, wall0.elapsed().as_secs_f64());
    let frames: usize = runs.iter().map(|r| r.frames).sum();
    let latencies: Vec<f64> = runs.iter().flat_map(|r| r.latencies.clone()).collect();
    let Some((median, p99)) = median_p99(latencies.clone()) else {
        eprintln!("{name}: no cycle commanded the board");
        return;
    };
    let ms = |s: f64| s * 1e3;
    eprintln!(
        "{name}: {} runs, {} commanding cycles of {frames} frames, load average {}\n  \
         frame arrival -> board command: median {:.3} ms, p99 {:.3} ms\n  \
         CPU (process, user + system): {:.1} us per frame, {:.1} % of one core over {:.2} s",
        runs.len(),
        latencies.len(),
        load_average(),
        ms(median),
        ms(p99),
        cpu / frames.max(1) as f64 * 1e6,
        cpu / wall * 100.0,
        wall,
    );
    let mut by_thread: Vec<(String, f64)> = Vec::new();
    for (name, cpu) in runs.iter().flat_map(|r| r.threads.iter()) {
        match by_thread.iter_mut().find(|(n, _)| n == name) {
            Some((_, total)) => *total += cpu,
            None => by_thread.push((name.clone(), *cpu)),
        }
    }
    for (name, cpu) in by_thread {
        eprintln!(
            "  CPU of {name:<18} {:>7.1} us per frame",
            cpu / frames.max(1) as f64 * 1e6
        );
    }
    let stages: Vec<StageTimes> = runs.iter().flat_map(|r| r.stages.clone()).collect();
    // The cycles that made a plan (the first of a run, and replans) carry the planner's
    // time in their decision: shown apart, as well as inside the figures above.
    let (planned, tracked): (Vec<&StageTimes>, Vec<&StageTimes>) =
        stages.iter().partition(|t| t.planned);
    for (what, set) in [("without a plan", &tracked), ("that planned", &planned)] {
        let totals: Vec<f64> = set.iter().map(|t| t.total()).collect();
        let max = totals.iter().copied().fold(f64::NAN, f64::max);
        if let Some((m, p)) = median_p99(totals) {
            eprintln!(
                "  {} cycles {what}: median {:.3} ms, p99 {:.3} ms, max {:.3} ms",
                set.len(),
                ms(m),
                ms(p),
                ms(max)
            );
        }
    }
    for stage in Stage::ALL {
        let times: Vec<f64> = stages.iter().filter_map(|t| t.of(stage)).collect();
        if let Some((m, p)) = median_p99(times) {
            eprintln!(
                "  {:<24} median {:>8.1} us, p99 {:>8.1} us",
                stage.name(),
                m * 1e6,
                p * 1e6
            );
        }
    }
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
        let mut spare = VecDeque::new();
        // Criterion calls the routine only for the benchmarks its filter selects.
        let mut selected = false;
        group.bench_function(name, |b| {
            selected = true;
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    while spare.is_empty() {
                        let run = run_latencies(&sensor, &board);
                        if run.is_empty() {
                            // A run that never commanded the board: nothing to time.
                            return total;
                        }
                        spare.extend(run);
                    }
                    if let Some(l) = spare.pop_front() {
                        total += Duration::from_secs_f64(l);
                    }
                }
                total
            })
        });
        if selected {
            report(name, &sensor, &board);
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
