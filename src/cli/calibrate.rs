//! `reorient calibrate threshold|creep`: run a calibration on a sensor (live, simulated
//! or recorded) and write it to the calibration TOML. Argument handling, file I/O and
//! printing only; the computations are `reorient::tactile::calibration`'s and the
//! scanner driving `reorient::scan::procedure`'s.

use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use crate::cli::sensor_select::{SelectOptions, build_scanner};
use crate::cli::sensor_spec::SensorSpec;
use anyhow::{Context, anyhow, bail};
use clap::{Args, Subcommand};
use reorient::record::replay::ReplaySpeed;
use reorient::scan::procedure::{
    HoldTestError, next_frame, record_hold_areas, record_hold_levels, sweep_areas,
};
use reorient::scan::sim::{SimConfig, SimScanner, default_scene};
use reorient::scan::{Frame, Hello, ScanSettings, Scanner, VirtualClock};
use reorient::tactile::calibration::creep_area::fit_creep_from_areas;
use reorient::tactile::calibration::file::{
    CreepCalibration, CreepFitSource, SensorIdentity, ThresholdCalibration,
};
use reorient::tactile::calibration::onset::DEFAULT_TOUCHED_LEVEL;
use reorient::tactile::calibration::threshold::{
    DEFAULT_PLATEAU_TOLERANCE, otsu_threshold, sweep_plateau,
};
use reorient::tactile::calibration::{
    Calibration, CreepFitOptions, HoldRecorder, SweepPoint, ThresholdMethod, calibration_to_update,
    fit_creep_law, rfc3339_utc,
};
use reorient_sensor::protocol::FrameMode;
use serde_json::json;

use super::output::{emit, emit_json};

/// Calibrate the tactile sensor: its comparator threshold, or its creep (thesis
/// appendix 2.2: the ink's conductance creeps "over 700 % in 15 minutes at 10 psi",
/// which swells the thresholded patch of a constant load).
///
/// The result goes to a calibration file (TOML: the sensor's identity from its Hello,
/// the date, the threshold, the creep law; docs/calibration.md) with --out. An existing
/// file is never overwritten without --force; with --force the new section is merged
/// into it (the other section kept, when the file is for the same device).
///
/// Examples:
///   reorient calibrate threshold --method sweep --out sensor.toml
///   reorient calibrate threshold --method otsu --sensor serial:/dev/ttyUSB0 --json
///   reorient calibrate creep --duration 900 --out sensor.toml --force
///   reorient calibrate creep --sensor replay:hold.mcap --per-taxel
///   reorient calibrate creep --sensor parallel:sim --comparator --duration 60 --rate 20
///   reorient calibrate show sensor.toml
#[derive(Debug, Args)]
#[command(verbatim_doc_comment)]
pub struct CalibrateArgs {
    #[command(subcommand)]
    pub what: Calibrate,
}

#[derive(Debug, Subcommand)]
pub enum Calibrate {
    /// Choose the comparator threshold.
    ///
    /// --method:
    ///   fixed:L   the level L (0–255), as given; the sensor is only asked its Hello
    ///   otsu      Otsu's level of the raw levels of --frames frames with contact (the
    ///             level that best separates loaded from unloaded taxels; raw frames:
    ///             sim, serial, or a raw recording)
    ///   sweep     step the device's threshold from --from to --to, count the taxels on
    ///             at each, and take the middle of the widest plateau (the run of levels
    ///             where the area changes by under --tolerance of itself per level): for
    ///             comparator-only devices (any sensor that takes SetThreshold; not a
    ///             recording). Keep the load on during the sweep; at --rate 1000 the
    ///             sweep takes a quarter of a second, before creep grows much.
    ///
    /// On the default `sim` sensor (the ¼"×3" peg at 10 psi, on a virtual clock) the
    /// area falls gently from level ~5 to ~63 and steeply past the fully covered taxels'
    /// 75; the sweep chooses level 33–34 (seeds 0–4), where the patch is ~248 taxels
    /// against the footprint's 236.
    #[command(verbatim_doc_comment)]
    Threshold(ThresholdArgs),
    /// Measure the sensor's creep in a hold test and fit the log-time law
    /// x(t) = x0·(1 + c·log10(1 + t/τ)) (appendix 2.2).
    ///
    /// Keep a constant load on the sensor from the start for --duration seconds; raw
    /// levels are read at --rate, each taxel's time counted from the first frame it was
    /// touched. c and τ are fitted for the whole sensor (--per-taxel: also each taxel's
    /// own c). `sim` runs on a virtual clock (a 900 s hold takes seconds); a recording is
    /// read as fast as possible; a live sensor takes the real time.
    ///
    /// --comparator: for a device without raw levels (parallel ports, bit-mode links), the
    /// law is fitted from the contact area under a few thresholds instead.
    ///
    /// The fit is then used to compensate: each taxel's raw level is divided by the
    /// law's factor for its time since load before thresholding, or, on a comparator-only
    /// device, the threshold is raised by the same factor over time.
    #[command(verbatim_doc_comment)]
    Creep(CreepArgs),
    /// Load a calibration file, check it, and print it (what a run loads at start).
    ///
    /// A corrupt file, an unknown field, or a NaN, infinite or out-of-range value is
    /// refused with the field's name.
    #[command(verbatim_doc_comment)]
    Show(ShowArgs),
}

