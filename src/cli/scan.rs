//! `reorient scan`: acquire frames from any sensor backend
//! and print their statistics; optionally record them. Argument handling and printing
//! only; the acquisition is `reorient::scan`.

use std::path::{Path, PathBuf};

use crate::cli::sensor_select::{SelectOptions, build_scanner};
use crate::cli::sensor_spec::SensorSpec;
use anyhow::{Context, anyhow, bail};
use clap::{Args, ValueEnum};
use reorient::record::replay::ReplaySpeed;
use reorient::record::{Metadata, ScanRecorder};
use reorient::scan::frame::packed;
use reorient::scan::lifecycle::DEFAULT_THRESHOLD;
use reorient::scan::runner::{RunEnd, RunOptions, spawn};
use reorient::scan::summary::{ScanSummary, SummaryBuilder};
use reorient::scan::{Frame, ScanEvent, ScanSettings};
use reorient::tactile::calibration::file::{CreepCalibration, SensorIdentity};
use reorient::tactile::calibration::onset::DEFAULT_TOUCHED_LEVEL;
use reorient::tactile::calibration::{Calibration, CreepCompensator, load_calibration};
use reorient::telemetry::records::FrameRecord;
use reorient::telemetry::{Telemetry, TelemetryBus};
use reorient_sensor::protocol::{FrameMode, Hello};

use super::output::{emit, emit_json};

/// Acquire tactile frames from a sensor backend and print their statistics
///
/// SPEC picks the backend; everything after it is the same for all of them:
///   sim                   the array model in process, rendering the ¼"×3" peg
///                         (6.35 × 76.2 mm) centred across the pad at 30°, 10 psi
///   serial:PATH[@BAUD]    the wire protocol (docs/protocol.md) on a serial device,
///                         default 115200 baud; e.g. the path `reorient emulate sensor`
///                         prints
///   parallel:gpio:CHIP    the scanning electronics of appendix A2.3 driven from this host
///                         through a GPIO chip (gpiochipN; build with --features gpio)
///   parallel:ppdev:DEV    … through a PC parallel port (/dev/parportN; --features ppdev)
///   parallel:sim          … through the simulated port (the array model behind the lines)
///   replay:FILE           an MCAP recording with frames (docs/recording.md): one made
///                         with --record, by `reorient run --record`, or a fixture
///                         (fixtures/*.mcap); at the recorded timing × --speed, or
///                         --fast; --loop to repeat
///
/// It prints: frames received, the rate achieved, taxels on (mean, min, max), the link's
/// damaged and lost messages, reboots, disconnects and reconnects (a serial scanner
/// reconnects with backoff after a hang-up or a stall), scans discarded, and errors.
/// `--json` prints the same as one JSON document. The run stops after --frames frames,
/// when a recording ends, or when a reconnect gives up (exit status 2, after printing
/// what was received).
///
/// Examples:
///   reorient scan --frames 200 --rate 500
///   reorient scan --sensor serial:/dev/pts/3@1000000 --rate 200 --record session.mcap
///   reorient scan --sensor replay:session.mcap --fast --json
///   reorient scan --sensor replay:fixtures/peg-straight.mcap --frames 1000
///   reorient scan --sensor parallel:sim --rate 1000 --threshold 40
#[derive(Debug, Args)]
#[command(verbatim_doc_comment)]
pub struct ScanArgs {
    /// The sensor backend (see above).
    #[arg(long, default_value = "sim", value_name = "SPEC")]
    pub sensor: String,
    /// Stop after this many frames.
    #[arg(
        long,
        default_value_t = 100,
        value_name = "N",
        allow_hyphen_values = true
    )]
    pub frames: u64,
    /// Frames per second to ask the device for, 1..=20000 (replay: ignored, the recording's
    /// timing).
    #[arg(
        long,
        default_value_t = 100,
        value_name = "HZ",
        allow_hyphen_values = true,
        value_parser = clap::value_parser!(u16).range(1..=20000)
    )]
    pub rate: u16,
    /// Frame mode: `bits` (the comparator's bit per taxel) or `raw` (8-bit levels; serial
    /// and sim only).
    #[arg(long, value_enum, default_value_t = ModeArg::Bits)]
    pub mode: ModeArg,
    /// Comparator threshold level, 0–255 of the ADC's scale, sent to the scanner at
    /// start. Default: the calibration's level, else 27, a half-covered taxel under the
    /// scenes' 10 psi grip (a fully covered one reads 75).
    #[arg(long, value_name = "LEVEL", allow_hyphen_values = true)]
    pub threshold: Option<u8>,
    /// The sensor's calibration (docs/calibration.md). Default:
    /// $XDG_CONFIG_HOME/reorient/calibration.toml (or ~/.config/…) if it exists. Its
    /// threshold is sent to the scanner; in raw mode its creep law compensates each
    /// frame's levels before the taxels on are counted. A malformed file is an error.
    #[arg(long, value_name = "FILE")]
    pub calibration: Option<PathBuf>,
    /// Seed of the simulated array's gain spread and read noise (sim, parallel:sim).
    #[arg(
        long,
        default_value_t = 0,
        value_name = "N",
        allow_hyphen_values = true
    )]
    pub seed: u64,
    /// Record every frame to FILE as MCAP (docs/recording.md): the frames on
    /// /tactile/frame, /tactile/bits (and /tactile/raw in raw mode), the device's stamps
    /// on /tactile/device, its Hello as the `device` metadata. An existing file is never
    /// overwritten without --force. Written in chunks of at most 1 s, each flushed whole:
    /// a crash loses at most the last one.
    #[arg(long, value_name = "FILE")]
    pub record: Option<PathBuf>,
    /// With --record: overwrite FILE if it exists.
    #[arg(long, requires = "record")]
    pub force: bool,
    /// Replay: the recorded timing divided by this factor (2 = twice as fast).
    #[arg(long, default_value_t = 1.0, value_name = "FACTOR",
          value_parser = super::parse::finite_number, conflicts_with = "fast", allow_hyphen_values = true)]
    pub speed: f64,
    /// Replay: as fast as possible.
    #[arg(long)]
    pub fast: bool,
    /// Replay: start again at the end (stops at --frames).
    #[arg(long = "loop")]
    pub looping: bool,
    /// Print one JSON document on stdout and nothing else there.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub live: super::live_args::LiveArgs,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModeArg {
    Bits,
    Raw,
}

