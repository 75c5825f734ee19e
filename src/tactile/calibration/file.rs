//! The calibration file: a `Calibration` as TOML, written by `reorient calibrate` and
//! loaded at start. Every field has a documented default, so a file may hold only what
//! was calibrated; parsing refuses NaN, infinite and out-of-range values by name.
//!
//! ```toml
//! created = "2026-12-12T13:25:03Z"   # RFC 3339, UTC
//!
//! [sensor]                            # the device's Hello
//! firmware = [1, 0]
//! boot_count = 1
//! rows = 44
//! cols = 44
//! pitch_um = 1270
//!
//! [threshold]
//! level = 27                          # comparator level, on = level ≥ this
//! method = "sweep"                    # fixed | otsu | sweep
//! plateau = [20, 34]                  # sweep only: the plateau's first and last level
//!
//! [creep]                             # appendix 2.2's log-time law, only from a fit
//! coefficient = 3.8                   # c
//! time_constant_s = 10.0              # τ
//! fitted_from = "levels"              # levels | areas (comparator only)
//! residual_rms = 0.4                  # levels (areas: taxels)
//! hold_s = 900.0
//! taxels = [[412, 3.79], [413, 3.81]] # optional: (taxel, own c)
//! ```

use serde::{Deserialize, Serialize};

use super::creep::{CreepFit, CreepLaw};
use super::creep_area::AreaCreepFit;
use super::threshold::ThresholdMethod;

/// Why a calibration file could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationFileError {
    #[error("not a calibration file: {0}")]
    Syntax(String),
    #[error("{field} = {value} is not allowed: {rule}")]
    Value {
        field: &'static str,
        value: String,
        rule: &'static str,
    },
    #[error("cannot write the calibration as TOML: {0}")]
    Write(String),
    /// The file could not be written (the message of the I/O error, so the type stays
    /// comparable).
    #[error("{path}: cannot write it: {error}")]
    Save { path: String, error: String },
}

/// The device a calibration belongs to (its Hello, docs/protocol.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorIdentity {
    /// Firmware version `[major, minor]`. Default `[0, 0]` (unknown).
    pub firmware: [u8; 2],
    /// The device's boot count at calibration. Default 0 (unknown).
    pub boot_count: u32,
    /// Default 44.
    pub rows: u8,
    /// Default 44.
    pub cols: u8,
    /// Taxel pitch, µm. Default 1270 (50 mil, appendix 2.1).
    pub pitch_um: u16,
}

impl Default for SensorIdentity {
    fn default() -> Self {
        Self {
            firmware: [0, 0],
            boot_count: 0,
            rows: 44,
            cols: 44,
            pitch_um: 1270,
        }
    }
}

impl SensorIdentity {
    /// The identity a device's Hello announces.
    pub fn from_hello(hello: &reorient_sensor::protocol::Hello) -> Self {
        Self {
            firmware: [hello.firmware_major, hello.firmware_minor],
            boot_count: hello.boot_count,
            rows: hello.rows,
            cols: hello.cols,
            pitch_um: hello.pitch_um,
        }
    }

    /// Whether two identities name the same kind of device (firmware and geometry; the
    /// boot count changes at every power-up).
    pub fn same_device(&self, other: &SensorIdentity) -> bool {
        (self.firmware, self.rows, self.cols, self.pitch_um)
            == (other.firmware, other.rows, other.cols, other.pitch_um)
    }

    /// What differs between the device a calibration was made on (`self`) and the
    /// connected `device`, in words ("firmware 0.0 there, 1.0 here"); `None` for the same
    /// kind of device.
    pub fn mismatch(&self, device: &SensorIdentity) -> Option<String> {
        let mut differences = Vec::new();
        if self.firmware != device.firmware {
            differences.push(format!(
                "firmware {}.{} there, {}.{} here",
                self.firmware[0], self.firmware[1], device.firmware[0], device.firmware[1]
            ));
        }
        if (self.rows, self.cols) != (device.rows, device.cols) {
            differences.push(format!(
                "a {}×{} array there, {}×{} here",
                self.rows, self.cols, device.rows, device.cols
            ));
        }
        if self.pitch_um != device.pitch_um {
            differences.push(format!(
                "a {} µm pitch there, {} µm here",
                self.pitch_um, device.pitch_um
            ));
        }
        (!differences.is_empty()).then(|| differences.join("; "))
    }
}

impl std::fmt::Display for SensorIdentity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}×{} taxels at {} µm, firmware {}.{}, boot {}",
            self.rows,
            self.cols,
            self.pitch_um,
            self.firmware[0],
            self.firmware[1],
            self.boot_count
        )
    }
}