#[derive(Debug, Args)]
pub struct ShowArgs {
    /// The calibration file (TOML).
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Print one JSON document on stdout and nothing else there.
    #[arg(long)]
    pub json: bool,
}

/// What both calibrations share.
#[derive(Debug, Args)]
pub struct CommonArgs {
    /// The sensor backend, as for `reorient scan` (sim, serial:PATH[@BAUD],
    /// parallel:sim|gpio:CHIP|ppdev:DEV, replay:FILE).
    #[arg(long, default_value = "sim", value_name = "SPEC")]
    pub sensor: String,
    /// Seed of the simulated array's gain spread and read noise (sim, parallel:sim).
    #[arg(
        long,
        default_value_t = 0,
        value_name = "N",
        allow_hyphen_values = true
    )]
    pub seed: u64,
    /// Write the calibration to FILE (TOML).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Merge into an existing --out file (replacing the section calibrated now).
    #[arg(long)]
    pub force: bool,
    /// Print one JSON document on stdout and nothing else there.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct ThresholdArgs {
    /// fixed:L, otsu or sweep (see above).
    #[arg(long, value_name = "METHOD", value_parser = parse_method)]
    pub method: MethodArg,
    /// otsu: frames to pool.
    #[arg(
        long,
        default_value_t = 20,
        value_name = "N",
        allow_hyphen_values = true
    )]
    pub frames: usize,
    /// Frames per second to ask for, 1..=20000.
    #[arg(
        long,
        default_value_t = 1000,
        value_name = "HZ",
        allow_hyphen_values = true,
        value_parser = clap::value_parser!(u16).range(1..=20000)
    )]
    pub rate: u16,
    /// sweep: the first level.
    #[arg(
        long,
        default_value_t = 1,
        value_name = "LEVEL",
        allow_hyphen_values = true
    )]
    pub from: u8,
    /// sweep: the last level.
    #[arg(
        long,
        default_value_t = 254,
        value_name = "LEVEL",
        allow_hyphen_values = true
    )]
    pub to: u8,
    /// sweep: frames averaged at each level.
    #[arg(
        long,
        default_value_t = 1,
        value_name = "N",
        allow_hyphen_values = true
    )]
    pub frames_per_level: usize,
    /// sweep: the largest relative area change per level inside a plateau.
    #[arg(long, default_value_t = DEFAULT_PLATEAU_TOLERANCE, value_name = "FRACTION",
          value_parser = super::parse::finite_number, allow_hyphen_values = true)]
    pub tolerance: f64,
    #[command(flatten)]
    pub common: CommonArgs,
}

