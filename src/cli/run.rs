//! `reorient run`: one closed-loop reorientation, on the simulation by default. Argument
//! handling and printing only; the loop is `reorient::runtime`.

use std::path::PathBuf;

use crate::cli::sensor_spec as spec;
use anyhow::{Context, anyhow, bail};
use clap::{Args, ValueEnum};
use reorient::plan::multi_push::{MultiPushConfig, MultiPushRequest};
use reorient::plan::nearest::nearest_reachable;
use reorient::plan::reach::NearestTarget;
use reorient::plan::sequencer::GainDesign;
use reorient::record::metadata::Metadata;
use reorient::runtime::live::{AfterStop, Pace, spawn};
use reorient::runtime::lockstep::PegSim;
use reorient::runtime::pipeline::{
    BoardBackend, Pipeline, PipelineConfig, PipelineError, SensorBackend,
};
use reorient::runtime::scenario::seeded_target;
use reorient::runtime::scenario::{Scenario, Sensing};
use reorient::runtime::settings::RunSettings;
use reorient::runtime::step::{PushCounts, RunSummary};
use reorient::runtime::supervisor::MAX_TIME_LIMIT_S;
use reorient::runtime::table_sim::{
    ArcRails, CONVERGENCE, LawDelta, THESIS_DELTA, TablePath, TableRun, TableSimConfig,
    run_table_experiment,
};
use reorient::scan::sim::SimConfig;
use reorient::tactile::calibration::{Calibration, load_calibration};
use reorient::telemetry::StopReason;
use reorient::telemetry::TelemetryBus;
use reorient_sensor::emulator::faults::FaultSpec;
use serde::Serialize;

use super::live_args::{LiveArgs, finish as finish_live, forward_commands, live_commands};
use super::output::{emit, emit_json};
use super::parse::{finite_number, gains, pose};
use super::plan::StrategyArg;
use super::session_recording::{RECORDER_CAPACITY, run_metadata, start};