/// The threshold section.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ThresholdCalibration {
    /// Comparator level (on = level ≥ this). Default 27, the half-covered taxel at 10 psi.
    pub level: u8,
    /// How it was chosen. Default `fixed`.
    pub method: ThresholdMethod,
    /// The sweep's plateau `[first, last]` level. Default none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plateau: Option<[u8; 2]>,
}

impl Default for ThresholdCalibration {
    fn default() -> Self {
        Self {
            level: 27,
            method: ThresholdMethod::Fixed,
            plateau: None,
        }
    }
}

/// What a creep fit was made from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CreepFitSource {
    /// Raw levels of each loaded taxel (`creep::fit_creep_law`); residual in levels.
    #[default]
    Levels,
    /// Contact areas under a few thresholds, comparator only
    /// (`creep_area::fit_creep_from_areas`); residual in taxels.
    Areas,
}

/// The creep section: the fitted law of appendix 2.2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CreepCalibration {
    /// `c`. Default 0 (no compensation).
    pub coefficient: f64,
    /// `τ`, s. Default 1.
    pub time_constant_s: f64,
    /// What the fit was made from. Default `levels`.
    pub fitted_from: CreepFitSource,
    /// RMS residual of the fit: levels (`fitted_from = "levels"`) or taxels (`"areas"`).
    /// Default 0.
    pub residual_rms: f64,
    /// Length of the hold test, s. Default 0.
    pub hold_s: f64,
    /// Per-taxel coefficients `[taxel, c]`. Default none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub taxels: Vec<(usize, f64)>,
}

impl CreepCalibration {
    /// The calibration of a fit to the loaded taxels' raw levels over a hold test
    /// (appendix 2.2's log-time law), with each taxel's own coefficient.
    pub fn from_fit(fit: &CreepFit) -> Self {
        Self {
            coefficient: fit.law.coefficient,
            time_constant_s: fit.law.time_constant_s,
            fitted_from: CreepFitSource::Levels,
            residual_rms: fit.residual_rms,
            hold_s: fit.span_s,
            taxels: fit
                .per_taxel
                .iter()
                .map(|t| (t.taxel, t.coefficient))
                .collect(),
        }
    }

    /// The calibration of a fit to the comparator's patch area over a hold test of
    /// `hold_s` seconds (no per-taxel coefficients: the bits carry no levels).
    pub fn from_area_fit(fit: &AreaCreepFit, hold_s: f64) -> Self {
        Self {
            coefficient: fit.law.coefficient,
            time_constant_s: fit.law.time_constant_s,
            fitted_from: CreepFitSource::Areas,
            residual_rms: fit.residual_rms,
            hold_s,
            taxels: Vec::new(),
        }
    }
}

impl Default for CreepCalibration {
    fn default() -> Self {
        Self {
            coefficient: CreepLaw::NONE.coefficient,
            time_constant_s: CreepLaw::NONE.time_constant_s,
            fitted_from: CreepFitSource::Levels,
            residual_rms: 0.0,
            hold_s: 0.0,
            taxels: Vec::new(),
        }
    }
}

impl CreepCalibration {
    pub fn law(&self) -> CreepLaw {
        CreepLaw {
            coefficient: self.coefficient,
            time_constant_s: self.time_constant_s,
        }
    }
}

/// A sensor's calibration.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Calibration {
    /// When it was made, RFC 3339 UTC ([`rfc3339_utc`]). Default empty (unknown).
    pub created: String,
    pub sensor: SensorIdentity,
    /// Default: level 27, fixed.
    pub threshold: ThresholdCalibration,
    /// The fitted creep law; absent (no section) when none was fitted: no compensation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub creep: Option<CreepCalibration>,
}

impl Calibration {
    /// Parse and check a calibration file's text.
    pub fn from_toml(text: &str) -> Result<Self, CalibrationFileError> {
        let calibration: Calibration =
            toml::from_str(text).map_err(|e| CalibrationFileError::Syntax(e.to_string()))?;
        calibration.validate()?;
        Ok(calibration)
    }

    /// The file's text.
    pub fn to_toml(&self) -> Result<String, CalibrationFileError> {
        self.validate()?;
        toml::to_string(self).map_err(|e| CalibrationFileError::Write(e.to_string()))
    }

