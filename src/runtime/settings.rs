//! The settings file of `reorient run --config FILE`: TOML, every key optional, laid over
//! the defaults of [`Scenario`]; command-line flags are laid over the file. Units at
//! the file are the command line's: millimetres, degrees, seconds.
//!
//! ```toml
//! seed = 7
//! [peg]
//! width_mm = 6.35
//! length_mm = 76.2
//! [target]
//! x_mm = 30.0
//! y_mm = 27.0
//! angle_deg = 10.0
//! [reorient]
//! strategy = "tangent"          # tangent | bisect | peg3 | one_step
//! v0_mm_s = 5.0
//! saturation_deg = 85.0
//! band_deg = [2.0, 80.0]
//! gains = [-10.0, -0.1, -0.001] # k_phi, k_d[, k_i]
//! [supervisor]
//! time_limit_s = 120.0
//! [control]
//! period_s = 0.01
//! ```
//!
//! Unknown keys are errors (a misspelt key silently ignored would run something else).

use std::path::Path;

use serde::Deserialize;

use crate::control::Gains;
use crate::geometry::Pose;
use crate::plan::Strategy;
use crate::plan::sequencer::GainDesign;
use crate::runtime::scenario::Scenario;
use crate::runtime::supervisor::SupervisorConfig;

/// Why a settings file or value cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SettingsError {
    #[error("cannot read {path}: {message}")]
    Read { path: String, message: String },
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
    #[error("{key} = {value}: {why}")]
    Value {
        key: &'static str,
        value: String,
        why: &'static str,
    },
}

/// A pose in the file: the peg's centre (mm) and axis angle (degrees), pad frame.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSettings {
    pub x_mm: f64,
    pub y_mm: f64,
    pub angle_deg: f64,
}

impl PoseSettings {
    pub fn pose(&self) -> Pose {
        Pose::new(self.x_mm, self.y_mm, self.angle_deg.to_radians())
    }
}

#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PegSettings {
    pub width_mm: Option<f64>,
    pub length_mm: Option<f64>,
    pub grip_load_n: Option<f64>,
}

#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReorientSettings {
    pub strategy: Option<Strategy>,
    pub v0_mm_s: Option<f64>,
    pub saturation_deg: Option<f64>,
    pub band_deg: Option<[f64; 2]>,
    pub gains: Option<Vec<f64>>,
    pub max_replans: Option<usize>,
    pub position_tolerance_mm: Option<f64>,
    pub angle_tolerance_deg: Option<f64>,
}

#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControlSettings {
    pub period_s: Option<f64>,
    pub physics_substeps: Option<usize>,
}

/// The whole file.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunSettings {
    /// Seeds the sensor's noise and spread, and the target when none is given.
    pub seed: Option<u64>,
    pub peg: PegSettings,
    pub start: Option<PoseSettings>,
    pub target: Option<PoseSettings>,
    pub reorient: ReorientSettings,
    pub supervisor: Option<SupervisorConfig>,
    pub control: ControlSettings,
}