/// Run a reorientation in closed loop and report how it ended
///
/// The peg scenario (default): the ¼" × 3" peg (6.35 × 76.2 mm) held across the 55.88 mm
/// pad, pushed at its protruding end; the simulated scanner renders it with the array
/// model (response curve, creep, gain spread, noise, comparator), the pose estimator reads
/// each frame, the sequencer plans arcs to the target (thesis ch. 5) and tracks each with
/// the curvilinear law (eqs. 6.5–6.7), the cartesian controller drives the simulated
/// LM628 board, whose motion moves the peg by the exact sliding mechanics. The run ends
/// at the target or with a stated reason (lost contact, sensor or board error, workspace
/// limit, no plan, time limit).
///
/// The table scenario: the thesis's testbed, a 50 mm block pushed at a corner along a
/// line or an arc (experiments of §4.5 and §6.5), its orientation from the flange encoder.
///
/// Poses are the peg's centre and axis angle in the pad frame (mm, degrees; origin at the
/// outer corner of taxel (0, 0)). The run starts with the peg centred at 0°.
///
/// Settings come from the defaults, then --config FILE (TOML; see docs/runtime.md), then
/// the flags. With --headless the run goes as fast as it computes (a virtual clock;
/// --speed paces it to the wall clock) and prints a summary: reached, final_error
/// (target − final pose: x_mm, y_mm, angle_deg), duration_s, max_abs_theta_deg,
/// saturated_fraction, stop_reason. Exit status 0 when the target was reached, 1 when the
/// run stopped for another reason, 2 on bad input.
///
/// Examples:
///   reorient run --headless --target 30,28,0 --strategy one-step
///   reorient run --headless --json --seed 3          (the seed picks the target)
///   reorient run --headless --scenario table --path arc:300 --gains -10,-0.1,-0.001
#[derive(Debug, Args)]
#[command(verbatim_doc_comment)]
pub struct RunArgs {
    /// Which world.
    #[arg(long, value_enum, default_value_t = ScenarioArg::Peg)]
    pub scenario: ScenarioArg,
    /// How the loop sees the peg (peg scenario):
    ///   sim                  the simulated tactile scanner and the pose estimator
    ///   ideal                the world's true pose, no sensor
    ///   emulated[:FAULTS]    the sensor emulator on a pty in this process, rendering the
    ///                        world, read through the serial scanner; FAULTS as
    ///                        `reorient emulate sensor --faults` (e.g. hangup=0.4)
    ///   serial:PATH[@BAUD]   a real scanner (then --board must be serial too)
    #[arg(long, default_value = "sim", value_name = "SPEC", verbatim_doc_comment)]
    pub sensor: String,
    /// The motion-control board (peg scenario):
    ///   sim                  the simulated LM628 board
    ///   emulated[:FAULTS]    the board emulator on a pty in this process, moving the
    ///                        world's pusher, reached through the serial board
    ///   serial:PATH[@BAUD]   a real board
    #[arg(long, default_value = "sim", value_name = "SPEC", verbatim_doc_comment)]
    pub board: String,
    /// Run the threaded real-time pipeline (scanner → pose → controller → board threads on
    /// the wall clock) even on the sim backends; emulated and serial backends always do.
    #[arg(long)]
    pub real_time: bool,
    /// Record the run's telemetry to FILE (MCAP, docs/recording.md).
    #[arg(long, value_name = "FILE")]
    pub record: Option<PathBuf>,
    /// Let --record overwrite an existing file.
    #[arg(long, requires = "record")]
    pub force: bool,
    /// The sensor's calibration (docs/calibration.md): its threshold is the scanner's.
    /// Default: $XDG_CONFIG_HOME/reorient/calibration.toml (or ~/.config/…) if it exists.
    #[arg(long, value_name = "FILE")]
    pub calibration: Option<PathBuf>,
    /// Target pose X,Y,DEG (peg scenario). Without it (and without one in --config) the
    /// seed draws one: the rotation uniform in ±30°, the peg's centre uniform within 5 mm
    /// of the start (no filter: a target out of reach stops with the reason).
    #[arg(long, value_name = "X,Y,DEG", allow_hyphen_values = true)]
    pub target: Option<String>,
    /// The planning strategy (peg scenario). Default: multi-push on the simulation (a
    /// pusher at each end); tangent arcs at the −x end on the real-time pipeline and
    /// devices, which drive one pusher.
    #[arg(long, value_enum)]
    pub strategy: Option<StrategyArg>,
    /// Fixed gains K_PHI,K_D[,K_I] (rad/rad, rad/mm, rad/(mm·s)).
    #[arg(long, value_name = "K_PHI,K_D[,K_I]", allow_hyphen_values = true)]
    pub gains: Option<String>,
    /// A TOML settings file (docs/runtime.md, "Settings file").
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Seed of the sensor's gain spread and noise, and of the target when none is given
    /// (default 0).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub seed: Option<u64>,
    /// The table scenario's path: `line`, or `arc:RHO` (radius in mm).
    #[arg(
        long,
        value_name = "line|arc:RHO",
        default_value = "line",
        allow_hyphen_values = true
    )]
    pub path: String,
    /// The table scenario's law δ: `mechanics` (the block's locus distance, 41.25 mm for
    /// the 50 mm block; default), `thesis` (35 mm) or a value in mm.
    #[arg(long, value_name = "mechanics|thesis|MM", allow_hyphen_values = true)]
    pub law_delta: Option<String>,
    /// Print the summary and no dashboard. Without it the run opens in the dashboard
    /// (peg scenario, sim backends; the keys are in `reorient dashboard --help`).
    #[arg(long)]
    pub headless: bool,
    /// Print one JSON document on stdout and nothing else there.
    #[arg(long)]
    pub json: bool,
    /// End the run after this many simulated seconds, in (0, 86400] (peg: the supervisor's
    /// time limit, default 300; table: the experiment's length, default 120 on the line,
    /// 100 on an arc).
    #[arg(long, value_name = "S", value_parser = finite_number, allow_hyphen_values = true)]
    pub time_limit: Option<f64>,
    /// Pace the headless run: simulated seconds per wall second (default: as fast as
    /// it computes).
    #[arg(long, value_name = "X", value_parser = finite_number, allow_hyphen_values = true)]
    pub speed: Option<f64>,
    #[command(flatten)]
    pub live: LiveArgs,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ScenarioArg {
    /// The in-grasp peg on the tactile pad.
    Peg,
    /// The thesis's testbed: a block on a table.
    Table,
}

