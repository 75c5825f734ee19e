//! `reorient emulate sensor`: run the emulated tactile scanner on a pseudo-terminal or a
//! serial path. Argument handling and printing only; the device is
//! `reorient_sensor::emulator`.

use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use super::output::outln;
use anyhow::{Context, bail};
use clap::{Args, Subcommand};
use reorient_sensor::array::{ArrayParams, TaxelLayout};
use reorient_sensor::emulator::pty::{open_path, open_pty};
use reorient_sensor::emulator::{
    Emulator, EmulatorConfig, FaultSpec, Scene, SceneSource, StopReason,
};
use reorient_sensor::firmware::FirmwareConfig;
use reorient_sensor::protocol::{FrameMode, Start, link_frame_rate};
use serialport::TTYPort;

mod board;

/// Run an emulated device on a pseudo-terminal or a serial path.
#[derive(Debug, Args)]
pub struct EmulateArgs {
    #[command(subcommand)]
    pub device: EmulatedDevice,
}

#[derive(Debug, Subcommand)]
pub enum EmulatedDevice {
    /// The 44×44 tactile scanner: its firmware over the physical array model, speaking the
    /// wire protocol of docs/protocol.md.
    ///
    /// Prints the device path to open on stdout (one line), then serves until Ctrl-C,
    /// `--duration`, or a `hangup` fault. The host starts scanning with a Start message
    /// (or use `--autostart`); `cat PATH > capture.bin` then records the stream for
    /// `reorient decode`.
    ///
    /// Output is paced to `--baud` (8N1, baud/10 bytes a second), as a real UART would be;
    /// a pty alone would not pace it. At 115200 baud a 44×44 frame takes 262 bytes in bit
    /// mode (≤ 44 frames/s) and 1962 in raw mode (≤ 5.9 frames/s).
    ///
    /// Examples:
    ///   reorient emulate sensor --pty --autostart 40:bits
    ///   reorient emulate sensor --baud 1000000 --scene rotate --faults flip=1e-5,reboot=10
    ///   reorient emulate sensor --scene script:moves.txt --seed 7
    #[command(verbatim_doc_comment)]
    Sensor(SensorArgs),
    /// The arm's motion-control board: two LM628 axes (256 µs PID servo, trapezoidal
    /// velocity profiles, encoder quantisation) with their motors, speaking the board link
    /// of docs/protocol.md ("Board link", types 0x20–0x3F) over the sensor's framing.
    ///
    /// Prints the device path to open on stdout (one line), then serves until Ctrl-C,
    /// `--duration`, or a `hangup` fault. Every request is answered (Ack, Position,
    /// AxisStatus or Nak, echoing its seq); Telemetry follows every --telemetry-ms. The
    /// board's watchdog stops the axes when no request arrives for the configured time.
    ///
    /// Examples:
    ///   reorient emulate board --pty
    ///   reorient emulate board --faults drop=0.004,flip=5e-4,reboot=10 --seed 3
    #[command(verbatim_doc_comment)]
    Board(board::BoardArgs),
}

#[derive(Debug, Args)]
pub struct SensorArgs {
    /// Serve on a new pseudo-terminal (the default when no --port is given).
    #[arg(long, conflicts_with = "port")]
    pub pty: bool,
    /// Serve on this existing serial device instead (a UART, or one end of a socat pair).
    #[arg(long, value_name = "PATH")]
    pub port: Option<String>,
    /// Line rate the output is paced to, in 50..=4000000 baud.
    #[arg(long, default_value_t = 115_200, value_name = "N", allow_hyphen_values = true,
          value_parser = clap::value_parser!(u32).range(50..=4_000_000))]
    pub baud: u32,
    /// What presses on the pad: `static` (the ¼"×3" peg centred at 30°), `rotate` (the peg
    /// turning about the pad centre at 10°/s), or `script:FILE` (keyframe lines
    /// `t_s x_mm y_mm angle_deg [pressure_kpa]`, linearly interpolated, `#` comments).
    #[arg(long, default_value = "static", value_name = "SCENE")]
    pub scene: String,
    /// Faults on the device's output, e.g. `flip=1e-5,drop=1e-4,insert=1e-4,garbage=2,
    /// stall=3:0.5,hangup=10,reboot=5` (rates per bit or byte; times in seconds from start).
    #[arg(long, default_value = "none", value_name = "SPEC")]
    pub faults: String,
    /// Seed of every random part: the taxels' gain spread, the read noise, the faults.
    #[arg(
        long,
        default_value_t = 0,
        value_name = "N",
        allow_hyphen_values = true
    )]
    pub seed: u64,
    /// Start scanning at boot, as `RATE[:MODE]` with MODE `bits` (default) or `raw`.
    #[arg(long, value_name = "RATE[:MODE]", allow_hyphen_values = true)]
    pub autostart: Option<String>,
    /// Comparator threshold level at boot (0–255 of the ADC's scale). The default, 27, is
    /// the level of a half-covered taxel under the scenes' 10 psi grip with the array
    /// model's default response curve and readout (a fully covered taxel reads 75), so the
    /// thresholded patch is the peg's footprint until creep grows it.
    #[arg(
        long,
        default_value_t = 27,
        value_name = "LEVEL",
        allow_hyphen_values = true
    )]
    pub threshold: u8,
    /// Stop after this many seconds.
    #[arg(long, value_name = "SECONDS", value_parser = super::parse::finite_number, allow_hyphen_values = true)]
    pub duration: Option<f64>,
}

pub fn run(args: EmulateArgs) -> anyhow::Result<()> {
    match args.device {
        EmulatedDevice::Sensor(sensor) => run_sensor(sensor),
        EmulatedDevice::Board(args) => board::run(args),
    }
}

