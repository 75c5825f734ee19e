//! `reorient dashboard --attach` in a real pseudo-terminal (tmux) against a headless
//! `reorient run --live` in another process (issue 19, item 4): the contact image is
//! drawn and the states change between two captures; without --live-commands a pause is
//! refused with the reason and nothing reaches the server; with it the pause reaches the
//! server's loop — the dashboard shows the server's telemetry paused, the server's
//! summary counts the commands obeyed, and its recording (read with the `mcap` crate, not
//! ours) has a paused status. When the run ends the dashboard says it was disconnected and
//! keeps its last view; q leaves with the terminal restored. And without a terminal:
//! --attach conflicts with the local loop's flags, and a server that is not there is
//! named (exit 2) before the terminal is needed.

use std::path::Path;
use std::process::{Child, Stdio};

use crate::common;
use crate::common::tmux::Tmux;

/// A paced headless run of seed 4 (its target reached in 8.4 s of loop time) that
/// starts once a client has subscribed to every channel, on a port of the system's
/// choosing; the child, its address and its stderr (read on a thread to the end).
fn spawn_run(speed: &str, extra: &[&str]) -> (Child, String, std::thread::JoinHandle<String>) {
    let mut command = common::reorient_command();
    command
        .args([
            "run",
            "--headless",
            "--json",
            "--seed",
            "4",
            "--time-limit",
            "60",
        ])
        .args([
            "--speed",
            speed,
            "--live",
            "127.0.0.1:0",
            "--live-wait-client",
        ])
        .args(extra)
        .stdout(Stdio::null());
    common::spawn_live_reading_url(command)
}

fn attached(dir: &Path, label: &str, url: &str) -> Tmux {
    let bin = common::reorient_binary();
    let command = format!("{bin} dashboard --attach {url}; echo EXIT=$?; stty -a; sleep 600");
    Tmux::start(label, dir, &command)
}

/// Whether the run-state chip (the status line's first word) says `state`.
fn state_is(screen: &str, state: &str) -> bool {
    screen.lines().any(|l| {
        l.strip_prefix(' ')
            .is_some_and(|rest| rest.starts_with(state))
    })
}

/// The states panel's lines of φ and θ with their values (the panel's, not the charts':
/// `φ  -77.78°   d    0.42 mm`), once a cycle has been drawn.
fn states(screen: &str) -> Vec<String> {
    screen
        .lines()
        .filter_map(|l| {
            let at = l.find("│φ ").or_else(|| l.find("│θ "))?;
            let line: String = l[at..].chars().take(30).collect();
            line.contains('°').then_some(line)
        })
        .collect()
}

#[test]
fn an_attached_dashboard_shows_the_run_and_refuses_commands_without_live_commands() {
    let dir = tempfile::tempdir().unwrap();
    let (mut run, url, stderr) = spawn_run("0.5", &[]);
    let tmux = attached(dir.path(), "attach-ro", &url);
    // The contact image drawn (taxels in contact are half blocks) and the states shown.
    let first = tmux.wait_for("the contact image and the states", |s| {
        s.contains("contact image and pose")
            && s.matches('▀').count() + s.matches('▄').count() > 100
            && !states(s).is_empty()
            && s.contains(&format!("attached {url}"))
    });
    assert!(first.contains("(read-only)"), "{first}");
    let before = states(&first);
    let later = tmux.wait_for("the states to change", |s| states(s) != before);
    assert!(!states(&later).is_empty(), "{later}");
    tmux.keys(&["Space"]);
    let refused = tmux.wait_for("the refusal", |s| {
        s.contains("does not accept commands: start it with --live-commands")
    });
    assert!(
        refused.contains("pause refused: the server at"),
        "{refused}"
    );
    // The run ends (its target reached); the server closes; the view stays.
    let status = run.wait().unwrap();
    assert_eq!(status.code(), Some(0));
    let gone = tmux.wait_for("the disconnection", |s| s.contains("disconnected: "));
    assert!(gone.contains(" states ") && gone.contains("φ "), "{gone}");
    let stderr = stderr.join().unwrap();
    assert!(
        stderr.contains("client messages: 0 commands obeyed, 0 refused, 0 malformed"),
        "{stderr}"
    );
    tmux.keys(&["q"]);
    let after = tmux.wait_for_exit();
    assert!(after.contains("EXIT=0"), "{after}");
    tmux.assert_restored(&after);
}

#[test]
fn with_live_commands_a_pause_from_the_attached_dashboard_pauses_the_servers_loop() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("server.mcap");
    let file_arg = file.display().to_string();
    // Slow enough that the pause comes long before the target.
    let (mut run, url, stderr) =
        spawn_run("0.5", &["--live-commands", "--record", file_arg.as_str()]);
    let tmux = attached(dir.path(), "attach-rw", &url);
    let shown = tmux.wait_for("the live view, running", |s| {
        s.contains(" states ") && state_is(s, "running") && s.contains(&format!("attached {url}"))
    });
    assert!(!shown.contains("(read-only)"), "{shown}");
    tmux.keys(&["Space"]);
    // The server's own telemetry says paused.
    tmux.wait_for("the server's loop paused", |s| state_is(s, "paused"));
    tmux.keys(&["Space"]);
    tmux.wait_for("the server's loop running again", |s| {
        state_is(s, "running")
    });
    tmux.keys(&["q"]);
    let after = tmux.wait_for_exit();
    assert!(after.contains("EXIT=0"), "{after}");
    tmux.assert_restored(&after);
    // Detaching does not stop the server's run: it goes on to its target.
    let status = run.wait().unwrap();
    assert_eq!(status.code(), Some(0));
    let stderr = stderr.join().unwrap();
    assert!(
        stderr.contains("client messages: 2 commands obeyed, 0 refused, 0 malformed"),
        "{stderr}"
    );
    let bytes = std::fs::read(&file).unwrap();
    let mut paused = 0;
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        if message.channel.topic == "/status" {
            let v: serde_json::Value = serde_json::from_slice(&message.data).unwrap();
            paused += usize::from(v["paused"] == true);
        }
    }
    assert!(paused > 0, "no paused status in the server's recording");
}

#[test]
fn attach_conflicts_with_the_local_loops_flags_and_names_a_server_that_is_not_there() {
    for flag in [
        &["--seed", "3"][..],
        &["--speed", "2"],
        &["--live"],
        &["--once"],
    ] {
        let mut args = vec!["dashboard", "--attach", "ws://127.0.0.1:9"];
        args.extend_from_slice(flag);
        common::assert_refused(&args, "cannot be used with");
    }
    // The connection is tried before the terminal is needed: the reason, exit 2.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let url = format!("ws://127.0.0.1:{port}");
    common::assert_refused(
        &["dashboard", "--attach", url.as_str()],
        &format!("--attach {url}: cannot reach 127.0.0.1:{port}: connection refused"),
    );
    common::assert_refused(
        &["dashboard", "--attach", "http://127.0.0.1:1"],
        "is not a ws://HOST:PORT address",
    );
}
