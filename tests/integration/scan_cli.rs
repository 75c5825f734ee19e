//! `reorient scan`: statistics of each backend as one JSON
//! document, a recording replayed to the same statistics, a serial emulator end to end,
//! and clear refusals of bad input.

use crate::common;

use std::io::{BufRead, BufReader};
use std::process::Stdio;

use common::{assert_refused, mcap_chunk_offsets, number, reorient, reorient_json};

#[test]
fn sim_statistics_show_the_peg_at_the_asked_rate() {
    let doc = reorient_json("scan --frames 40 --rate 200 --seed 3 --json");
    assert_eq!(doc["frames"], 40);
    assert_eq!(doc["sensor"], "sim");
    assert_eq!(doc["device"]["rows"], 44);
    // the peg's footprint at threshold 27: more than the 245 fully covered taxels, fewer
    // than the 330 it touches (tests/scan_sim.rs checks taxel by taxel)
    let on = number(&doc, "taxels_on_mean");
    assert!(on > 200.0 && on < 330.0, "{on}");
    assert_eq!(doc["errors"].as_array().map(Vec::len), Some(0));
    assert!(doc["stopped_by"].is_null());
}

#[test]
fn a_recording_replays_to_the_same_statistics() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.mcap");
    let path = file.to_str().unwrap();
    let live = reorient_json(&format!(
        "scan --sensor parallel:sim --frames 30 --rate 500 --record {path} --json"
    ));
    assert!(number(&live, "max_scan_rate_hz") > 0.0);
    let replayed = reorient_json(&format!(
        "scan --sensor replay:{path} --fast --frames 100 --json"
    ));
    assert_eq!(replayed["frames"], 30);
    for key in [
        "taxels_on_mean",
        "taxels_on_min",
        "taxels_on_max",
        "seconds",
        "rate_hz",
    ] {
        assert_eq!(replayed[key], live[key], "{key}");
    }
    // never overwrite a recording, unless --force
    assert_refused(
        &format!("scan --frames 5 --record {path}"),
        "never overwritten",
    );
    let copy = dir.path().join("copy.mcap");
    std::fs::copy(&file, &copy).unwrap();
    let forced = reorient_json(&format!(
        "scan --frames 5 --record {} --force --json",
        copy.display()
    ));
    assert_eq!(forced["frames"], 5);
    let again = reorient_json(&format!(
        "scan --sensor replay:{} --fast --json",
        copy.display()
    ));
    assert_eq!(again["frames"], 5);
    // cut off in its last chunk, as by a crash: the frames of the whole chunks are
    // counted, then exit 2 saying it was cut off (300 frames: chunks of 256 KiB)
    let long = dir.path().join("long.mcap");
    let long = long.to_str().unwrap();
    reorient_json(&format!(
        "scan --sensor parallel:sim --frames 300 --rate 1000 --record {long} --json"
    ));
    let bytes = std::fs::read(long).unwrap();
    let chunks = mcap_chunk_offsets(&bytes);
    assert!(chunks.len() > 2, "{chunks:?}");
    std::fs::write(long, &bytes[..chunks[chunks.len() - 1] + 100]).unwrap();
    let out = reorient(&format!(
        "scan --sensor replay:{long} --fast --frames 1000 --json"
    ));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let stopped = doc["stopped_by"].as_str().unwrap_or_default();
    assert_eq!(out.status.code(), Some(2), "{doc}");
    assert!(stopped.contains("cut off"), "{stopped}");
    let frames = doc["frames"].as_u64().unwrap();
    assert!(frames > 0 && frames < 300, "{doc}");
    assert!(
        stopped.contains(&format!("played the {frames} frames recovered")),
        "{stopped}"
    );
}

