//! `reorient decode CAPTURE`: a raw capture of the tactile link decoded into its messages
//! and link statistics. Argument handling and printing only; the decoding is
//! `reorient_sensor::capture`.

use std::path::PathBuf;

use super::output::outln;
use anyhow::Context;
use clap::Args;
use reorient_sensor::capture::{CaptureReport, decode_capture};
use serde_json::json;

/// Decode a raw byte capture of the tactile link into frames and link statistics
///
/// CAPTURE is what `cat /dev/ttyUSB0 > capture.bin` saves: the device → host bytes as
/// they came. Every message is checked (COBS, length, CRC-32C; docs/protocol.md) and
/// damaged ones are dropped and counted; gaps in `seq` are counted as lost.
///
/// `--json` prints one document:
/// {"frames": [{"seq", "t_us", "mode", "threshold", "on": [[row, col], ...]}],
///  "stats": {"crc_errors", "cobs_errors", "length_errors", "lost", ...}}
/// where "on" lists the taxels set (mode 0) or at or above the threshold (mode 1).
#[derive(Debug, Args)]
#[command(verbatim_doc_comment)]
pub struct DecodeArgs {
    /// The capture file.
    pub capture: PathBuf,
    /// Print one JSON document on stdout and nothing else there.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: DecodeArgs) -> anyhow::Result<()> {
    let bytes = std::fs::read(&args.capture)
        .with_context(|| format!("reading capture {}", args.capture.display()))?;
    let report = decode_capture(&bytes);
    if args.json {
        outln!("{}", serde_json::to_string(&as_json(&report))?);
    } else {
        print_summary(&report, bytes.len());
    }
    Ok(())
}

fn as_json(report: &CaptureReport) -> serde_json::Value {
    let frames: Vec<_> = report
        .frames
        .iter()
        .map(|f| {
            json!({
                "seq": f.seq,
                "t_us": f.t_us,
                "mode": f.mode,
                "threshold": f.threshold,
                "rows": f.rows,
                "cols": f.cols,
                "on": f.on.iter().map(|&(r, c)| [r, c]).collect::<Vec<_>>(),
            })
        })
        .collect();
    let s = report.stats;
    json!({
        "frames": frames,
        "stats": {
            "crc_errors": s.crc_errors,
            "cobs_errors": s.cobs_errors,
            "length_errors": s.length_errors,
            "lost": s.lost,
            "unsupported": s.unsupported,
            "restarts": s.restarts,
            "messages": s.messages,
            "bytes": s.bytes,
            "hellos": report.hellos.len(),
            "statuses": report.statuses.len(),
            "device_errors": report.errors.len(),
            "host_messages": report.host_messages,
        },
    })
}

fn print_summary(report: &CaptureReport, len: usize) {
    outln!(
        "{len} bytes: {} messages accepted, {} frames",
        report.stats.messages,
        report.frames.len()
    );
    for (seq, t_us, h) in &report.hellos {
        outln!(
            "  hello  seq {seq:>5}  t {t_us:>10} us  firmware {}.{}  {}x{} taxels at {} um  boot {}",
            h.firmware_major,
            h.firmware_minor,
            h.rows,
            h.cols,
            h.pitch_um,
            h.boot_count
        );
    }
    for f in &report.frames {
        outln!(
            "  frame  seq {:>5}  t {:>10} us  mode {}  threshold {:>3}  {:>4} of {} taxels on",
            f.seq,
            f.t_us,
            f.mode,
            f.threshold,
            f.on.len(),
            usize::from(f.rows) * usize::from(f.cols)
        );
    }
    if let Some((_, _, s)) = report.statuses.last() {
        outln!(
            "  last status: {} frames sent, {} commands rejected, scanning at {:.2} frames/s",
            s.frames_sent,
            s.commands_rejected,
            f64::from(s.scan_rate_mhz) / 1000.0
        );
    }
    let s = report.stats;
    outln!(
        "link: {} CRC errors, {} COBS errors, {} length errors, {} unsupported, {} lost, {} restarts",
        s.crc_errors,
        s.cobs_errors,
        s.length_errors,
        s.unsupported,
        s.lost,
        s.restarts
    );
}
