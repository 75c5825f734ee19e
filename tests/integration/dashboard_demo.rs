//! The default dashboard as a newcomer sees it (issue 17), the built binary in a real
//! pseudo-terminal (tmux): the first target is reached, a countdown runs on the status
//! line and the screen keeps changing, the next seeded target starts by itself; `e` shows
//! the red banner with its reset key, scanning goes on and the threshold can be changed
//! under it, `R` clears it; `q` exits 0 with the terminal restored.

use crate::common;
use crate::common::tmux::Tmux;
use std::time::Duration;

/// The status badge's line (the one after the footer's separator is the status's first).
fn badge_line(screen: &str) -> String {
    screen
        .lines()
        .find(|l| {
            [
                "running",
                "TARGET REACHED",
                "STOPPED",
                "NO PLAN",
                "EMERGENCY STOP",
                "paused",
            ]
            .iter()
            .any(|b| l.starts_with(&format!(" {b} ")) || l.trim_end() == format!(" {b}"))
        })
        .unwrap_or_default()
        .to_owned()
}

#[test]
fn the_default_dashboard_demonstrates_target_after_target_and_stops_on_e() {
    let dir = tempfile::tempdir().unwrap();
    let bin = common::reorient_binary();
    let command = format!("{bin} dashboard; echo EXIT=$?; stty -a; sleep 600");
    let tmux = Tmux::start("demo", dir.path(), &command);
    tmux.wait_for("the live view", |s| s.contains(" states "));

    // The first run ends; its countdown to the next demonstration target shows.
    let counting = tmux.wait_for("the countdown after the first target", |s| {
        badge_line(s).contains("next demo target in")
    });
    assert!(counting.contains("demo: "), "{counting}");
    // The screen keeps changing after the stop (the countdown, the live images).
    std::thread::sleep(Duration::from_millis(700));
    assert_ne!(
        tmux.screen(true),
        counting,
        "the screen froze after the stop"
    );

    // The next target starts by itself: running again, or already a second stop.
    tmux.wait_for("the second target", |s| {
        let badge = badge_line(s);
        (badge.starts_with(" running") && s.contains("demo: 1 of 1"))
            || (!s.contains("demo: 0 of") && !s.contains("demo: 1 of 1"))
    });

    // The emergency stop: the red banner with the time and the reset key.
    tmux.keys(&["e"]);
    let stopped = tmux.wait_for("the emergency stop banner", |s| {
        s.contains(" EMERGENCY STOP — R resets ")
    });
    assert!(stopped.contains("EMERGENCY STOP at "), "{stopped}");
    assert!(
        badge_line(&stopped).starts_with(" EMERGENCY STOP "),
        "{}",
        badge_line(&stopped)
    );
    let coloured = tmux.screen(true);
    assert!(
        coloured.contains("\x1b[41m")
            || coloured.contains("\x1b[48;5;1m")
            || coloured.contains(";41m"),
        "the banner is not red"
    );
    // Scanning goes on under the stop: the images change, the threshold can be raised
    // and the frames carry it.
    std::thread::sleep(Duration::from_millis(700));
    assert_ne!(
        tmux.screen(true),
        coloured,
        "the screen froze under the stop"
    );
    tmux.keys(&["c"]);
    let calibration = tmux.wait_for("calibration view", |s| s.contains("threshold in force "));
    let level: u8 = calibration
        .split("threshold in force ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .expect("the threshold in force");
    tmux.keys(&["Up"]);
    tmux.wait_for("the raised threshold in the frames", |s| {
        s.contains(&format!("threshold in force {}", level + 1))
    });
    tmux.keys(&["c"]);
    tmux.wait_for("the live view again", |s| s.contains(" states "));
    // R clears it and the arm moves again.
    tmux.keys(&["R"]);
    tmux.wait_for("the banner gone", |s| !s.contains("EMERGENCY STOP at"));

    tmux.keys(&["q"]);
    let after = tmux.wait_for_exit();
    assert!(after.contains("EXIT=0"), "{after}");
    tmux.assert_restored(&after);
}
