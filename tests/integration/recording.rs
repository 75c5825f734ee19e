//! Recording and reading sessions: a recording reads back to the records published,
//! byte-identical for the same seed, never overwritten without `force`, recoverable when
//! cut off (at every 1/200 of a fixture, and by killing a recording child process), and
//! bad input — not MCAP, MCAP from another program, a missing channel, random or
//! corrupted bytes — gives a clear error and no panic. `replay --reprocess` of a fresh
//! recording reports no differences; the independent Python reader decodes it.

use crate::common;
use std::collections::BTreeMap;
use std::io::Cursor;
use std::process::Command;

use proptest::prelude::*;
use reorient::geometry::Pose;
use reorient::plan::Strategy;
use reorient::record::metadata::peg_sim_config;
use reorient::record::reprocess::reprocess;
use reorient::record::{
    Channel, Metadata, Recorder, RecordingError, SessionWriter, read_session, read_session_bytes,
};
use reorient::runtime::lockstep::PegSim;
use reorient::runtime::scenario::{Scenario, Sensing};
use reorient::scan::sim::SimConfig;
use reorient::telemetry::records::FrameRecord;
use reorient::telemetry::{Telemetry, TelemetryBus};

fn tactile_config() -> Scenario {
    let mut config = Scenario {
        sensing: Sensing::Tactile(SimConfig::seeded(11)),
        ..Scenario::default()
    };
    config.reorient.strategy = Strategy::OneStep;
    config.target = Pose::new(config.start.position.x + 3.0, config.start.position.y, 0.0);
    config
}

/// Run `config` with a recorder on it; the records published and the file's bytes.
fn record_run(config: Scenario, path: &std::path::Path) -> Vec<Telemetry> {
    let metadata = Metadata::new()
        .with_json("config", &peg_sim_config(&config))
        .unwrap();
    let recorder = Recorder::create(path, false, &metadata).unwrap();
    let mut sim = PegSim::new(config).unwrap();
    let handle = recorder.spawn(sim.telemetry.subscribe(1 << 18)).unwrap();
    let published = sim.telemetry.subscribe(1 << 18);
    sim.run();
    drop(sim);
    let summary = handle.wait().unwrap();
    let records: Vec<Telemetry> = published.receiver.try_iter().collect();
    assert_eq!(summary.records as usize, records.len());
    assert_eq!(summary.dropped, 0);
    records
}

#[test]
fn a_recording_reads_back_to_what_was_published_and_reprocesses_to_no_differences() {
    let dir = tempfile::tempdir().unwrap();
    for sensing in ["tactile", "ideal"] {
        let mut config = tactile_config();
        if sensing == "ideal" {
            config.sensing = Sensing::Ideal;
        }
        let path = dir.path().join(format!("{sensing}.mcap"));
        let published = record_run(config, &path);
        let session = read_session(&path).unwrap();
        assert_eq!(session.records, published, "{sensing}");
        assert!(session.truncation.is_none() && session.incomplete_frames == 0);
        assert_eq!(
            session.metadata.get("reorient").unwrap()["program"],
            "reorient"
        );
        assert_eq!(
            session.metadata.get("recorder").unwrap()["records"],
            published.len().to_string()
        );
        let report = reprocess(&session);
        assert!(
            report.differences.is_empty(),
            "{sensing}: {:?}",
            report.differences
        );
        assert!(report.cycles_compared > 30, "{sensing}: {report:?}");
        if sensing == "tactile" {
            assert!(report.poses_compared > 40);
        }
        // and through the command line
        let out = reorient(&["replay", path.to_str().unwrap(), "--reprocess", "--json"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(doc["differences"], serde_json::json!([]));
        assert_eq!(doc["cycles_compared"], report.cycles_compared);
    }
}

#[test]
fn what_was_never_recorded_is_not_compared_and_a_latched_plan_makes_a_mid_run_recording_whole() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    record_run(tactile_config(), &path);
    let whole = read_session(&path).unwrap();
    let frames = whole
        .records
        .iter()
        .filter(|r| matches!(r, Telemetry::Frame(_)))
        .count() as u64;
    // No pose records (as in a `scan` recording): every frame re-estimated, none a
    // difference.
    let mut no_poses = whole.clone();
    no_poses
        .records
        .retain(|r| !matches!(r, Telemetry::Pose(_)));
    let report = reprocess(&no_poses);
    assert!(report.differences.is_empty(), "{:?}", report.differences);
    assert_eq!(
        (report.poses_compared, report.poses_not_recorded),
        (0, frames)
    );
    // Begun mid-run: the records from the middle on. Without the plan, which was published
    // at the start, no cycle can be restated (skipped, not a difference); with it latched
    // first, as the dashboard's record key writes it, every cycle is compared.
    let plan = whole
        .records
        .iter()
        .find(|r| matches!(r, Telemetry::Plan(_)))
        .cloned()
        .expect("a plan");
    let middle = whole.records[whole.records.len() / 2].time();
    let mut mid_run = whole.clone();
    mid_run.records.retain(|r| r.time() > middle);
    let unlatched = reprocess(&mid_run);
    assert!(
        unlatched.differences.is_empty(),
        "{:?}",
        unlatched.differences
    );
    assert_eq!(unlatched.cycles_compared, 0);
    assert!(unlatched.cycles_skipped > 10, "{unlatched:?}");
    mid_run.records.insert(0, plan);
    let latched = reprocess(&mid_run);
    assert!(latched.differences.is_empty(), "{:?}", latched.differences);
    assert_eq!(
        latched.cycles_compared, unlatched.cycles_skipped,
        "{latched:?}"
    );
}

#[test]
fn the_same_seed_gives_byte_identical_files_and_no_file_is_overwritten_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.mcap"), dir.path().join("b.mcap"));
    record_run(tactile_config(), &a);
    record_run(tactile_config(), &b);
    let bytes = std::fs::read(&a).unwrap();
    assert_eq!(bytes, std::fs::read(&b).unwrap());
    let err = Recorder::create(&a, false, &Metadata::new()).err().unwrap();
    assert!(matches!(err, RecordingError::Exists { .. }), "{err}");
    assert!(err.to_string().contains("--force"));
    assert_eq!(std::fs::read(&a).unwrap(), bytes, "untouched");
    assert!(Recorder::create(&a, true, &Metadata::new()).is_ok());
}