/// Records the live server may fall behind by: a few seconds of an unpaced lockstep run.
const LIVE_CAPACITY: usize = 16384;

/// Exit status of a run that stopped short of the target.
pub const EXIT_NOT_REACHED: u8 = 1;

/// Run; `Ok(true)` when the target was reached.
pub fn run(args: &RunArgs) -> anyhow::Result<bool> {
    if let Some(speed) = args.speed
        && speed <= 0.0
    {
        bail!("--speed must be positive, got {speed}");
    }
    match args.scenario {
        ScenarioArg::Peg if args.law_delta.is_some() => bail!(
            "--law-delta belongs to the table scenario (`--scenario table`): the peg \
             scenario does not use it"
        ),
        ScenarioArg::Peg => run_peg(args),
        ScenarioArg::Table => run_table(args),
    }
}

/// Where the loop's frames come from and its commands go.
#[derive(Debug, Clone, PartialEq)]
enum Backends {
    /// The lockstep simulation on its virtual clock (`sensing` says how it sees the peg).
    Lockstep,
    /// The threaded real-time pipeline (boxed: the sensor backend carries the array model).
    Pipeline(Box<(SensorBackend, BoardBackend)>),
}

/// `serial:PATH[@BAUD]` → (path, baud), the scanner's syntax for both devices.
fn serial_device(text: &str, flag: &str) -> anyhow::Result<Option<(String, u32)>> {
    match spec::serial_device(text, flag)? {
        Some((path, _)) if path.is_empty() => bail!("{flag} `{text}`: the serial path is missing"),
        device => Ok(device),
    }
}

/// `emulated[:FAULTS]` → the fault spec.
fn emulated(text: &str, flag: &str) -> anyhow::Result<Option<FaultSpec>> {
    let faults = match text {
        "emulated" => "none",
        _ => match text.strip_prefix("emulated:") {
            Some(f) => f,
            None => return Ok(None),
        },
    };
    FaultSpec::parse(faults)
        .map(Some)
        .map_err(|e| anyhow!("{flag} `{text}`: {e}"))
}

fn backends(args: &RunArgs, seed: u64) -> anyhow::Result<(Backends, Sensing)> {
    let array = SimConfig::seeded(seed);
    let (sensor, sensing) = if args.sensor == "sim" {
        (SensorBackend::Sim(array), Sensing::Tactile(array))
    } else if args.sensor == "ideal" {
        if args.board != "sim" || args.real_time {
            bail!("--sensor ideal runs only on the lockstep simulation (--board sim)");
        }
        return Ok((Backends::Lockstep, Sensing::Ideal));
    } else if let Some(faults) = emulated(&args.sensor, "--sensor")? {
        (
            SensorBackend::EmulatedSerial { array, faults },
            Sensing::Tactile(array),
        )
    } else if let Some((path, baud)) = serial_device(&args.sensor, "--sensor")? {
        (
            SensorBackend::Serial { path, baud },
            Sensing::Tactile(array),
        )
    } else {
        bail!(
            "--sensor `{}` must be sim, ideal, emulated[:FAULTS] or serial:PATH[@BAUD]",
            args.sensor
        );
    };
    let board = if args.board == "sim" {
        BoardBackend::Sim
    } else if let Some(faults) = emulated(&args.board, "--board")? {
        BoardBackend::EmulatedSerial { faults }
    } else if let Some((path, baud)) = serial_device(&args.board, "--board")? {
        BoardBackend::Serial { path, baud }
    } else {
        bail!(
            "--board `{}` must be sim, emulated[:FAULTS] or serial:PATH[@BAUD]",
            args.board
        );
    };
    let lockstep = matches!(sensor, SensorBackend::Sim(_)) && board == BoardBackend::Sim;
    if lockstep && !args.real_time {
        Ok((Backends::Lockstep, sensing))
    } else {
        Ok((Backends::Pipeline(Box::new((sensor, board))), sensing))
    }
}

/// The peg scenario's settings, its backends, the calibration in force with its file, and
/// the seed that drew the target when none was given.
type PegSetup = (
    Scenario,
    Backends,
    Option<(Calibration, PathBuf)>,
    Option<u64>,
);

