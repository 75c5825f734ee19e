//! Recording from the command line: the metadata of a run, `--record FILE` on a run, and
//! the dashboard's record key (a new file per recording, in a directory).

use std::path::{Path, PathBuf};

use anyhow::Context;
use reorient::record::LogClock;
use reorient::record::metadata::{Metadata, peg_sim_config};
use reorient::record::recorder::{Recorder, RecorderHandle};
use reorient::runtime::scenario::Scenario;
use reorient::tactile::calibration::Calibration;
use reorient::tactile::calibration::file::rfc3339_utc;
use reorient::telemetry::{Telemetry, TelemetrySubscriber};
use reorient::tui::RecordToggle;

/// Records a recorder may fall behind by before the oldest are dropped: ten seconds of a
/// run's output (frames, poses, cycles and truth at 100 Hz).
pub const RECORDER_CAPACITY: usize = 4096;

/// The metadata of a peg run: its config, and the calibration in force.
pub fn run_metadata(
    config: &Scenario,
    calibration: Option<&Calibration>,
) -> anyhow::Result<Metadata> {
    let mut metadata = Metadata::new()
        .with_json("config", &peg_sim_config(config))
        .map_err(anyhow::Error::msg)?;
    if let Some(c) = calibration {
        metadata = metadata
            .with_json("calibration", c)
            .map_err(anyhow::Error::msg)?;
    }
    Ok(metadata)
}

/// The log clock of everything this process records or serves live: the wall clock,
/// with the loop's t = 0 at the first call (made when the loop starts), so the recording
/// and the live stream of a run carry the same log times and Foxglove's timeline shows
/// when the run happened (the records keep the loop's clock).
pub fn log_clock() -> LogClock {
    static CLOCK: std::sync::OnceLock<LogClock> = std::sync::OnceLock::new();
    *CLOCK.get_or_init(LogClock::wall_now)
}

/// Refuse a `--record` path that cannot be a new recording (a directory, or in a directory
/// that does not exist), before any work: the recorder opens it only once the run starts.
pub fn check_record_path(path: &Path) -> anyhow::Result<()> {
    if path.is_dir() {
        anyhow::bail!("--record {}: is a directory", path.display());
    }
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty());
    if let Some(parent) = parent
        && !parent.is_dir()
    {
        anyhow::bail!(
            "--record {}: the directory {} does not exist",
            path.display(),
            parent.display()
        );
    }
    Ok(())
}

/// Open `path` for recording and start writing what `subscriber` receives, on
/// [`log_clock`], after the `latched` records.
pub fn start(
    path: &Path,
    force: bool,
    metadata: &Metadata,
    latched: &[Telemetry],
    subscriber: TelemetrySubscriber<Telemetry>,
) -> anyhow::Result<RecorderHandle> {
    let recorder = Recorder::create(path, force, metadata)
        .with_context(|| format!("--record {}", path.display()))?
        .with_log_clock(log_clock())
        .with_latched(latched)
        .with_context(|| format!("--record {}", path.display()))?;
    Ok(recorder.spawn(subscriber)?)
}

/// The dashboard's record key: each start opens a new file `DIR/session-<UTC time>.mcap`
/// (never an existing one) and writes the latched records it is given (the plan in
/// force), then the stream from then on; each stop closes it. `tap` is a subscription
/// opened before the loop started; between recordings its records are discarded.
pub fn dashboard_toggle(
    dir: PathBuf,
    metadata: Metadata,
    tap: TelemetrySubscriber<Telemetry>,
) -> RecordToggle {
    let mut running: Option<(RecorderHandle, PathBuf)> = None;
    Box::new(move |on: bool, latched: &[Telemetry]| {
        if !on {
            let Some((handle, path)) = running.take() else {
                return Err("not recording".into());
            };
            let summary = handle.finish().map_err(|e| e.to_string())?;
            return Ok(format!(
                "recorded {} records to {} ({} dropped)",
                summary.records,
                path.display(),
                summary.dropped
            ));
        }
        if running.is_some() {
            return Err("already recording".into());
        }
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_secs())
            .unwrap_or(0);
        let name = format!("session-{}.mcap", rfc3339_utc(now).replace(':', "-"));
        let path = dir.join(name);
        // What waited while not recording is not part of this recording.
        for _ in tap.receiver.try_iter() {}
        let handle =
            start(&path, false, &metadata, latched, tap.clone()).map_err(|e| format!("{e:#}"))?;
        let shown = format!("recording to {}", path.display());
        running = Some((handle, path));
        Ok(shown)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use reorient::record::reader::read_session;
    use reorient::telemetry::StopReason;
    use reorient::telemetry::TelemetryBus;
    use reorient::telemetry::records::{PlanRecord, StoppedRecord};

    fn stop(t: f64) -> Telemetry {
        Telemetry::Stopped(StoppedRecord {
            t,
            reason: StopReason::EmergencyStop,
        })
    }

    #[test]
    fn the_record_key_writes_what_came_while_recording_into_a_new_file() {
        let dir = tempfile::tempdir().unwrap();
        let mut bus = TelemetryBus::new();
        let tap = bus.subscribe(RECORDER_CAPACITY);
        let mut toggle = dashboard_toggle(dir.path().to_path_buf(), Metadata::new(), tap);
        assert!(toggle(false, &[]).is_err(), "not recording yet");
        bus.publish(&stop(0.5)); // before the recording: not in it
        // The plan in force, published before the recording: latched into it first.
        let plan = Telemetry::Plan(PlanRecord {
            t: 0.25,
            strategy: "multi-push".into(),
            branch: "plan".into(),
            target: [30.0, 28.0, 0.1],
            steps: Vec::new(),
        });
        let started = toggle(true, std::slice::from_ref(&plan)).unwrap();
        assert!(toggle(true, &[]).is_err(), "already recording");
        bus.publish(&stop(1.0));
        bus.publish(&stop(2.0));
        let done = toggle(false, &[]).unwrap();
        assert!(done.contains("recorded 3 records"), "{started} / {done}");
        let file = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| p.extension().is_some_and(|x| x == "mcap"))
            .expect("a session file");
        let session = read_session(&file).unwrap();
        let times: Vec<f64> = session.records.iter().map(Telemetry::time).collect();
        assert_eq!(times, vec![0.25, 1.0, 2.0]);
        assert_eq!(session.records[0], plan);
    }
}