    /// Write the file via a temporary file and a rename, so that a failed write leaves
    /// the old file whole. `make_dir`: make a missing directory first (for the default
    /// location under `$XDG_CONFIG_HOME`, which may not exist yet; a path the user named
    /// in a missing directory is refused instead).
    pub fn write_atomically(
        &self,
        path: &std::path::Path,
        make_dir: bool,
    ) -> Result<(), CalibrationFileError> {
        let text = self.to_toml()?;
        let failed = |p: &std::path::Path, e: std::io::Error| CalibrationFileError::Save {
            path: p.display().to_string(),
            error: e.to_string(),
        };
        if let Some(dir) = path
            .parent()
            .filter(|d| make_dir && !d.as_os_str().is_empty())
        {
            std::fs::create_dir_all(dir).map_err(|e| failed(dir, e))?;
        }
        let mut tmp = path.as_os_str().to_owned();
        tmp.push(".tmp");
        let tmp = std::path::PathBuf::from(tmp);
        std::fs::write(&tmp, text).map_err(|e| failed(&tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| failed(path, e))
    }

    /// One line for people: the threshold, the creep law or none, the sensor and the date.
    pub fn summary(&self) -> String {
        let creep = match &self.creep {
            Some(c) => format!(
                "creep c = {:.3}, τ = {:.2} s",
                c.coefficient, c.time_constant_s
            ),
            None => "no creep law".to_string(),
        };
        let created = if self.created.is_empty() {
            "undated"
        } else {
            &self.created
        };
        format!(
            "threshold {} ({}), {creep}; sensor {}; made {created}",
            self.threshold.level,
            self.threshold.method.name(),
            self.sensor
        )
    }

    /// Refuse values the rest of the system cannot use.
    pub fn validate(&self) -> Result<(), CalibrationFileError> {
        if let Some(c) = &self.creep {
            Self::validate_creep(c, &self.sensor)?;
        }
        if let Some([a, b]) = self.threshold.plateau
            && a > b
        {
            return Err(CalibrationFileError::Value {
                field: "threshold.plateau",
                value: format!("[{a}, {b}]"),
                rule: "first level ≤ last level",
            });
        }
        Ok(())
    }

    fn validate_creep(
        c: &CreepCalibration,
        sensor: &SensorIdentity,
    ) -> Result<(), CalibrationFileError> {
        let finite_at_least = |field, value: f64, min: f64, strict: bool| {
            let ok = value.is_finite() && if strict { value > min } else { value >= min };
            if ok {
                Ok(())
            } else {
                Err(CalibrationFileError::Value {
                    field,
                    value: value.to_string(),
                    rule: if strict {
                        "a finite number > 0"
                    } else {
                        "a finite number ≥ 0"
                    },
                })
            }
        };
        finite_at_least("creep.coefficient", c.coefficient, 0.0, false)?;
        finite_at_least("creep.time_constant_s", c.time_constant_s, 0.0, true)?;
        finite_at_least("creep.residual_rms", c.residual_rms, 0.0, false)?;
        finite_at_least("creep.hold_s", c.hold_s, 0.0, false)?;
        let taxels = usize::from(sensor.rows) * usize::from(sensor.cols);
        for &(taxel, coefficient) in &c.taxels {
            if taxel >= taxels {
                return Err(CalibrationFileError::Value {
                    field: "creep.taxels",
                    value: taxel.to_string(),
                    rule: "a taxel index below rows·cols",
                });
            }
            finite_at_least("creep.taxels coefficient", coefficient, 0.0, false)?;
        }
        Ok(())
    }
}

/// A time as RFC 3339 in UTC, `YYYY-MM-DDThh:mm:ssZ`, from whole seconds since the Unix
/// epoch (the CLI passes `SystemTime::now()`'s). The civil date is Howard Hinnant's
/// `civil_from_days` (proleptic Gregorian calendar).
pub fn rfc3339_utc(unix_s: u64) -> String {
    let days = (unix_s / 86_400) as i64;
    let secs = unix_s % 86_400;
    let (y, m, d) = civil_from_days(days);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        secs / 3600,
        secs / 60 % 60,
        secs % 60
    )
}

fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn dates_against_known_instants() {
        assert_eq!(rfc3339_utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(rfc3339_utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(rfc3339_utc(1_709_251_199), "2024-02-29T23:59:59Z");
        assert_eq!(rfc3339_utc(4_102_444_800), "2100-01-01T00:00:00Z");
    }

    #[test]
    fn an_empty_file_is_all_defaults() {
        assert_eq!(Calibration::from_toml("").unwrap(), Calibration::default());
    }

    #[test]
    fn corrupt_and_nan_files_are_refused_by_name() {
        let nan = "[creep]\ncoefficient = nan\n";
        let e = Calibration::from_toml(nan).unwrap_err();
        assert!(e.to_string().contains("creep.coefficient"), "{e}");
        let negative_tau = "[creep]\ntime_constant_s = -1.0\n";
        assert!(Calibration::from_toml(negative_tau).is_err());
        let e = Calibration::from_toml("[threshold]\nlevel = 300\n").unwrap_err();
        assert!(matches!(e, CalibrationFileError::Syntax(_)), "{e}");
        let e = Calibration::from_toml("[threshold]\nlevle = 3\n").unwrap_err();
        assert!(e.to_string().contains("levle"), "{e}");
        let e = Calibration::from_toml("[creep]\ntaxels = [[5000, 1.0]]\n").unwrap_err();
        assert!(e.to_string().contains("creep.taxels"), "{e}");
        let bad = Calibration {
            creep: Some(CreepCalibration {
                time_constant_s: f64::NAN,
                ..CreepCalibration::default()
            }),
            ..Calibration::default()
        };
        assert!(bad.to_toml().is_err());
    }

    #[test]
    fn no_fit_writes_no_creep_section() {
        let text = Calibration::default().to_toml().unwrap();
        assert!(!text.contains("[creep]"), "{text}");
        assert_eq!(Calibration::from_toml(&text).unwrap().creep, None);
        // A file with a section reads it (the defaults fill what it omits).
        let c = Calibration::from_toml("[creep]\ncoefficient = 2.5\n").unwrap();
        assert_eq!(c.creep.map(|c| c.coefficient), Some(2.5));
    }

    #[test]
    fn identities_and_their_differences_in_words() {
        let here = SensorIdentity {
            firmware: [1, 0],
            boot_count: 7,
            ..SensorIdentity::default()
        };
        assert_eq!(
            here.to_string(),
            "44×44 taxels at 1270 µm, firmware 1.0, boot 7"
        );
        let rebooted = SensorIdentity {
            boot_count: 8,
            ..here
        };
        assert_eq!(here.mismatch(&rebooted), None);
        let other = SensorIdentity {
            firmware: [0, 9],
            rows: 32,
            pitch_um: 1000,
            ..here
        };
        assert_eq!(
            other.mismatch(&here).as_deref(),
            Some(
                "firmware 0.9 there, 1.0 here; a 32×44 array there, 44×44 here; \
                 a 1000 µm pitch there, 1270 µm here"
            )
        );
    }

    #[test]
    fn written_atomically_into_a_new_directory() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("reorient/calibration.toml");
        let c = Calibration {
            created: rfc3339_utc(0),
            ..Calibration::default()
        };
        assert!(
            c.write_atomically(&path, false).is_err(),
            "no directory made"
        );
        c.write_atomically(&path, true).unwrap();
        let back = Calibration::from_toml(&std::fs::read_to_string(&path).unwrap()).unwrap();
        assert_eq!(back, c);
        assert!(!dir.path().join("reorient/calibration.toml.tmp").exists());
        assert_eq!(
            c.summary(),
            "threshold 27 (fixed), no creep law; sensor 44×44 taxels at 1270 µm, \
             firmware 0.0, boot 0; made 1970-01-01T00:00:00Z"
        );
    }

    fn calibration() -> impl Strategy<Value = Calibration> {
        (
            any::<[u8; 2]>(),
            any::<u32>(),
            any::<u8>(),
            prop::option::of(any::<[u8; 2]>().prop_map(|[a, b]| [a.min(b), a.max(b)])),
            0.0..100.0f64,
            1e-3..1e4f64,
            0.0..10.0f64,
            prop::collection::vec((0usize..1936, 0.0..20.0f64), 0..5),
            0u64..8_000_000_000,
        )
            .prop_map(
                |(fw, boot, level, plateau, c, tau, res, taxels, t)| Calibration {
                    created: rfc3339_utc(t),
                    sensor: SensorIdentity {
                        firmware: fw,
                        boot_count: boot,
                        ..SensorIdentity::default()
                    },
                    threshold: ThresholdCalibration {
                        level,
                        method: ThresholdMethod::Sweep,
                        plateau,
                    },
                    creep: Some(CreepCalibration {
                        coefficient: c,
                        time_constant_s: tau,
                        fitted_from: if fw[0] % 2 == 0 {
                            CreepFitSource::Levels
                        } else {
                            CreepFitSource::Areas
                        },
                        residual_rms: res,
                        hold_s: 900.0,
                        taxels,
                    })
                    .filter(|_| level % 3 != 0),
                },
            )
    }

    proptest! {
        #[test]
        fn arbitrary_text_never_panics(text in "\\PC*") {
            let _ = Calibration::from_toml(&text);
        }

        #[test]
        fn toml_like_text_never_panics(
            text in "(\\[(sensor|threshold|creep)\\]\n)?([a-z_]{1,16} = (-?[0-9.e]{1,8}|nan|inf|\"[a-z]*\"|\\[[0-9, .]*\\])\n){0,6}"
        ) {
            let _ = Calibration::from_toml(&text);
        }

        #[test]
        fn round_trip(c in calibration()) {
            let text = c.to_toml().unwrap();
            prop_assert_eq!(Calibration::from_toml(&text).unwrap(), c);
        }
    }
}
