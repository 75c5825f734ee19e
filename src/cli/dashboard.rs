//! `reorient` with no subcommand (or `reorient dashboard`): the terminal dashboard on the
//! simulated in-grasp peg performing a reorientation.

use anyhow::{Context, Result, anyhow};
use clap::Args;
use reorient::dashboard::{App, keys, run_live};
use reorient::runtime::live::{AfterStop, Pace, spawn};
use reorient::runtime::peg_sim::{PegSim, PegSimConfig, Sensing};
use reorient::runtime::targets::seeded_target;
use reorient::scan::sim::SimConfig;
use reorient_sensor::protocol::FrameMode;

use super::parse::pose;
use super::plan::StrategyArg;

/// The terminal dashboard on the simulated in-grasp peg (what `reorient` alone opens).
///
/// The ¼" × 3" peg is held across the 55.88 mm pad; the simulated 44×44 array (creep and
/// noise on) renders it at 100 frames/s with raw levels; the pose estimator, the
/// curvilinear controller and the arm reorient it by tangent arcs to a reachable target
/// picked with the seed, in real time. The dashboard shows the raw levels and the contact image with the pose,
/// the states, their time histories, a top-down view and the loop's health; it calibrates
/// the threshold and the creep, and commands the loop. It needs a terminal of at least
/// 120×40 cells. After the target is reached the loop waits for a new one (t or the arrow
/// keys).
#[derive(Debug, Clone, Args)]
#[command(after_help = key_help())]
pub struct DashboardArgs {
    /// Simulated seconds per wall-clock second.
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// Seed of the simulated array's gain spread and read noise, and of the target.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The calibration file the calibration view's `w` writes.
    #[arg(long, default_value = "calibration.toml")]
    pub calibration: String,
    /// The first target X,Y,DEG (pad frame, mm, degrees); default a reachable one picked
    /// with --seed.
    #[arg(long, allow_hyphen_values = true)]
    pub target: Option<String>,
    /// The planning strategy; default tangent arcs.
    #[arg(long, value_enum)]
    pub strategy: Option<StrategyArg>,
}

impl Default for DashboardArgs {
    fn default() -> Self {
        Self {
            speed: 1.0,
            seed: 0,
            calibration: "calibration.toml".into(),
            target: None,
            strategy: None,
        }
    }
}

fn key_help() -> String {
    format!("Keys:\n{}", keys::help_text())
}

/// Open the dashboard until the user quits.
pub fn run(args: DashboardArgs) -> Result<()> {
    let mut config = PegSimConfig {
        sensing: Sensing::Tactile(SimConfig::seeded(args.seed)),
        frame_mode: FrameMode::Raw,
        ..PegSimConfig::default()
    };
    if let Some(strategy) = args.strategy {
        config.reorient.strategy = strategy.into();
    }
    config.target = match &args.target {
        Some(text) => pose(text, "--target")?,
        None => seeded_target(args.seed, &config).context("no target for the dashboard")?,
    };
    let mut sim = PegSim::new(config).context("cannot start the simulation")?;
    let telemetry = sim.telemetry.subscribe(TELEMETRY_CAPACITY);
    let handle = spawn(
        sim,
        Pace::RealTime { speed: args.speed },
        AfterStop::AwaitCommands,
    )
    .map_err(|e| anyhow!("--speed {}: {e}", args.speed))?;
    let app = App::live(false, args.calibration);
    run_live(app, handle, telemetry, None).context("the dashboard failed")
}

/// Records the dashboard may fall behind by before the oldest are dropped: a second of
/// the loop's output (frames, poses, cycles and truth at 100 Hz).
const TELEMETRY_CAPACITY: usize = 1024;
