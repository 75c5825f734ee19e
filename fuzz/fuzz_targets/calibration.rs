//! Fuzz the calibration file: the body, with the properties it checks, is
//! `reorient::testkit::parser_checks::calibration` (shared with the proptest equivalent in
//! tests/integration/fuzz_equivalent.rs).

#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| reorient::testkit::parser_checks::calibration(data));