#[derive(Debug, Args)]
pub struct CreepArgs {
    /// Length of the hold test, s (device time; virtual for sim), in (0, 7200]; with
    /// --rate, at most 18000 frames in all (each loaded taxel's samples are kept for the
    /// fit).
    #[arg(long, default_value_t = 900.0, value_name = "S",
          value_parser = super::parse::finite_number, allow_hyphen_values = true)]
    pub duration: f64,
    /// Frames per second during the hold, in 1..=1000 (early samples fix τ: keep it ≥ 1).
    #[arg(long, default_value_t = 1, value_name = "HZ",
          value_parser = clap::value_parser!(u16).range(1..=1000), allow_hyphen_values = true)]
    pub rate: u16,
    /// Also fit each taxel's own creep coefficient.
    #[arg(long, conflicts_with = "comparator")]
    pub per_taxel: bool,
    /// Comparator-only device (no raw levels): sweep the threshold at the load's onset
    /// (at 1000 frames/s), then record the contact area under --levels in turn, one per
    /// frame, and fit the law to the areas.
    #[arg(long)]
    pub comparator: bool,
    /// --comparator: the thresholds cycled during the hold (high enough to stay informative
    /// as creep multiplies the levels by up to ~8).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "40,80,160,240",
        value_name = "L,L,..",
        allow_hyphen_values = true
    )]
    pub levels: Vec<u8>,
    #[command(flatten)]
    pub common: CommonArgs,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MethodArg {
    Fixed(u8),
    Otsu,
    Sweep,
}

fn parse_method(text: &str) -> Result<MethodArg, String> {
    match text {
        "otsu" => Ok(MethodArg::Otsu),
        "sweep" => Ok(MethodArg::Sweep),
        _ => text
            .strip_prefix("fixed:")
            .and_then(|l| l.parse::<u8>().ok())
            .map(MethodArg::Fixed)
            .ok_or_else(|| format!("`{text}`: expected fixed:L (L a level 0–255), otsu or sweep")),
    }
}

pub fn run(args: CalibrateArgs) -> anyhow::Result<()> {
    match args.what {
        Calibrate::Threshold(a) => threshold(&a),
        Calibrate::Creep(a) => creep(&a),
        Calibrate::Show(a) => show(&a),
    }
}

fn show(args: &ShowArgs) -> anyhow::Result<()> {
    let calibration = load(&args.file)?;
    if args.json {
        return emit_json(&calibration, false);
    }
    let s = calibration.sensor;
    let t = calibration.threshold;
    let mut text = format!(
        "{}: made {}
sensor: {}x{} taxels at {} µm, firmware {}.{}, boot {}
threshold {} ({})",
        args.file.display(),
        if calibration.created.is_empty() {
            "(no date)"
        } else {
            &calibration.created
        },
        s.rows,
        s.cols,
        s.pitch_um,
        s.firmware[0],
        s.firmware[1],
        s.boot_count,
        t.level,
        t.method.name()
    );
    if let Some([a, b]) = t.plateau {
        text += &format!(", plateau {a}..={b}");
    }
    text += &match &calibration.creep {
        Some(c) => format!(
            "\ncreep: c = {:.4}, τ = {:.3} s, residual {:.3} {}, hold {:.0} s, {} per-taxel coefficients\n",
            c.coefficient,
            c.time_constant_s,
            c.residual_rms,
            match c.fitted_from {
                CreepFitSource::Levels => "levels",
                CreepFitSource::Areas => "taxels (fitted from areas)",
            },
            c.hold_s,
            c.taxels.len()
        ),
        None => "\ncreep: none (no law fitted: no compensation)\n".to_string(),
    };
    emit(&text)
}

/// Read and check a calibration file.
fn load(path: &Path) -> anyhow::Result<Calibration> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the calibration file", path.display()))?;
    Calibration::from_toml(&text).with_context(|| format!("{}", path.display()))
}

/// A configured scanner for `--sensor`: `sim` on a virtual clock, a recording as fast as
/// possible, anything else on the real clock.
fn open_sensor(common: &CommonArgs) -> anyhow::Result<(Box<dyn Scanner>, Hello)> {
    let spec = SensorSpec::parse(&common.sensor)?;
    let mut scanner: Box<dyn Scanner> = if spec == SensorSpec::Sim {
        let config = SimConfig::seeded(common.seed);
        Box::new(SimScanner::new(
            config,
            Box::new(default_scene(config.layout)),
            VirtualClock::new(),
        )?)
    } else {
        let options = SelectOptions {
            seed: common.seed,
            replay_speed: ReplaySpeed::AsFastAsPossible,
            looping: false,
        };
        build_scanner(&spec, options)?
    };
    let hello = scanner
        .configure()
        .with_context(|| format!("--sensor {}", common.sensor))?;
    Ok((scanner, hello))
}

