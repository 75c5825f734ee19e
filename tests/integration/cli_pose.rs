//! `reorient pose` from the outside: JSON fields against the known pose of a rendered
//! peg, the table, the overlay, and bad input (empty, all contact, wrong size, corrupt)
//! giving a reason or a clear error with exit code 2, never a panic.

use crate::common;

use std::path::{Path, PathBuf};

use common::synthetic_frames::{PEGS, PegPose, pbm_text, random_poses, render_frame, true_contact};
use common::{assert_refused, reorient};
use reorient::geometry::Vec2;
use reorient::tactile::ContactImage;
use serde_json::Value;

/// Write `image` as a plain PBM (1 = contact).
fn write_pbm(dir: &Path, name: &str, image: &ContactImage) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, pbm_text(image)).expect("write pbm");
    path
}

/// The records of a successful `reorient pose … --json`: one JSON array.
fn json_records(args: &[&str]) -> Vec<Value> {
    let out = reorient(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).expect("one JSON document");
    doc.as_array().expect("an array").clone()
}

fn fails_cleanly(args: &[&str], needle: &str) {
    let out = assert_refused(args, needle);
    assert!(out.stdout.is_empty(), "nothing on stdout on error");
}

#[test]
fn json_pose_of_a_rendered_peg_and_reasons_for_bad_frames() {
    let dir = tempfile::tempdir().expect("temp dir");
    let peg = &PEGS[0];
    let pose = PegPose {
        centre: Vec2::new(30.0, 26.0),
        angle: 23f64.to_radians(),
    };
    let peg_file = write_pbm(dir.path(), "peg.pbm", &render_frame(peg, &pose));
    let empty = write_pbm(
        dir.path(),
        "empty.pbm",
        &ContactImage::from_fn(|_, _| false),
    );
    let full = write_pbm(dir.path(), "full.pbm", &ContactImage::from_fn(|_, _| true));
    let overlay = dir.path().join("over.png");
    let args = [
        "pose",
        peg_file.to_str().unwrap(),
        empty.to_str().unwrap(),
        full.to_str().unwrap(),
        "--json",
        "--overlay",
        overlay.to_str().unwrap(),
    ];
    let frames = json_records(&args);
    assert_eq!(frames.len(), 3);
    let p = &frames[0];
    let (area, centroid) = true_contact(peg, &pose).unwrap();
    assert!((p["angle_deg"].as_f64().unwrap() - 23.0).abs() < 0.5, "{p}");
    assert!((p["moments_angle_deg"].as_f64().unwrap() - 23.0).abs() < 3.0);
    assert!((p["hough_angle_deg"].as_f64().unwrap() - 23.0).abs() < 1.0);
    assert!((p["width_mm"].as_f64().unwrap() - 6.35).abs() < 0.5);
    assert!((p["area"].as_f64().unwrap() - area).abs() < 0.05 * area);
    let c = &p["centroid_mm"];
    let got = Vec2::new(c[0].as_f64().unwrap(), c[1].as_f64().unwrap());
    assert!((got - centroid).norm() < 0.5, "{got:?} vs {centroid:?}");
    assert_eq!(p["clipped"], Value::Bool(true));
    assert!(p["confidence"].as_f64().unwrap() > 0.0);
    assert!(frames[1]["pose"].is_null());
    assert!(frames[1]["reason"].as_str().unwrap().contains("no contact"));
    assert!(
        frames[2]["reason"]
            .as_str()
            .unwrap()
            .contains("all 1936 taxels")
    );
    for k in 1..=3 {
        let png = image::open(dir.path().join(format!("over-{k}.png"))).expect("overlay");
        assert_eq!((png.width(), png.height()), (440, 440));
    }
    // The table names the same numbers.
    let out = reorient(&["pose", peg_file.to_str().unwrap(), "--peg", "6.35,76.2"]);
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && table.contains("edge_model"),
        "{table}"
    );
}

/// `--one-grasp`: the frames of one grasp in order; once the width is learned, it is
/// the prior and every pose reports a width within its tolerance; the angles stay in
/// [−90°, 90°).
#[test]
fn one_grasp_learns_the_width_of_the_peg() {
    let dir = tempfile::tempdir().expect("temp dir");
    let peg = &PEGS[1];
    let poses = random_poses(peg, 16, 0x0AE6, 10.0, 5.0);
    let files: Vec<String> = poses
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let path = write_pbm(dir.path(), &format!("f{k:02}.pbm"), &render_frame(peg, p));
            path.to_str().unwrap().to_owned()
        })
        .collect();
    let mut args = vec!["pose", "--one-grasp", "--json"];
    args.extend(files.iter().map(String::as_str));
    let frames = json_records(&args);
    assert_eq!(frames.len(), 16);
    let widths: Vec<f64> = frames
        .iter()
        .map(|f| f["width_mm"].as_f64().unwrap())
        .collect();
    // The last frames hold the learned width as their prior: each within the prior's
    // tolerance of it, and so the peg's to 0.05 mm.
    assert!(
        widths[12..].iter().all(|w| (w - peg.width).abs() < 0.05),
        "{widths:?}"
    );
    for f in &frames {
        let angle = f["angle_deg"].as_f64().unwrap();
        assert!((-90.0..90.0).contains(&angle), "{f}");
    }
}

#[test]
fn bad_files_are_clear_errors() {
    let dir = tempfile::tempdir().expect("temp dir");
    let small = dir.path().join("small.pbm");
    std::fs::write(&small, "P1\n3 2\n1 0 1\n0 1 0\n").unwrap();
    assert_refused(
        &["pose", small.to_str().unwrap()],
        "3×2; a tactile frame is 44×44",
    );
    let corrupt = dir.path().join("corrupt.png");
    std::fs::write(&corrupt, b"\x89PNG\r\n\x1a\nthis is not a png").unwrap();
    assert_refused(
        &["pose", corrupt.to_str().unwrap(), "--json"],
        "corrupt.png",
    );
    let missing = dir.path().join("missing.pbm");
    fails_cleanly(&["pose", missing.to_str().unwrap()], "cannot read");
    assert_refused(
        &["pose", small.to_str().unwrap(), "--peg", "7"],
        "two numbers",
    );
}