impl RunSettings {
    /// Read and parse `path`.
    pub fn load(path: &Path) -> Result<Self, SettingsError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| SettingsError::Read {
            path: shown.clone(),
            message: e.to_string(),
        })?;
        Self::parse(&text).map_err(|message| SettingsError::Parse {
            path: shown,
            message,
        })
    }

    /// Parse TOML text.
    pub fn parse(text: &str) -> Result<Self, String> {
        toml::from_str(text).map_err(|e| e.to_string())
    }

    /// `base` with these settings laid over it, each value checked.
    pub fn apply(&self, mut base: Scenario) -> Result<Scenario, SettingsError> {
        let peg = &mut base.peg;
        set_positive(&mut peg.width_mm, self.peg.width_mm, "peg.width_mm")?;
        set_positive(&mut peg.length_mm, self.peg.length_mm, "peg.length_mm")?;
        set_positive(
            &mut peg.grip_load_n,
            self.peg.grip_load_n,
            "peg.grip_load_n",
        )?;
        // The peg is a long bar gripped across its width: a width at or above the length
        // describes no peg the sequencer can push end-on (the pusher lands in the grasp).
        if peg.width_mm >= peg.length_mm {
            return Err(SettingsError::Value {
                key: if self.peg.width_mm.is_some() {
                    "peg.width_mm"
                } else {
                    "peg.length_mm"
                },
                value: format!("{} (length {})", peg.width_mm, peg.length_mm),
                why: "the peg's width must be less than its length",
            });
        }
        let side = crate::geometry::pad::pad_side();
        if peg.width_mm > side {
            return Err(value_error(
                "peg.width_mm",
                peg.width_mm,
                "must not exceed the pad's side (55.88 mm)",
            ));
        }
        if peg.length_mm > MAX_PEG_LENGTH_MM {
            return Err(value_error(
                "peg.length_mm",
                peg.length_mm,
                "must be at most 1000 mm",
            ));
        }
        if let Some(p) = &self.start {
            base.start = finite_pose(p, "start")?;
        }
        if let Some(p) = &self.target {
            base.target = finite_pose(p, "target")?;
        }
        let r = &self.reorient;
        let config = &mut base.reorient;
        if let Some(s) = r.strategy {
            config.strategy = s;
        }
        set_positive(&mut config.v0, r.v0_mm_s, "reorient.v0_mm_s")?;
        if !(1e-3..=1e3).contains(&config.v0) {
            return Err(value_error(
                "reorient.v0_mm_s",
                config.v0,
                "must be in [0.001, 1000] mm/s",
            ));
        }
        if let Some(limit) = r.saturation_deg {
            if !(limit.is_finite() && limit > 0.0 && limit < 90.0) {
                return Err(value_error(
                    "reorient.saturation_deg",
                    limit,
                    "must be in (0, 90)",
                ));
            }
            config.saturation = limit.to_radians();
        }
        if let Some([a, b]) = r.band_deg {
            if !(a.is_finite() && b.is_finite() && 0.0 <= a && a < b && b < 90.0) {
                return Err(SettingsError::Value {
                    key: "reorient.band_deg",
                    value: format!("[{a}, {b}]"),
                    why: "must be [A, B] with 0 ≤ A < B < 90",
                });
            }
            config.band = (a.to_radians(), b.to_radians());
        }
        if config.band.1 > config.saturation + 1e-12 {
            return Err(SettingsError::Value {
                key: "reorient.band_deg",
                value: format!("{:.3}", config.band.1.to_degrees()),
                why: "the band's top must not exceed the saturation",
            });
        }
        if let Some(g) = &r.gains {
            let gains = Gains::from_slice(g)
                .ok()
                .filter(|_| g.iter().all(|k| k.abs() <= 1e6))
                .ok_or_else(|| SettingsError::Value {
                    key: "reorient.gains",
                    value: format!("{g:?}"),
                    why: "must be 2 or 3 finite numbers [k_phi, k_d, k_i], each within ±1e6",
                })?;
            config.gains = GainDesign::Fixed(gains);
        }
        if let Some(n) = r.max_replans {
            config.max_replans = n;
        }
        set_positive(
            &mut config.position_tolerance,
            r.position_tolerance_mm,
            "reorient.position_tolerance_mm",
        )?;
        if let Some(deg) = r.angle_tolerance_deg {
            let mut rad = config.angle_tolerance;
            set_positive(&mut rad, Some(deg), "reorient.angle_tolerance_deg")?;
            config.angle_tolerance = deg.to_radians();
        }
        if let Some(s) = self.supervisor {
            s.check()
                .map_err(|(field, value, why)| SettingsError::Value {
                    key: supervisor_key(field),
                    value: value.to_string(),
                    why,
                })?;
            base.supervisor = s;
        }
        set_positive(
            &mut base.control_dt,
            self.control.period_s,
            "control.period_s",
        )?;
        if let Some(n) = self.control.physics_substeps {
            if n == 0 {
                return Err(value_error(
                    "control.physics_substeps",
                    0.0,
                    "must be at least 1",
                ));
            }
            base.physics_substeps = n;
        }
        Ok(base)
    }
}

/// The longest peg accepted (mm): a metre, thirteen times the thesis's 76.2 mm peg.
const MAX_PEG_LENGTH_MM: f64 = 1000.0;

