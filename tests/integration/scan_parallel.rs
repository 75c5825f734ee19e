//! The `parallel` backend: the firmware core run on the host over a digital port. Over the
//! simulated port it must give the very frames the `sim` backend gives for the same scene
//! and seed (noise and creep on); a port error mid-scan must be reported, the scan
//! discarded, and the port reopened; raw mode and a missing DAC are refused; the Linux
//! ports (features `gpio`, `ppdev`) give clear errors when the device is absent.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use reorient::scan::parallel::{DigitalPort, ParallelScanner, PortError, SimulatedPort};
use reorient::scan::sim::{SimConfig, SimScanner, default_scene};
use reorient::scan::{
    Frame, LifecycleState, ScanError, ScanEvent, ScanSettings, Scanner, VirtualClock,
};
use reorient_sensor::protocol::FrameMode;

fn simulated(seed: u64) -> ParallelScanner<SimulatedPort, VirtualClock> {
    let open = move || {
        let config = SimConfig::seeded(seed);
        SimulatedPort::new(config, Box::new(default_scene(config.layout)))
    };
    ParallelScanner::new(Box::new(open), VirtualClock::new())
}

fn sim(seed: u64) -> SimScanner<VirtualClock> {
    let config = SimConfig::seeded(seed);
    SimScanner::new(
        config,
        Box::new(default_scene(config.layout)),
        VirtualClock::new(),
    )
    .unwrap()
}

fn next_frame(s: &mut impl Scanner) -> Frame {
    loop {
        match s.next_event().unwrap() {
            Some(ScanEvent::Frame(f)) => return f,
            Some(_) => {}
            None => panic!("the source ended"),
        }
    }
}

#[test]
fn over_the_simulated_port_the_frames_equal_the_sim_backends() {
    let settings = ScanSettings {
        rate_hz: 2000,
        ..ScanSettings::default()
    };
    let (mut a, mut b) = (sim(5), simulated(5));
    for s in [&mut a as &mut dyn Scanner, &mut b] {
        s.configure().unwrap();
        s.activate(settings).unwrap();
    }
    let mut previous: Option<Frame> = None;
    let mut changes = 0;
    for k in 0..1200 {
        if k == 600 {
            // a threshold change reaches both from the next frame
            a.set_threshold(40).unwrap();
            b.set_threshold(40).unwrap();
        }
        let (fa, fb) = (next_frame(&mut a), next_frame(&mut b));
        assert!(fa.same_image(&fb), "frame {k} differs");
        assert_eq!(
            (fa.seq, fa.device_time_s, fa.host_time_s),
            (fb.seq, fb.device_time_s, fb.host_time_s),
            "frame {k}"
        );
        assert_eq!(fa.threshold, if k >= 600 { 40 } else { 27 });
        changes += usize::from(previous.is_some_and(|p| !p.same_image(&fa)));
        previous = Some(fa);
    }
    // the equality is not trivial: read noise and creep change the image frame to frame
    eprintln!("sim vs parallel: 1200 frames equal; the image changed {changes} times");
    assert!(changes > 100, "{changes}");
    let stats = b.stats();
    eprintln!(
        "parallel over the simulated port: {} frames, scan allows {:.0} frames/s (debug build)",
        stats.frames, stats.max_scan_rate_hz
    );
    assert!(stats.max_scan_rate_hz > 0.0);
}

#[test]
fn another_seed_gives_other_frames() {
    let settings = ScanSettings::default();
    let (mut a, mut b) = (simulated(1), simulated(2));
    for s in [&mut a, &mut b] {
        s.configure().unwrap();
        s.activate(settings).unwrap();
    }
    let differ = (0..50).any(|_| !next_frame(&mut a).same_image(&next_frame(&mut b)));
    assert!(differ);
}

#[test]
fn raw_mode_is_refused_on_a_digital_port() {
    let mut s = simulated(0);
    s.configure().unwrap();
    let raw = ScanSettings {
        mode: FrameMode::Raw,
        ..ScanSettings::default()
    };
    let err = s.activate(raw).unwrap_err();
    assert!(matches!(err, ScanError::Unsupported(_)), "{err}");
    assert!(err.to_string().contains("bit mode"), "{err}");
}

/// A port whose comparator read fails once, after `fail_at` line operations in total;
/// it has no threshold DAC.
struct FlakyPort {
    operations: Arc<AtomicU64>,
    fail_at: u64,
}

