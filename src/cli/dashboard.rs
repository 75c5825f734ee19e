//! `reorient` with no subcommand (or `reorient dashboard`): the terminal dashboard on the
//! simulated in-grasp peg performing a reorientation.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow};
use clap::Args;
use reorient::live::attach;
use reorient::runtime::live::{AfterStop, Pace, spawn};
use reorient::runtime::lockstep::PegSim;
use reorient::runtime::scenario::{Scenario, Sensing};
use reorient::tactile::calibration::{
    Calibration, SensorIdentity, default_calibration_path, load_calibration,
};
use reorient::tui::calibration::CalibrationOut;
use reorient::tui::demo::{Demo, dashboard_scenario};
use reorient::tui::reach_shading::{ReachSettings, ReachShading};
use reorient::tui::{App, DashboardError, keys, run_attached, run_live};

use super::live_args::{LiveArgs, live_commands};
use reorient_sensor::protocol::FrameMode;

use super::parse::pose;
use super::plan::StrategyArg;
use super::session_recording::{RECORDER_CAPACITY, dashboard_toggle, run_metadata};

/// The terminal dashboard on the simulated in-grasp peg (what `reorient` alone opens).
///
/// The ¼" × 3" peg is held across the 55.88 mm pad; the simulated 44×44 array (creep and
/// noise on) renders it at 100 frames/s with raw levels; the pose estimator, the
/// curvilinear controller and the arm reorient it by tangent arcs to a reachable target
/// picked with the seed, in real time. The dashboard shows the raw levels and the contact image with the pose,
/// the states, their time histories, a top-down view and the loop's health; it calibrates
/// the threshold and the creep, and commands the loop. It needs a terminal of at least
/// 132×44 cells. With no --target the dashboard demonstrates: after each target is reached
/// (or the loop stops short of it) a countdown of a few seconds runs on the status line,
/// then the next seeded target is sent (n sends it at once; --once stops after the
/// first). With --target it waits for a new one (t, the arrow keys, or n for a seeded
/// one). The stop is said in words with what to do next; every command is acknowledged
/// when the loop's records show it in force, or refused with the reason. `e` is the
/// emergency stop (a red banner); `R` asks the loop to reset it. With NO_COLOR set the
/// images' overlays are drawn as glyphs. Without a terminal it exits 2; SIGTERM and
/// SIGHUP restore the terminal (exit 128 + the signal).
///
/// With --attach ws://HOST:PORT it opens on the live stream of another process or
/// machine (`reorient run --live`, `dashboard --live`, `scan --live`, `replay --live`)
/// instead of a simulation of its own: every view as on a local loop. It is read-only
/// unless that server was started with --live-commands; then pause, target, gains,
/// threshold and the emergency stop go to its loop. q detaches; the server's loop goes
/// on. For example, on the rig's machine `reorient run --headless --speed 1 --live
/// 0.0.0.0:8765 --live-commands`, and on yours `reorient dashboard --attach
/// ws://RIG:8765`.
#[derive(Debug, Clone, Args)]
#[command(after_help = key_help())]
pub struct DashboardArgs {
    /// Watch the live stream of a server at URL (ws://HOST:PORT; Foxglove's WebSocket
    /// protocol, docs/live.md) instead of running a simulation: no local loop.
    #[arg(
        long,
        value_name = "URL",
        conflicts_with_all = [
            "speed", "seed", "calibration", "target", "once", "strategy", "record_dir",
            "live", "live_commands", "live_wait_client",
        ]
    )]
    pub attach: Option<String>,
    /// Simulated seconds per wall-clock second.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub speed: f64,
    /// Seed of the simulated array's gain spread and read noise, and of the target.
    #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
    pub seed: u64,
    /// The calibration in force (docs/calibration.md): its threshold is the scanner's from
    /// the start. Default: $XDG_CONFIG_HOME/reorient/calibration.toml (or ~/.config/…) if
    /// it exists, as for run and scan; a file named here must exist.
    #[arg(long, value_name = "FILE")]
    pub calibration: Option<PathBuf>,
    /// Where the calibration view's `w` writes the calibration (the sensor's identity from
    /// its Hello, the threshold in force, and the creep law if a hold test was fitted).
    /// Default: the file of the calibration in force, else the default location above.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Let `w` replace a calibration file already at the --out path, as `reorient
    /// calibrate --force` does: merged when it is this kind of sensor's (its creep law
    /// kept unless one was fitted), replaced when another's; a file there that is not a
    /// readable calibration is never replaced.
    #[arg(long)]
    pub force: bool,
    /// The first target X,Y,DEG (pad frame, mm, degrees); default one drawn by --seed
    /// (rotation within ±30°, the centre within 5 mm; no filter).
    #[arg(long, allow_hyphen_values = true)]
    pub target: Option<String>,
    /// Stop the demonstration after the first target: wait for the user instead of
    /// counting down to the next seeded target.
    #[arg(long)]
    pub once: bool,
    /// The planning strategy; default multi-push (a pusher at each end).
    #[arg(long, value_enum)]
    pub strategy: Option<StrategyArg>,
    /// Where the record key (r) writes its sessions, one new MCAP file each
    /// (session-<UTC time>.mcap; docs/recording.md).
    #[arg(long, value_name = "DIR", default_value = ".")]
    pub record_dir: PathBuf,
    #[command(flatten)]
    pub live: LiveArgs,
}

