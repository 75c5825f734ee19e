//! A tmux server of the test's own (its own socket, killed when dropped) running one
//! command in a 160×48 pane: the dashboard tests drive the built binary in a real
//! pseudo-terminal through it — keys in, the screen out, the pane's terminal state.

use std::process::Command;
use std::time::{Duration, Instant};

/// How long [`Tmux::wait_for`] waits before it fails.
pub const WAIT_LIMIT: Duration = Duration::from_secs(60);

pub struct Tmux {
    socket: String,
}

impl Tmux {
    /// A new server, named by `label` and the test process, running `command` in `dir`
    /// in the session `dash` of 160×48 cells.
    pub fn start(label: &str, dir: &std::path::Path, command: &str) -> Self {
        let tmux = Self {
            socket: format!("reorient-{label}-{}", std::process::id()),
        };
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

    /// A tmux command on this server (no configuration file).
    pub fn cmd(&self, args: &[&str]) -> Command {
        let mut c = Command::new("tmux");
        c.args(["-L", &self.socket, "-f", "/dev/null"]).args(args);
        c
    }

    /// The screen as text; with `escapes`, with its colours as escape sequences.
    pub fn screen(&self, escapes: bool) -> String {
        let mut args = vec!["capture-pane", "-p", "-t", "dash"];
        if escapes {
            args.push("-e");
        }
        let out = self.cmd(&args).output().expect("tmux capture-pane runs");
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// Type `keys` (tmux key names: "Space", "Up", "q"...).
    pub fn keys(&self, keys: &[&str]) {
        let mut args = vec!["send-keys", "-t", "dash"];
        args.extend_from_slice(keys);
        assert!(
            self.cmd(&args)
                .status()
                .expect("tmux send-keys runs")
                .success()
        );
    }

    /// Wait (up to [`WAIT_LIMIT`]) for the screen to satisfy `what`; the screen.
    pub fn wait_for(&self, label: &str, what: impl Fn(&str) -> bool) -> String {
        let t0 = Instant::now();
        loop {
            let screen = self.screen(false);
            if what(&screen) {
                return screen;
            }
            assert!(
                t0.elapsed() < WAIT_LIMIT,
                "no {label} within {WAIT_LIMIT:?}:\n{screen}"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// A tmux format about the pane, e.g. `#{alternate_on}`.
    pub fn display(&self, format: &str) -> String {
        let out = self
            .cmd(&["display-message", "-p", "-t", "dash", format])
            .output()
            .expect("tmux display-message runs");
        String::from_utf8_lossy(&out.stdout).trim().to_owned()
    }

    /// The screen once the command has ended and the shell has printed `stty -a` after
    /// `EXIT=`: waiting for `EXIT=` alone races the `stty` output under load.
    pub fn wait_for_exit(&self) -> String {
        self.wait_for("the exit status and stty -a", |s| {
            s.contains("EXIT=") && s.contains("icanon") && s.contains("echo")
        })
    }

    /// After the command ended: the terminal was restored — the alternate screen left,
    /// the line discipline canonical and echoing again (`stty -a`'s output on `screen`).
    pub fn assert_restored(&self, screen: &str) {
        assert_eq!(
            self.display("#{alternate_on}"),
            "0",
            "the alternate screen was left"
        );
        assert!(
            screen.contains(" icanon") && screen.contains(" echo "),
            "{screen}"
        );
        assert!(!screen.contains("-icanon"), "{screen}");
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = self.cmd(&["kill-server"]).status();
    }
}
