//! Sensor calibration (issue 6, thesis appendix 2.2): the comparator threshold and the
//! creep of the conductive ink, which under 10 psi grows a taxel's conductance "over 700 %
//! in 15 minutes" and so swells the thresholded patch of a constant load.
//!
//! - [`threshold`]: a fixed level, Otsu's level on raw frames, or the plateau of a
//!   threshold sweep (comparator-only devices);
//! - [`onset`]: each taxel's load onset, seen from the frames;
//! - [`hold`]: a hold test's record (level against time since load per taxel);
//! - [`creep`]: the log-time law `x = x0·(1 + c·log10(1 + t/τ))` and its fit;
//! - [`creep_area`]: the same law fitted on a comparator-only device, from the contact
//!   area under a few thresholds;
//! - [`compensation`]: the time-since-load correction of raw levels, and the rising
//!   threshold schedule for comparator-only devices;
//! - [`hysteresis`]: loading against unloading, reported;
//! - [`file`](mod@file): the [`Calibration`] TOML with the sensor's identity and the date.
//!
//! Pure computation on levels and areas; the CLI (`reorient calibrate`) runs the scanner
//! and reads and writes the files.

pub mod compensation;
pub mod creep;
pub mod creep_area;
pub mod file;
pub mod hold;
pub mod hysteresis;
pub mod load;
pub mod onset;
pub mod threshold;

pub use compensation::{CreepCompensator, compensated_threshold};
pub use creep::{CreepError, CreepFit, CreepFitOptions, CreepLaw, fit_creep_law};
pub use file::{Calibration, CalibrationFileError, SensorIdentity, rfc3339_utc};
pub use hold::HoldRecorder;
pub use load::{
    CalibrationError, calibration_to_update, default_calibration_path, load_calibration,
};
pub use threshold::{Plateau, SweepPoint, ThresholdError, ThresholdMethod};