fn run_sensor(args: SensorArgs) -> anyhow::Result<()> {
    let layout = TaxelLayout::default();
    let scene = parse_scene(&args.scene, &layout)?;
    let faults = FaultSpec::parse(&args.faults).context("--faults")?;
    let autostart = args
        .autostart
        .as_deref()
        .map(parse_autostart)
        .transpose()
        .context("--autostart")?;
    if let Some(d) = args.duration
        && !(d.is_finite() && d > 0.0)
    {
        bail!("--duration must be a positive number of seconds, got {d}");
    }
    let config = EmulatorConfig {
        baud: args.baud,
        layout,
        array: ArrayParams {
            seed: args.seed,
            ..ArrayParams::default()
        },
        firmware: FirmwareConfig {
            boot_threshold: args.threshold,
            ..FirmwareConfig::default()
        },
        faults,
        fault_seed: args.seed.wrapping_add(1),
        autostart,
    };
    let mut emulator =
        Emulator::new(config, SceneSource { scene, layout }).context("emulator configuration")?;
    let report = serve_on_port_or_pty(
        args.port.as_deref(),
        args.baud,
        args.duration,
        |path| announce(path, &args),
        |port, stop| Ok(emulator.serve(port, stop)?),
    )?;
    let why = stop_reason_text(report.reason);
    eprintln!(
        "{why} after {:.1} s: {} frames, {} bytes, {} boot(s)",
        report.seconds, report.frames_sent, report.bytes_written, report.boots
    );
    Ok(())
}

/// The path on stdout (for scripts), the rest on stderr.
fn announce(path: &str, args: &SensorArgs) {
    outln!("{path}");
    eprintln!(
        "emulated tactile scanner on {path} at {} baud (link allows ≤ {:.1} bit-mode or {:.2} raw-mode frames/s); scene {}, faults {}",
        args.baud,
        link_frame_rate(args.baud, 44, 44, FrameMode::Bits),
        link_frame_rate(args.baud, 44, 44, FrameMode::Raw),
        args.scene,
        args.faults
    );
}

/// Serve on `port` (an existing serial path) or else a new pseudo-terminal, announcing the
/// path first, until `duration` seconds (if given) have passed or `serve` returns: the
/// skeleton every emulated device shares.
fn serve_on_port_or_pty<R>(
    port: Option<&str>,
    baud: u32,
    duration: Option<f64>,
    announce: impl FnOnce(&str),
    serve: impl FnOnce(&mut TTYPort, &AtomicBool) -> anyhow::Result<R>,
) -> anyhow::Result<R> {
    let stop = AtomicBool::new(false);
    std::thread::scope(|scope| {
        if let Some(seconds) = duration {
            let stop = &stop;
            scope.spawn(move || stop_after(seconds, stop));
        }
        match port {
            Some(path) => {
                let mut device =
                    open_path(path, baud).with_context(|| format!("opening {path}"))?;
                announce(path);
                serve(&mut device, &stop)
            }
            None => {
                let mut pty = open_pty().context("opening a pseudo-terminal")?;
                announce(&pty.path);
                serve(&mut pty.device, &stop)
            }
        }
    })
}

/// How serving ended, for the closing line on stderr.
fn stop_reason_text(reason: StopReason) -> &'static str {
    match reason {
        StopReason::Requested => "stopped",
        StopReason::HungUp => "hung up (fault)",
    }
}

fn stop_after(seconds: f64, stop: &AtomicBool) {
    let until = Instant::now() + Duration::from_secs_f64(seconds);
    while Instant::now() < until {
        std::thread::sleep(Duration::from_millis(20));
    }
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
}

fn parse_scene(text: &str, layout: &TaxelLayout) -> anyhow::Result<Scene> {
    match text {
        "static" => Ok(Scene::default_static(layout)),
        "rotate" => Ok(Scene::default_rotate(layout)),
        _ => match text.strip_prefix("script:") {
            Some(path) => {
                let script = std::fs::read_to_string(path)
                    .with_context(|| format!("reading scene script {path}"))?;
                Scene::parse_script(&script).with_context(|| format!("scene script {path}"))
            }
            None => bail!("--scene `{text}`: expected static, rotate or script:FILE"),
        },
    }
}

fn parse_autostart(text: &str) -> anyhow::Result<Start> {
    let (rate, mode) = text.split_once(':').unwrap_or((text, "bits"));
    let rate_hz: u16 = rate
        .trim()
        .parse()
        .ok()
        .filter(|r| *r > 0)
        .with_context(|| format!("`{rate}` is not a rate in Hz (1–65535)"))?;
    let mode = match mode.trim() {
        "bits" | "0" => 0,
        "raw" | "1" => 1,
        other => bail!("mode `{other}`: expected bits or raw"),
    };
    Ok(Start { rate_hz, mode })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn autostart_parses_and_refuses() {
        assert_eq!(
            parse_autostart("40").unwrap(),
            Start {
                rate_hz: 40,
                mode: 0
            }
        );
        assert_eq!(
            parse_autostart("5:raw").unwrap(),
            Start {
                rate_hz: 5,
                mode: 1
            }
        );
        assert!(parse_autostart("0").is_err());
        assert!(parse_autostart("10:grey").is_err());
    }

    #[test]
    fn scene_names_are_checked() {
        let layout = TaxelLayout::default();
        assert!(parse_scene("static", &layout).is_ok());
        assert!(parse_scene("spin", &layout).is_err());
        assert!(parse_scene("script:/nonexistent/file", &layout).is_err());
    }
}