fn start(
    scanner: &mut dyn Scanner,
    common: &CommonArgs,
    settings: ScanSettings,
) -> anyhow::Result<()> {
    scanner
        .activate(settings)
        .with_context(|| format!("--sensor {}: cannot start scanning", common.sensor))
}

/// A frame's raw levels, or a clear refusal.
fn raw_levels<'a>(frame: &'a Frame, sensor: &str) -> anyhow::Result<&'a [u8]> {
    frame.raw.as_deref().with_context(|| {
        format!("--sensor {sensor}: its frames carry no raw levels (a comparator-only device, or a bit-mode recording); use --method sweep for the threshold")
    })
}

fn threshold(args: &ThresholdArgs) -> anyhow::Result<()> {
    let common = &args.common;
    // Every value is checked whatever the method, before the sensor is opened.
    if args.frames == 0 {
        bail!("--frames must be at least 1");
    }
    if args.frames_per_level == 0 {
        bail!("--frames-per-level must be at least 1");
    }
    if !(args.tolerance > 0.0 && args.tolerance < 1.0) {
        bail!(
            "--tolerance must be a fraction in (0, 1), got {}",
            args.tolerance
        );
    }
    check_out(common)?;
    let (mut scanner, hello) = open_sensor(common)?;
    let mut report = serde_json::Map::new();
    let section = match args.method {
        MethodArg::Fixed(level) => ThresholdCalibration {
            level,
            method: ThresholdMethod::Fixed,
            plateau: None,
        },
        MethodArg::Otsu => {
            start(
                scanner.as_mut(),
                common,
                settings(args.rate, FrameMode::Raw),
            )?;
            let mut frames = Vec::new();
            while frames.len() < args.frames {
                let Some(frame) = next_frame(scanner.as_mut())? else {
                    break;
                };
                frames.push(frame);
            }
            let levels = frames
                .iter()
                .map(|f| raw_levels(f, &common.sensor))
                .collect::<anyhow::Result<Vec<_>>>()?;
            let level = otsu_threshold(&levels, DEFAULT_TOUCHED_LEVEL)
                .with_context(|| format!("--sensor {}", common.sensor))?;
            report.insert("frames".into(), frames.len().into());
            ThresholdCalibration {
                level,
                method: ThresholdMethod::Otsu,
                plateau: None,
            }
        }
        MethodArg::Sweep => {
            if args.from >= args.to {
                bail!("--from {} must be below --to {}", args.from, args.to);
            }
            start(
                scanner.as_mut(),
                common,
                settings(args.rate, FrameMode::Bits),
            )?;
            let levels: Vec<u8> = (args.from..=args.to).collect();
            let points: Vec<SweepPoint> =
                sweep_areas(scanner.as_mut(), &levels, args.frames_per_level)
                    .with_context(|| format!("--sensor {}: the sweep", common.sensor))?;
            let taxels = usize::from(hello.rows) * usize::from(hello.cols);
            let plateau = sweep_plateau(&points, taxels, args.tolerance)
                .with_context(|| format!("--sensor {}", common.sensor))?;
            report.insert("plateau".into(), serde_json::to_value(plateau)?);
            report.insert("sweep".into(), serde_json::to_value(&points)?);
            ThresholdCalibration {
                level: plateau.level,
                method: ThresholdMethod::Sweep,
                plateau: Some([plateau.from_level, plateau.to_level]),
            }
        }
    };
    let _ = scanner.deactivate();
    let text = format!(
        "threshold {} ({})\n{}",
        section.level,
        section.method.name(),
        section.plateau.map_or(String::new(), |[a, b]| format!(
            "plateau: levels {a}..={b}\n"
        ))
    );
    report.insert("threshold".into(), serde_json::to_value(section)?);
    finish(common, &hello, report, &text, |c| c.threshold = section)
}