fn peg_config(args: &RunArgs) -> anyhow::Result<PegSetup> {
    // The flags' values first: a bad one is refused before the seeded target is planned.
    if let Some(path) = &args.record {
        super::session_recording::check_record_path(path)?;
    }
    let fixed_gains = args.gains.as_deref().map(flag_gains).transpose()?;
    let limit = time_limit(args)?;
    let target = args
        .target
        .as_deref()
        .map(|text| pose(text, "--target"))
        .transpose()?;
    let settings = match &args.config {
        Some(path) => RunSettings::load(path)?,
        None => RunSettings::default(),
    };
    let mut config = settings.apply(Scenario::default())?;
    let seed = args.seed.or(settings.seed).unwrap_or(0);
    let (backends, sensing) = backends(args, seed)?;
    config.sensing = sensing;
    let calibration = load_calibration(args.calibration.as_deref())?;
    if let Some((c, path)) = &calibration {
        config.threshold = c.threshold.level;
        if !args.json {
            eprintln!(
                "calibration {}: threshold {}",
                path.display(),
                c.threshold.level
            );
        }
    }
    let mut target_seed = None;
    match (target, &settings.target) {
        (Some(target), _) => config.target = target,
        (None, Some(_)) => {}
        // No target anywhere: the seed draws one (a rotation uniform in ±30°, the centre
        // uniform within 5 mm; no filter: plan::targets).
        (None, None) => {
            config.target = seeded_target(seed, &config)?;
            target_seed = Some(seed);
        }
    }
    let side = reorient::geometry::pad::pad_side();
    let on_pad = |v: f64| (0.0..=side).contains(&v);
    if !(on_pad(config.target.position.x) && on_pad(config.target.position.y)) {
        bail!(
            "{}: the peg's centre {:.2}, {:.2} mm is off the pad (0–{side:.2} mm on each axis)",
            if args.target.is_some() {
                "--target"
            } else {
                "the target in --config"
            },
            config.target.position.x,
            config.target.position.y
        );
    }
    if let Some(s) = args.strategy {
        config.reorient.strategy = s.into();
    }
    if matches!(backends, Backends::Pipeline(_))
        && config.reorient.strategy == reorient::plan::Strategy::MultiPush
    {
        // One board drives one pusher: the −x end's. Multi-push needs the +x one too.
        if args.strategy.is_some() {
            bail!(
                "--strategy multi-push needs a pusher at each end, which only the simulation \
                 has (--sensor sim --board sim without --real-time); the real-time pipeline \
                 drives one board: use --strategy tangent"
            );
        }
        config.reorient.strategy = reorient::plan::Strategy::Tangent;
    }
    if let Some(limit) = limit {
        config.supervisor.time_limit_s = limit;
    }
    if let Some(gains) = fixed_gains {
        config.reorient.gains = GainDesign::Fixed(gains);
    }
    Ok((config, backends, calibration, target_seed))
}