impl Default for DashboardArgs {
    fn default() -> Self {
        Self {
            attach: None,
            speed: 1.0,
            seed: 0,
            calibration: None,
            out: None,
            force: false,
            target: None,
            once: false,
            strategy: None,
            record_dir: PathBuf::from("."),
            live: LiveArgs::default(),
        }
    }
}

fn key_help() -> String {
    format!("Keys:\n{}", keys::help_text())
}

/// The message when there is no terminal to draw in.
pub const NEEDS_A_TERMINAL: &str = "the dashboard needs a terminal; use `reorient run --headless`";

/// Refuse, before any work, to open the dashboard without a terminal to draw in and read
/// keys from.
pub fn require_terminal() -> Result<()> {
    use std::io::IsTerminal;
    if std::io::stdout().is_terminal() && std::io::stdin().is_terminal() {
        Ok(())
    } else {
        Err(anyhow!(NEEDS_A_TERMINAL))
    }
}

/// Open the dashboard until the user quits.
pub fn run(args: DashboardArgs) -> Result<()> {
    if let Some(url) = &args.attach {
        return attach_to(url, &args);
    }
    // The inputs first, so that a bad one is named even where there is no terminal.
    let given = match &args.target {
        Some(text) => Some(pose(text, "--target")?),
        None => None,
    };
    if !(args.speed.is_finite() && args.speed > 0.0) {
        return Err(anyhow!(
            "--speed must be a finite number > 0 (simulated seconds per second), got {}",
            args.speed
        ));
    }
    let calibration = load_calibration(args.calibration.as_deref())?;
    require_terminal()?;
    // The seeded target is drawn with no search (plan::targets), so it is at once.
    let seed = args.seed;
    let mut config = dashboard_scenario(seed).context("no target for the dashboard")?;
    if let Some((c, _)) = &calibration {
        config.threshold = c.threshold.level;
    }
    let out = calibration_out(
        args.out.as_deref(),
        calibration.as_ref().map(|(_, p)| p.as_path()),
        args.force,
    );
    if let Some(strategy) = args.strategy {
        config.reorient.strategy = strategy.into();
    }
    if let Some(target) = given {
        config.target = target;
    }
    // The demonstration's next target is the next seed's; it goes on by itself only
    // without --target and --once.
    let demo = Demo::new(
        seed.wrapping_add(1),
        config.start,
        given.is_none() && !args.once,
    );
    open_with(
        config,
        args.speed,
        out,
        args.record_dir,
        calibration.as_ref().map(|(c, _)| c),
        &args.live,
        demo,
    )
}

/// `--attach URL`: the dashboard on the server's stream. The connection is made first, so
/// that a server that is not there (or not one of ours) is named even without a terminal.
fn attach_to(url: &str, args: &DashboardArgs) -> Result<()> {
    let (handle, telemetry) =
        attach(url, TELEMETRY_CAPACITY).with_context(|| format!("--attach {url}"))?;
    require_terminal()?;
    let mut app = App::live(false, String::new());
    // `w` writes here, under the --out rules; the sensor's identity is the server's and
    // unknown here, so the calibration view says what is missing.
    app.calibration_out = calibration_out(args.out.as_deref(), None, args.force);
    ended_by_signal(run_attached(app, handle, telemetry)).context("the dashboard failed")
}