fn creep(args: &CreepArgs) -> anyhow::Result<()> {
    let common = &args.common;
    if !(args.duration > 0.0 && args.duration <= MAX_HOLD_S) {
        bail!(
            "--duration must be in (0, {MAX_HOLD_S}] s, got {}",
            args.duration
        );
    }
    let frames = args.duration * f64::from(args.rate);
    if frames > MAX_HOLD_FRAMES {
        bail!(
            "--duration {} s at --rate {} Hz is {frames} frames; at most {MAX_HOLD_FRAMES} are kept for the fit",
            args.duration,
            args.rate
        );
    }
    if args.comparator && args.levels.is_empty() {
        bail!("--levels: give at least one threshold level");
    }
    check_out(common)?;
    let (mut scanner, hello) = open_sensor(common)?;
    let (section, mut report, text) = if args.comparator {
        creep_from_areas(args, scanner.as_mut())?
    } else {
        creep_from_levels(args, scanner.as_mut(), &hello)?
    };
    let _ = scanner.deactivate();
    let growth = section.law().factor(section.hold_s) - 1.0;
    let text = format!(
        "{text}the fitted law grows a loaded taxel's level by {:.0} % over the hold\n",
        growth * 100.0
    );
    report.insert("creep".into(), serde_json::to_value(&section)?);
    report.insert("growth_over_hold".into(), growth.into());
    finish(common, &hello, report, &text, |c| {
        c.creep = Some(section.clone())
    })
}

/// The longest hold test (s): two hours, eight times the thesis's 15 minutes.
const MAX_HOLD_S: f64 = 7200.0;
/// The most frames a hold test keeps: each loaded taxel keeps a sample per frame for the
/// fit (16 bytes), so 18000 frames of a full 44×44 patch are about 560 MB at worst.
const MAX_HOLD_FRAMES: f64 = 18_000.0;

type CreepOutcome = (
    CreepCalibration,
    serde_json::Map<String, serde_json::Value>,
    String,
);

/// The hold test on raw levels.
fn creep_from_levels(
    args: &CreepArgs,
    scanner: &mut dyn Scanner,
    hello: &Hello,
) -> anyhow::Result<CreepOutcome> {
    let common = &args.common;
    start(scanner, common, settings(args.rate, FrameMode::Raw))?;
    let taxels = usize::from(hello.rows) * usize::from(hello.cols);
    let mut recorder = HoldRecorder::new(taxels, DEFAULT_TOUCHED_LEVEL);
    record_hold_levels(scanner, args.duration, &mut recorder).map_err(|e| match e {
        HoldTestError::NoRawLevels => anyhow!(
            "--sensor {}: {e}; use --comparator for a hold test on the comparator's areas",
            common.sensor
        ),
        other => {
            anyhow::Error::new(other).context(format!("--sensor {}: the hold test", common.sensor))
        }
    })?;
    let options = CreepFitOptions {
        per_taxel: args.per_taxel,
        ..CreepFitOptions::default()
    };
    let fit = fit_creep_law(&recorder.holds(), options).with_context(|| {
        format!(
            "--sensor {}: the hold test ({} frames, {} taxels loaded)",
            common.sensor,
            recorder.frames(),
            recorder.loaded_taxels()
        )
    })?;
    let section = CreepCalibration::from_fit(&fit);
    let text = format!(
        "creep: c = {:.4}, τ = {:.3} s (RMS residual {:.3} levels; {} taxels, {} samples over {:.0} s)\n",
        fit.law.coefficient,
        fit.law.time_constant_s,
        fit.residual_rms,
        fit.taxels_used,
        fit.samples_used,
        fit.span_s
    );
    let mut report = serde_json::Map::new();
    report.insert("method".into(), "raw levels".into());
    report.insert("frames".into(), recorder.frames().into());
    report.insert("taxels_used".into(), fit.taxels_used.into());
    report.insert("samples_used".into(), fit.samples_used.into());
    Ok((section, report, text))
}

