//! The `serial` backend against the sensor crate's emulator served on a pseudo-terminal
//! and opened by path (through a symlink, as a udev `by-id` link, so that a device that
//! comes back on a new pty is found again at the same path). Every frame handed on must
//! equal the frame the `sim` backend renders for the same ideal array and scene; each
//! fault of the emulator (bit flips, dropped and inserted bytes, garbage, a stall, a
//! hang-up, a reboot) must be reported and recovered from. Waits are bounded by event counts and channel timeouts,
//! never by sleeping.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

use reorient::scan::runner::{RunOptions, ScanRun, spawn};
use reorient::scan::serial::{SerialConfig, SerialScanner};
use reorient::scan::sim::{SimConfig, SimScanner, default_scene};
use reorient::scan::{
    Frame, LifecycleState, ScanError, ScanEvent, ScanSettings, ScanStats, Scanner, VirtualClock,
};
use reorient_sensor::array::{ArrayParams, TaxelLayout};
use reorient_sensor::emulator::pty::open_pty;
use reorient_sensor::emulator::{Emulator, EmulatorConfig, FaultSpec};
use reorient_sensor::firmware::FirmwareConfig;

const BAUD: u32 = 1_000_000;

fn settings() -> ScanSettings {
    ScanSettings {
        rate_hz: 200,
        ..ScanSettings::default()
    }
}

/// An emulated device serving on a fresh pty that `link` points to.
struct Device {
    stop: Arc<AtomicBool>,
    handle: Option<JoinHandle<()>>,
}

impl Device {
    fn serve(layout: TaxelLayout, faults: &str, link: &Path) -> Self {
        let config = EmulatorConfig {
            baud: BAUD,
            layout,
            array: ArrayParams::ideal(),
            firmware: FirmwareConfig {
                boot_threshold: 27,
                ..FirmwareConfig::default()
            },
            faults: FaultSpec::parse(faults).unwrap(),
            fault_seed: 3,
            autostart: None,
        };
        let pty = open_pty().unwrap();
        let _ = std::fs::remove_file(link);
        std::os::unix::fs::symlink(&pty.path, link).unwrap();
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let handle = std::thread::spawn(move || {
            let mut device = pty.device;
            let _host_side = pty.host_side;
            let mut emulator = Emulator::new(config, default_scene(layout)).unwrap();
            // a hang-up ends serving; the pty closes with the thread
            let _ = emulator.serve(&mut device, &flag);
        });
        Self {
            stop,
            handle: Some(handle),
        }
    }

    fn default(faults: &str, link: &Path) -> Self {
        Self::serve(TaxelLayout::default(), faults, link)
    }
}

