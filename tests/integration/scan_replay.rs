//! The `replay` backend on MCAP recordings: a captured sim session (raw mode, noise and
//! creep on) replayed frame for frame — exactly as fast as possible, at the recorded
//! timing on a virtual clock (exact) and on the real clock (stated tolerance), at a speed
//! factor, looping —, a fixture of `fixtures/` (a `reorient run` recording, no device
//! stamps), a recording cut short (every frame of its whole chunks, then an error saying
//! so) and files that are not recordings with frames.

use crate::common;

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use common::mcap_chunk_offsets;
use reorient::record::replay::{ReplayConfig, ReplayScanner, ReplaySpeed};
use reorient::record::{Metadata, ScanRecorder, read_session};
use reorient::scan::runner::{RunEnd, RunOptions, spawn};
use reorient::scan::sim::{SimConfig, SimScanner, default_scene};
use reorient::scan::{
    Clock, Frame, RealClock, ScanError, ScanEvent, ScanSettings, Scanner, VirtualClock,
};
use reorient::telemetry::Telemetry;
use reorient_sensor::protocol::FrameMode;

/// Capture `n` frames of the default scene at `rate_hz` in raw mode into `path`.
fn capture(path: &Path, n: usize, rate_hz: u16) -> Vec<Frame> {
    let config = SimConfig::seeded(11);
    let mut sim = SimScanner::new(
        config,
        Box::new(default_scene(config.layout)),
        VirtualClock::new(),
    )
    .unwrap();
    let hello = sim.configure().unwrap();
    sim.activate(ScanSettings {
        rate_hz,
        mode: FrameMode::Raw,
        ..ScanSettings::default()
    })
    .unwrap();
    let mut writer = ScanRecorder::create(path, false, &hello, Metadata::new()).unwrap();
    let mut frames = Vec::new();
    while frames.len() < n {
        if let Some(ScanEvent::Frame(f)) = sim.next_event().unwrap() {
            writer.write_frame(&f).unwrap();
            frames.push(f);
        }
    }
    writer.finish().unwrap();
    frames
}

fn config(path: &Path) -> ReplayConfig {
    ReplayConfig {
        path: path.to_str().unwrap().into(),
        speed: ReplaySpeed::AsFastAsPossible,
        looping: false,
    }
}

fn replay<C: Clock>(path: &Path, speed: ReplaySpeed, looping: bool, clock: C) -> ReplayScanner<C> {
    let config = ReplayConfig {
        path: path.to_str().unwrap().into(),
        speed,
        looping,
    };
    let mut r = ReplayScanner::new(config, clock).unwrap();
    r.configure().unwrap();
    r.activate(ScanSettings::default()).unwrap();
    assert!(matches!(
        r.next_event(),
        Ok(Some(ScanEvent::Connected { .. }))
    ));
    r
}

/// Frames until the end (or `limit`), each with the clock time it was handed on.
fn play<C: Clock>(r: &mut ReplayScanner<C>, clock: &impl Clock, limit: usize) -> Vec<(Frame, f64)> {
    let mut out = Vec::new();
    while out.len() < limit {
        match r.next_event().unwrap() {
            Some(ScanEvent::Frame(f)) => out.push((f, clock.now_s())),
            Some(_) => {}
            None => break,
        }
    }
    out
}

#[test]
fn as_fast_as_possible_gives_the_same_frames_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.mcap");
    let recorded = capture(&path, 300, 500);
    let clock = VirtualClock::new();
    let mut r = replay(&path, ReplaySpeed::AsFastAsPossible, false, clock.clone());
    let got: Vec<Frame> = play(&mut r, &clock, usize::MAX)
        .into_iter()
        .map(|p| p.0)
        .collect();
    assert_eq!(got, recorded);
    // noise and creep make the frames differ from one another: the equality is real
    assert!(recorded.windows(2).any(|w| w[0].raw != w[1].raw));
    assert_eq!(clock.now_s(), 0.0);
}

#[test]
fn speed_one_on_a_virtual_clock_reproduces_the_recorded_timing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.mcap");
    let recorded = capture(&path, 200, 250);
    for factor in [1.0, 2.0, 0.5] {
        let clock = VirtualClock::new();
        clock.advance(3.0);
        let mut r = replay(&path, ReplaySpeed::Factor(factor), false, clock.clone());
        let got = play(&mut r, &clock, usize::MAX);
        assert_eq!(got.len(), recorded.len());
        for ((f, at), rec) in got.iter().zip(&recorded) {
            assert_eq!(f, rec);
            let expected = 3.0 + (rec.host_time_s - recorded[0].host_time_s) / factor;
            assert!(
                (at - expected).abs() < 1e-9,
                "factor {factor}: {at} vs {expected}"
            );
        }
    }
}