fn run_peg(args: &RunArgs) -> anyhow::Result<bool> {
    if !args.headless {
        super::dashboard::require_terminal()?;
    }
    let (config, backends, calibration_file, target_seed) = peg_config(args)?;
    let calibration = calibration_file.as_ref().map(|(c, _)| c.clone());
    if !args.headless {
        if backends != Backends::Lockstep || config.sensing == Sensing::Ideal {
            bail!(
                "the dashboard runs on the simulation (--sensor sim --board sim); pass \
                 --headless for other backends"
            );
        }
        super::dashboard::open(
            config,
            args.speed.unwrap_or(1.0),
            super::dashboard::calibration_out(
                None,
                calibration_file.as_ref().map(|(_, p)| p.as_path()),
                false,
            ),
            PathBuf::from("."),
            calibration.as_ref(),
            &args.live,
        )?;
        return Ok(true);
    }
    let metadata = run_metadata(&config, calibration.as_ref())?;
    // What the offer of a nearest reachable target needs once the run has the config.
    let scenario = config.clone();
    let open_recorder = |subscriber| {
        args.record
            .as_deref()
            .map(|path| start(path, args.force, &metadata, &[], subscriber))
            .transpose()
    };
    let (summary, recorder) = match backends {
        Backends::Lockstep => {
            let mut sim = PegSim::new(config).context("cannot start the simulation")?;
            let recorder = open_recorder(sim.telemetry.subscribe(RECORDER_CAPACITY))?;
            let live = args
                .live
                .start(sim.telemetry.subscribe(LIVE_CAPACITY), args.json)?;
            let summary = match (args.speed, &live) {
                (None, None) => sim.run(),
                (speed, _) => {
                    let pace =
                        speed.map_or(Pace::AsFastAsPossible, |speed| Pace::RealTime { speed });
                    let handle = spawn(sim, pace, AfterStop::End).map_err(anyhow::Error::msg)?;
                    forward_commands(
                        live_commands(&live),
                        |c| handle.send(c),
                        || handle.is_finished(),
                    );
                    handle.wait().map_err(anyhow::Error::msg)?
                }
            };
            finish_live(live)?;
            (summary, recorder)
        }
        Backends::Pipeline(devices) => {
            let (sensor, board) = *devices;
            if args.speed.is_some() {
                bail!("--speed paces the lockstep simulation; the real-time pipeline runs at 1");
            }
            let mut pipeline = Pipeline::new(PipelineConfig::of_sim(&config, sensor, board))?;
            // A device path that does not exist is a bad flag (exit 2), not a device that
            // failed at start-up (a stop, exit 1).
            for (flag, text) in [("--sensor", &args.sensor), ("--board", &args.board)] {
                if let Some((path, _)) = serial_device(text, flag)?
                    && !std::path::Path::new(&path).exists()
                {
                    bail!("{flag} `{text}`: {path} does not exist");
                }
            }
            let recorder = open_recorder(pipeline.telemetry.subscribe(RECORDER_CAPACITY))?;
            let live = args
                .live
                .start(pipeline.telemetry.subscribe(LIVE_CAPACITY), args.json)?;
            let handle = match pipeline.start() {
                Ok(handle) => handle,
                // The input was valid and the device failed as it started (a link that
                // hangs up at once, a board that does not answer): the run stopped short,
                // with the reason, as any later device failure stops it.
                Err(PipelineError::Sensor(message)) => {
                    let summary = RunSummary {
                        target_seed,
                        ..start_failed(&config, StopReason::SensorError { message })
                    };
                    return finish_start_failure(&summary, recorder, live, args.json);
                }
                Err(PipelineError::Board(message)) => {
                    let summary = RunSummary {
                        target_seed,
                        ..start_failed(&config, StopReason::BoardError { message })
                    };
                    return finish_start_failure(&summary, recorder, live, args.json);
                }
                Err(e) => return Err(e.into()),
            };
            forward_commands(
                live_commands(&live),
                |c| handle.send(c),
                || handle.is_finished(),
            );
            let summary = handle.wait()?;
            finish_live(live)?;
            (summary, recorder)
        }
    };
    if let Some(handle) = recorder {
        let recorded = handle.finish()?;
        if !args.json {
            eprintln!(
                "recorded {} records ({} dropped)",
                recorded.records, recorded.dropped
            );
        }
    }
    let summary = RunSummary {
        target_seed,
        ..summary
    };
    let nearest = nearest_if_unreachable(&summary, &scenario)?;
    report_with_nearest(&summary, nearest, args.json)?;
    Ok(summary.reached)
}

/// A run that stopped with "no plan" before its first push (the target valid but out of
/// the planner's reach from the start): the nearest reachable target from the start, by
/// the sequencer's own multi-push request (plan::nearest); `None` for any other stop.
fn nearest_if_unreachable(
    summary: &RunSummary,
    config: &Scenario,
) -> anyhow::Result<Option<Option<NearestTarget>>> {
    let unplanned = matches!(summary.stop_reason, StopReason::NoPlan { .. }) && summary.pushes == 0;
    if summary.reached
        || !unplanned
        || config.reorient.strategy != reorient::plan::Strategy::MultiPush
    {
        return Ok(None);
    }
    let r = &config.reorient;
    let settings = MultiPushConfig {
        push_speed_mm_s: r.v0,
        ..r.multi_push
    };
    let request =
        MultiPushRequest::for_peg(&config.peg, &config.start, r.band, r.grasp_margin, settings)?;
    let lever = 0.5 * config.peg.length_mm;
    Ok(Some(nearest_reachable(
        &config.start,
        &config.target,
        &request,
        lever,
    )?))
}