/// A raw session recorded by `scan --record` and re-recorded from its replay by `scan
/// --sensor replay:… --record`: the second recording replays to the same frames as the
/// first (bits, raw levels, sequence numbers, device stamps and host times), so the
/// recording keeps everything a scanner delivers.
#[test]
fn scan_record_keeps_every_frame_exactly() {
    use reorient::record::replay::read_recording;
    let dir = tempfile::tempdir().unwrap();
    let first = dir.path().join("first.mcap");
    let second = dir.path().join("second.mcap");
    let (first, second) = (first.to_str().unwrap(), second.to_str().unwrap());
    let live = reorient_json(&format!(
        "scan --mode raw --frames 40 --rate 200 --seed 4 --record {first} --json"
    ));
    assert_eq!(live["frames"], 40);
    let recorded = read_recording(first).unwrap();
    assert_eq!(recorded.frames.len(), 40);
    assert!(recorded.truncation.is_none());
    assert!(recorded.frames.iter().all(|f| f.raw.is_some()));
    assert_eq!(
        recorded.frames.iter().map(|f| f.seq).collect::<Vec<_>>(),
        (0..40).collect::<Vec<_>>()
    );
    // the device's own stamps, not the stand-ins
    assert!(
        recorded
            .frames
            .iter()
            .any(|f| f.device_time_s != f.host_time_s)
    );
    assert_eq!(recorded.hello.rows, 44);
    reorient_json(&format!(
        "scan --sensor replay:{first} --fast --frames 40 --record {second} --json"
    ));
    let replayed = read_recording(second).unwrap();
    assert_eq!(replayed, recorded);
    // it is an ordinary session too: the channels with their schema names
    let session = reorient::record::read_session(first).unwrap();
    let topics: Vec<(&str, &str)> = session
        .channels
        .iter()
        .map(|c| (c.topic.as_str(), c.schema.as_str()))
        .collect();
    for expected in [
        ("/tactile/frame", "reorient.Frame"),
        ("/tactile/bits", "foxglove.RawImage"),
        ("/tactile/raw", "foxglove.RawImage"),
        ("/tactile/device", "reorient.DeviceStamp"),
    ] {
        assert!(topics.contains(&expected), "{topics:?}");
    }
    assert_eq!(
        session.metadata.json("device").unwrap()["rows"],
        serde_json::json!(44)
    );
    assert_eq!(session.metadata.json("config").unwrap()["mode"], "raw");
}