impl DigitalPort for FlakyPort {
    fn name(&self) -> &str {
        "flaky port"
    }
    fn write_row_address(&mut self, _row: u8) -> Result<(), PortError> {
        self.operations.fetch_add(1, Ordering::Relaxed);
        Ok(())
    }
    fn write_column_address(&mut self, _col: u8) -> Result<(), PortError> {
        self.operations.fetch_add(1, Ordering::Relaxed);
        Ok(())
    }
    fn read_comparator(&mut self) -> Result<bool, PortError> {
        let n = self.operations.fetch_add(1, Ordering::Relaxed);
        if n == self.fail_at {
            return Err(PortError::Io {
                port: "flaky port".into(),
                reason: "read failed".into(),
            });
        }
        // a checkerboard, so that a frame has content
        Ok(n.is_multiple_of(2))
    }
    fn has_threshold_dac(&self) -> bool {
        false
    }
    fn write_threshold(&mut self, _level: u8) -> Result<(), PortError> {
        Err(PortError::Unsupported {
            port: "flaky port".into(),
            reason: "no DAC".into(),
        })
    }
}

#[test]
fn a_port_error_mid_scan_discards_the_frame_and_the_port_is_reopened() {
    let operations = Arc::new(AtomicU64::new(0));
    let counter = Arc::clone(&operations);
    // a 44x44 bit-mode scan is 44 row writes + 1936 × (column write + read) = 3916
    // operations: fail in the middle of the third frame
    let open = move || {
        Ok(FlakyPort {
            operations: Arc::clone(&counter),
            fail_at: 2 * 3916 + 2000,
        })
    };
    let mut s = ParallelScanner::new(Box::new(open), VirtualClock::new());
    s.configure().unwrap();
    s.activate(ScanSettings::default()).unwrap();
    let mut events = Vec::new();
    while events
        .iter()
        .filter(|e| matches!(e, ScanEvent::Frame(_)))
        .count()
        < 5
    {
        if s.state() == LifecycleState::Error {
            s.recover().unwrap();
        }
        events.push(s.next_event().unwrap().unwrap());
    }
    let kinds: Vec<&str> = events
        .iter()
        .map(|e| match e {
            ScanEvent::Frame(_) => "frame",
            ScanEvent::Connected { reboot: false, .. } => "hello",
            ScanEvent::Connected { reboot: true, .. } => "reconnected",
            ScanEvent::Error(ScanError::Port { .. }) => "port error",
            _ => "other",
        })
        .collect();
    assert_eq!(
        kinds,
        [
            "hello",
            "frame",
            "frame",
            "port error",
            "reconnected",
            "frame",
            "frame",
            "frame"
        ]
    );
    let stats = s.stats();
    assert_eq!((stats.frames, stats.discarded, stats.reconnects), (5, 1, 1));
    // every frame handed on is a whole pattern: a row's reads all fall on operations of
    // one parity (89 operations a row), so rows alternate all on and all off; a frame cut
    // by the error would break it
    for e in &events {
        if let ScanEvent::Frame(f) = e {
            assert_eq!(f.on_count(), 22 * 44, "seq {}", f.seq);
            for row in 0..44 {
                let on = (0..44).filter(|c| f.is_on(row * 44 + c)).count();
                assert!(on == 0 || on == 44, "seq {} row {row}: {on}", f.seq);
            }
        }
    }
    // and a port without DAC lines cannot take a threshold
    let err = s.set_threshold(30).unwrap_err();
    assert!(err.to_string().contains("no threshold DAC"), "{err}");
}

#[cfg(feature = "gpio")]
#[test]
fn an_absent_gpio_chip_is_a_clear_error() {
    use reorient::scan::parallel::gpio::{GpioLines, GpioPort};
    let open = || GpioPort::open("gpiochip97", GpioLines::default());
    let mut s = ParallelScanner::new(Box::new(open), VirtualClock::new());
    let err = s.configure().unwrap_err();
    assert_eq!(
        err,
        ScanError::NotFound {
            path: "/dev/gpiochip97".into()
        }
    );
    assert_eq!(s.state(), LifecycleState::Unconfigured);
    // a file that is not a GPIO chip
    let err = GpioPort::open("/dev/null", GpioLines::default())
        .err()
        .unwrap();
    assert!(err.to_string().contains("/dev/null"), "{err}");
}

#[cfg(feature = "ppdev")]
#[test]
fn an_absent_parallel_port_is_a_clear_error() {
    use reorient::scan::parallel::ppdev::PpdevPort;
    let open = || PpdevPort::open("/dev/parport7");
    let mut s = ParallelScanner::new(Box::new(open), VirtualClock::new());
    let err = s.configure().unwrap_err();
    assert_eq!(
        err,
        ScanError::NotFound {
            path: "/dev/parport7".into()
        }
    );
    // a device that is not a parallel port refuses PPCLAIM
    let err = PpdevPort::open("/dev/null").err().unwrap();
    assert!(err.to_string().contains("PPCLAIM"), "{err}");
}