#[test]
fn speed_one_on_the_real_clock_is_within_the_stated_tolerance() {
    // 60 frames at 200 Hz: 0.295 s of recorded time. Tolerance: never more than 0.1 ms
    // early; late by less than 5 ms on average and 100 ms at worst (a shared 2-core
    // machine's scheduling: one run under load saw 22 ms once). Each frame is due at an
    // absolute time, so a late frame does not delay the ones after it.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.mcap");
    let recorded = capture(&path, 60, 200);
    let clock = RealClock::start();
    let mut r = replay(&path, ReplaySpeed::Factor(1.0), false, clock);
    let t0 = Instant::now();
    let mut errors = Vec::new();
    for rec in &recorded {
        match r.next_event().unwrap() {
            Some(ScanEvent::Frame(f)) => {
                assert_eq!(&f, rec);
                let expected = rec.host_time_s - recorded[0].host_time_s;
                errors.push(t0.elapsed().as_secs_f64() - expected);
            }
            other => panic!("expected a frame, got {other:?}"),
        }
    }
    let worst_late = errors.iter().cloned().fold(f64::MIN, f64::max);
    let worst_early = errors.iter().cloned().fold(f64::MAX, f64::min);
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    eprintln!(
        "replay at speed 1: timing error mean {:.3} ms, latest {:.3} ms, earliest {:.3} ms",
        mean * 1e3,
        worst_late * 1e3,
        worst_early * 1e3
    );
    assert!(worst_early > -1e-4, "{worst_early}");
    assert!(mean < 0.005, "{mean}");
    assert!(worst_late < 0.1, "{worst_late}");
}

#[test]
fn looping_starts_again_one_period_after_the_last_frame() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.mcap");
    let recorded = capture(&path, 10, 100);
    let clock = VirtualClock::new();
    let mut r = replay(&path, ReplaySpeed::Factor(1.0), true, clock.clone());
    let got = play(&mut r, &clock, 25);
    assert_eq!(got.len(), 25);
    for (k, (f, at)) in got.iter().enumerate() {
        assert_eq!(f, &recorded[k % 10]);
        // 10 ms apart throughout, across the loops
        assert!((at - k as f64 * 0.01).abs() < 1e-9, "{k}: {at}");
    }
}

#[test]
fn set_threshold_rethresholds_raw_frames() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.mcap");
    let recorded = capture(&path, 5, 100);
    let clock = VirtualClock::new();
    let mut r = replay(&path, ReplaySpeed::AsFastAsPossible, false, clock.clone());
    r.set_threshold(60).unwrap();
    let got = play(&mut r, &clock, usize::MAX);
    for ((f, _), rec) in got.iter().zip(&recorded) {
        assert_eq!(f.threshold, 60);
        let raw = rec.raw.as_ref().unwrap();
        assert_eq!(f.on_count(), raw.iter().filter(|&&l| l >= 60).count());
        assert!(f.on_count() < rec.on_count());
    }
}

#[test]
fn a_fixture_replays_to_its_recorded_frames() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/peg-straight.mcap");
    let session = read_session(&path).unwrap();
    let recorded: Vec<_> = session
        .records
        .iter()
        .filter_map(|r| match r {
            Telemetry::Frame(f) => Some(f.clone()),
            _ => None,
        })
        .collect();
    assert!(recorded.len() > 10, "{}", recorded.len());
    let clock = VirtualClock::new();
    let mut r = ReplayScanner::new(config(&path), clock.clone()).unwrap();
    let hello = r.configure().unwrap();
    // a `reorient run` recording has no Hello: the default firmware's, 44×44
    assert_eq!(
        hello,
        reorient_sensor::firmware::FirmwareConfig::default().hello(44, 44)
    );
    r.activate(ScanSettings::default()).unwrap();
    let got = play(&mut r, &clock, usize::MAX);
    assert_eq!(got.len(), recorded.len());
    for ((f, _), rec) in got.iter().zip(&recorded) {
        assert_eq!(
            (f.seq, f.host_time_s, f.threshold),
            (rec.seq, rec.t, rec.threshold)
        );
        // no device stamps: the stand-ins
        assert_eq!((f.device_seq, f.device_time_s), (rec.seq as u16, rec.t));
        assert_eq!(&f.raw, &rec.raw);
        let bits: Vec<u8> = (0..f.taxel_count()).map(|k| u8::from(f.is_on(k))).collect();
        assert_eq!(bits, rec.bits);
    }
    assert!(got.iter().any(|(f, _)| f.on_count() > 0));
}