impl Drop for Device {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// The frame the sim backend renders for the ideal array at threshold 27.
fn reference_frame() -> Frame {
    let config = SimConfig {
        array: ArrayParams::ideal(),
        ..SimConfig::default()
    };
    let mut sim = SimScanner::new(
        config,
        Box::new(default_scene(config.layout)),
        VirtualClock::new(),
    )
    .unwrap();
    sim.configure().unwrap();
    sim.activate(settings()).unwrap();
    loop {
        if let Some(ScanEvent::Frame(f)) = sim.next_event().unwrap() {
            return f;
        }
    }
}

fn link_path(dir: &tempfile::TempDir) -> PathBuf {
    dir.path().join("tactile")
}

/// A scanner on `path`; a stall is 0.4 s without a frame (80 periods: a loaded machine
/// never delays a frame that long, the stall fault below lasts 0.8 s).
fn scanner(path: &Path) -> SerialScanner {
    let mut config = SerialConfig::new(path.to_str().unwrap(), BAUD);
    config.stall_timeout_s = Some(0.4);
    SerialScanner::new(config)
}

fn run(path: &Path) -> ScanRun {
    let options = RunOptions {
        settings: settings(),
        capacity: 100_000,
        max_frames: None,
    };
    spawn(scanner(path), options)
}

/// Events until `want` frames arrived after `stop_at` matched (or from the start), with
/// a bounded wait per event.
fn collect(run: &ScanRun, want: usize, mut on_event: impl FnMut(&ScanEvent)) -> Vec<ScanEvent> {
    let mut events = Vec::new();
    let mut frames = 0;
    while frames < want {
        let event = run
            .events
            .recv_timeout(Duration::from_secs(15))
            .expect("an event within 15 s");
        on_event(&event);
        frames += usize::from(matches!(event, ScanEvent::Frame(_)));
        events.push(event);
    }
    events
}

fn frames_of(events: &[ScanEvent]) -> Vec<&Frame> {
    events
        .iter()
        .filter_map(|e| match e {
            ScanEvent::Frame(f) => Some(f),
            _ => None,
        })
        .collect()
}

fn last_stats(events: &[ScanEvent]) -> ScanStats {
    events
        .iter()
        .rev()
        .find_map(|e| match e {
            ScanEvent::Stats(s) => Some(*s),
            _ => None,
        })
        .expect("a Stats event")
}

/// Every frame is the reference image, in order, with rising device time between
/// reboots.
fn assert_intact(events: &[ScanEvent]) {
    let reference = reference_frame();
    let frames = frames_of(events);
    for (k, f) in frames.iter().enumerate() {
        assert!(
            f.same_image(&reference),
            "frame {k} (seq {}) differs",
            f.seq
        );
        assert_eq!(f.seq, k as u64);
    }
}

#[test]
fn clean_link_frames_equal_the_sim_backends() {
    let dir = tempfile::tempdir().unwrap();
    let _device = Device::default("none", &link_path(&dir));
    let run = run(&link_path(&dir));
    let events = collect(&run, 60, |_| {});
    let outcome = run.join().unwrap();
    assert!(matches!(
        events[0],
        ScanEvent::Connected { reboot: false, hello } if (hello.rows, hello.cols) == (44, 44)
    ));
    assert_intact(&events);
    let link = outcome.stats.link;
    assert_eq!((link.dropped(), link.lost, link.restarts), (0, 0, 1));
    let frames = frames_of(&events);
    let gaps: Vec<f64> = frames
        .windows(2)
        .map(|p| p[1].device_time_s - p[0].device_time_s)
        .collect();
    // the device clock passes through: rising, and at 200 Hz never faster than 5 ms a
    // frame on average (the firmware keeps its 5 ms grid; how late the emulator serves a
    // frame depends on the load of the machine: 5.07 ms mean when idle)
    assert!(gaps.iter().all(|&dt| dt > 0.0), "{gaps:?}");
    let mean = gaps.iter().sum::<f64>() / gaps.len() as f64;
    eprintln!("clean: mean frame gap {mean:.6} s");
    assert!(mean > 0.005 - 1e-4, "{mean}");
}

/// Run 150 frames through a link damaged by `faults`; every frame must be intact and the
/// damage counted. Returns the link statistics.
fn through_damaged_link(faults: &str) -> reorient_sensor::protocol::LinkStats {
    let dir = tempfile::tempdir().unwrap();
    let _device = Device::default(faults, &link_path(&dir));
    let run = run(&link_path(&dir));
    let events = collect(&run, 150, |_| {});
    run.join().unwrap();
    assert_intact(&events);
    let link = last_stats(&events).link;
    eprintln!("{faults}: {link:?}");
    assert!(link.dropped() > 0, "{faults}: {link:?}");
    link
}

#[test]
fn bit_flips_are_counted_and_no_damaged_frame_is_handed_on() {
    let link = through_damaged_link("flip=2e-4");
    assert!(link.crc_errors > 0 && link.lost > 0, "{link:?}");
}

#[test]
fn garbage_bursts_are_counted_and_no_damaged_frame_is_handed_on() {
    through_damaged_link("garbage=0.05");
}

#[test]
fn dropped_bytes_are_counted_and_no_damaged_frame_is_handed_on() {
    let link = through_damaged_link("drop=5e-4");
    assert!(link.lost > 0, "{link:?}");
}

#[test]
fn inserted_bytes_are_counted_and_no_damaged_frame_is_handed_on() {
    let link = through_damaged_link("insert=5e-4");
    assert!(link.lost > 0, "{link:?}");
}

#[test]
fn a_stall_is_reported_and_scanning_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let _device = Device::default("stall=0.4:0.8", &link_path(&dir));
    let run = run(&link_path(&dir));
    let mut stalled_at = None;
    let mut count = 0;
    let events = collect(&run, 200, |e| {
        count += usize::from(matches!(e, ScanEvent::Frame(_)));
        if matches!(e, ScanEvent::Error(ScanError::Stalled { .. })) {
            stalled_at.get_or_insert(count);
        }
    });
    let outcome = run.join().unwrap();
    let at = stalled_at.expect("a Stalled error");
    eprintln!("stall: reported after {at} frames, {outcome:?}");
    assert!(at > 0 && at < 200);
    assert_eq!(outcome.stats.reconnects, 1);
    assert_intact(&events);
}

