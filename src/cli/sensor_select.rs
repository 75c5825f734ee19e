//! Building the backend a [`SensorSpec`] names, ready to configure: the one place that
//! knows every backend's constructor, so the CLI (and later the runtime) stay the same
//! whatever the sensor.

use super::sensor_spec::SensorSpec;
use reorient::record::replay::{ReplayConfig, ReplayScanner, ReplaySpeed};
use reorient::scan::parallel::{ParallelScanner, SimulatedPort};
use reorient::scan::serial::{SerialConfig, SerialScanner};
use reorient::scan::sim::{SimConfig, SimScanner, default_scene};
use reorient::scan::{RealClock, ScanError, Scanner};

/// What the backends need besides the spec.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelectOptions {
    /// Seed of the simulated array (gain spread, read noise): `sim` and `parallel:sim`.
    pub seed: u64,
    /// `replay` only.
    pub replay_speed: ReplaySpeed,
    /// `replay` only: start again at the end.
    pub looping: bool,
}

impl Default for SelectOptions {
    fn default() -> Self {
        Self {
            seed: 0,
            replay_speed: ReplaySpeed::Factor(1.0),
            looping: false,
        }
    }
}

/// The scanner for `spec`, on the real clock; nothing is opened until configure.
pub fn build_scanner(
    spec: &SensorSpec,
    options: SelectOptions,
) -> Result<Box<dyn Scanner>, ScanError> {
    let clock = RealClock::start();
    let config = SimConfig::seeded(options.seed);
    Ok(match spec {
        SensorSpec::Sim => Box::new(SimScanner::new(
            config,
            Box::new(default_scene(config.layout)),
            clock,
        )?),
        SensorSpec::Serial { path, baud } => {
            Box::new(SerialScanner::new(SerialConfig::new(path, *baud)))
        }
        SensorSpec::ParallelSim => {
            let open = move || SimulatedPort::new(config, Box::new(default_scene(config.layout)));
            Box::new(ParallelScanner::new(Box::new(open), clock))
        }
        SensorSpec::ParallelGpio { chip } => gpio_scanner(chip, clock)?,
        SensorSpec::ParallelPpdev { device } => ppdev_scanner(device, clock)?,
        SensorSpec::Replay { path } => Box::new(ReplayScanner::new(
            ReplayConfig {
                path: path.clone(),
                speed: options.replay_speed,
                looping: options.looping,
            },
            clock,
        )?),
    })
}

#[cfg(feature = "gpio")]
fn gpio_scanner(chip: &str, clock: RealClock) -> Result<Box<dyn Scanner>, ScanError> {
    use reorient::scan::parallel::gpio::{GpioLines, GpioPort};
    let chip = chip.to_string();
    let open = move || GpioPort::open(&chip, GpioLines::default());
    Ok(Box::new(ParallelScanner::new(Box::new(open), clock)))
}

#[cfg(not(feature = "gpio"))]
fn gpio_scanner(_chip: &str, _clock: RealClock) -> Result<Box<dyn Scanner>, ScanError> {
    Err(not_built("gpio", "parallel:gpio"))
}

#[cfg(feature = "ppdev")]
fn ppdev_scanner(device: &str, clock: RealClock) -> Result<Box<dyn Scanner>, ScanError> {
    use reorient::scan::parallel::ppdev::PpdevPort;
    let device = device.to_string();
    let open = move || PpdevPort::open(&device);
    Ok(Box::new(ParallelScanner::new(Box::new(open), clock)))
}

#[cfg(not(feature = "ppdev"))]
fn ppdev_scanner(_device: &str, _clock: RealClock) -> Result<Box<dyn Scanner>, ScanError> {
    Err(not_built("ppdev", "parallel:ppdev"))
}

#[cfg(not(all(feature = "gpio", feature = "ppdev")))]
fn not_built(feature: &str, spec: &str) -> ScanError {
    ScanError::Unsupported(format!(
        "--sensor {spec}: this reorient was built without the `{feature}` feature (cargo build --features {feature})"
    ))
}