#[test]
fn a_file_cut_anywhere_gives_back_its_whole_chunks() {
    let path = format!("{}/fixtures/table-line.mcap", env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(path).unwrap();
    let full = read_session_bytes(&bytes, "table-line").unwrap();
    let (mut recovered_min, mut recovered_max, mut lost_max) = (usize::MAX, 0, 0);
    let mut cuts = 0;
    for k in 1..200 {
        let cut = bytes.len() * k / 200;
        match read_session_bytes(&bytes[..cut], "cut") {
            Ok(s) => {
                let t = s.truncation.as_ref().expect("a cut file is reported cut");
                assert_eq!(t.valid_bytes + t.lost_bytes, cut as u64);
                // What comes back is the start of the recording, record for record.
                assert_eq!(
                    s.records[..],
                    full.records[..s.records.len()],
                    "cut at {cut}"
                );
                let share = 100 * s.records.len() / full.records.len();
                recovered_min = recovered_min.min(share);
                recovered_max = recovered_max.max(share);
                lost_max = lost_max.max(t.lost_bytes);
                cuts += 1;
            }
            Err(e) => assert!(
                matches!(
                    e,
                    RecordingError::NothingRecovered { .. } | RecordingError::NotMcap { .. }
                ),
                "cut at {cut}: {e}"
            ),
        }
    }
    eprintln!(
        "{cuts} of 199 cuts readable; recovered {recovered_min}%..{recovered_max}% of the records; \
         at most {lost_max} bytes lost after the last whole chunk"
    );
    assert!(cuts >= 190);
    // A chunk spans at most a second of the recording's 20 s: a cut at 99.5 % of the file
    // keeps nearly everything.
    assert!(recovered_max >= 90);
}

/// The child's side of the kill test: record frames until killed.
#[test]
fn recording_child() {
    let Ok(path) = std::env::var("REORIENT_RECORDING_CHILD") else {
        return;
    };
    let recorder = Recorder::create(&path, false, &Metadata::new()).unwrap();
    let mut bus = TelemetryBus::new();
    let _handle = recorder.spawn(bus.subscribe(1 << 16)).unwrap();
    for seq in 0u64.. {
        let on = (seq % 1936) as usize;
        let mut bits = vec![0u8; 1936];
        bits[on] = 1;
        bus.publish(&Telemetry::Frame(FrameRecord {
            t: seq as f64 * 0.01,
            seq,
            rows: 44,
            cols: 44,
            threshold: 27,
            bits,
            raw: Some((0..1936).map(|k| ((k as u64 + seq) % 251) as u8).collect()),
        }));
        if seq % 64 == 0 {
            // Let the recorder keep up: the test is of the file, not of dropping.
            std::thread::yield_now();
        }
    }
}

#[test]
fn a_recording_process_killed_mid_write_leaves_a_readable_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("killed.mcap");
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "recording::recording_child",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("REORIENT_RECORDING_CHILD", &path)
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait for a few chunks on disk (a bounded wait on the file, not a timed assertion).
    let mut size = 0;
    for _ in 0..6000 {
        size = std::fs::metadata(&path).map_or(0, |m| m.len());
        if size > 400_000 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(size > 400_000, "the child wrote {size} bytes");
    let session = read_session(&path).unwrap();
    let frames: Vec<&FrameRecord> = session
        .records
        .iter()
        .map(|r| match r {
            Telemetry::Frame(f) => f,
            other => panic!("{other:?}"),
        })
        .collect();
    let t = session
        .truncation
        .as_ref()
        .expect("a killed recording has no footer");
    eprintln!(
        "killed at {} bytes: {} frames recovered from {} chunks, {} bytes lost: {}",
        std::fs::metadata(&path).unwrap().len(),
        frames.len(),
        t.chunks,
        t.lost_bytes,
        t.reason
    );
    assert!(frames.len() > 100);
    // Every frame recovered is whole, and they are the first ones, in order.
    for (k, f) in frames.iter().enumerate() {
        assert_eq!(f.seq, k as u64);
        assert_eq!(f.bits.iter().position(|&b| b == 1), Some(k % 1936));
        assert_eq!(f.raw.as_ref().unwrap()[0], (k % 251) as u8);
    }
}

/// An MCAP written by "another program": these channels, JSON messages.
fn foreign_mcap(channels: &[(&str, &str)]) -> Vec<u8> {
    let mut out = Cursor::new(Vec::new());
    {
        let mut w = mcap::WriteOptions::new()
            .library("other-recorder 2.0")
            .create(&mut out)
            .unwrap();
        for (k, (topic, schema)) in channels.iter().enumerate() {
            let s = w.add_schema(schema, "jsonschema", b"{}").unwrap();
            let c = w.add_channel(s, topic, "json", &BTreeMap::new()).unwrap();
            let header = mcap::records::MessageHeader {
                channel_id: c,
                sequence: k as u32,
                log_time: 1000,
                publish_time: 1000,
            };
            w.write_to_known_channel(&header, b"{\"x\":1}").unwrap();
        }
        w.finish().unwrap();
    }
    out.into_inner()
}

#[test]
fn bad_input_gets_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let err = |bytes: &[u8]| read_session_bytes(bytes, "in.mcap").unwrap_err();

    let e = err(b"{\"format\":\"reorient-scan-fixture\"}\n");
    assert!(matches!(e, RecordingError::NotMcap { .. }), "{e}");
    assert!(e.to_string().contains("in.mcap: not an MCAP file"), "{e}");
    assert!(err(b"").to_string().contains("empty"));

    let other = foreign_mcap(&[
        ("/camera/image", "sensor_msgs/Image"),
        ("/imu", "foxglove.Imu"),
    ]);
    let e = err(&other);
    assert!(matches!(e, RecordingError::NotReorient { .. }), "{e}");
    let text = e.to_string();
    assert!(
        text.contains("not a reorient recording") && text.contains("other-recorder 2.0"),
        "{text}"
    );
    assert!(text.contains("/camera/image (sensor_msgs/Image)"), "{text}");

    // Ours, less one channel.
    let ours: Vec<(&str, &str)> = Channel::ALL
        .iter()
        .filter(|c| **c != Channel::Bits)
        .map(|c| (c.topic(), c.schema_name()))
        .collect();
    let e = err(&foreign_mcap(&ours));
    assert!(matches!(e, RecordingError::MissingChannel { .. }), "{e}");
    assert!(
        e.to_string()
            .contains("no channel /tactile/bits (foxglove.RawImage)"),
        "{e}"
    );

    // Cut before the first chunk: only the magic and part of the header.
    let mut session = Cursor::new(Vec::new());
    let w = SessionWriter::new(&mut session, &Metadata::new(), "x").unwrap();
    w.finish(0).unwrap();
    let whole = session.into_inner();
    let e = err(&whole[..30]);
    assert!(matches!(e, RecordingError::NothingRecovered { .. }), "{e}");
    assert!(e.to_string().contains("cut off"), "{e}");

    // A message that does not decode, in a chunk that is whole.
    let mut bad = Cursor::new(Vec::new());
    {
        let mut w = mcap::WriteOptions::new().create(&mut bad).unwrap();
        let mut pose = 0;
        for c in Channel::ALL {
            let s = w.add_schema(c.schema_name(), "jsonschema", b"{}").unwrap();
            let id = w
                .add_channel(s, c.topic(), "json", &BTreeMap::new())
                .unwrap();
            if c == Channel::Pose {
                pose = id;
            }
        }
        let header = mcap::records::MessageHeader {
            channel_id: pose,
            sequence: 0,
            log_time: 5,
            publish_time: 5,
        };
        w.write_to_known_channel(&header, b"{\"t\":\"soon\"}")
            .unwrap();
        w.finish().unwrap();
    }
    let e = err(&bad.into_inner());
    assert!(matches!(e, RecordingError::BadMessage { .. }), "{e}");
    assert!(e.to_string().contains("/tactile/pose"), "{e}");

    // The command line: exit status 2 and the message, for each.
    let missing = dir.path().join("absent.mcap");
    let text_file = dir.path().join("notes.mcap");
    std::fs::write(&text_file, "hello").unwrap();
    let foreign = dir.path().join("foreign.mcap");
    std::fs::write(&foreign, &other).unwrap();
    for (file, says) in [
        (&missing, "no such file"),
        (&text_file, "not an MCAP file"),
        (&foreign, "not a reorient recording"),
    ] {
        let out = reorient(&["replay", file.to_str().unwrap(), "--headless"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.contains(says) && !stderr.contains("panicked"),
            "{stderr}"
        );
    }
}

#[test]
fn the_interactive_replay_needs_a_terminal_and_says_so() {
    // Without --headless the replay opens the dashboard's replay view; a test's output
    // is no terminal, which gets a clear error rather than garbage or a panic.
    let file = format!("{}/fixtures/peg-straight.mcap", env!("CARGO_MANIFEST_DIR"));
    let mut child = common::reorient_command();
    child.args(["replay", &file]);
    // In a session of its own the child has no controlling terminal (no /dev/tty), even
    // when the tests run from one.
    // SAFETY: setsid is async-signal-safe and touches no memory of the parent.
    unsafe {
        std::os::unix::process::CommandExt::pre_exec(&mut child, || {
            if libc::setsid() < 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let out = child.output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr.contains("terminal") && !stderr.contains("panicked"),
        "{stderr}"
    );
    let out = reorient(&["replay", &file, "--headless", "--json", "--speed", "2"]);
    assert!(out.status.success());
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["records"]["frame"], doc["records"]["pose"]);
    assert!(doc["stop"].as_str().unwrap().starts_with("target reached"));
    let span = doc["end_s"].as_f64().unwrap() - doc["start_s"].as_f64().unwrap();
    assert!((doc["replay_s"].as_f64().unwrap() - span / 2.0).abs() < 1e-12);
}

#[test]
fn the_python_mcap_reader_decodes_a_recording() {
    let ok = Command::new("python3")
        .args(["-c", "import mcap"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        eprintln!("python3 with the mcap package is not installed here (CI installs it): skipped");
        return;
    }
    let root = env!("CARGO_MANIFEST_DIR");
    for name in ["peg-arc.mcap", "creep-hold.mcap"] {
        let file = format!("{root}/fixtures/{name}");
        let out = Command::new("python3")
            .args([&format!("{root}/scripts/read_mcap.py"), &file, "--json"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(doc["errors"], serde_json::json!([]));
        let session = read_session(&file).unwrap();
        for c in &session.channels {
            let listed = doc["channels"]
                .as_array()
                .unwrap()
                .iter()
                .any(|x| x["topic"] == c.topic.as_str() && x["schema"] == c.schema.as_str());
            assert!(listed, "{name}: {} ({})", c.topic, c.schema);
            let n = doc["topics"][&c.topic]["messages"].as_u64().unwrap_or(0);
            assert_eq!(n, c.messages, "{name}: {}", c.topic);
        }
        assert_eq!(doc["metadata"]["reorient"]["program"], "reorient");
    }
}

fn reorient(args: &[&str]) -> std::process::Output {
    common::reorient_command().args(args).output().unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..4096)) {
        let _ = read_session_bytes(&bytes, "random");
        let mut with_magic = mcap::MAGIC.to_vec();
        with_magic.extend(&bytes);
        let _ = read_session_bytes(&with_magic, "random");
    }

    #[test]
    fn corrupted_recordings_never_panic(
        flips in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8)
    ) {
        let path = format!("{}/fixtures/peg-3step.mcap", env!("CARGO_MANIFEST_DIR"));
        let mut bytes = std::fs::read(path).unwrap();
        for (at, value) in flips {
            let k = at.index(bytes.len());
            bytes[k] ^= value | 1;
        }
        let _ = read_session_bytes(&bytes, "corrupted");
    }
}