/// The hold test of a comparator-only device: an onset sweep, then areas under
/// `--levels` in turn. Time under load is counted from the first frame with contact.
fn creep_from_areas(args: &CreepArgs, scanner: &mut dyn Scanner) -> anyhow::Result<CreepOutcome> {
    let common = &args.common;
    let context = || format!("--sensor {}: the comparator hold test", common.sensor);
    start(scanner, common, settings(1000, FrameMode::Bits))?;
    // the load is on from the start: the first frame is the onset
    let first = next_frame(scanner)?.with_context(|| format!("{}: no frames", context()))?;
    if first.on_count() == 0 {
        bail!(
            "{}: no taxel is on at threshold {} at the start: put the load on before starting",
            context(),
            first.threshold
        );
    }
    let onset_s = first.device_time_s;
    let levels: Vec<u8> = (1..=254).collect();
    let sweep: Vec<SweepPoint> = sweep_areas(scanner, &levels, 1).with_context(context)?;
    scanner.deactivate().with_context(context)?;
    start(scanner, common, settings(args.rate, FrameMode::Bits))?;
    let hold =
        record_hold_areas(scanner, &args.levels, onset_s, args.duration).with_context(context)?;
    let fit = fit_creep_from_areas(&sweep, &hold).with_context(context)?;
    let section = CreepCalibration::from_area_fit(&fit, hold.last().map_or(0.0, |s| s.loaded_s));
    let text = format!(
        "creep (comparator only, from the area under levels {:?}): c = {:.4}, τ = {:.3} s (RMS residual {:.2} taxels over {} frames)\n",
        args.levels, fit.law.coefficient, fit.law.time_constant_s, fit.residual_rms, fit.samples
    );
    let mut report = serde_json::Map::new();
    report.insert("method".into(), "comparator areas".into());
    report.insert("frames".into(), fit.samples.into());
    report.insert("residual_rms_taxels".into(), fit.residual_rms.into());
    Ok((section, report, text))
}

fn settings(rate_hz: u16, mode: FrameMode) -> ScanSettings {
    ScanSettings {
        rate_hz,
        mode,
        ..ScanSettings::default()
    }
}

/// Refuse an existing --out without --force before any work is done.
fn check_out(common: &CommonArgs) -> anyhow::Result<()> {
    if let Some(path) = &common.out
        && path.exists()
        && !common.force
    {
        bail!(
            "--out {}: the file exists; pass --force to merge this calibration into it",
            path.display()
        );
    }
    Ok(())
}

/// Write (or merge) the calibration and print the report.
fn finish(
    common: &CommonArgs,
    hello: &Hello,
    mut report: serde_json::Map<String, serde_json::Value>,
    text: &str,
    set: impl FnOnce(&mut Calibration),
) -> anyhow::Result<()> {
    let identity = SensorIdentity::from_hello(hello);
    let mut text = format!(
        "sensor {}: {}x{} taxels at {} µm, firmware {}.{}, boot {}\n{text}",
        common.sensor,
        identity.rows,
        identity.cols,
        identity.pitch_um,
        identity.firmware[0],
        identity.firmware[1],
        identity.boot_count
    );
    report.insert("sensor".into(), common.sensor.clone().into());
    report.insert("identity".into(), serde_json::to_value(identity)?);
    if let Some(path) = &common.out {
        let (mut calibration, merged) = calibration_to_update(path, &identity)
            .context("--out: cannot merge into it (remove it, or choose another file)")?;
        calibration.sensor = identity;
        calibration.created = now_rfc3339();
        set(&mut calibration);
        calibration
            .write_atomically(path, false)
            .with_context(|| format!("--out {}", path.display()))?;
        let verb = if merged { "merged into" } else { "written to" };
        text += &format!("calibration {verb} {}\n", path.display());
        report.insert(
            "out".into(),
            json!({ "path": path.display().to_string(), "merged": merged }),
        );
    }
    if common.json {
        emit_json(&report, false)
    } else {
        emit(&text)
    }
}

/// The system time now as RFC 3339 UTC (a clock before 1970 reads as the epoch).
fn now_rfc3339() -> String {
    let secs = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    rfc3339_utc(secs)
}