#[test]
fn a_truncated_recording_yields_every_whole_chunk_then_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.mcap");
    // 300 raw frames at 100 Hz: several chunks (256 KiB or 1 s each)
    let recorded = capture(&path, 300, 100);
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let options = RunOptions {
        settings: ScanSettings::default(),
        capacity: 1000,
        max_frames: None,
    };
    let scanner = ReplayScanner::new(config(&path), VirtualClock::new()).unwrap();
    let (outcome, events) = spawn(scanner, options).wait_keeping_events().unwrap();
    let frames: Vec<&Frame> = events
        .iter()
        .filter_map(|e| match e {
            ScanEvent::Frame(f) => Some(f),
            _ => None,
        })
        .collect();
    // about half the frames, a prefix of the recording, exactly as recorded
    assert!(frames.len() > 60 && frames.len() < 240, "{}", frames.len());
    assert!(frames.iter().zip(&recorded).all(|(a, b)| *a == b));
    let reason = events
        .iter()
        .find_map(|e| match e {
            ScanEvent::Error(ScanError::Recording { reason, .. }) => Some(reason.clone()),
            _ => None,
        })
        .expect("a recording error");
    assert!(reason.contains("cut off"), "{reason}");
    assert!(
        reason.contains(&format!("played the {} frames recovered", frames.len())),
        "{reason}"
    );
    // the run ends on that error, reported once
    assert!(
        matches!(&outcome.end, RunEnd::Failed(ScanError::Recording { .. })),
        "{:?}",
        outcome.end
    );
    let errors = events
        .iter()
        .filter(|e| matches!(e, ScanEvent::Error(_)))
        .count();
    assert_eq!(errors, 1);
}

#[track_caller]
fn refused(path: &Path) -> ScanError {
    ReplayScanner::new(config(path), VirtualClock::new())
        .unwrap()
        .configure()
        .unwrap_err()
}

#[test]
fn bad_recordings_are_refused_at_configure() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.mcap");
    let err = refused(&missing);
    assert!(matches!(err, ScanError::NotFound { .. }), "{err}");

    let garbage = dir.path().join("garbage.mcap");
    std::fs::write(&garbage, b"\x00\xffnot json\n").unwrap();
    let err = refused(&garbage);
    assert!(err.to_string().contains("not an MCAP file"), "{err}");

    // the old interim format is refused as not MCAP
    let jsonl = dir.path().join("old.jsonl");
    std::fs::write(
        &jsonl,
        b"{\"format\":\"reorient-scan-fixture\",\"version\":1}\n",
    )
    .unwrap();
    let err = refused(&jsonl);
    assert!(err.to_string().contains("not an MCAP file"), "{err}");

    // MCAP from another program
    let foreign = dir.path().join("foreign.mcap");
    {
        let mut w = mcap::WriteOptions::new()
            .library("other-recorder 2.0")
            .create(std::io::BufWriter::new(
                std::fs::File::create(&foreign).unwrap(),
            ))
            .unwrap();
        let s = w.add_schema("sensor_msgs/Image", "ros2msg", b"").unwrap();
        w.add_channel(s, "/camera/image", "cdr", &BTreeMap::new())
            .unwrap();
        w.finish().unwrap();
    }
    let err = refused(&foreign);
    assert!(
        err.to_string().contains("not a reorient recording"),
        "{err}"
    );

    // a reorient recording without frames
    let empty = dir.path().join("empty.mcap");
    let hello = reorient_sensor::firmware::FirmwareConfig::default().hello(44, 44);
    ScanRecorder::create(&empty, false, &hello, Metadata::new())
        .unwrap()
        .finish()
        .unwrap();
    let err = refused(&empty);
    assert!(err.to_string().contains("no frames"), "{err}");

    // cut inside its one chunk of frames (20 frames: 0.19 s, about 110 kB before zstd)
    let cut = dir.path().join("cut.mcap");
    capture(&cut, 20, 100);
    let bytes = std::fs::read(&cut).unwrap();
    // Channels are declared with their first message: the frames' chunk is the first.
    let frames_chunk = mcap_chunk_offsets(&bytes)[0];
    std::fs::write(&cut, &bytes[..frames_chunk + 100]).unwrap();
    let err = refused(&cut);
    assert!(err.to_string().contains("no frames"), "{err}");
    assert!(err.to_string().contains("cut off"), "{err}");

    // a device that is not 44×44
    let small = dir.path().join("small.mcap");
    let hello = reorient_sensor::firmware::FirmwareConfig::default().hello(32, 32);
    let mut w = ScanRecorder::create(&small, false, &hello, Metadata::new()).unwrap();
    w.write_frame(&Frame {
        seq: 0,
        device_seq: 0,
        device_time_s: 0.0,
        host_time_s: 0.0,
        rows: 32,
        cols: 32,
        threshold: 27,
        bits: vec![0; 128],
        raw: None,
    })
    .unwrap();
    w.finish().unwrap();
    let err = refused(&small);
    assert!(
        matches!(err, ScanError::Dimensions { rows: 32, .. }),
        "{err}"
    );

    // recordings are never overwritten without force
    let again = ScanRecorder::create(&small, false, &hello, Metadata::new());
    assert!(matches!(
        again,
        Err(reorient::record::RecordingError::Exists { .. })
    ));
    assert!(ScanRecorder::create(&small, true, &hello, Metadata::new()).is_ok());

    let bad_speed = ReplayConfig {
        speed: ReplaySpeed::Factor(0.0),
        ..config(&small)
    };
    assert!(ReplayScanner::new(bad_speed, VirtualClock::new()).is_err());
}
