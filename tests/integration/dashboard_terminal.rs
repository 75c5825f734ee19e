//! The dashboard's terminal manners (issue 17): without a terminal it says so and exits 2
//! before any work; in a real pseudo-terminal (tmux) SIGTERM ends it with the terminal
//! restored (no alternate screen left, the line discipline canonical and echoing again)
//! and the shell's 128 + 15.

use crate::common;
use crate::common::tmux::Tmux;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[test]
fn without_a_terminal_the_dashboard_says_what_to_use_and_exits_2() {
    for args in [&["dashboard", "--seed", "3"][..], &["run"][..]] {
        let t0 = Instant::now();
        let out = common::reorient_command()
            .args(args)
            .stdin(Stdio::null())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains("the dashboard needs a terminal; use `reorient run --headless`"),
            "{args:?}: {stderr}"
        );
        // Refused before any work: at once.
        assert!(t0.elapsed() < Duration::from_secs(2), "{:?}", t0.elapsed());
    }
}

#[test]
fn sigterm_restores_the_terminal() {
    let dir = tempfile::tempdir().unwrap();
    let bin = common::reorient_binary();
    // The dashboard in the foreground (a background job would get no terminal input),
    // its pid written first by the shell that `exec`s it.
    let command = format!(
        "sh -c 'echo $$ > pid; exec {bin} dashboard --seed 3'; echo EXIT=$?; stty -a; sleep 600"
    );
    let tmux = Tmux::start("term", dir.path(), &command);
    // The seeded target is drawn with no search: the live view comes at once.
    tmux.wait_for("the live view", |s| s.contains(" states "));
    assert_eq!(tmux.display("#{alternate_on}"), "1");
    let pid = std::fs::read_to_string(dir.path().join("pid")).unwrap();
    let pid = pid.trim();
    assert!(
        Command::new("kill")
            .args(["-TERM", pid])
            .status()
            .unwrap()
            .success()
    );
    let after = tmux.wait_for_exit();
    assert!(after.contains("EXIT=143"), "{after}");
    tmux.assert_restored(&after);
}
