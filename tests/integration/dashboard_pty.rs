//! The whole dashboard in a real pseudo-terminal (tmux): start the built `reorient`, wait
//! for the live view, see the tactile image and the states change, pause, open the
//! calibration view, raise the threshold and see the frames carry it, open the help,
//! quit, and check the terminal was restored and the exit status is 0.

use crate::common;
use std::process::Command;
use std::time::{Duration, Instant};

/// A tmux server of its own (its own socket), killed when dropped.
struct Tmux {
    socket: String,
}

impl Tmux {
    fn start(dir: &std::path::Path, command: &str) -> Self {
        let socket = format!("reorient-test-{}", std::process::id());
        let tmux = Self { socket };
        let ok = tmux
            .cmd(&[
                "new-session",
                "-d",
                "-s",
                "dash",
                "-x",
                "160",
                "-y",
                "48",
                "-c",
            ])
            .arg(dir)
            .arg(command)
            .status()
            .expect("tmux is needed for this test (apt-get install tmux)")
            .success();
        assert!(ok, "tmux did not start");
        tmux
    }

    fn cmd(&self, args: &[&str]) -> Command {
        let mut c = Command::new("tmux");
        c.args(["-L", &self.socket, "-f", "/dev/null"]).args(args);
        c
    }

    /// The screen as text; with `escapes`, with its colours as escape sequences.
    fn screen(&self, escapes: bool) -> String {
        let mut args = vec!["capture-pane", "-p", "-t", "dash"];
        if escapes {
            args.push("-e");
        }
        let out = self.cmd(&args).output().unwrap();
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    fn keys(&self, keys: &[&str]) {
        let mut args = vec!["send-keys", "-t", "dash"];
        args.extend_from_slice(keys);
        assert!(self.cmd(&args).status().unwrap().success());
    }

    /// Wait (up to a minute) for the screen to satisfy `what`; the screen.
    fn wait_for(&self, label: &str, what: impl Fn(&str) -> bool) -> String {
        let t0 = Instant::now();
        loop {
            let screen = self.screen(false);
            if what(&screen) {
                return screen;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(60),
                "no {label} within a minute:\n{screen}"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    fn display(&self, format: &str) -> String {
        let out = self
            .cmd(&["display-message", "-p", "-t", "dash", format])
            .output()
            .unwrap();
        String::from_utf8_lossy(&out.stdout).trim().to_owned()
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = self.cmd(&["kill-server"]).status();
    }
}

/// The states panel's lines (the right-hand column of the top rows).
fn states_panel(screen: &str) -> String {
    screen
        .lines()
        .take(24)
        .map(|l| l.chars().skip(92).collect::<String>())
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_dashboard_runs_in_a_terminal_and_restores_it() {
    let dir = tempfile::tempdir().unwrap();
    let bin = common::reorient_binary();
    // The default reorientation (the seeded target) at a quarter of real time.
    let command = format!("{bin} dashboard --speed 0.25; echo EXIT=$?; stty -a; sleep 600");
    let tmux = Tmux::start(dir.path(), &command);

    let first = tmux.wait_for("live view with a control cycle", |s| {
        s.contains(" states ") && s.contains("segment ") && s.contains("φ ")
    });
    assert_eq!(
        tmux.display("#{alternate_on}"),
        "1",
        "the dashboard is on the alternate screen"
    );
    // The tactile image: half-block cells in 24-bit colour.
    let coloured = tmux.screen(true);
    assert!(first.matches('▀').count() >= 2 * 44 * 22, "{first}");
    assert!(coloured.contains("\x1b[38;2;"), "no 24-bit colours");
    // The states change as the loop runs.
    let before = states_panel(&first);
    tmux.wait_for("the states changing", |s| states_panel(s) != before);

    tmux.keys(&["Space"]);
    // The status badge starts its line (tmux trims the spaces after it).
    tmux.wait_for("paused", |s| s.lines().any(|l| l.trim_end() == " paused"));

    tmux.keys(&["c"]);
    tmux.wait_for("calibration view", |s| s.contains("threshold in force 27"));
    tmux.keys(&["Up"]);
    tmux.wait_for("threshold 28 in the frames", |s| {
        s.contains("threshold in force 28")
    });

    tmux.keys(&["?"]);
    tmux.wait_for("help", |s| s.contains("help: every key"));

    tmux.keys(&["q"]);
    let after = tmux.wait_for("exit", |s| s.contains("EXIT="));
    assert!(after.contains("EXIT=0"), "{after}");
    assert_eq!(
        tmux.display("#{alternate_on}"),
        "0",
        "the alternate screen was left"
    );
    // Raw mode was undone: the line discipline echoes and is canonical again.
    assert!(
        after.contains(" icanon") && after.contains(" echo "),
        "{after}"
    );
    assert!(!after.contains("-icanon"), "{after}");
}