#[test]
fn serial_end_to_end_against_the_emulator() {
    let mut child = common::reorient_command()
        .args([
            "emulate",
            "sensor",
            "--pty",
            "--baud",
            "1000000",
            "--duration",
            "20",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut path = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut path)
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let recording = dir.path().join("serial.mcap");
    let recording = recording.to_str().unwrap();
    let doc = reorient_json(&format!(
        "scan --sensor serial:{}@1000000 --frames 30 --rate 100 --record {recording} --json",
        path.trim()
    ));
    let _ = child.kill();
    let _ = child.wait();
    // the captured serial session replays to the same statistics
    let replayed = reorient_json(&format!("scan --sensor replay:{recording} --fast --json"));
    for key in [
        "frames",
        "taxels_on_mean",
        "taxels_on_min",
        "taxels_on_max",
        "seconds",
    ] {
        assert_eq!(replayed[key], doc[key], "{key}");
    }
    assert_eq!(doc["frames"], 30);
    assert_eq!(doc["crc_errors"], 0);
    assert_eq!(doc["device"]["max_rate_hz"], 1000);
    // the rate is the emulator's, a debug build on a shared machine: at most what was
    // asked, plus the jitter of 30 host arrival times; tests/scan_serial.rs checks the
    // device-clock spacing
    let rate = number(&doc, "rate_hz");
    assert!(rate > 40.0 && rate < 115.0, "{rate}");
}

#[test]
fn bad_input_is_refused_clearly() {
    assert_refused("scan --sensor usb", "expected sim, serial:PATH");
    assert_refused(
        "scan --sensor serial:/dev/no-such-scanner",
        "no such device",
    );
    assert_refused(
        "scan --sensor replay:/no/such/recording.mcap",
        "no such device or file",
    );
    assert_refused("scan --sensor serial:/dev/null@fast", "baud `fast`");
    assert_refused("scan --frames 0", "--frames must be at least 1");
    assert_refused("scan --rate 0", "--rate");
    assert_refused("scan --sensor parallel:sim --mode raw", "bit mode");
    assert_refused(
        "scan --sensor replay:x --speed 0",
        "--speed must be a positive",
    );
    // the hardware ports: not built in, or built in and absent (no such hardware here)
    if cfg!(feature = "gpio") {
        assert_refused(
            "scan --sensor parallel:gpio:gpiochip97",
            "/dev/gpiochip97: no such device",
        );
    } else {
        assert_refused("scan --sensor parallel:gpio:gpiochip0", "--features gpio");
    }
    if cfg!(feature = "ppdev") {
        assert_refused(
            "scan --sensor parallel:ppdev:/dev/parport7",
            "/dev/parport7: no such device",
        );
    } else {
        assert_refused(
            "scan --sensor parallel:ppdev:/dev/parport0",
            "--features ppdev",
        );
    }
    let help = String::from_utf8(reorient("scan --help").stdout).unwrap();
    assert!(
        help.contains("Examples:") && help.contains("parallel:ppdev:DEV"),
        "{help}"
    );
}

/// `--calibration FILE` (or the XDG default file) sets the threshold sent to the scanner
/// and, in raw mode, compensates creep; `--threshold` overrides it; a malformed or
/// missing explicit file is refused naming it.
#[test]
fn the_calibration_is_loaded_at_start() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("cal.toml");
    std::fs::write(&file, "[threshold]\nlevel = 40\nmethod = \"sweep\"\n").unwrap();
    let path = file.display();
    let at_27 = reorient_json("scan --frames 5 --json");
    let at_40 = reorient_json(&format!("scan --frames 5 --calibration {path} --json"));
    assert_eq!(
        (number(&at_27, "threshold"), number(&at_40, "threshold")),
        (27.0, 40.0)
    );
    assert!(number(&at_40, "taxels_on_max") < number(&at_27, "taxels_on_min"));
    let explicit = reorient_json(&format!(
        "scan --frames 5 --calibration {path} --threshold 30 --json"
    ));
    assert_eq!(number(&explicit, "threshold"), 30.0);
    // The default location, $XDG_CONFIG_HOME/reorient/calibration.toml.
    std::fs::create_dir_all(dir.path().join("reorient")).unwrap();
    std::fs::copy(&file, dir.path().join("reorient/calibration.toml")).unwrap();
    let output = common::reorient_command()
        .args(["scan", "--frames", "5", "--json"])
        .env("XDG_CONFIG_HOME", dir.path())
        .output()
        .unwrap();
    assert!(output.status.success());
    let doc: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(number(&doc, "threshold"), 40.0);
    // Raw frames over 1 s of creep (c = 3.8, τ = 10 s: +16 % conductance): the taxels
    // on grow without compensation and stay put with it.
    let creep = dir.path().join("creep.toml");
    std::fs::write(
        &creep,
        "[creep]\ncoefficient = 3.8\ntime_constant_s = 10.0\n",
    )
    .unwrap();
    let line = "scan --frames 200 --rate 200 --mode raw --json";
    let raw = reorient_json(line);
    let compensated = reorient_json(&format!("{line} --calibration {}", creep.display()));
    let growth = |d: &serde_json::Value| number(d, "taxels_on_max") - number(d, "taxels_on_min");
    assert!(
        growth(&compensated) < growth(&raw),
        "{raw} vs {compensated}"
    );
    std::fs::write(&file, "[threshold]\nlevel = \"high\"\n").unwrap();
    assert_refused(&format!("scan --frames 5 --calibration {path}"), "cal.toml");
    let missing = dir.path().join("missing.toml");
    assert_refused(
        &format!("scan --frames 5 --calibration {}", missing.display()),
        "missing.toml",
    );
}
