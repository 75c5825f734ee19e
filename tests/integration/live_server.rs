//! The live server against a client nobody here wrote: @foxglove/ws-protocol's
//! FoxgloveClient (scripts/foxglove_client.mjs, its packages from `npm ci --prefix
//! scripts/node`). A headless `run --live --live-wait-client --record FILE` streams to it;
//! what it counts per channel equals the recording's counts, and the first message of
//! each channel equals the recording's, log time and JSON. A client that sends garbage,
//! commands without --live-commands, a huge frame, and disconnects mid-stream leaves the
//! run's summary as it is without it.
//!
//! Without node or the npm packages the tests are skipped, except in CI (the
//! environment variable CI set, as .ci/run does), where they fail.

use crate::common;
use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Child, Command, Stdio};

use serde_json::Value;

fn root() -> &'static str {
    env!("CARGO_MANIFEST_DIR")
}

fn node_ready() -> Result<(), String> {
    let package = format!("{}/scripts/node/node_modules/@foxglove/ws-protocol", root());
    if !Path::new(&package).is_dir() {
        return Err(format!(
            "{package} is missing (npm ci --prefix scripts/node)"
        ));
    }
    let out = Command::new("node")
        .arg("--version")
        .output()
        .map_err(|e| format!("node: {e}"))?;
    if out.status.success() {
        Ok(())
    } else {
        Err("node --version failed".into())
    }
}

fn ready_or_skip() -> bool {
    match node_ready() {
        Ok(()) => true,
        Err(why) => {
            assert!(
                std::env::var_os("CI").is_none(),
                "CI is set but the live client cannot run: {why}"
            );
            eprintln!("{why}: skipped (CI installs it)");
            false
        }
    }
}

/// A short, paced headless run: the seed's target, reached in 2.87 s of loop time, at 6×
/// the wall clock.
const RUN: [&str; 9] = [
    "run",
    "--headless",
    "--json",
    "--seed",
    "4",
    "--time-limit",
    "8",
    "--speed",
    "6",
];

/// Start `reorient` with `args` and the live server on a port of the system's choosing;
/// the child and the address it printed.
fn spawn_live(args: &[&str]) -> (Child, String, std::thread::JoinHandle<String>) {
    let mut command = common::reorient_command();
    command
        .args(args)
        .args(["--live", "127.0.0.1:0"])
        .stdout(Stdio::piped());
    common::spawn_live_reading_url(command)
}

fn client(url: &str, extra: &[&str]) -> Child {
    Command::new("node")
        .arg(format!("{}/scripts/foxglove_client.mjs", root()))
        .arg(url)
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn json_of(child: Child) -> (Value, String) {
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let doc = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}\n{stderr}", String::from_utf8_lossy(&out.stdout)));
    (doc, stderr)
}

/// The recording's messages: count, first log time and first JSON per topic.
fn recorded(path: &Path) -> BTreeMap<String, (u64, u64, Value)> {
    let bytes = std::fs::read(path).unwrap();
    let mut out: BTreeMap<String, (u64, u64, Value)> = BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        let entry = out.entry(message.channel.topic.clone()).or_insert_with(|| {
            (
                0,
                message.log_time,
                serde_json::from_slice(&message.data).unwrap(),
            )
        });
        entry.0 += 1;
    }
    out
}

/// `v` with every number as an f64.
fn as_f64s(v: &Value) -> Value {
    match v {
        Value::Number(n) => serde_json::json!(n.as_f64()),
        Value::Array(a) => Value::Array(a.iter().map(as_f64s).collect()),
        Value::Object(m) => Value::Object(m.iter().map(|(k, x)| (k.clone(), as_f64s(x))).collect()),
        other => other.clone(),
    }
}

