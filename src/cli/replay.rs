//! `reorient replay`: a recorded session, summarised or re-run through the pipeline.
//! Argument handling and printing only; reading and reprocessing are
//! `reorient::recording`.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::Args;
use reorient::record::reprocess::{ReprocessReport, reprocess};
use reorient::record::{ChannelInfo, Session, Truncation, read_session};
use reorient::telemetry::{Telemetry, TelemetryBus};
use serde::Serialize;

use super::output::{emit, emit_json};

/// Replay a recorded session (an MCAP file from `run --record` or `scan --record`)
///
/// --headless prints what the recording holds: its channels with their schemas and
/// message counts, the records of each kind, the time span, how the run stopped, its
/// metadata, and what was lost if the file was cut off (a crash or a kill loses at most
/// the last chunk; the rest is recovered).
///
/// --reprocess re-runs the pose estimation on every recorded frame, and the state
/// estimation (φ, d, progress, and the pose the loop saw) on every control cycle whose
/// inputs were recorded, and compares with what was recorded; a recording made by the
/// same version shows no differences. --json prints the differences as one document.
///
/// Without --headless or --reprocess the recording opens in the dashboard's replay view,
/// at --speed times the recorded pace.
///
/// Examples:
///   reorient replay fixtures/peg-straight.mcap --headless
///   reorient replay run.mcap --reprocess --json
#[derive(Debug, Args)]
#[command(verbatim_doc_comment)]
pub struct ReplayArgs {
    /// The recording.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Print a summary instead of opening the dashboard.
    #[arg(long)]
    pub headless: bool,
    /// Replay pace: the recorded timing divided by this factor (2 = twice as fast).
    #[arg(long, default_value_t = 1.0, value_name = "X",
          value_parser = super::parse::finite_number, allow_hyphen_values = true)]
    pub speed: f64,
    /// Re-run the pose and state estimation on the recorded frames and compare.
    #[arg(long)]
    pub reprocess: bool,
    /// Print one JSON document on stdout and nothing else there.
    #[arg(long)]
    pub json: bool,
    /// With --headless and --live: the recording is streamed to the live clients at
    /// --speed, then the summary printed.
    #[command(flatten)]
    pub live: super::live_args::LiveArgs,
}

/// What `--headless` prints.
#[derive(Debug, Serialize)]
struct Summary {
    file: String,
    library: String,
    channels: Vec<ChannelInfo>,
    records: BTreeMap<&'static str, u64>,
    start_s: Option<f64>,
    end_s: Option<f64>,
    /// How long the replay takes at --speed.
    replay_s: f64,
    poses_found: u64,
    poses_missed: u64,
    stop: Option<String>,
    metadata: BTreeMap<String, BTreeMap<String, String>>,
    truncation: Option<Truncation>,
    incomplete_frames: u64,
}

pub fn run(args: &ReplayArgs) -> anyhow::Result<()> {
    if args.speed <= 0.0 {
        bail!("--speed must be a positive factor, got {}", args.speed);
    }
    if !args.headless && !args.reprocess {
        super::dashboard::require_terminal()?;
    }
    let session = read_session(&args.file)?;
    if !args.headless && !args.reprocess {
        // Said inside the view (the full screen would hide stderr), and after it.
        let damage = session.truncation.as_ref().map(|t| {
            format!(
                "{}; {} bytes lost after byte {}: showing the {} whole chunks before",
                t.reason, t.lost_bytes, t.valid_bytes, t.chunks
            )
        });
        let shown = reorient::tui::run_replay(session.records, damage.clone());
        if let Some(damage) = &damage {
            eprintln!("warning: {}: {damage}", args.file.display());
        }
        return shown.with_context(|| format!("the replay of {}", args.file.display()));
    }
    if let Some(t) = &session.truncation
        && !args.json
    {
        eprintln!(
            "warning: {}: {}; {} bytes lost, the {} whole chunks before are read",
            args.file.display(),
            t.reason,
            t.lost_bytes,
            t.chunks
        );
    }
    if args.live.live.is_some() {
        if !args.headless || args.reprocess {
            bail!("replay --live streams with --headless only (not the dashboard or --reprocess)");
        }
        stream_live(&session.records, args)?;
    }
    if args.reprocess {
        let report = reprocess(&session);
        return if args.json {
            emit_json(&report, false)
        } else {
            emit(&reprocess_text(&report))
        };
    }
    let summary = summarise(&session, args);
    if args.json {
        emit_json(&summary, false)
    } else {
        emit(&summary_text(&summary))
    }
}

