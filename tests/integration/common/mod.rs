//! Helpers shared by the integration tests: run the built binary and read its output (the
//! arguments as one whitespace-separated line, or as a slice when one holds a space), and
//! the brute-force mechanics reference; [`tmux`]: the built binary in a real
//! pseudo-terminal.

#![allow(dead_code)]

pub mod tmux;

use std::process::{Command, Output};

pub use reorient::testkit::{brute_force, synthetic_frames};

/// The arguments of a command line: a whitespace-separated line, or a slice of arguments.
pub trait CliArgs {
    /// The arguments, one string each.
    fn to_args(&self) -> Vec<String>;
}

impl CliArgs for &str {
    fn to_args(&self) -> Vec<String> {
        self.split_whitespace().map(str::to_owned).collect()
    }
}

impl CliArgs for &String {
    fn to_args(&self) -> Vec<String> {
        self.as_str().to_args()
    }
}

impl CliArgs for &[&str] {
    fn to_args(&self) -> Vec<String> {
        self.iter().map(|a| (*a).to_owned()).collect()
    }
}

impl<const N: usize> CliArgs for &[&str; N] {
    fn to_args(&self) -> Vec<String> {
        self.iter().map(|a| (*a).to_owned()).collect()
    }
}

impl CliArgs for &Vec<&str> {
    fn to_args(&self) -> Vec<String> {
        self.iter().map(|a| (*a).to_owned()).collect()
    }
}

/// The built `reorient` binary as a command, for tests that spawn it themselves (stdin,
/// environment, a pseudo-terminal).
pub fn reorient_command() -> Command {
    Command::new(reorient_binary())
}

/// The path of the built `reorient` binary.
pub fn reorient_binary() -> &'static str {
    env!("CARGO_BIN_EXE_reorient")
}

/// Run `reorient` with `args` and wait for it.
pub fn reorient(args: impl CliArgs) -> Output {
    reorient_command()
        .args(args.to_args())
        .output()
        .expect("the reorient binary runs")
}

/// Run `reorient`, expect success and exactly one JSON document on stdout.
pub fn reorient_json(args: impl CliArgs) -> serde_json::Value {
    let line = args.to_args().join(" ");
    let output = reorient(args);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "`{line}` failed: {stderr}");
    serde_json::from_slice(&output.stdout).expect("stdout is exactly one JSON document")
}

/// Run `reorient`, expect exit status 2, a message on stderr containing `needle`, nothing
/// on stdout and no panic; the output for further checks.
pub fn assert_refused(args: impl CliArgs, needle: &str) -> Output {
    let line = args.to_args().join(" ");
    let output = reorient(args);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "`{line}`: {stderr}");
    assert!(
        stderr.contains(needle),
        "`{line}`: expected `{needle}` in {stderr}"
    );
    assert!(!stderr.contains("panicked"), "`{line}` panicked: {stderr}");
    assert!(output.stdout.is_empty(), "`{line}` printed on stdout");
    output
}

/// Complex numbers `[{"re":..,"im":..}]` from a JSON array.
pub fn complex_list(value: &serde_json::Value) -> Vec<(f64, f64)> {
    value
        .as_array()
        .expect("an array of complex numbers")
        .iter()
        .map(|c| (c["re"].as_f64().expect("re"), c["im"].as_f64().expect("im")))
        .collect()
}

/// A number from a JSON object.
pub fn number(value: &serde_json::Value, key: &str) -> f64 {
    value[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` is a number in {value}"))
}

/// Where an MCAP file's chunks start (top-level records after the 8 magic bytes: opcode
/// u8, length u64 little-endian, body), to cut a recording as a crash would.
pub fn mcap_chunk_offsets(bytes: &[u8]) -> Vec<usize> {
    let mut at = 8;
    let mut chunks = Vec::new();
    while at + 9 <= bytes.len() {
        if bytes[at] == 0x06 {
            chunks.push(at);
        }
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap());
        at += 9 + len as usize;
    }
    chunks
}

/// Run `reorient` with `args` (stdin empty), killing it if it has not ended within
/// `limit`: the output, or `Err` naming the command when it had to be killed.
pub fn reorient_within(args: impl CliArgs, limit: std::time::Duration) -> Result<Output, String> {
    use std::io::Read;
    use std::process::Stdio;
    let line = args.to_args().join(" ");
    let mut child = reorient_command()
        .args(args.to_args())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("`{line}` did not start: {e}"))?;
    // Drain both pipes on threads so a chatty child never blocks on a full pipe.
    let drain = |mut pipe: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            let _ = pipe.read_to_end(&mut bytes);
            bytes
        })
    };
    let stdout = drain(Box::new(child.stdout.take().expect("piped stdout")));
    let stderr = drain(Box::new(child.stderr.take().expect("piped stderr")));
    let deadline = std::time::Instant::now() + limit;
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break status,
            Ok(None) if std::time::Instant::now() < deadline => {
                std::thread::sleep(std::time::Duration::from_millis(10));
            }
            _ => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!("`{line}` did not end within {limit:?}: killed"));
            }
        }
    };
    Ok(Output {
        status,
        stdout: stdout.join().unwrap_or_default(),
        stderr: stderr.join().unwrap_or_default(),
    })
}

/// Spawn `command` (a `reorient … --live ADDR` whose stderr is piped) and read its stderr
/// up to the line `live on URL`: the child, the URL, and a thread that drains the rest
/// of stderr (so that the child never blocks on it) and returns it at the end.
pub fn spawn_live_reading_url(
    mut command: Command,
) -> (std::process::Child, String, std::thread::JoinHandle<String>) {
    use std::io::{BufRead, BufReader};
    let mut child = command
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the reorient binary starts");
    let stderr = child.stderr.take().expect("stderr is piped");
    let mut lines = BufReader::new(stderr).lines();
    let url = loop {
        let line = lines
            .next()
            .expect("the run ended before it said where")
            .expect("stderr reads");
        if let Some(url) = line.strip_prefix("live on ") {
            break url.to_owned();
        }
    };
    let rest =
        std::thread::spawn(move || lines.map_while(Result::ok).collect::<Vec<_>>().join("\n"));
    (child, url, rest)
}

/// A seeded tactile push of 4 mm along the peg's axis with raw levels (so that every
/// channel of a frame is exercised), by the one-step strategy, in the lockstep simulation.
pub fn raw_axial_push_sim() -> reorient::runtime::lockstep::PegSim {
    use reorient::runtime::scenario::{Scenario, Sensing};
    let mut config = Scenario {
        sensing: Sensing::Tactile(reorient::scan::sim::SimConfig::seeded(3)),
        frame_mode: reorient_sensor::protocol::FrameMode::Raw,
        ..Scenario::default()
    };
    config.reorient.strategy = reorient::plan::Strategy::OneStep;
    config.target =
        reorient::geometry::Pose::new(config.start.position.x + 4.0, config.start.position.y, 0.0);
    reorient::runtime::lockstep::PegSim::new(config).expect("the simulation starts")
}