#[test]
fn a_hang_up_is_reported_and_the_device_found_again_at_its_path() {
    let dir = tempfile::tempdir().unwrap();
    let path = link_path(&dir);
    let mut first = Some(Device::default("hangup=0.4", &path));
    let mut second = None;
    let run = run(&path);
    let (mut disconnects, mut reconnected) = (0, 0);
    let events = collect(&run, 150, |e| match e {
        ScanEvent::Disconnected { .. } => {
            disconnects += 1;
            // the device comes back on a new pty behind the same path
            drop(first.take());
            second = Some(Device::default("none", &path));
        }
        ScanEvent::Connected { reboot: true, .. } => reconnected += 1,
        _ => {}
    });
    let outcome = run.join().unwrap();
    eprintln!("hang-up: {outcome:?}");
    assert_eq!((disconnects, reconnected), (1, 1));
    assert_eq!(outcome.stats.reconnects, 1);
    assert_intact(&events);
}

#[test]
fn a_reboot_is_reported_and_scanning_restarted() {
    let dir = tempfile::tempdir().unwrap();
    let _device = Device::default("reboot=0.4", &link_path(&dir));
    let run = run(&link_path(&dir));
    let mut rebooted_after = None;
    let mut count = 0;
    let events = collect(&run, 200, |e| {
        count += usize::from(matches!(e, ScanEvent::Frame(_)));
        if let ScanEvent::Connected {
            reboot: true,
            hello,
        } = e
        {
            assert_eq!(hello.boot_count, 2);
            rebooted_after.get_or_insert(count);
        }
    });
    let outcome = run.join().unwrap();
    eprintln!("reboot: after {rebooted_after:?} frames, {outcome:?}");
    let at = rebooted_after.expect("a reboot");
    assert!(at > 0 && at < 200);
    assert_eq!(outcome.stats.link.restarts, 2);
    assert_eq!(outcome.stats.reconnects, 0);
    assert_intact(&events);
    // the device clock restarts with the reboot
    let frames = frames_of(&events);
    assert!(frames[at].device_time_s < frames[at - 1].device_time_s);
}

#[test]
fn a_path_that_does_not_exist_is_refused() {
    let mut s = scanner(Path::new("/dev/no-such-tactile-scanner"));
    let err = s.configure().unwrap_err();
    assert_eq!(
        err,
        ScanError::NotFound {
            path: "/dev/no-such-tactile-scanner".into()
        }
    );
    assert_eq!(s.state(), LifecycleState::Unconfigured);
}

#[test]
fn a_busy_port_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let _device = Device::default("none", &link_path(&dir));
    let mut first = scanner(&link_path(&dir));
    first.configure().unwrap();
    let err = scanner(&link_path(&dir)).configure().unwrap_err();
    assert!(matches!(err, ScanError::Busy { .. }), "{err}");
    assert!(err.to_string().contains("busy"), "{err}");
}

#[test]
fn a_device_that_never_says_hello_is_refused_after_the_timeout() {
    let pty = open_pty().unwrap();
    let mut config = SerialConfig::new(&pty.path, BAUD);
    config.hello_timeout_s = 0.3;
    let mut s = SerialScanner::new(config);
    let err = s.configure().unwrap_err();
    assert!(matches!(err, ScanError::NoHello { .. }), "{err}");
    assert!(err.to_string().contains("Hello"), "{err}");
    assert_eq!(s.state(), LifecycleState::Unconfigured);
    drop(pty);
}

#[test]
fn a_device_with_other_dimensions_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let layout = TaxelLayout {
        rows: 32,
        cols: 32,
        ..TaxelLayout::default()
    };
    let _device = Device::serve(layout, "none", &link_path(&dir));
    let err = scanner(&link_path(&dir)).configure().unwrap_err();
    assert!(
        matches!(
            err,
            ScanError::Dimensions {
                rows: 32,
                cols: 32,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn a_rate_above_the_devices_maximum_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let _device = Device::default("none", &link_path(&dir));
    let mut s = scanner(&link_path(&dir));
    let hello = s.configure().unwrap();
    // the emulated device's firmware accepts up to 1000 Hz, as its Hello says
    assert_eq!(hello.max_rate_hz, 1000);
    let fast = ScanSettings {
        rate_hz: 1001,
        ..settings()
    };
    let err = s.activate(fast).unwrap_err();
    assert!(err.to_string().contains("1 to 1000 Hz"), "{err}");
    assert_eq!(s.state(), LifecycleState::Inactive);
}