pub fn run(args: ScanArgs) -> anyhow::Result<()> {
    let spec = SensorSpec::parse(&args.sensor)?;
    if args.frames == 0 {
        bail!("--frames must be at least 1");
    }
    if args.speed <= 0.0 {
        bail!("--speed must be a positive factor, got {}", args.speed);
    }
    if let Some(path) = &args.record
        && path.exists()
        && !args.force
    {
        bail!(
            "--record {}: the file exists; choose a new name or give --force (a recording is never overwritten without it)",
            path.display()
        );
    }
    let options = SelectOptions {
        seed: args.seed,
        replay_speed: if args.fast {
            ReplaySpeed::AsFastAsPossible
        } else {
            ReplaySpeed::Factor(args.speed)
        },
        looping: args.looping,
    };
    let calibration = load_calibration(args.calibration.as_deref())?;
    let threshold = args
        .threshold
        .or(calibration.as_ref().map(|(c, _)| c.threshold.level))
        .unwrap_or(DEFAULT_THRESHOLD);
    if let Some((c, path)) = &calibration {
        eprintln!(
            "calibration {}: threshold {} ({}){}",
            path.display(),
            c.threshold.level,
            c.threshold.method.name(),
            match c.creep.as_ref().filter(|_| c.has_creep()) {
                Some(creep) => format!(
                    ", creep c = {} τ = {} s",
                    creep.coefficient, creep.time_constant_s
                ),
                None => String::new(),
            }
        );
    }
    let settings = ScanSettings {
        rate_hz: args.rate,
        mode: match args.mode {
            ModeArg::Bits => FrameMode::Bits,
            ModeArg::Raw => FrameMode::Raw,
        },
        threshold,
    };
    let mut compensation = calibration
        .as_ref()
        .filter(|(c, _)| c.has_creep())
        .and_then(|(c, _)| FrameCompensation::new(c, threshold));
    let scanner = build_scanner(&spec, options)?;
    let run = spawn(
        scanner,
        RunOptions {
            settings,
            capacity: 4096,
            max_frames: Some(args.frames),
        },
    );
    let mut builder = SummaryBuilder::default();
    let mut recorder = None;
    let mut record_error = None;
    // The live stream: each frame as the loop would publish it (as the recording holds it).
    let mut bus = TelemetryBus::new();
    let live = args.live.start(bus.subscribe(1 << 14), args.json)?;
    for event in run.events.iter() {
        if let ScanEvent::Frame(frame) = &event
            && live.is_some()
        {
            bus.publish(&Telemetry::Frame(FrameRecord::of_frame(
                frame,
                frame.host_time_s,
            )));
        }
        if let (ScanEvent::Connected { hello, .. }, Some((c, path))) = (&event, &calibration) {
            warn_if_other_device(c, path, hello);
        }
        match (&event, compensation.as_mut()) {
            (ScanEvent::Frame(frame), Some(comp)) => {
                builder.note(&ScanEvent::Frame(comp.apply(frame)));
            }
            _ => builder.note(&event),
        }
        if let Some(path) = &args.record
            && record_error.is_none()
            && let Err(e) = record(path, &args, &settings, &event, &mut recorder)
        {
            // stop safely: every chunk closed so far is already on disk
            record_error = Some(e);
            run.request_stop();
        }
    }
    let outcome = run.wait()?;
    drop(bus);
    super::live_args::finish(live)?;
    if let (Some(writer), Some(path)) = (recorder, &args.record) {
        let closed = writer
            .finish()
            .with_context(|| format!("--record {}", path.display()));
        if let Err(e) = closed
            && record_error.is_none()
        {
            record_error = Some(e);
        }
    }
    let summary = builder.finish(&outcome);
    let failure = match (&outcome.end, record_error) {
        (_, Some(e)) => Some(e),
        (RunEnd::Failed(e), None) => Some(anyhow!("{e}")),
        _ => None,
    };
    if let Some(e) = &failure
        && summary.frames == 0
    {
        bail!("--sensor {}: {e:#}", args.sensor);
    }
    print_summary(&args, &summary, failure.as_ref())?;
    match failure {
        Some(e) => Err(e.context(format!("--sensor {} stopped", args.sensor))),
        None => Ok(()),
    }
}

