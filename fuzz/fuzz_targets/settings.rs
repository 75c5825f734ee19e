//! Fuzz the settings file of `reorient run --config`: the body, with the properties it
//! checks, is `reorient::testkit::parser_checks::settings` (shared with the proptest
//! equivalent in tests/integration/fuzz_equivalent.rs).

#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| reorient::testkit::parser_checks::settings(data));
