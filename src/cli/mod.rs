//! Subcommands of `reorient`: one file each, printing and argument handling only.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub mod arm;
pub mod calibrate;
pub mod dashboard;
pub mod decode;
pub mod emulate;
mod live_args;
pub mod locus;
mod locus_plot;
mod output;
pub mod parse;
pub mod place;
pub mod plan;
mod plan_multi_push;
mod plan_plot;
pub mod plant_args;
pub mod plot;
pub mod poles;
pub mod pose;
mod pose_overlay;
pub mod reach;
mod reach_plot;
pub mod replay;
pub mod run;
pub mod scan;
mod sensor_select;
pub mod sensor_spec;
mod session_recording;
mod shape;
pub mod simulate;

/// Exit status for invalid input or a failed computation (clap uses the same for bad flags).
pub const EXIT_BAD_INPUT: u8 = 2;

/// Reorient a peg in a parallel-jaw gripper by pushing it, watched through a 44×44 tactile
/// array.
///
/// Units at the command line: millimetres and degrees. Every computing subcommand takes
/// `--json` and then prints one JSON document on stdout and nothing else there.
/// Exit status: 0 on success, 2 on invalid input (a clear message says which input and why).
///
/// With no subcommand, `reorient` opens the terminal dashboard on the simulated in-grasp
/// peg performing a reorientation (`reorient dashboard --help` lists its keys).
#[derive(Debug, Parser)]
#[command(name = "reorient", version, about, long_about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    // Each subcommand's help (summary, details, example) is the doc comment of its
    // arguments struct.
    Locus(locus::LocusArgs),
    Poles(poles::PolesArgs),
    Place(place::PlaceArgs),
    Simulate(simulate::SimulateArgs),
    Plan(plan::PlanArgs),
    Reach(reach::ReachArgs),
    Decode(decode::DecodeArgs),
    Emulate(emulate::EmulateArgs),
    Arm(arm::ArmArgs),
    /// The peg's pose in the grasp from 44×44 tactile images (thesis appendix 2.4).
    Pose(pose::PoseArgs),
    Scan(scan::ScanArgs),
    Run(run::RunArgs),
    Replay(replay::ReplayArgs),
    Calibrate(calibrate::CalibrateArgs),
    Dashboard(dashboard::DashboardArgs),
}

/// Run the chosen subcommand (the dashboard when none is given); the process's exit status.
pub fn dispatch(cli: Cli) -> anyhow::Result<ExitCode> {
    let done = |result: anyhow::Result<()>| result.map(|()| ExitCode::SUCCESS);
    let Some(command) = cli.command else {
        return done(dashboard::run(dashboard::DashboardArgs::default()));
    };
    done(match command {
        Command::Dashboard(args) => dashboard::run(args),
        Command::Locus(args) => locus::run(&args),
        Command::Emulate(args) => emulate::run(args),
        Command::Decode(args) => decode::run(args),
        Command::Poles(args) => poles::run(args),
        Command::Place(args) => place::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Plan(args) => {
            return plan::run(&args).map(|planned| {
                if planned {
                    ExitCode::SUCCESS
                } else {
                    ExitCode::from(plan::EXIT_UNREACHABLE)
                }
            });
        }
        Command::Reach(args) => reach::run(&args),
        Command::Arm(args) => arm::run(&args),
        Command::Pose(args) => pose::run(&args),
        Command::Scan(args) => scan::run(args),
        Command::Run(args) => {
            return run::run(&args).map(|reached| {
                if reached {
                    ExitCode::SUCCESS
                } else {
                    ExitCode::from(run::EXIT_NOT_REACHED)
                }
            });
        }
        Command::Replay(args) => replay::run(&args),
        Command::Calibrate(args) => calibrate::run(args),
    })
}