/// The settings key of a supervisor field, as the file spells it.
fn supervisor_key(field: &str) -> &'static str {
    match field {
        "position_tolerance_mm" => "supervisor.position_tolerance_mm",
        "angle_tolerance_deg" => "supervisor.angle_tolerance_deg",
        "min_confidence" => "supervisor.min_confidence",
        "low_confidence_frames" => "supervisor.low_confidence_frames",
        "lost_contact_frames" => "supervisor.lost_contact_frames",
        "sensor_timeout_s" => "supervisor.sensor_timeout_s",
        _ => "supervisor.time_limit_s",
    }
}

fn value_error(key: &'static str, value: f64, why: &'static str) -> SettingsError {
    SettingsError::Value {
        key,
        value: value.to_string(),
        why,
    }
}

fn set_positive(
    slot: &mut f64,
    value: Option<f64>,
    key: &'static str,
) -> Result<(), SettingsError> {
    if let Some(v) = value {
        if !(v.is_finite() && v > 0.0) {
            return Err(value_error(key, v, "must be positive and finite"));
        }
        *slot = v;
    }
    Ok(())
}

fn finite_pose(p: &PoseSettings, key: &'static str) -> Result<Pose, SettingsError> {
    if [p.x_mm, p.y_mm, p.angle_deg].iter().all(|v| v.is_finite()) {
        Ok(p.pose())
    } else {
        Err(SettingsError::Value {
            key,
            value: format!("{p:?}"),
            why: "every coordinate must be finite",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_documented_example_parses_and_applies() {
        let doc = include_str!("settings.rs");
        let example: String = doc
            .lines()
            .skip_while(|l| !l.contains("```toml"))
            .skip(1)
            .take_while(|l| !l.contains("```"))
            .map(|l| l.trim_start_matches("//!").trim_start())
            .collect::<Vec<_>>()
            .join("\n");
        let settings = RunSettings::parse(&example).unwrap();
        let config = settings.apply(Scenario::default()).unwrap();
        assert_eq!(settings.seed, Some(7));
        assert_eq!(config.target, Pose::new(30.0, 27.0, 10f64.to_radians()));
        assert_eq!(config.supervisor.time_limit_s, 120.0);
        assert_eq!(config.reorient.strategy, Strategy::Tangent);
    }

    #[test]
    fn bad_values_and_unknown_keys_are_refused_with_the_key() {
        for (text, key) in [
            ("[reorient]\nv0_mm_s = -1", "v0_mm_s"),
            ("[reorient]\nsaturation_deg = 95", "saturation_deg"),
            ("[reorient]\nband_deg = [10, 5]", "band_deg"),
            ("[reorient]\nband_deg = [2, 88]", "band_deg"),
            ("[reorient]\ngains = [1]", "gains"),
            ("[control]\nphysics_substeps = 0", "physics_substeps"),
            ("[peg]\nwidth_mm = 0", "width_mm"),
            ("[peg]\nwidth_mm = 80\nlength_mm = 6", "peg.width_mm"),
            ("[peg]\nlength_mm = 5", "peg.length_mm"),
            ("[peg]\nwidth_mm = 56\nlength_mm = 100", "peg.width_mm"),
            ("[peg]\nlength_mm = 1e9", "peg.length_mm"),
            (
                "[supervisor]\ntime_limit_s = inf",
                "supervisor.time_limit_s",
            ),
            (
                "[supervisor]\ntime_limit_s = nan",
                "supervisor.time_limit_s",
            ),
            ("[supervisor]\ntime_limit_s = 0", "supervisor.time_limit_s"),
            ("[supervisor]\ntime_limit_s = -5", "supervisor.time_limit_s"),
            (
                "[supervisor]\ntime_limit_s = 1e9",
                "supervisor.time_limit_s",
            ),
            (
                "[supervisor]\nsensor_timeout_s = 0",
                "supervisor.sensor_timeout_s",
            ),
            (
                "[supervisor]\nmin_confidence = 2",
                "supervisor.min_confidence",
            ),
            (
                "[supervisor]\nlost_contact_frames = 0",
                "supervisor.lost_contact_frames",
            ),
        ] {
            let settings = RunSettings::parse(text).unwrap();
            let err = settings.apply(Scenario::default()).unwrap_err();
            assert!(err.to_string().contains(key), "{text}: {err}");
        }
        for text in ["[reorient]\nspeed = 5", "sed = 3", "[target]\nx_mm = 1"] {
            assert!(RunSettings::parse(text).is_err(), "{text}");
        }
    }
}
