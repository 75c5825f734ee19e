//! The rooms of `src/` depend downward only (ARCHITECTURE.md, docs/architecture.md): this
//! reads every `use crate::…` / `crate::…` path in the library's code (test modules left
//! out) and fails on an import that runs up the floors or sideways into a room of the
//! same floor, which is how a cycle between rooms would start.

use std::collections::BTreeMap;
use std::fs;
use std::path::Path;

/// Each room's floor, from the bottom: a room may use rooms on lower floors only.
const FLOORS: &[(&str, u32)] = &[
    ("geometry", 0),
    ("mechanics", 1),
    ("plant", 1),
    ("control", 2),
    ("tactile", 2),
    ("world", 2),
    ("estimate", 3),
    ("arm", 3),
    ("scan", 3),
    ("plan", 4),
    ("telemetry", 5),
    ("runtime", 6),
    ("record", 7),
    ("live", 8),
    ("tui", 9),
    ("testkit", 10),
];

fn floor_of(room: &str) -> Option<u32> {
    FLOORS.iter().find(|(r, _)| *r == room).map(|(_, f)| *f)
}

/// The rooms named by the crate paths in `code` (comments and test modules left out).
fn rooms_used(code: &str) -> Vec<String> {
    let library = code.split("#[cfg(test)]").next().unwrap_or("");
    let mut used = Vec::new();
    for line in library.lines() {
        let line = line.split("//").next().unwrap_or("");
        let mut rest = line;
        while let Some(at) = rest.find("crate::") {
            rest = &rest[at + "crate::".len()..];
            // `crate::{a::X, b::Y}`: every name before a `::` inside the braces.
            if let Some(inner) = rest.strip_prefix('{') {
                for part in inner.split([',', '{', '}']) {
                    if let Some((room, _)) = part.trim().split_once("::") {
                        used.push(room.to_owned());
                    }
                }
            } else {
                let room: String = rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                used.push(room);
            }
        }
    }
    used
}

fn library_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in fs::read_dir(dir).expect("src/ is readable").flatten() {
        let path = entry.path();
        if path.is_dir() {
            library_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn every_room_has_a_floor() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    for entry in fs::read_dir(&src).expect("src/").flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if entry.path().is_dir() && name != "cli" {
            assert!(
                floor_of(&name).is_some(),
                "room `{name}` has no floor in FLOORS"
            );
        }
    }
}

#[test]
fn no_room_imports_upward_or_sideways() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut violations = BTreeMap::new();
    for (room, floor) in FLOORS {
        let mut files = Vec::new();
        library_files(&src.join(room), &mut files);
        for file in files {
            let code = fs::read_to_string(&file).expect("a source file");
            for used in rooms_used(&code) {
                if used == *room {
                    continue;
                }
                if let Some(other) = floor_of(&used)
                    && other >= *floor
                {
                    violations
                        .entry(format!("{room} (floor {floor}) → {used} (floor {other})"))
                        .or_insert_with(Vec::new)
                        .push(file.display().to_string());
                }
            }
        }
    }
    assert!(
        violations.is_empty(),
        "imports that do not run down: {violations:#?}"
    );
}

#[test]
fn the_reader_sees_grouped_and_qualified_paths() {
    let code = "use crate::{geometry::Vec2, plan::{Plan, Segment}};\nlet x = crate::tui::draw();\n// crate::live::ignored\n#[cfg(test)]\nuse crate::record::X;";
    assert_eq!(rooms_used(code), ["geometry", "plan", "tui"]);
}
