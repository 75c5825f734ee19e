//! `reorient emulate board --pty`: the command prints a device path; the serial backend
//! opened on it configures and activates the board, moves an axis and reads it back.

use crate::common;
use std::io::{BufRead, BufReader};
use std::process::Stdio;
use std::time::{Duration, Instant};

use reorient::arm::board::serial::{SerialBoard, SerialConfig};
use reorient::arm::board::{Axis, AxisSet, Board, BoardLifecycle, BoardSetup, Trajectory};

#[test]
fn emulated_board_serves_the_serial_backend() {
    let mut child = common::reorient_command()
        .args(["emulate", "board", "--pty", "--duration", "5"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start reorient");
    let mut path = String::new();
    BufReader::new(child.stdout.take().expect("stdout"))
        .read_line(&mut path)
        .expect("the device path line");
    let path = path.trim().to_string();
    assert!(path.starts_with("/dev/"), "printed `{path}`");
    let port = serialport::new(&path, 1_000_000)
        .timeout(Duration::from_millis(2))
        .open()
        .expect("open the device path");
    let patient = SerialConfig {
        reply_timeout: Duration::from_millis(250),
        ..SerialConfig::default()
    };
    let mut host = SerialBoard::new(port, patient);
    host.configure(&BoardSetup::default()).unwrap();
    host.activate().unwrap();
    host.load_trajectory(Axis::Revolute, Trajectory::velocity(200_000, false))
        .unwrap();
    let t0 = Instant::now();
    host.start(AxisSet::BOTH).unwrap();
    while t0.elapsed() < Duration::from_millis(300) {
        host.ping().unwrap();
        host.listen(Duration::from_millis(20)).unwrap();
    }
    let position = host.read_real_position(Axis::Revolute).unwrap();
    let t = t0.elapsed().as_secs_f64();
    let _ = child.kill();
    let _ = child.wait();
    // Still ramping at the listing's acceleration word 20 (20/65536 counts/sample², about
    // 4,660 counts/s² at 256 µs): about ½·a·t² counts, backwards.
    let ramp = 0.5 * 20.0 / 65536.0 / (256e-6f64).powi(2) * t * t;
    let moved = -f64::from(position);
    assert!(
        moved > 0.5 * ramp && moved < 1.5 * ramp,
        "moved {moved} counts, ramp {ramp}"
    );
    assert_eq!(host.lifecycle(), BoardLifecycle::Active);
    assert_eq!(host.stats().retries, 0);
}

#[test]
fn bad_fault_spec_is_refused() {
    let out = common::reorient_command()
        .args(["emulate", "board", "--faults", "warp=1"])
        .output()
        .expect("run reorient");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--faults"));
    assert!(out.stdout.is_empty());
}
