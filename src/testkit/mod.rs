//! Test helpers shared by the integration tests and the benchmarks (feature `testkit`):
//! references written apart from the code under test, and frame renderers.
//!
//! - [`brute_force`]: the fixed-contact rotation centre by dense midpoint sums and
//!   bisection, the independent reference of the mechanics tests and the benchmarks' peer;
//! - [`parser_checks`]: the bodies of the fuzz targets (fuzz/), also driven by proptest;
//! - [`synthetic_frames`]: tactile frames of a peg of known pose, through the sensor
//!   crate's array model or by exact coverage.

pub mod brute_force;
pub mod parser_checks;
pub mod synthetic_frames;