/// [`report`], and for a target out of reach (`nearest`: `Some`) the reason and the
/// nearest reachable target on stderr (as `reorient plan` says them) and, in JSON, the
/// summary's `nearest_reachable` (x_mm, y_mm, angle_deg, pushes; null if none).
fn report_with_nearest(
    summary: &RunSummary,
    nearest: Option<Option<NearestTarget>>,
    json: bool,
) -> anyhow::Result<()> {
    let Some(nearest) = nearest else {
        return report(summary, json);
    };
    eprintln!(
        "unreachable: {}\nnearest reachable target: {}",
        summary.stop_reason,
        super::plan_multi_push::nearest_text(nearest)
    );
    if !json {
        return report(summary, json);
    }
    let mut doc = serde_json::to_value(summary)?;
    doc["nearest_reachable"] = nearest.map_or(serde_json::Value::Null, |n| {
        serde_json::json!({
            "x_mm": n.pose.position.x,
            "y_mm": n.pose.position.y,
            "angle_deg": reorient::geometry::wrap_angle(n.pose.angle).to_degrees(),
            "pushes": n.pushes,
        })
    });
    emit_json(&doc, true)
}

/// The summary of a run whose devices failed as it started: the peg where it started.
fn start_failed(config: &Scenario, reason: StopReason) -> RunSummary {
    RunSummary::of_run(
        reason,
        (&config.start, &config.start, &config.target),
        0.0,
        &PushCounts::default(),
        Vec::new(),
    )
}

/// End a run that failed at start-up: close the recording and the live server, print the
/// summary (the reason on stderr too, as a stop is reported), exit status 1.
fn finish_start_failure(
    summary: &RunSummary,
    recorder: Option<reorient::record::recorder::RecorderHandle>,
    live: Option<reorient::live::LiveHandle>,
    json: bool,
) -> anyhow::Result<bool> {
    finish_live(live)?;
    if let Some(handle) = recorder {
        handle.finish()?;
    }
    if json {
        eprintln!("{}", summary.stop_reason);
    }
    report(summary, json)?;
    Ok(false)
}

fn report(summary: &RunSummary, json: bool) -> anyhow::Result<()> {
    if json {
        return emit_json(summary, true);
    }
    let e = &summary.final_error;
    let chosen = summary
        .target_seed
        .map_or(String::new(), |s| format!(" (drawn by seed {s})"));
    let mut pushes = String::new();
    for (k, p) in summary.push_log.iter().enumerate() {
        let achieved = p.achieved.map_or(String::new(), |a| format!(", truly {a}"));
        pushes.push_str(&format!(
            "  push {}: {} at the {}{}: planned {}, seen {}{achieved}\n",
            k + 1,
            p.kind,
            p.end.name(),
            if p.cut_short { " (cut short)" } else { "" },
            p.predicted,
            p.estimated,
        ));
    }
    emit(&format!(
        "from {} to {}{chosen}: {} pushes, {} transits\n{pushes}{}\n\
         final error: x {:+.3} mm, y {:+.3} mm, angle {:+.3}°\n\
         duration {:.2} s, max |θ| {:.2}°, saturated {:.1} % of cycles\n",
        summary.start,
        summary.target,
        summary.pushes,
        summary.transits,
        summary.stop_reason,
        e.x_mm,
        e.y_mm,
        e.angle_deg,
        summary.duration_s,
        summary.max_abs_theta_deg,
        100.0 * summary.saturated_fraction
    ))
}

/// The table scenario's summary: the same keys as the peg's, where "reached" means the
/// block converged onto the path (`table_sim::CONVERGENCE`: its corner within 1 mm of the
/// path and its heading within 1° of the steady heading, held for the last 10 s), and the
/// final error is the corner's offset d (y_mm) and the heading error (angle_deg) from the
/// path (x_mm: 0, the path has no end point).
#[derive(Debug, Serialize)]
struct TableSummary {
    reached: bool,
    final_error: reorient::runtime::step::FinalError,
    duration_s: f64,
    max_abs_theta_deg: f64,
    saturated_fraction: f64,
    stop_reason: String,
    d_overshoot_mm: f64,
    /// Since when the block has stayed within the bounds (s), if it is within them.
    within_since_s: Option<f64>,
    /// The block's steady heading on the path (0 on the line), degrees.
    steady_phi_deg: f64,
}

