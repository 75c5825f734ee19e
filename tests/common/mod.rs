//! Helpers shared by the integration tests: run the built binary and read its output
//! (each takes the arguments as one whitespace-separated line), and the brute-force
//! mechanics reference.

#![allow(dead_code)]

use std::process::{Command, Output};

pub mod brute_force;
pub mod cli;
pub mod synthetic_frames;

/// Run `reorient` with the arguments of `line`.
pub fn reorient(line: &str) -> Output {
    Command::new(env!("CARGO_BIN_EXE_reorient"))
        .args(line.split_whitespace())
        .output()
        .expect("the reorient binary runs")
}

/// Run `reorient`, expect success and exactly one JSON document on stdout.
pub fn reorient_json(line: &str) -> serde_json::Value {
    let output = reorient(line);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "`{line}` failed: {stderr}");
    serde_json::from_slice(&output.stdout).expect("stdout is exactly one JSON document")
}

/// Run `reorient`, expect exit status 2, a message on stderr containing `needle`, nothing
/// on stdout and no panic.
pub fn assert_refused(line: &str, needle: &str) {
    let output = reorient(line);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "`{line}`: {stderr}");
    assert!(
        stderr.contains(needle),
        "`{line}`: expected `{needle}` in {stderr}"
    );
    assert!(!stderr.contains("panicked"), "`{line}` panicked: {stderr}");
    assert!(output.stdout.is_empty(), "`{line}` printed on stdout");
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
