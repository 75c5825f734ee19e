//! Frames per second each scan backend sustains on this host, and the host CPU per frame.
//!
//! Each backend is configured and activated once, then asked for frames back to back
//! (`next_event` until a frame): one iteration is one frame. Group `frames` measures wall
//! time (criterion's throughput line gives frames/s); group `cpu` measures the CPU time of
//! the benchmark thread, which is the host's CPU per frame (for `serial`, the emulated
//! device runs in another thread and is not counted).
//!
//! - `sim_bits`, `sim_raw`: the array model rendering the default peg scene (noise and
//!   creep on), on a virtual clock asking 20 kHz, so nothing waits.
//! - `parallel_sim_bits`: the firmware core run on the host over the simulated port (one
//!   array sensing, 44 row and 3872 column/comparator line operations per frame).
//! - `replay_fast`: a 500-frame bit-mode recording replayed as fast as possible, looping.
//! - `serial_bits`: the sensor emulator on a pty at 20 Mbaud told to scan at 5 kHz, read
//!   through the wire protocol: the rate is the emulator's (its loop and its array model),
//!   the CPU is the host's decoding.

use std::hint::black_box;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use criterion::measurement::{Measurement, ValueFormatter, WallTime};
use criterion::{BenchmarkGroup, Criterion, Throughput, criterion_group, criterion_main};
use reorient::record::replay::{ReplayConfig, ReplayScanner, ReplaySpeed};
use reorient::record::{Metadata, ScanRecorder};
use reorient::scan::parallel::{ParallelScanner, SimulatedPort};
use reorient::scan::serial::{SerialConfig, SerialScanner};
use reorient::scan::sim::{SimConfig, SimScanner, default_scene};
use reorient::scan::{Frame, ScanEvent, ScanSettings, Scanner, VirtualClock};
use reorient_sensor::emulator::pty::open_pty;
use reorient_sensor::emulator::{Emulator, EmulatorConfig};
use reorient_sensor::firmware::FirmwareConfig;
use reorient_sensor::protocol::FrameMode;

/// CPU time of the calling thread (`CLOCK_THREAD_CPUTIME_ID`).
struct ThreadCpu;

fn thread_cpu() -> Duration {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through a valid pointer.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

struct CpuFormatter;

impl ValueFormatter for CpuFormatter {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        let (factor, unit) = if typical < 1e3 {
            (1.0, "ns cpu")
        } else if typical < 1e6 {
            (1e-3, "µs cpu")
        } else {
            (1e-6, "ms cpu")
        };
        values.iter_mut().for_each(|v| *v *= factor);
        unit
    }
    fn scale_throughputs(&self, _t: f64, _th: &Throughput, values: &mut [f64]) -> &'static str {
        // frames per CPU-second
        values.iter_mut().for_each(|v| *v = 1e9 / *v);
        "frames/cpu-s"
    }
    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}

impl Measurement for ThreadCpu {
    type Intermediate = Duration;
    type Value = Duration;
    fn start(&self) -> Duration {
        thread_cpu()
    }
    fn end(&self, start: Duration) -> Duration {
        thread_cpu().saturating_sub(start)
    }
    fn add(&self, a: &Duration, b: &Duration) -> Duration {
        *a + *b
    }
    fn zero(&self) -> Duration {
        Duration::ZERO
    }
    fn to_f64(&self, v: &Duration) -> f64 {
        v.as_nanos() as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &CpuFormatter
    }
}

fn next_frame(s: &mut dyn Scanner) -> Frame {
    loop {
        match s.next_event() {
            Ok(Some(ScanEvent::Frame(f))) => return f,
            Ok(Some(_)) => {}
            other => panic!("the backend stopped: {other:?}"),
        }
    }
}

fn started(mut s: Box<dyn Scanner>, rate_hz: u16, mode: FrameMode) -> Box<dyn Scanner> {
    s.configure().expect("configure");
    s.activate(ScanSettings {
        rate_hz,
        mode,
        ..ScanSettings::default()
    })
    .expect("activate");
    s
}

