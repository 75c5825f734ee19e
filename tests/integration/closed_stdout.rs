//! A closed stdout ends the program quietly (issue 20): `reorient locus … | head -1` and
//! `reorient pose FILE --json | head -c 10` panicked with "failed printing to stdout:
//! Broken pipe" (exit 101). Each command here runs with its stdout a real pipe whose
//! reading end is closed, before it writes or after the first bytes; it must end with
//! status 0 and no panic.

use crate::common;

use std::io::Read;
use std::process::Stdio;
use std::time::{Duration, Instant};

use common::reorient_command;
use common::synthetic_frames::{PEGS, PegPose, pbm_text, render_frame};
use reorient::geometry::Vec2;

/// Run `args` with stdout a pipe from which `read` bytes are read before its reading end
/// is closed; the exit status and stderr.
fn run_with_closed_stdout(args: &[&str], read: usize) -> (Option<i32>, String) {
    let mut child = reorient_command()
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("reorient starts");
    let mut stdout = child.stdout.take().expect("piped stdout");
    let mut first = vec![0u8; read];
    if read > 0 {
        // Like `head -c N`: take the first bytes, then go away.
        let _ = stdout.read_exact(&mut first);
    }
    drop(stdout);
    let mut stderr = child.stderr.take().expect("piped stderr");
    let deadline = Instant::now() + Duration::from_secs(30);
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        assert!(
            Instant::now() < deadline,
            "`{}` did not end with its stdout closed",
            args.join(" ")
        );
        std::thread::sleep(Duration::from_millis(10));
    };
    let mut text = String::new();
    let _ = stderr.read_to_string(&mut text);
    (status.code(), text)
}

#[test]
fn every_printing_path_ends_quietly_when_stdout_closes() {
    let dir = tempfile::tempdir().expect("temp dir");
    let frame = dir.path().join("peg.pbm");
    let pose = PegPose {
        centre: Vec2::new(28.0, 27.0),
        angle: 15f64.to_radians(),
    };
    std::fs::write(&frame, pbm_text(&render_frame(&PEGS[0], &pose))).expect("write pbm");
    let frame = frame.to_str().expect("utf-8 path");
    // Long outputs (a fine locus sweep: far more than a pipe's 64 KiB buffer) and short
    // ones, from each way the subcommands print: as they go (locus, pose, arm, decode)
    // and in one piece (poles, simulate, plan).
    let commands: Vec<Vec<&str>> = vec![
        "locus --shape rect:20,10 --contact 10,0 --angles 0.5:89.5:0.05"
            .split(' ')
            .collect(),
        "locus --shape rect:20,10 --contact 10,0 --angles 0.5:89.5:0.05 --json"
            .split(' ')
            .collect(),
        vec!["pose", frame, "--json"],
        vec!["pose", frame, frame, frame],
        "poles --model line --gains -10,-0.07".split(' ').collect(),
        "simulate line --gains -10,-0.07 --t 60 --csv"
            .split(' ')
            .collect(),
        "arm fk --d 120 --theta -30".split(' ').collect(),
    ];
    for args in &commands {
        for read in [0, 10] {
            let (code, stderr) = run_with_closed_stdout(args, read);
            let line = args.join(" ");
            assert!(!stderr.contains("panicked"), "`{line}` panicked: {stderr}");
            assert_eq!(code, Some(0), "`{line}` (read {read} bytes): {stderr}");
        }
    }
}
