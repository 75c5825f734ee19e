//! Finding and loading the calibration at start (issue 6: "a `Calibration` saved as TOML
//! with the sensor's identity and the date, loaded at start").
//!
//! One rule for every command that reads frames ([`load_calibration`]):
//!
//! 1. an explicit path (`--calibration FILE`) is read, and a missing file is an error:
//!    the user asked for it;
//! 2. else the default location, `$XDG_CONFIG_HOME/reorient/calibration.toml`, with
//!    `$HOME/.config` when `XDG_CONFIG_HOME` is unset or empty (the XDG base-directory
//!    rule); a missing default file is no calibration (`Ok(None)`): an uncalibrated
//!    sensor runs at the documented defaults (threshold 27, no creep compensation);
//! 3. a file that exists but cannot be read or parsed is always an error, naming the file
//!    and the field, never silently replaced by the defaults.
//!
//! Whether the file is for the connected sensor is [`Calibration::is_for`]: the identity
//! is only known once the device's Hello arrives, after the start.

use std::path::{Path, PathBuf};

use super::file::{Calibration, CalibrationFileError, SensorIdentity};

/// The default file's path below the configuration directory.
pub const DEFAULT_RELATIVE_PATH: &str = "reorient/calibration.toml";

/// Why the calibration could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    // The cause is in the message (not a `source`), so that it is printed once.
    #[error("calibration {}: cannot read it: {error}", path.display())]
    Read {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("calibration {}: {error}", path.display())]
    Malformed {
        path: PathBuf,
        error: CalibrationFileError,
    },
}

/// The calibration to use and the file it came from: `explicit` if given (an error if it
/// is missing), else the default file if it exists ([`default_calibration_path`]), else
/// `Ok(None)`. A file that exists is parsed and checked; any fault is an error.
pub fn load_calibration(
    explicit: Option<&Path>,
) -> Result<Option<(Calibration, PathBuf)>, CalibrationError> {
    let config_home = std::env::var_os("XDG_CONFIG_HOME").map(PathBuf::from);
    let home = std::env::var_os("HOME").map(PathBuf::from);
    let default = default_calibration_path(config_home.as_deref(), home.as_deref());
    load_calibration_from(explicit, default.as_deref())
}

/// The default calibration file: `config_home/reorient/calibration.toml`, with
/// `home/.config` for an unset or empty `config_home` (`None` with neither).
pub fn default_calibration_path(
    config_home: Option<&Path>,
    home: Option<&Path>,
) -> Option<PathBuf> {
    let base = match config_home.filter(|p| !p.as_os_str().is_empty()) {
        Some(dir) => dir.to_path_buf(),
        None => home.filter(|p| !p.as_os_str().is_empty())?.join(".config"),
    };
    Some(base.join(DEFAULT_RELATIVE_PATH))
}

/// [`load_calibration`] with the default location given (no environment read).
pub fn load_calibration_from(
    explicit: Option<&Path>,
    default: Option<&Path>,
) -> Result<Option<(Calibration, PathBuf)>, CalibrationError> {
    let path = match (explicit, default) {
        (Some(path), _) => path,
        (None, Some(path)) if path.exists() => path,
        (None, _) => return Ok(None),
    };
    let read_error = |error| CalibrationError::Read {
        path: path.to_path_buf(),
        error,
    };
    let text = std::fs::read_to_string(path).map_err(read_error)?;
    let calibration =
        Calibration::from_toml(&text).map_err(|error| CalibrationError::Malformed {
            path: path.to_path_buf(),
            error,
        })?;
    Ok(Some((calibration, path.to_path_buf())))
}

