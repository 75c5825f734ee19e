//! The width prior frame by frame, for docs/tactile.md ("Width prior"): on the accuracy
//! test's frame sets (random poses and a slowly turning grasp, clean and 1 % flipped,
//! both pegs; the sensor crate's array model renders them), the angle and centroid
//! errors of the fused pose with the width free, told (`PoseConfig::peg_width`) and
//! learned over the grasp (`PoseEstimator`), and each frame on which the prior moves
//! the angle error by more than 0.15° the wrong way, with the path each estimate took.
//!
//! Usage: cargo run --example width_prior_frames -- [TOLERANCE_MM] [--frames]
//! (the prior's tolerance, `PoseConfig::peg_width_tolerance`; 0 holds the width exactly).

use reorient::tactile::line_fit::axis_angle_difference;
use reorient::tactile::pose::WIDTH_TOLERANCE_MM;
use reorient::tactile::{
    ContactImage, ContactPose, PAD_PITCH_MM, PoseConfig, PoseEstimator, estimate_pose,
};
use reorient::testkit::synthetic_frames::{
    PEGS, Peg, PegPose, SplitMix64, flip_taxels, random_poses, render_frame, true_contact,
    turning_grasp_poses,
};

/// Sum of squared angle errors (°²), worst angle error (°), sum of squared centroid
/// errors (taxel²).
#[derive(Default)]
struct Sums {
    angle2: f64,
    worst: f64,
    centroid2: f64,
}

impl Sums {
    fn add(&mut self, (angle, centroid): (f64, f64)) {
        self.angle2 += angle * angle;
        self.worst = self.worst.max(angle.abs());
        self.centroid2 += centroid * centroid;
    }

    fn text(&self, n: usize) -> String {
        let n = n.max(1) as f64;
        format!(
            "{:.3}° RMS, {:.3}° worst, {:.3} taxel",
            (self.angle2 / n).sqrt(),
            self.worst,
            (self.centroid2 / n).sqrt()
        )
    }
}

fn errors(pose: &ContactPose, truth: &PegPose, peg: &Peg) -> anyhow::Result<(f64, f64)> {
    let (_, centroid) =
        true_contact(peg, truth).ok_or_else(|| anyhow::anyhow!("the peg is off the pad"))?;
    Ok((
        axis_angle_difference(pose.axis_angle, truth.angle).to_degrees(),
        (pose.centre_of_pressure - centroid).norm() / PAD_PITCH_MM,
    ))
}

fn path(pose: &ContactPose) -> String {
    format!(
        "{:?}{}",
        pose.source,
        if pose.exact { " exact" } else { " fit" }
    )
}

fn main() -> anyhow::Result<()> {
    let mut tolerance = WIDTH_TOLERANCE_MM;
    let mut per_frame = false;
    for arg in std::env::args().skip(1) {
        if arg == "--frames" {
            per_frame = true;
        } else {
            tolerance = arg.parse()?;
        }
    }
    println!("width prior tolerance {tolerance} mm");
    for (i, peg) in PEGS.iter().enumerate() {
        // The accuracy test's sets and seeds (tests/integration/tactile_pose_accuracy.rs).
        let inset = if peg.length > 60.0 { 8.0 } else { 10.0 };
        let random = random_poses(peg, 250, 0x7AC7_11E0 + i as u64, inset, 5.0);
        let turning = turning_grasp_poses(peg, 250, 5.0);
        for (kind, poses, flip_seed) in [
            ("random", &random, 0xF11F + i as u64),
            ("turning", &turning, 0x7E11 + i as u64),
        ] {
            let clean: Vec<ContactImage> = poses.iter().map(|p| render_frame(peg, p)).collect();
            let mut rng = SplitMix64(flip_seed);
            let flipped: Vec<ContactImage> =
                clean.iter().map(|f| flip_taxels(f, 19, &mut rng)).collect();
            for (noise, frames) in [("clean", &clean), ("1% flipped", &flipped)] {
                let free = PoseConfig {
                    peg_width_tolerance: tolerance,
                    ..PoseConfig::default()
                };
                let told = PoseConfig {
                    peg_width: Some(peg.width),
                    ..free.clone()
                };
                let mut grasp = PoseEstimator::new(free.clone());
                let mut sums: [Sums; 3] = Default::default();
                for (k, (truth, frame)) in poses.iter().zip(frames).enumerate() {
                    let estimates = [
                        estimate_pose(frame, &free)?,
                        estimate_pose(frame, &told)?,
                        grasp.estimate(frame)?,
                    ];
                    let mut e = [(0.0, 0.0); 3];
                    for (j, pose) in estimates.iter().enumerate() {
                        e[j] = errors(pose, truth, peg)?;
                        sums[j].add(e[j]);
                    }
                    let worse = |j: usize| e[j].0.abs() > e[0].0.abs() + 0.15;
                    if per_frame && (worse(1) || worse(2)) {
                        println!(
                            "  frame {k:3} at {:7.2}°: free {:+.3}° ({}, width {:.3}), told {:+.3}° ({}), learned {:+.3}° ({}, prior {:?})",
                            truth.angle.to_degrees(),
                            e[0].0,
                            path(&estimates[0]),
                            estimates[0].width.unwrap_or(f64::NAN),
                            e[1].0,
                            path(&estimates[1]),
                            e[2].0,
                            path(&estimates[2]),
                            grasp.width_prior(),
                        );
                    }
                }
                let n = poses.len();
                println!(
                    "{} {kind} {noise} ({n} frames): free {}; told {}; learned {} (learned width {:?} mm)",
                    peg.name,
                    sums[0].text(n),
                    sums[1].text(n),
                    sums[2].text(n),
                    grasp.width_prior()
                );
            }
        }
    }
    Ok(())
}