/// Publish `records` to the live server at `--speed` times their recorded pace: each
/// record when the wall clock has come as far from the first as its `t` has, divided by
/// the speed.
fn stream_live(records: &[Telemetry], args: &ReplayArgs) -> anyhow::Result<()> {
    let mut bus = TelemetryBus::new();
    let live = args.live.start(bus.subscribe(1 << 14), args.json)?;
    let started = std::time::Instant::now();
    let first = records.first().map_or(0.0, Telemetry::time);
    for record in records {
        let due = ((record.time() - first) / args.speed).max(0.0);
        let wait = due - started.elapsed().as_secs_f64();
        if wait > 0.0 && wait.is_finite() {
            std::thread::sleep(std::time::Duration::from_secs_f64(wait));
        }
        bus.publish(record);
    }
    drop(bus);
    super::live_args::finish(live)?;
    Ok(())
}

fn kind(record: &Telemetry) -> &'static str {
    match record {
        Telemetry::Frame(_) => "frame",
        Telemetry::Pose(_) => "pose",
        Telemetry::Cycle(_) => "cycle",
        Telemetry::Plan(_) => "plan",
        Telemetry::Truth(_) => "truth",
        Telemetry::Status(_) => "status",
        Telemetry::Stopped(_) => "stopped",
        Telemetry::Transit(_) => "transit",
    }
}

fn summarise(session: &Session, args: &ReplayArgs) -> Summary {
    let mut records = BTreeMap::new();
    let (mut found, mut missed) = (0, 0);
    let mut stop = None;
    for r in &session.records {
        *records.entry(kind(r)).or_insert(0) += 1;
        match r {
            Telemetry::Pose(p) if p.pose.is_some() => found += 1,
            Telemetry::Pose(_) => missed += 1,
            Telemetry::Stopped(s) => stop = Some(format!("{} at {:.3} s", s.reason, s.t)),
            _ => {}
        }
    }
    let start_s = session.records.first().map(Telemetry::time);
    let end_s = session.records.last().map(Telemetry::time);
    Summary {
        file: args.file.display().to_string(),
        library: session.library.clone(),
        channels: session.channels.clone(),
        records,
        start_s,
        end_s,
        replay_s: end_s
            .zip(start_s)
            .map_or(0.0, |(e, s)| (e - s) / args.speed),
        poses_found: found,
        poses_missed: missed,
        stop,
        metadata: session.metadata.records().clone(),
        truncation: session.truncation.clone(),
        incomplete_frames: session.incomplete_frames,
    }
}

fn summary_text(s: &Summary) -> String {
    let mut text = format!("{}: written by {}\n", s.file, s.library);
    if let (Some(a), Some(b)) = (s.start_s, s.end_s) {
        text += &format!(
            "{a:.3} s to {b:.3} s ({:.3} s; {:.3} s to replay)\n",
            b - a,
            s.replay_s
        );
    }
    text += "channels:\n";
    for c in &s.channels {
        text += &format!(
            "  {:<24} {:<28} {:>7} messages\n",
            c.topic, c.schema, c.messages
        );
    }
    let counts: Vec<String> = s.records.iter().map(|(k, n)| format!("{n} {k}")).collect();
    text += &format!("records: {}\n", counts.join(", "));
    text += &format!(
        "poses: {} found, {} frames without one\n",
        s.poses_found, s.poses_missed
    );
    text += &format!(
        "stopped: {}\n",
        s.stop.as_deref().unwrap_or("(not recorded)")
    );
    let names: Vec<&str> = s.metadata.keys().map(String::as_str).collect();
    text += &format!("metadata: {}\n", names.join(", "));
    match &s.truncation {
        Some(t) => {
            text += &format!(
                "cut off: {}; {} bytes lost after byte {}, {} frames incomplete\n",
                t.reason, t.lost_bytes, t.valid_bytes, s.incomplete_frames
            )
        }
        None => text += "complete: the file ends with its footer\n",
    }
    text
}

fn reprocess_text(r: &ReprocessReport) -> String {
    let mut text = format!(
        "pose: {} frames re-estimated, {} compared, {} not compared (no pose was recorded for them); state: {} cycles compared, {} skipped (their inputs were not recorded)\n",
        r.frames, r.poses_compared, r.poses_not_recorded, r.cycles_compared, r.cycles_skipped
    );
    if r.differences.is_empty() {
        text += "no differences\n";
        return text;
    }
    text += &format!("{} differences:\n", r.differences.len());
    for d in r.differences.iter().take(20) {
        text += &format!(
            "  t = {:.3} s {} {}: recorded {}, reprocessed {}\n",
            d.t, d.stage, d.field, d.recorded, d.reprocessed
        );
    }
    if r.differences.len() > 20 {
        text += &format!(
            "  … {} more (--json lists them all)\n",
            r.differences.len() - 20
        );
    }
    text
}