/// `--gains` parsed, the message naming the flag.
fn flag_gains(text: &str) -> anyhow::Result<reorient::control::Gains> {
    gains(text).map_err(|e| anyhow!("--gains `{text}`: {e}"))
}

fn time_limit(args: &RunArgs) -> anyhow::Result<Option<f64>> {
    match args.time_limit {
        Some(s) if !(s > 0.0 && s <= MAX_TIME_LIMIT_S) => {
            bail!("--time-limit must be in (0, {MAX_TIME_LIMIT_S}] s, got {s}")
        }
        other => Ok(other),
    }
}

fn table_path(text: &str) -> anyhow::Result<TablePath> {
    if text == "line" {
        return Ok(TablePath::Line);
    }
    let Some(rho) = text.strip_prefix("arc:") else {
        bail!("--path `{text}` must be `line` or `arc:RHO`");
    };
    let rho = finite_number(rho).map_err(|e| anyhow!("--path `{text}`: {e}"))?;
    if !(rho > 0.0 && rho <= 1e6) {
        bail!("--path arc:{rho}: the radius must be in (0, 1000000] mm");
    }
    Ok(TablePath::Arc { rho })
}

/// `--law-delta`: `mechanics`, `thesis` or a δ in (0, 10000] mm.
fn law_delta(text: &str) -> anyhow::Result<LawDelta> {
    match text {
        "mechanics" => Ok(LawDelta::Mechanics),
        "thesis" => Ok(LawDelta::Mm(THESIS_DELTA)),
        _ => {
            let delta = finite_number(text).map_err(|e| {
                anyhow!("--law-delta `{text}`: mechanics, thesis or a δ in mm ({e})")
            })?;
            if !(delta > 0.0 && delta <= 1e4) {
                bail!("--law-delta {delta}: δ must be in (0, 10000] mm");
            }
            Ok(LawDelta::Mm(delta))
        }
    }
}

/// Flags of the peg scenario that the table scenario has no use for: it is refused
/// with the flag's name rather than silently ignored.
fn refuse_peg_flags(args: &RunArgs) -> anyhow::Result<()> {
    let given = [
        ("--target", args.target.is_some()),
        ("--strategy", args.strategy.is_some()),
        ("--config", args.config.is_some()),
        ("--sensor", args.sensor != "sim"),
        ("--board", args.board != "sim"),
        ("--real-time", args.real_time),
        ("--calibration", args.calibration.is_some()),
        ("--seed", args.seed.is_some()),
        ("--speed", args.speed.is_some()),
        ("--live", args.live.live.is_some()),
    ];
    let refused: Vec<&str> = given
        .iter()
        .filter(|(_, present)| *present)
        .map(|(flag, _)| *flag)
        .collect();
    if !refused.is_empty() {
        bail!(
            "{} belong{} to the peg scenario: the table scenario (the thesis's testbed, \
             its flange encoder and the simulated arm, no tactile sensor) does not use {}",
            refused.join(", "),
            if refused.len() == 1 { "s" } else { "" },
            if refused.len() == 1 { "it" } else { "them" }
        );
    }
    Ok(())
}

/// The table run's settings as the recording's metadata.
fn table_metadata(config: &TableSimConfig, law_delta: f64) -> anyhow::Result<Metadata> {
    let path = match config.path {
        TablePath::Line => serde_json::json!({"kind": "line"}),
        TablePath::Arc { rho } => serde_json::json!({"kind": "arc", "rho_mm": rho}),
    };
    let g = config.gains;
    let value = serde_json::json!({
        "scenario": "table",
        "path": path,
        "gains": [g.k_phi, g.k_d, g.k_i.unwrap_or(0.0)],
        "model_delta_mm": law_delta,
        "v0_mm_s": config.v0,
        "saturation_deg": config.saturation.to_degrees(),
        "phi0_deg": config.phi0.to_degrees(),
        "d0_mm": config.d0,
        "duration_s": config.duration,
        "control_dt_s": config.control_dt,
        "integrator_zone_mm": config.integrator_zone,
        "block_side_mm": config.block.side_mm,
        "flange_offset_mm": config.block.flange_offset_mm,
        "link_length_mm": config.cartesian.geometry.link_length,
        "arc_rails": match config.arc_rails {
            ArcRails::Chord => "chord",
            ArcRails::Tangent => "tangent",
        },
    });
    Metadata::new()
        .with_json("config", &value)
        .map_err(anyhow::Error::msg)
}

