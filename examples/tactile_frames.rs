//! Write synthetic tactile frames of both pegs (PBM), their ground truth, this crate's
//! fused pose of each, and this crate's time per frame, for
//! `scripts/opencv_pose_compare.py`.
//!
//! Usage: cargo run --release --example tactile_frames -- OUT_DIR [FRAMES_PER_PEG]

use std::time::Instant;

use reorient::tactile::{ContactImage, PoseConfig, estimate_pose};
use serde_json::json;

use reorient::testkit::synthetic_frames;

use synthetic_frames::{PEGS, pbm_text, random_poses, render_frame, true_contact};

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let out = std::path::PathBuf::from(
        args.next()
            .ok_or_else(|| anyhow::anyhow!("usage: tactile_frames OUT_DIR [FRAMES_PER_PEG]"))?,
    );
    let per_peg: usize = args.next().map_or(Ok(100), |s| s.parse())?;
    std::fs::create_dir_all(&out)?;
    let mut frames: Vec<(String, ContactImage, serde_json::Value)> = Vec::new();
    for (i, peg) in PEGS.iter().enumerate() {
        let inset = if peg.length > 60.0 { 8.0 } else { 10.0 };
        for (k, pose) in random_poses(peg, per_peg, 0xC0FE + i as u64, inset, 5.0)
            .iter()
            .enumerate()
        {
            let image = render_frame(peg, pose);
            let name = format!("{}_{k:04}.pbm", peg.name);
            std::fs::write(out.join(&name), pbm_text(&image))?;
            let (_, centroid) =
                true_contact(peg, pose).ok_or_else(|| anyhow::anyhow!("peg off the pad"))?;
            let truth = json!({
                "peg": peg.name,
                "angle_deg": pose.angle.to_degrees(),
                "centroid_mm": [centroid.x, centroid.y],
            });
            frames.push((name, image, truth));
        }
    }
    let config = PoseConfig::default();
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let start = Instant::now();
        for (_, image, _) in &frames {
            std::hint::black_box(estimate_pose(std::hint::black_box(image), &config).ok());
        }
        best = best.min(start.elapsed().as_secs_f64() / frames.len() as f64);
    }
    let records: Vec<_> = frames
        .iter()
        .map(|(name, image, truth)| {
            let pose = estimate_pose(image, &config).ok();
            json!({
                "file": name,
                "truth": truth,
                "ours": pose.map(|p| json!({
                    "angle_deg": p.axis_angle.to_degrees(),
                    "centroid_mm": [p.centre_of_pressure.x, p.centre_of_pressure.y],
                })),
            })
        })
        .collect();
    let doc = json!({ "ours_seconds_per_frame": best, "frames": records });
    std::fs::write(out.join("frames.json"), serde_json::to_string_pretty(&doc)?)?;
    println!(
        "{} frames in {}; ours {:.2} µs/frame",
        frames.len(),
        out.display(),
        best * 1e6
    );
    Ok(())
}