/// The calibration's creep law applied to raw frames: each taxel's level divided by the
/// law's factor for its time since load (`CreepCompensator`, appendix 2.2), thresholded
/// at the run's level. Bit frames carry no level to correct and pass unchanged (their
/// compensation is the raised threshold schedule, which the scanner would have to be
/// sent frame by frame; `reorient scan` keeps one threshold).
struct FrameCompensation {
    compensator: Option<CreepCompensator>,
    calibration: CreepCalibration,
    threshold: u8,
}

impl FrameCompensation {
    /// `None` for a calibration with no creep law.
    fn new(calibration: &Calibration, threshold: u8) -> Option<Self> {
        Some(Self {
            compensator: None,
            calibration: calibration.creep.clone()?,
            threshold,
        })
    }

    fn apply(&mut self, frame: &Frame) -> Frame {
        let Some(raw) = &frame.raw else {
            return frame.clone();
        };
        let (creep, taxels) = (&self.calibration, raw.len());
        let compensator = self.compensator.get_or_insert_with(|| {
            CreepCompensator::from_calibration(creep, taxels, DEFAULT_TOUCHED_LEVEL)
        });
        let on = compensator.thresholded(frame.device_time_s, raw, self.threshold);
        Frame {
            bits: packed(on.into_iter()),
            ..frame.clone()
        }
    }
}

