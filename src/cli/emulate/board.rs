//! `reorient emulate board`: the emulated LM628 motion-control board on a pseudo-terminal
//! or a serial path. Argument handling and printing only; the board is
//! `reorient::arm::board::emulator`.

use crate::cli::output::outln;
use anyhow::{Context, bail};
use clap::Args;
use reorient::arm::board::emulator::{BoardEmulator, BoardEmulatorConfig};
use reorient_sensor::emulator::FaultSpec;

#[derive(Debug, Args)]
pub struct BoardArgs {
    /// Serve on a new pseudo-terminal (the default when no --port is given).
    #[arg(long, conflicts_with = "port")]
    pub pty: bool,
    /// Serve on this existing serial device instead (a UART, or one end of a socat pair).
    #[arg(long, value_name = "PATH")]
    pub port: Option<String>,
    /// Line rate when serving on --port (a pty is not paced), in 50..=4000000 baud.
    #[arg(long, default_value_t = 115_200, value_name = "N", allow_hyphen_values = true,
          value_parser = clap::value_parser!(u32).range(50..=4_000_000))]
    pub baud: u32,
    /// Faults, e.g. `drop=0.004,flip=5e-4,stall=3:0.5,hangup=10,reboot=5`: the rates
    /// (per byte, per bit) damage both directions; times are seconds from start.
    #[arg(long, default_value = "none", value_name = "SPEC")]
    pub faults: String,
    /// Seed of the fault streams.
    #[arg(
        long,
        default_value_t = 0,
        value_name = "N",
        allow_hyphen_values = true
    )]
    pub seed: u64,
    /// Milliseconds between Telemetry messages.
    #[arg(
        long,
        default_value_t = 20,
        value_name = "MS",
        allow_hyphen_values = true
    )]
    pub telemetry_ms: u32,
    /// Stop after this many seconds.
    #[arg(long, value_name = "SECONDS", value_parser = crate::cli::parse::finite_number, allow_hyphen_values = true)]
    pub duration: Option<f64>,
}

pub fn run(args: BoardArgs) -> anyhow::Result<()> {
    let faults = FaultSpec::parse(&args.faults).context("--faults")?;
    if args.telemetry_ms == 0 {
        bail!("--telemetry-ms must be at least 1");
    }
    if let Some(d) = args.duration
        && !(d.is_finite() && d > 0.0)
    {
        bail!("--duration must be a positive number of seconds, got {d}");
    }
    let config = BoardEmulatorConfig {
        faults,
        fault_seed: args.seed,
        telemetry_period: f64::from(args.telemetry_ms) / 1e3,
        ..BoardEmulatorConfig::default()
    };
    let mut emulator = BoardEmulator::new(config).context("board emulator configuration")?;
    let report = super::serve_on_port_or_pty(
        args.port.as_deref(),
        args.baud,
        args.duration,
        |path| announce(path, &args),
        |port, stop| Ok(emulator.serve(port, stop)?),
    )?;
    let why = super::stop_reason_text(report.reason);
    eprintln!(
        "{why} after {:.1} s: {} requests ({} retries answered from cache), {} telemetry, {} boot(s)",
        report.seconds,
        report.requests,
        report.retries_answered,
        report.telemetry_sent,
        report.boots
    );
    Ok(())
}

/// The path on stdout (for scripts), the rest on stderr.
fn announce(path: &str, args: &BoardArgs) {
    outln!("{path}");
    eprintln!(
        "emulated LM628 motion-control board (2 axes, 256 µs samples) on {path}; telemetry every {} ms, faults {}",
        args.telemetry_ms, args.faults
    );
}