#[test]
fn a_live_client_receives_every_message_of_the_recording() {
    if !ready_or_skip() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("run.mcap");
    let mut args = RUN.to_vec();
    args.extend(["--live-wait-client", "--record", file.to_str().unwrap()]);
    let (run, url, _) = spawn_live(&args);
    let watcher = client(&url, &["--until-stopped", "--timeout", "120"]);
    let (doc, stderr) = json_of(watcher);
    let run = run.wait_with_output().unwrap();
    assert!(run.status.code().is_some_and(|c| c <= 1), "{run:?}");
    assert_eq!(doc["errors"], serde_json::json!([]), "{stderr}");
    assert_eq!(doc["subprotocol"], "foxglove.sdk.v1");

    let recording = recorded(&file);
    let counts = doc["counts"].as_object().unwrap();
    // Every recorded channel was advertised with the recording's schema name.
    for topic in recording.keys() {
        assert!(counts.contains_key(topic), "{topic} not advertised");
    }
    let session = reorient::record::read_session(&file).unwrap();
    for c in &session.channels {
        assert_eq!(doc["channels"][&c.topic], c.schema.as_str(), "{}", c.topic);
    }
    // Equal counts on every channel (the advertised one the recording leaves out, being
    // empty, has 0), and the same first message, to the log time and the JSON value.
    let mut total = 0;
    for (topic, n) in counts {
        let n = n.as_u64().unwrap();
        let (want, first_ns, first) = recording.get(topic).cloned().unwrap_or((0, 0, Value::Null));
        assert_eq!(n, want, "{topic}");
        total += n;
        if n > 0 {
            let got = &doc["first"][topic];
            assert_eq!(got["log_time_ns"], first_ns.to_string(), "{topic}");
            // JavaScript writes 0.0 as 0: compare the numbers as numbers.
            assert_eq!(as_f64s(&got["message"]), as_f64s(&first), "{topic}");
        }
    }
    assert!(total > 1000, "{total} messages");
    assert!(counts["/tf"].as_u64().unwrap() > 0 && counts["/scene"].as_u64().unwrap() > 0);
}

#[test]
fn an_abusive_client_changes_nothing_in_the_run() {
    if !ready_or_skip() {
        return;
    }
    let plain = common::reorient_command().args(RUN).output().unwrap();
    let plain: Value = serde_json::from_slice(&plain.stdout).unwrap();

    // Paced at the wall clock (2.9 s) so that the client's abuse (under a second from its
    // start) lands while the loop runs.
    let mut paced = RUN.to_vec();
    paced[8] = "1";
    let (run, url, rest) = spawn_live(&paced);
    let (sent, _) = json_of(client(&url, &["--abuse"]));
    let out = run.wait_with_output().unwrap();
    let stderr = rest.join().unwrap();
    let summary: Value =
        serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {stderr}"));
    let sent = sent["sent"].as_array().unwrap();
    assert!(sent.iter().any(|s| s == "20 MiB frame"), "{sent:?}");
    // The run is deterministic: the same summary, to the last digit, as without a client.
    assert_eq!(summary, plain);
    assert!(!stderr.contains("panicked"), "{stderr}");
    // The server saw each of the client's messages for what it was: the pause refused
    // (no --live-commands), the bad command, the oversized one, the stranger topic.
    assert!(
        stderr.contains("0 commands obeyed, 1 refused, 1 malformed, 1 oversized, 1 unknown"),
        "{stderr}"
    );
}

#[test]
fn with_live_commands_the_clients_pause_is_obeyed() {
    if !ready_or_skip() {
        return;
    }
    // The same abuse, with --live-commands: the pause stops the arm (the run, 2.87 s of
    // pushing without it, runs into its 4 s limit), and the rest is still dropped.
    let mut paced = RUN.to_vec();
    paced[6] = "4";
    paced[8] = "1";
    paced.push("--live-commands");
    let (run, url, rest) = spawn_live(&paced);
    let _ = json_of(client(&url, &["--abuse"]));
    let out = run.wait_with_output().unwrap();
    let stderr = rest.join().unwrap();
    let summary: Value =
        serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {stderr}"));
    assert_eq!(summary["stop_reason"]["reason"], "timeout", "{summary}");
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr.contains("1 commands obeyed, 0 refused, 1 malformed, 1 oversized, 1 unknown"),
        "{stderr}"
    );
}