/// The `--out` rule for a calibration about to be written to `path` for the device
/// `identity`: the calibration to update and whether it is the file's (merged: its other
/// sections kept) — the file's when it is for the same kind of device, a fresh one when
/// there is no file or it is another device's (which says nothing about this one). A file
/// that exists but is not a readable calibration is an error: it is left untouched.
pub fn calibration_to_update(
    path: &Path,
    identity: &SensorIdentity,
) -> Result<(Calibration, bool), CalibrationError> {
    if !path.exists() {
        return Ok((Calibration::default(), false));
    }
    let old = match load_calibration_from(Some(path), None)? {
        Some((old, _)) => old,
        None => return Ok((Calibration::default(), false)),
    };
    if old.is_for(identity) {
        Ok((old, true))
    } else {
        Ok((Calibration::default(), false))
    }
}

impl Calibration {
    /// Whether this calibration was made on the kind of device `identity` describes
    /// (firmware and geometry; the boot count changes at every power-up).
    pub fn is_for(&self, identity: &SensorIdentity) -> bool {
        self.sensor.same_device(identity)
    }

    /// Whether the file carries a creep law to compensate (c > 0).
    pub fn has_creep(&self) -> bool {
        self.creep.as_ref().is_some_and(|c| c.coefficient > 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn explicit_default_absent_and_malformed_files() {
        let dir = tempfile::tempdir().unwrap();
        let default = dir.path().join(DEFAULT_RELATIVE_PATH);
        // No file at the default location: no calibration, not an error.
        assert!(
            load_calibration_from(None, Some(&default))
                .unwrap()
                .is_none()
        );
        assert!(load_calibration_from(None, None).unwrap().is_none());
        // A missing explicit file is an error.
        let missing = dir.path().join("missing.toml");
        let err = load_calibration_from(Some(&missing), Some(&default)).unwrap_err();
        assert!(matches!(err, CalibrationError::Read { .. }), "{err}");
        assert!(err.to_string().contains("missing.toml"), "{err}");
        // The default file is found and parsed.
        std::fs::create_dir_all(default.parent().unwrap()).unwrap();
        std::fs::write(&default, "[threshold]\nlevel = 34\nmethod = \"sweep\"\n").unwrap();
        let (calibration, path) = load_calibration_from(None, Some(&default))
            .unwrap()
            .unwrap();
        assert_eq!((calibration.threshold.level, path), (34, default.clone()));
        assert!(!calibration.has_creep());
        assert!(calibration.is_for(&SensorIdentity::default()));
        // An explicit file wins over the default one.
        let explicit = dir.path().join("explicit.toml");
        std::fs::write(
            &explicit,
            "[creep]\ncoefficient = 3.8\ntime_constant_s = 10.0\n",
        )
        .unwrap();
        let (calibration, path) = load_calibration_from(Some(&explicit), Some(&default))
            .unwrap()
            .unwrap();
        assert_eq!((calibration.threshold.level, path), (27, explicit));
        assert!(calibration.has_creep());
        // A malformed file is an error naming the file and the fault.
        std::fs::write(&default, "[threshold]\nlevel = \"high\"\n").unwrap();
        let err = load_calibration_from(None, Some(&default)).unwrap_err();
        assert!(matches!(err, CalibrationError::Malformed { .. }), "{err}");
        assert!(err.to_string().contains("calibration.toml"), "{err}");
        std::fs::write(&default, "[creep]\ntime_constant_s = -1.0\n").unwrap();
        let err = load_calibration_from(None, Some(&default)).unwrap_err();
        assert!(err.to_string().contains("time_constant_s"), "{err}");
    }

    #[test]
    fn the_default_path_follows_xdg() {
        let xdg = default_calibration_path(Some(Path::new("/c")), Some(Path::new("/h")));
        assert_eq!(xdg, Some(PathBuf::from("/c/reorient/calibration.toml")));
        let home = default_calibration_path(Some(Path::new("")), Some(Path::new("/h")));
        assert_eq!(
            home,
            Some(PathBuf::from("/h/.config/reorient/calibration.toml"))
        );
        assert_eq!(default_calibration_path(None, None), None);
    }
}
