//! The whole dashboard in a real pseudo-terminal (tmux): start the built `reorient`, wait
//! for the live view, see the tactile image and the states change, pause, open the
//! calibration view, raise the threshold and see the frames carry it, open the help,
//! quit, and check the terminal was restored and the exit status is 0.

use crate::common;
use crate::common::tmux::Tmux;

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
    let tmux = Tmux::start("pty", dir.path(), &command);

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
    let after = tmux.wait_for_exit();
    assert!(after.contains("EXIT=0"), "{after}");
    // Raw mode was undone: the line discipline echoes and is canonical again.
    tmux.assert_restored(&after);
}