/// Write the table run's telemetry to `path` through the peg scenario's recorder.
fn record_table(
    path: &std::path::Path,
    force: bool,
    config: &TableSimConfig,
    run: &TableRun,
    json: bool,
) -> anyhow::Result<()> {
    let metadata = table_metadata(config, run.law_delta)?;
    let records = run.telemetry(config);
    let mut bus = TelemetryBus::new();
    // Room for every record: the run is already computed, nothing need be dropped.
    let subscriber = bus.subscribe(records.len() + 1);
    let handle = start(path, force, &metadata, &[], subscriber)?;
    for record in &records {
        bus.publish(record);
    }
    // The stream ends with the bus: the recorder writes everything, then closes the file.
    drop(bus);
    let recorded = handle.wait()?;
    if !json {
        eprintln!(
            "recorded {} records ({} dropped)",
            recorded.records, recorded.dropped
        );
    }
    Ok(())
}

fn run_table(args: &RunArgs) -> anyhow::Result<bool> {
    refuse_peg_flags(args)?;
    let mut config = TableSimConfig::for_path(table_path(&args.path)?);
    if let Some(text) = &args.gains {
        config.gains = flag_gains(text)?;
    }
    if let Some(text) = &args.law_delta {
        config.law_delta = law_delta(text)?;
    }
    if let Some(limit) = time_limit(args)? {
        config.duration = limit;
    }
    let run = run_table_experiment(&config).map_err(anyhow::Error::msg)?;
    let Some(last) = run.samples.last() else {
        bail!("the table run produced no samples");
    };
    if let Some(path) = &args.record {
        record_table(path, args.force, &config, &run, args.json)?;
    }
    let reached = run.converged(&CONVERGENCE);
    let within_since = run.within_since(&CONVERGENCE);
    let summary = TableSummary {
        reached,
        final_error: reorient::runtime::step::FinalError {
            x_mm: 0.0,
            y_mm: last.true_d,
            angle_deg: run.heading_error(last).to_degrees(),
        },
        duration_s: last.t,
        max_abs_theta_deg: run
            .samples
            .iter()
            .map(|s| s.theta.abs())
            .fold(0.0, f64::max)
            .to_degrees(),
        saturated_fraction: run.saturated_fraction(config.saturation),
        stop_reason: match (&run.stopped, within_since) {
            (Some(reason), _) => reason.clone(),
            (None, Some(t)) if reached => {
                format!("converged onto the path (within 1 mm and 1° since t = {t:.1} s)")
            }
            (None, _) => format!(
                "time limit ({:.0} s) before converging (within 1 mm and 1° for the last {:.0} s)",
                config.duration, CONVERGENCE.hold_s
            ),
        },
        d_overshoot_mm: run.d_overshoot(),
        within_since_s: within_since,
        steady_phi_deg: run.steady_phi.to_degrees(),
    };
    if args.json {
        emit_json(&summary, true)?;
    } else {
        emit(&format!(
            "{}\nfinal d {:+.3} mm, φ − φ_ss {:+.3}° (φ_ss {:+.2}°); overshoot of d {:.2} mm; \
             max |θ| {:.2}°\n",
            summary.stop_reason,
            last.true_d,
            summary.final_error.angle_deg,
            summary.steady_phi_deg,
            summary.d_overshoot_mm,
            summary.max_abs_theta_deg
        ))?;
    }
    Ok(reached)
}

impl From<StrategyArg> for reorient::plan::Strategy {
    fn from(s: StrategyArg) -> Self {
        match s {
            StrategyArg::Tangent => Self::Tangent,
            StrategyArg::Bisect => Self::Bisect,
            StrategyArg::Peg3 => Self::Peg3,
            StrategyArg::OneStep => Self::OneStep,
            StrategyArg::MultiPush => Self::MultiPush,
        }
    }
}