/// Where `w` writes: `explicit` if given, else the file the calibration in force came
/// from, else the default location ([`default_calibration_path`]), else
/// `calibration.toml` here (neither `XDG_CONFIG_HOME` nor `HOME` set); `force` as given.
pub fn calibration_out(
    explicit: Option<&Path>,
    loaded: Option<&Path>,
    force: bool,
) -> CalibrationOut {
    let named = explicit.or(loaded).map(Path::to_path_buf);
    let make_dir = named.is_none();
    let config_home = std::env::var_os("XDG_CONFIG_HOME").map(PathBuf::from);
    let home = std::env::var_os("HOME").map(PathBuf::from);
    let path = named
        .or_else(|| default_calibration_path(config_home.as_deref(), home.as_deref()))
        .unwrap_or_else(|| PathBuf::from("calibration.toml"));
    CalibrationOut {
        path: path.display().to_string(),
        force,
        make_dir,
    }
}

/// Open the dashboard on the simulated peg run `config` (streamed with raw levels, which
/// the heat map, the histogram and the creep test need), paced at `speed`, until the user
/// quits. The record key writes new files in `record_dir`; `calibration` (and its path for
/// the calibration view's `w`) is the one in force; `live` serves the stream to live
/// clients, whose commands (with `--live-commands`) go to the loop beside the keys'.
pub fn open(
    config: Scenario,
    speed: f64,
    calibration_out: CalibrationOut,
    record_dir: PathBuf,
    calibration: Option<&Calibration>,
    live: &LiveArgs,
) -> Result<()> {
    let demo = Demo::new(1, config.start, false);
    open_with(
        config,
        speed,
        calibration_out,
        record_dir,
        calibration,
        live,
        demo,
    )
}

/// [`open`] with the demonstration `demo`.
fn open_with(
    mut config: Scenario,
    speed: f64,
    calibration_out: CalibrationOut,
    record_dir: PathBuf,
    calibration: Option<&Calibration>,
    live: &LiveArgs,
    demo: Demo,
) -> Result<()> {
    config.frame_mode = FrameMode::Raw;
    let sensing = config.sensing.clone();
    let metadata = run_metadata(&config, calibration)?;
    let reach = ReachSettings::of(&config.reorient, &config.peg);
    let mut sim = PegSim::new(config).context("cannot start the simulation")?;
    let telemetry = sim.telemetry.subscribe(TELEMETRY_CAPACITY);
    let tap = sim.telemetry.subscribe(RECORDER_CAPACITY);
    let server = live.start(sim.telemetry.subscribe(RECORDER_CAPACITY), false)?;
    let handle = spawn(sim, Pace::RealTime { speed }, AfterStop::AwaitCommands)
        .map_err(|e| anyhow!("--speed {speed}: {e}"))?;
    if let Some(commands) = live_commands(&server) {
        // Ends when the server does (its sender goes) or the loop has gone.
        let inbox = handle.command_sender();
        std::thread::Builder::new()
            .name("reorient-live-commands".into())
            .spawn(move || {
                for command in commands.iter() {
                    if inbox.send(command).is_err() {
                        break;
                    }
                }
            })
            .context("cannot start the live commands' thread")?;
    }
    let mut app = App::live(true, String::new());
    app.calibration_out = calibration_out;
    // The identity `w` writes: the Hello of the simulated sensor the loop reads.
    if let Sensing::Tactile(sim) = &sensing {
        app.calibration.sensor = Some(SensorIdentity::from_hello(&sim.hello()));
    }
    app.demo = demo;
    app.reach = Some(ReachShading::new(reach));
    let toggle = dashboard_toggle(record_dir, metadata, tap);
    let shown = ended_by_signal(run_live(app, handle, telemetry, Some(toggle)))
        .context("the dashboard failed");
    if let Some(server) = server {
        let summary = server.finish()?;
        eprintln!(
            "live: {} records ({} dropped); client messages: {} commands obeyed, {} refused, \
             {} malformed, {} oversized, {} unknown",
            summary.records,
            summary.dropped,
            summary.commands_obeyed,
            summary.commands_refused,
            summary.malformed,
            summary.oversized,
            summary.unknown
        );
    }
    shown
}

/// The dashboard's result; a signal that ended it (the terminal already restored) ends
/// the process with 128 + its number, as a shell expects.
fn ended_by_signal<T>(result: Result<T, DashboardError>) -> Result<T, DashboardError> {
    if let Err(DashboardError::Signalled(signal)) = &result {
        eprintln!(
            "reorient: {}; the terminal is restored",
            DashboardError::Signalled(*signal)
        );
        std::process::exit(128 + signal);
    }
    result
}

/// Records the dashboard may fall behind by before the oldest are dropped: a second of
/// the loop's output (frames, poses, cycles and truth at 100 Hz).
const TELEMETRY_CAPACITY: usize = 1024;