fn sim(mode: FrameMode) -> Box<dyn Scanner> {
    let config = SimConfig::seeded(1);
    let s = SimScanner::new(
        config,
        Box::new(default_scene(config.layout)),
        VirtualClock::new(),
    )
    .expect("sim");
    started(Box::new(s), 20_000, mode)
}

fn parallel_sim() -> Box<dyn Scanner> {
    let open = || {
        let config = SimConfig::seeded(1);
        SimulatedPort::new(config, Box::new(default_scene(config.layout)))
    };
    let s = ParallelScanner::new(Box::new(open), VirtualClock::new());
    started(Box::new(s), 20_000, FrameMode::Bits)
}

/// A looping fast replay of 500 recorded frames (the file lives as long as the bench).
fn replay(dir: &tempfile::TempDir) -> Box<dyn Scanner> {
    let path = dir.path().join("bench.mcap");
    if !path.exists() {
        let mut source = sim(FrameMode::Bits);
        let hello = reorient::scan::sim::SimConfig::default().hello();
        let mut writer =
            ScanRecorder::create(&path, false, &hello, Metadata::new()).expect("recording");
        for _ in 0..500 {
            writer
                .write_frame(&next_frame(source.as_mut()))
                .expect("frame");
        }
        writer.finish().expect("closed");
    }
    let config = ReplayConfig {
        path: path.to_string_lossy().into_owned(),
        speed: ReplaySpeed::AsFastAsPossible,
        looping: true,
    };
    let s = ReplayScanner::new(config, VirtualClock::new()).expect("replay");
    started(Box::new(s), 100, FrameMode::Bits)
}

/// The emulator serving on a pty until dropped.
struct Emulated {
    path: String,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Emulated {
    fn start() -> Self {
        let pty = open_pty().expect("a pty");
        let path = pty.path.clone();
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let config = EmulatorConfig {
            baud: 20_000_000,
            firmware: FirmwareConfig {
                max_rate_hz: 5000,
                boot_threshold: 27,
                ..FirmwareConfig::default()
            },
            ..EmulatorConfig::default()
        };
        let thread = std::thread::spawn(move || {
            let (mut device, _host) = (pty.device, pty.host_side);
            let mut emulator =
                Emulator::new(config, default_scene(config.layout)).expect("emulator");
            let _ = emulator.serve(&mut device, &flag);
        });
        Self {
            path,
            stop,
            thread: Some(thread),
        }
    }
}

impl Drop for Emulated {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn serial(device: &Emulated) -> Box<dyn Scanner> {
    let s = SerialScanner::new(SerialConfig::new(&device.path, 20_000_000));
    started(Box::new(s), 5000, FrameMode::Bits)
}

fn per_backend<M: Measurement>(group: &mut BenchmarkGroup<'_, M>, dir: &tempfile::TempDir) {
    group.throughput(Throughput::Elements(1));
    let backends: Vec<(&str, Box<dyn Scanner>)> = vec![
        ("sim_bits", sim(FrameMode::Bits)),
        ("sim_raw", sim(FrameMode::Raw)),
        ("parallel_sim_bits", parallel_sim()),
        ("replay_fast", replay(dir)),
    ];
    for (name, mut scanner) in backends {
        group.bench_function(name, |b| b.iter(|| black_box(next_frame(scanner.as_mut()))));
    }
    let device = Emulated::start();
    let mut scanner = serial(&device);
    group.bench_function("serial_bits", |b| {
        b.iter(|| black_box(next_frame(scanner.as_mut())))
    });
    drop(scanner);
}

fn frames(c: &mut Criterion<WallTime>) {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut group = c.benchmark_group("frames");
    per_backend(&mut group, &dir);
    group.finish();
}

fn cpu(c: &mut Criterion<ThreadCpu>) {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut group = c.benchmark_group("cpu");
    per_backend(&mut group, &dir);
    group.finish();
}

fn config<M: Measurement>(c: Criterion<M>) -> Criterion<M> {
    c.sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
}

criterion_group! {
    name = wall;
    config = config(Criterion::default());
    targets = frames
}
criterion_group! {
    name = thread_cpu_time;
    config = config(Criterion::default().with_measurement(ThreadCpu));
    targets = cpu
}
criterion_main!(wall, thread_cpu_time);
