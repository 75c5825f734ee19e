//! The `--sensor` syntax: which backend, and where.
//!
//! - `sim`: the array model rendering the default scene in process;
//! - `serial:PATH[@BAUD]`: the wire protocol on a serial device (default 115200 baud);
//! - `parallel:gpio:CHIP`: the scanning electronics on a GPIO chip (`/dev/gpiochipN`, or
//!   just `gpiochipN`), feature `gpio`;
//! - `parallel:ppdev:DEV`: … on a PC parallel port (`/dev/parportN`), feature `ppdev`;
//! - `parallel:sim`: … on the simulated port (the array model behind the digital lines);
//! - `replay:FILE`: an MCAP recording with frames (docs/fixtures.md, docs/recording.md).

use reorient::scan::ScanError;

/// The default line rate of `serial:PATH`, the sensor emulator's default.
pub const DEFAULT_BAUD: u32 = 115_200;

/// `serial:PATH[@BAUD]` → `Some((PATH, BAUD))` (BAUD default [`DEFAULT_BAUD`], at least
/// 300); `None` for any other text. `flag` names the option in the error. The path may be
/// empty: callers say what it should have been.
pub fn serial_device(text: &str, flag: &str) -> Result<Option<(String, u32)>, ScanError> {
    let Some(rest) = text.strip_prefix("serial:") else {
        return Ok(None);
    };
    let (path, baud) = match rest.rsplit_once('@') {
        Some((path, baud)) => match baud.parse::<u32>() {
            Ok(b) if b >= 300 => (path, b),
            _ => {
                return Err(ScanError::Setting(format!(
                    "{flag} `{text}`: baud `{baud}` is not a rate ≥ 300"
                )));
            }
        },
        None => (rest, DEFAULT_BAUD),
    };
    Ok(Some((path.to_owned(), baud)))
}

/// A parsed `--sensor` value.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SensorSpec {
    Sim,
    Serial { path: String, baud: u32 },
    ParallelGpio { chip: String },
    ParallelPpdev { device: String },
    ParallelSim,
    Replay { path: String },
}

const EXPECTED: &str = "expected sim, serial:PATH[@BAUD], parallel:gpio:CHIP, parallel:ppdev:DEV, parallel:sim or replay:FILE";

impl SensorSpec {
    /// Parse a `--sensor` value; the error names the value and what was expected.
    pub fn parse(text: &str) -> Result<Self, ScanError> {
        let bad = |why: &str| ScanError::Setting(format!("--sensor `{text}`: {why}"));
        let nonempty = |s: &str, what: &str| {
            if s.is_empty() {
                Err(bad(&format!("{what} is missing ({EXPECTED})")))
            } else {
                Ok(s.to_string())
            }
        };
        if text == "sim" {
            return Ok(SensorSpec::Sim);
        }
        if text == "parallel:sim" {
            return Ok(SensorSpec::ParallelSim);
        }
        if let Some(device) = serial_device(text, "--sensor")? {
            return Ok(SensorSpec::Serial {
                path: nonempty(&device.0, "the serial path")?,
                baud: device.1,
            });
        }
        if let Some(chip) = text.strip_prefix("parallel:gpio:") {
            return Ok(SensorSpec::ParallelGpio {
                chip: nonempty(chip, "the GPIO chip")?,
            });
        }
        if let Some(device) = text.strip_prefix("parallel:ppdev:") {
            return Ok(SensorSpec::ParallelPpdev {
                device: nonempty(device, "the parallel port device")?,
            });
        }
        if let Some(path) = text.strip_prefix("replay:") {
            return Ok(SensorSpec::Replay {
                path: nonempty(path, "the recording's path")?,
            });
        }
        Err(bad(EXPECTED))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_backend_parses() {
        assert_eq!(SensorSpec::parse("sim").unwrap(), SensorSpec::Sim);
        assert_eq!(
            SensorSpec::parse("serial:/dev/ttyUSB0@1000000").unwrap(),
            SensorSpec::Serial {
                path: "/dev/ttyUSB0".into(),
                baud: 1_000_000
            }
        );
        assert_eq!(
            SensorSpec::parse("serial:/dev/pts/3").unwrap(),
            SensorSpec::Serial {
                path: "/dev/pts/3".into(),
                baud: DEFAULT_BAUD
            }
        );
        assert_eq!(
            SensorSpec::parse("parallel:gpio:gpiochip0").unwrap(),
            SensorSpec::ParallelGpio {
                chip: "gpiochip0".into()
            }
        );
        assert_eq!(
            SensorSpec::parse("parallel:ppdev:/dev/parport0").unwrap(),
            SensorSpec::ParallelPpdev {
                device: "/dev/parport0".into()
            }
        );
        assert_eq!(
            SensorSpec::parse("replay:a.mcap").unwrap(),
            SensorSpec::Replay {
                path: "a.mcap".into()
            }
        );
    }

    proptest::proptest! {
        #[test]
        fn arbitrary_text_never_panics(text in ".*") {
            let _ = SensorSpec::parse(&text);
        }

        #[test]
        fn serial_specs_round_trip(path in "/[a-z0-9/._-]{1,30}", baud in 300u32..) {
            let parsed = SensorSpec::parse(&format!("serial:{path}@{baud}")).unwrap();
            proptest::prop_assert_eq!(parsed, SensorSpec::Serial { path, baud });
        }
    }

    #[test]
    fn bad_specs_say_what_was_expected() {
        for bad in [
            "",
            "serial:",
            "serial:/dev/x@fast",
            "serial:/dev/x@9",
            "usb",
            "replay:",
        ] {
            let err = SensorSpec::parse(bad).unwrap_err().to_string();
            assert!(err.contains(&format!("`{bad}`")), "{err}");
        }
    }
}