/// A warning on stderr when the calibration was made on another kind of device.
fn warn_if_other_device(calibration: &Calibration, path: &Path, hello: &Hello) {
    let identity = SensorIdentity::from_hello(hello);
    if let Some(differences) = calibration.sensor.mismatch(&identity) {
        eprintln!(
            "warning: calibration {} was made on another kind of sensor ({differences}); \
             its threshold and creep law may not fit this one: calibrate this sensor \
             (reorient calibrate) or pass --calibration",
            path.display(),
        );
    }
}

/// Write `event` to the recording (opened at the device's Hello, with the command's
/// settings as the `config` metadata).
fn record(
    path: &Path,
    args: &ScanArgs,
    settings: &ScanSettings,
    event: &ScanEvent,
    recorder: &mut Option<ScanRecorder>,
) -> anyhow::Result<()> {
    match event {
        ScanEvent::Connected { hello, .. } if recorder.is_none() => {
            let config = serde_json::json!({
                "command": "scan",
                "sensor": args.sensor,
                "rate_hz": settings.rate_hz,
                "mode": format!("{:?}", args.mode).to_lowercase(),
                "threshold": settings.threshold,
                "seed": args.seed,
            });
            let extra = Metadata::new()
                .with_json("config", &config)
                .map_err(|e| anyhow!(e))?;
            *recorder = Some(
                ScanRecorder::create(path, args.force, hello, extra)
                    .with_context(|| format!("--record {}", path.display()))?
                    .with_log_clock(super::session_recording::log_clock()),
            );
        }
        ScanEvent::Frame(frame) => {
            if let Some(writer) = recorder.as_mut() {
                writer
                    .write_frame(frame)
                    .with_context(|| format!("--record {}", path.display()))?;
            }
        }
        _ => {}
    }
    Ok(())
}

fn print_summary(
    args: &ScanArgs,
    s: &ScanSummary,
    failure: Option<&anyhow::Error>,
) -> anyhow::Result<()> {
    if args.json {
        let mut value = serde_json::to_value(s)?;
        if let Some(map) = value.as_object_mut() {
            map.insert("sensor".into(), args.sensor.clone().into());
            map.insert("rate_asked_hz".into(), args.rate.into());
            map.insert(
                "stopped_by".into(),
                failure.map(|e| format!("{e:#}")).into(),
            );
        }
        return emit_json(&value, false);
    }
    let mut text = String::new();
    if let Some(d) = &s.device {
        text += &format!(
            "sensor {}: {}x{} taxels at {} µm, firmware {}.{}, up to {} frames/s, boot {}\n",
            args.sensor,
            d.rows,
            d.cols,
            d.pitch_um,
            d.firmware[0],
            d.firmware[1],
            d.max_rate_hz,
            d.boot_count
        );
    }
    text += &format!(
        "{} frames in {:.3} s: {:.1} frames/s (asked {}), threshold {}\n",
        s.frames,
        s.seconds,
        s.rate_hz,
        args.rate,
        s.threshold.map_or("-".into(), |t| t.to_string())
    );
    text += &format!(
        "taxels on: mean {:.1}, min {}, max {}\n",
        s.taxels_on_mean, s.taxels_on_min, s.taxels_on_max
    );
    text += &format!(
        "link: {} CRC, {} COBS, {} length errors, {} unsupported, {} messages lost; {} reboots, {} disconnects, {} reconnects; {} scans discarded, {} events dropped\n",
        s.crc_errors,
        s.cobs_errors,
        s.length_errors,
        s.unsupported,
        s.lost,
        s.reboots,
        s.disconnects,
        s.reconnects,
        s.discarded,
        s.dropped_events
    );
    if s.max_scan_rate_hz > 0.0 {
        text += &format!(
            "the port scans a frame in {:.1} µs: up to {:.0} frames/s back to back\n",
            1e6 / s.max_scan_rate_hz,
            s.max_scan_rate_hz
        );
    }
    for e in &s.errors {
        text += &format!("error: {e}\n");
    }
    emit(&text)
}
