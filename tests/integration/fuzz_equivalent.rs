//! The proptest equivalents of the fuzz targets (fuzz/, docs/fuzzing.md): the same bodies
//! (`reorient::testkit::parser_checks`, which call the program's entry points and panic
//! when a property fails) driven by proptest instead of libFuzzer, for machines without a
//! nightly toolchain. Each target gets arbitrary bytes and its seed corpus
//! (fuzz/seeds/TARGET/) damaged: bytes overwritten, a cut, a splice of another seed.
//! Every seed and every input the fuzzer ever found a fault with (fuzz/regressions/TARGET/)
//! is also run as it is.
//!
//! The case count is proptest's (256, or `PROPTEST_CASES`; `.ci/run` raises it when it
//! runs these in place of the fuzzer).

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use reorient::testkit::parser_checks::{self, TARGETS};

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz")
}

/// The files of `fuzz/KIND/TARGET/`, sorted.
fn files(kind: &str, target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = fuzz_dir().join(kind).join(target);
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return Vec::new();
    };
    let mut paths: Vec<PathBuf> = entries
        .map(|e| e.expect("a directory entry").path())
        .collect();
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            (p, bytes)
        })
        .collect()
}

fn seeds(target: &str) -> Vec<Vec<u8>> {
    files("seeds", target).into_iter().map(|(_, b)| b).collect()
}

#[test]
fn every_target_is_built_and_seeded() {
    let manifest = std::fs::read_to_string(fuzz_dir().join("Cargo.toml")).expect("fuzz/Cargo.toml");
    for (name, _) in TARGETS {
        assert!(
            manifest.contains(&format!("path = \"fuzz_targets/{name}.rs\"")),
            "fuzz/Cargo.toml has no target {name}"
        );
        assert!(
            fuzz_dir().join(format!("fuzz_targets/{name}.rs")).is_file(),
            "no fuzz/fuzz_targets/{name}.rs"
        );
        let seeds = seeds(name);
        assert!(seeds.len() >= 2, "{name}: {} seeds", seeds.len());
        assert!(
            seeds.iter().all(|s| s.len() <= 32 * 1024),
            "{name}: a seed over 32 KiB"
        );
    }
}

#[test]
fn every_seed_and_regression_passes() {
    for (name, check) in TARGETS {
        for kind in ["seeds", "regressions"] {
            for (path, bytes) in files(kind, name) {
                println!("{name}: {}", path.display());
                check(&bytes);
            }
        }
    }
}

/// Damage to a seed: bytes overwritten at (index, value), then a cut and a splice.
#[derive(Debug, Clone)]
struct Damage {
    seed: prop::sample::Index,
    writes: Vec<(prop::sample::Index, u8)>,
    cut: Option<prop::sample::Index>,
    splice: Option<(
        prop::sample::Index,
        prop::sample::Index,
        prop::sample::Index,
    )>,
}

fn damage() -> impl Strategy<Value = Damage> {
    (
        any::<prop::sample::Index>(),
        prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 0..12),
        prop::option::of(any::<prop::sample::Index>()),
        prop::option::of(any::<(
            prop::sample::Index,
            prop::sample::Index,
            prop::sample::Index,
        )>()),
    )
        .prop_map(|(seed, writes, cut, splice)| Damage {
            seed,
            writes,
            cut,
            splice,
        })
}

/// `damage` applied to one of `seeds`: the other seeds give the spliced-in tail.
fn damaged(seeds: &[Vec<u8>], damage: &Damage) -> Vec<u8> {
    let mut bytes = damage.seed.get(seeds).clone();
    if bytes.is_empty() {
        return bytes;
    }
    for (at, value) in &damage.writes {
        let k = at.index(bytes.len());
        bytes[k] = *value;
    }
    if let Some(cut) = damage.cut {
        bytes.truncate(cut.index(bytes.len() + 1));
    }
    if let Some((other, from, to)) = damage.splice {
        let other = other.get(seeds);
        let at = to.index(bytes.len() + 1);
        bytes.truncate(at);
        bytes.extend_from_slice(&other[from.index(other.len() + 1).min(other.len())..]);
    }
    bytes
}

fn run(target: fn(&[u8]), name: &str, damage: &Damage, random: &[u8]) {
    let seeds = seeds(name);
    target(&damaged(&seeds, damage));
    target(random);
}

proptest! {
    #[test]
    fn link_decoder(d in damage(), random in prop::collection::vec(any::<u8>(), 0..2048)) {
        run(parser_checks::link_decoder, "link_decoder", &d, &random);
    }

    #[test]
    fn board_protocol(d in damage(), random in prop::collection::vec(any::<u8>(), 0..2048)) {
        run(parser_checks::board_protocol, "board_protocol", &d, &random);
    }

    #[test]
    fn board_emulator(d in damage(), random in prop::collection::vec(any::<u8>(), 0..1024)) {
        run(parser_checks::board_emulator, "board_emulator", &d, &random);
    }

    #[test]
    fn mcap_reader(d in damage(), random in prop::collection::vec(any::<u8>(), 0..2048)) {
        let mut with_magic = b"\x89MCAP0\r\n".to_vec();
        with_magic.extend(&random);
        run(parser_checks::mcap_reader, "mcap_reader", &d, &with_magic);
    }

    #[test]
    fn contact_file(d in damage(), random in prop::collection::vec(any::<u8>(), 0..2048)) {
        run(parser_checks::contact_file, "contact_file", &d, &random);
    }

    #[test]
    fn settings(d in damage(), random in "\\PC{0,200}") {
        run(parser_checks::settings, "settings", &d, random.as_bytes());
    }

    #[test]
    fn calibration(d in damage(), random in "\\PC{0,200}") {
        run(parser_checks::calibration, "calibration", &d, random.as_bytes());
    }
}
