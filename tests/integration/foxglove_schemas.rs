//! The `foxglove.*` messages of a recording validate against the official schemas
//! (`@foxglove/schemas` 2.1.0, vendored in src/record/schemas/) with an independent
//! validator: Python's `jsonschema`, reading the file with the `mcap` package
//! (scripts/validate_foxglove.py). The recording is a short headless run of the command
//! line, so what is checked is what users record: wall-clock log times, no channel
//! without data, the 3-D scene.
//!
//! Without python3, `jsonschema` or `mcap` the test is skipped, except in CI (the
//! environment variable CI set, as .ci/run does), where it fails.

use crate::common;
use std::process::Command;

use reorient::record::{Channel, read_session};

fn python_ready() -> Result<(), String> {
    let out = Command::new("python3")
        .args(["-c", "import jsonschema, mcap"])
        .output()
        .map_err(|e| format!("python3: {e}"))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(String::from_utf8_lossy(&out.stderr).into_owned())
    }
}

#[test]
fn every_foxglove_message_of_a_run_validates_against_the_official_schemas() {
    if let Err(why) = python_ready() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but python3 with jsonschema and mcap is missing: {why}"
        );
        eprintln!(
            "python3 with jsonschema and mcap is not installed here (CI installs them): skipped"
        );
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("run.mcap");
    let run = common::reorient_command()
        .args(["run", "--headless", "--json", "--strategy", "one-step"])
        .args(["--target", "30,28,0", "--time-limit", "3", "--record"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(
        run.status.code().is_some_and(|c| c <= 1),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let root = env!("CARGO_MANIFEST_DIR");
    let out = Command::new("python3")
        .arg(format!("{root}/scripts/validate_foxglove.py"))
        .arg(&file)
        .arg("--json")
        .output()
        .unwrap();
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stderr)));
    assert_eq!(doc["errors"], serde_json::json!([]));
    assert!(out.status.success());

    // Every foxglove.* message the reader sees was validated, on every foxglove channel.
    let session = read_session(&file).unwrap();
    let foxglove: Vec<_> = session
        .channels
        .iter()
        .filter(|c| c.schema.starts_with("foxglove."))
        .collect();
    let schemas = ["foxglove.RawImage", "foxglove.ImageAnnotations"]
        .into_iter()
        .chain(["foxglove.FrameTransform", "foxglove.SceneUpdate"]);
    for name in schemas {
        let recorded: u64 = foxglove
            .iter()
            .filter(|c| c.schema == name)
            .map(|c| c.messages)
            .sum();
        assert!(recorded > 0, "no {name} messages");
        assert_eq!(doc["schemas"][name].as_u64(), Some(recorded), "{name}");
    }

    // A sim run sends no raw levels: /tactile/raw is not declared.
    assert!(
        !session
            .channels
            .iter()
            .any(|c| c.topic == Channel::Raw.topic()),
        "{:?}",
        session.channels
    );
    assert!(session.channels.iter().all(|c| c.messages > 0));
}

#[test]
fn log_times_are_on_the_wall_clock_and_the_records_keep_the_loops() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("run.mcap");
    let now_ns = || {
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .as_nanos() as u64
    };
    let before = now_ns();
    let run = common::reorient_command()
        .args(["run", "--headless", "--json", "--strategy", "one-step"])
        .args(["--target", "30,28,0", "--time-limit", "1", "--record"])
        .arg(&file)
        .output()
        .unwrap();
    let after = now_ns();
    assert!(run.status.code().is_some_and(|c| c <= 1));
    let bytes = std::fs::read(&file).unwrap();
    let stream = mcap::MessageStream::new(&bytes).unwrap();
    // (log time, the record's t) of the first frame stamp and the first status.
    let (mut frame, mut status) = (None, None);
    for message in stream {
        let message = message.unwrap();
        let slot = match message.channel.topic.as_str() {
            "/tactile/frame" => &mut frame,
            "/status" => &mut status,
            _ => continue,
        };
        if slot.is_none() {
            let value: serde_json::Value = serde_json::from_slice(&message.data).unwrap();
            *slot = Some((message.log_time, value["t"].as_f64().unwrap()));
        }
        if frame.is_some() && status.is_some() {
            break;
        }
    }
    let ((frame_ns, frame_t), (status_ns, status_t)) = (frame.unwrap(), status.unwrap());
    let ns = |t: f64| (t * 1e9).round() as i128;
    // Log time = the wall clock's reading at the loop's t = 0 plus t: that reading is
    // within the process's life, the same for every record (to the ns each t was rounded
    // to), and t itself stays on the loop's clock (a frame in the first second).
    let epoch = frame_ns as i128 - ns(frame_t);
    assert!(
        (before as i128..=after as i128).contains(&epoch),
        "{before} ≤ {epoch} ≤ {after}"
    );
    assert_eq!(status_ns as i128 - ns(status_t), epoch);
    assert!((0.0..1.0).contains(&frame_t), "t = {frame_t}");
}

#[test]
fn the_foxglove_layout_opens_the_recordings_channels() {
    let path = format!("{}/docs/foxglove-layout.json", env!("CARGO_MANIFEST_DIR"));
    let layout: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    // Every topic a panel names (a string starting with '/', a message path's topic
    // before its first '.') is one of the channels.
    fn topics(v: &serde_json::Value, out: &mut Vec<String>) {
        match v {
            serde_json::Value::String(s) if s.starts_with('/') => {
                out.push(s.split('.').next().unwrap_or(s).to_owned());
            }
            serde_json::Value::Array(a) => a.iter().for_each(|x| topics(x, out)),
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    if k.starts_with('/') {
                        out.push(k.clone());
                    }
                    topics(x, out);
                }
            }
            _ => {}
        }
    }
    let mut named = Vec::new();
    topics(&layout["configById"], &mut named);
    let known: Vec<&str> = Channel::ALL.iter().map(|c| c.topic()).collect();
    for t in &named {
        assert!(known.contains(&t.as_str()), "{t} is not a channel");
    }
    // The panels the issue asks for: the image with its overlay, φ, d, θ, the 3-D view.
    for want in [
        "/tactile/bits",
        "/tactile/pose_overlay",
        "/control/cycle",
        "/scene",
    ] {
        assert!(named.iter().any(|t| t == want), "{want}");
    }
    let text = layout["configById"].to_string();
    for path in [
        "/control/cycle.phi",
        "/control/cycle.d",
        "/control/cycle.theta",
    ] {
        assert!(text.contains(path), "{path}");
    }
    assert!(
        layout["configById"]
            .as_object()
            .unwrap()
            .keys()
            .any(|k| k.starts_with("3D!"))
    );
}
