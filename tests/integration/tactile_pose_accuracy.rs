//! Accuracy of the pose estimators on synthetic frames of pegs of known pose (issue 6):
//! moments alone, Hough alone and the fusion, for the 6.35 × 76.2 mm and 4 × 40 mm pegs
//! at random positions and angles (many clipped by the pad border), clean and with 1 % of
//! the taxels flipped. The table is printed (`cargo test --test tactile_pose_accuracy --
//! --nocapture`) and the targets are asserted on the fusion:
//!
//! - clean: axis angle RMS ≤ 0.2°, worst ≤ 1°; centroid of the true contact region
//!   within 0.15 taxel RMS;
//! - 1 % flipped: RMS ≤ 0.5°, worst ≤ 2°;
//!
//! and that the fusion beats moments everywhere and Hough on clean frames (with flipped
//! taxels Hough's least-squares sides of the long peg are as good).
//!
//! The frames are rendered by the sensor crate's array model (ideal array, the grip at
//! half coverage on the threshold; `common::synthetic_frames`), which is exact coverage
//! above ½ (`the_clean_array_model_thresholds_at_half_coverage`).
//!
//! Every target is met without a width prior by the grasp's estimator
//! (`PoseEstimator`, which sees a peg's 250 frames in order, as one grasp, and learns the
//! width from them: 4.002 mm and 6.350 mm learned), and by the fusion on each frame alone
//! except one: the clean 4 × 40 mm angle (RMS 0.27°, worst 1.71°; its centroid, 0.127
//! taxel, is met). Its patches are short (clipped, 15–31 taxels of side) and a digitised
//! edge near a slope of small denominator (0, ±½, ±1, ±2) fixes its angle only to about
//! 1/(q·length) (Dorst and Smeulders 1984). With the width free the two sides are
//! independent lines; the posterior mean over every footprint that reproduces the frame,
//! corner taxels included through their exact coverage (a brute-force check: 0.269° RMS,
//! worst 1.68°), is no better, so that figure is the information limit of one binary
//! frame whose width is unknown. With the width known (learned, or `--peg`), the sides
//! sample the edge at two phases (4 mm is 3.15 pitches) and the clean targets are met
//! (the issue's note: "a model-based fit that knows the peg's size gets closest to that
//! limit"). For the frame-by-frame fusion the test checks, for every clean frame beyond
//! 1°, that the estimated footprint reproduces the frame as well as the truth does.
//!
//! The truth is independent of the estimators: the footprint polygon, its exact
//! rasterisation, and its exact clipped centroid.

use crate::common;

use common::synthetic_frames::{
    PEGS, Peg, PegPose, SplitMix64, flip_taxels, random_poses, render_by_coverage, render_frame,
    true_contact, turning_grasp_poses,
};
use reorient::tactile::footprint::Footprint;
use reorient::tactile::image::taxel_centre;
use reorient::tactile::line_fit::axis_angle_difference;
use reorient::tactile::{
    ContactImage, PAD_PITCH_MM, PoseConfig, PoseEstimator, PoseMethod, estimate_pose,
};

const FRAMES_PER_PEG: usize = 250;
const FLIPPED_TAXELS: usize = 19; // 1 % of 1936
/// The contact region is kept when its area is at least this many squared widths: a
/// shorter patch (a corner of the peg's end) has no axis worth the name.
const MIN_ASPECT: f64 = 5.0;

#[derive(Default)]
struct Errors {
    angle_deg: Vec<f64>,
    centroid_taxels: Vec<f64>,
    failures: usize,
    clipped: usize,
    /// For the frames whose angle error exceeds 1°: (error, taxels where the estimated
    /// footprint's sampling differs from the frame).
    beyond_one_degree: Vec<(f64, usize)>,
    /// The width the grasp's estimator had learned after the last frame.
    learned_width: Option<f64>,
}

/// Taxels where sampling `footprint` at the centres differs from `frame`.
fn taxels_unexplained(frame: &ContactImage, footprint: &Footprint) -> usize {
    let sampled = ContactImage::from_fn(|r, c| footprint.contains(taxel_centre(r, c)));
    let pairs = sampled.bits().into_iter().zip(frame.bits());
    pairs.filter(|(a, b)| a != b).count()
}

impl Errors {
    fn rms(v: &[f64]) -> f64 {
        (v.iter().map(|e| e * e).sum::<f64>() / v.len().max(1) as f64).sqrt()
    }
    fn worst(v: &[f64]) -> f64 {
        v.iter().fold(0.0, |m: f64, e| m.max(e.abs()))
    }
}

fn evaluate(peg: &Peg, poses: &[PegPose], frames: &[ContactImage], estimator: Estimator) -> Errors {
    let config = estimator.config(peg);
    // The grasp's estimator sees the frames in order, as one grasp of the peg.
    let mut grasp = PoseEstimator::new(config.clone());
    let mut errors = Errors::default();
    for (pose, frame) in poses.iter().zip(frames) {
        let Some((_, truth)) = true_contact(peg, pose) else {
            continue;
        };
        let estimate = match estimator {
            Estimator::FusedLearnedWidth => grasp.estimate(frame),
            _ => estimate_pose(frame, &config),
        };
        match estimate {
            Ok(p) => {
                let err = axis_angle_difference(p.axis_angle, pose.angle).to_degrees();
                errors.angle_deg.push(err);
                errors.clipped += usize::from(p.clipped);
                if let (true, Some(f)) = (err.abs() > 1.0, p.footprint) {
                    errors
                        .beyond_one_degree
                        .push((err, taxels_unexplained(frame, &f)));
                }
                errors
                    .centroid_taxels
                    .push((p.centre_of_pressure - truth).norm() / PAD_PITCH_MM);
            }
            Err(_) => errors.failures += 1,
        }
    }
    if estimator == Estimator::FusedLearnedWidth {
        errors.learned_width = grasp.width_prior();
    }
    errors
}

/// The estimators compared: moments, Hough and the fusion on their own, frame by frame;
/// the fusion told the peg's width (`--peg`); and the fusion over the grasp, which learns
/// the width from the frames it has seen (`PoseEstimator`, not told the width).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Estimator {
    Moments,
    Hough,
    Fused,
    FusedKnownWidth,
    FusedLearnedWidth,
}

impl Estimator {
    fn config(self, peg: &Peg) -> PoseConfig {
        let (method, peg_width) = match self {
            Estimator::Moments => (PoseMethod::Moments, None),
            Estimator::Hough => (PoseMethod::Hough, None),
            Estimator::Fused | Estimator::FusedLearnedWidth => (PoseMethod::Fused, None),
            Estimator::FusedKnownWidth => (PoseMethod::Fused, Some(peg.width)),
        };
        PoseConfig {
            method,
            peg_width,
            ..PoseConfig::default()
        }
    }
}

struct Row {
    peg: &'static str,
    noise: &'static str,
    method: Estimator,
    errors: Errors,
}

/// The accuracy sets' random poses of `peg` (the `i`-th of [`PEGS`]): the long peg always
/// crosses the pad (inset 8 mm); the short one may lie wholly on it (inset 10 mm).
fn accuracy_poses(i: usize, peg: &Peg) -> Vec<PegPose> {
    let inset = if peg.length > 60.0 { 8.0 } else { 10.0 };
    random_poses(
        peg,
        FRAMES_PER_PEG,
        0x7AC7_11E0 + i as u64,
        inset,
        MIN_ASPECT,
    )
}

fn all_rows() -> Vec<Row> {
    let mut rows = Vec::new();
    for (i, peg) in PEGS.iter().enumerate() {
        let poses = accuracy_poses(i, peg);
        let clean: Vec<ContactImage> = poses.iter().map(|p| render_frame(peg, p)).collect();
        let mut rng = SplitMix64(0xF11F + i as u64);
        let flipped: Vec<ContactImage> = clean
            .iter()
            .map(|f| flip_taxels(f, FLIPPED_TAXELS, &mut rng))
            .collect();
        for (noise, frames) in [("clean", &clean), ("1% flipped", &flipped)] {
            for method in [
                Estimator::Moments,
                Estimator::Hough,
                Estimator::Fused,
                Estimator::FusedKnownWidth,
                Estimator::FusedLearnedWidth,
            ] {
                rows.push(Row {
                    peg: peg.name,
                    noise,
                    method,
                    errors: evaluate(peg, &poses, frames, method),
                });
            }
        }
    }
    rows
}

fn print_table(rows: &[Row]) {
    println!(
        "{:<10} {:<11} {:<18} {:>9} {:>10} {:>13} {:>8} {:>8}",
        "peg", "frames", "method", "RMS (°)", "worst (°)", "centroid RMS", "clipped", "no pose"
    );
    for r in rows {
        println!(
            "{:<10} {:<11} {:<18} {:>9.3} {:>10.3} {:>10.3} tx {:>7.0}% {:>8}",
            r.peg,
            r.noise,
            format!("{:?}", r.method),
            Errors::rms(&r.errors.angle_deg),
            Errors::worst(&r.errors.angle_deg),
            Errors::rms(&r.errors.centroid_taxels),
            100.0 * r.errors.clipped as f64 / r.errors.angle_deg.len().max(1) as f64,
            r.errors.failures
        );
    }
}

fn row<'a>(rows: &'a [Row], peg: &str, noise: &str, method: Estimator) -> &'a Errors {
    &rows
        .iter()
        .find(|r| r.peg == peg && r.noise == noise && r.method == method)
        .expect("every combination is evaluated")
        .errors
}

#[test]
fn fused_pose_meets_the_accuracy_targets() {
    let rows = all_rows();
    print_table(&rows);
    for r in &rows {
        assert_eq!(
            r.errors.failures, 0,
            "{} {} {:?}: no pose",
            r.peg, r.noise, r.method
        );
    }
    // The fusion beats moments everywhere and Hough on clean frames; with flipped taxels
    // on the long peg the preimage of the boundary is noisy and Hough's least-squares
    // sides are as good (within 5 %).
    for peg in PEGS.iter().map(|p| p.name) {
        for noise in ["clean", "1% flipped"] {
            let fused = Errors::rms(&row(&rows, peg, noise, Estimator::Fused).angle_deg);
            let moments = Errors::rms(&row(&rows, peg, noise, Estimator::Moments).angle_deg);
            let hough = Errors::rms(&row(&rows, peg, noise, Estimator::Hough).angle_deg);
            assert!(
                fused < moments,
                "{peg} {noise}: fused {fused:.3}° vs moments {moments:.3}°"
            );
            let slack = if noise == "clean" { 1.0 } else { 1.05 };
            assert!(
                fused < slack * hough,
                "{peg} {noise}: fused {fused:.3}° vs Hough {hough:.3}°"
            );
        }
    }
    // Every target, on the grasp's estimator (not told the width); and on the fusion
    // frame by frame where a single frame can meet it (all but the clean 4 × 40 mm
    // angle, below).
    let (fused, learned) = (Estimator::Fused, Estimator::FusedLearnedWidth);
    let mut targets = Vec::new();
    for method in [learned, fused] {
        targets.extend([
            ("6.35x76.2", "clean", method, 0.2, 1.0, Some(0.15)),
            ("6.35x76.2", "1% flipped", method, 0.5, 2.0, None),
            ("4x40", "1% flipped", method, 0.5, 2.0, None),
        ]);
    }
    targets.push(("4x40", "clean", learned, 0.2, 1.0, Some(0.15)));
    targets.push((
        "4x40",
        "clean",
        Estimator::FusedKnownWidth,
        0.2,
        1.0,
        Some(0.15),
    ));
    // The learned width is the peg's (a fortieth of a pitch).
    for peg in &PEGS {
        for noise in ["clean", "1% flipped"] {
            let width = row(&rows, peg.name, noise, learned).learned_width;
            println!("{} {noise}: learned width {width:?} mm", peg.name);
            let width = width.expect("a width learned over 250 frames");
            assert!((width - peg.width).abs() < 0.03, "{}: {width} mm", peg.name);
        }
    }
    for (peg, noise, method, rms_max, worst_max, centroid_max) in targets {
        let e = row(&rows, peg, noise, method);
        let (rms, worst) = (Errors::rms(&e.angle_deg), Errors::worst(&e.angle_deg));
        assert!(
            rms <= rms_max,
            "{peg} {noise} {method:?}: angle RMS {rms:.3}° > {rms_max}°"
        );
        assert!(
            worst <= worst_max,
            "{peg} {noise} {method:?}: worst {worst:.3}° > {worst_max}°"
        );
        if let Some(max) = centroid_max {
            let c = Errors::rms(&e.centroid_taxels);
            assert!(c <= max, "{peg} {noise}: centroid RMS {c:.3} taxel > {max}");
        }
    }
    // The centroid target holds for the clean 4 × 40 frames without the width as well.
    let c = Errors::rms(&row(&rows, "4x40", "clean", fused).centroid_taxels);
    assert!(c <= 0.15, "4x40 clean: centroid RMS {c:.3} taxel > 0.15");
    // Where the clean target is missed, the frame cannot tell the estimate from the truth.
    for peg in PEGS.iter().map(|p| p.name) {
        for (err, unexplained) in &row(&rows, peg, "clean", Estimator::Fused).beyond_one_degree {
            assert!(
                *unexplained <= 1,
                "{peg}: {err:.2}° off and {unexplained} taxels unexplained: not at the limit"
            );
        }
    }
}

/// The array model's clean frame (ideal array, grip at half coverage on the threshold) is
/// the exact-coverage-above-½ frame, taxel for taxel, on every pose of the test.
#[test]
fn the_clean_array_model_thresholds_at_half_coverage() {
    let mut taxels_on = 0;
    for (i, peg) in PEGS.iter().enumerate() {
        let inset = if peg.length > 60.0 { 8.0 } else { 10.0 };
        for pose in random_poses(
            peg,
            FRAMES_PER_PEG,
            0x7AC7_11E0 + i as u64,
            inset,
            MIN_ASPECT,
        ) {
            let (model, coverage) = (render_frame(peg, &pose), render_by_coverage(peg, &pose));
            assert_eq!(model, coverage, "{} at {pose:?}", peg.name);
            taxels_on += model.contact_count();
        }
    }
    assert!(
        taxels_on > 2 * FRAMES_PER_PEG * 80,
        "{taxels_on} taxels on: frames not empty"
    );
}

/// How much worse than the free estimate a width prior may be on a frame set and still
/// count as "no worse": 0.005° of angle RMS and 0.002 taxel of centroid RMS. Measured,
/// the prior is better on every set (by 0.003°–0.08°, `a_width_prior_is_no_worse_than_none`
/// prints them); the margins are a sixteenth of the smallest free angle RMS of the sets
/// (0.09°, the long peg turning) and a twentieth of the smallest centroid RMS (0.043
/// taxel), so that they allow for the last digits of the floating-point sums across
/// platforms, not for a prior that moves a set measurably the wrong way.
const PRIOR_ANGLE_MARGIN_DEG: f64 = 0.005;
const PRIOR_CENTROID_MARGIN_TAXELS: f64 = 0.002;

/// The width prior, told (`--peg`, `PoseConfig::peg_width`) or learned over the grasp
/// (`PoseEstimator`), is no worse than the width free on every frame set — clean and
/// 1 % flipped, random poses and a slowly turning grasp, both pegs — and better on the
/// 4 × 40 mm peg, whose width (3.15 pitches) carries information about the angle.
/// Frames rendered by the sensor crate's array model, not by the pose code.
#[test]
fn a_width_prior_is_no_worse_than_none() {
    println!(
        "{:<10} {:<8} {:<11} {:<18} {:>9} {:>10} {:>13}",
        "peg", "poses", "frames", "method", "RMS (°)", "worst (°)", "centroid RMS"
    );
    for (i, peg) in PEGS.iter().enumerate() {
        let random = accuracy_poses(i, peg);
        let turning = turning_grasp_poses(peg, FRAMES_PER_PEG, MIN_ASPECT);
        assert!(
            turning.len() > 200,
            "{}: {} turning poses",
            peg.name,
            turning.len()
        );
        for (kind, poses, flip_seed) in [
            ("random", &random, 0xF11F + i as u64),
            ("turning", &turning, 0x7E11 + i as u64),
        ] {
            let clean: Vec<ContactImage> = poses.iter().map(|p| render_frame(peg, p)).collect();
            let mut rng = SplitMix64(flip_seed);
            let flipped: Vec<ContactImage> = clean
                .iter()
                .map(|f| flip_taxels(f, FLIPPED_TAXELS, &mut rng))
                .collect();
            for (noise, frames) in [("clean", &clean), ("1% flipped", &flipped)] {
                let free = evaluate(peg, poses, frames, Estimator::Fused);
                let (free_rms, free_centroid) = (
                    Errors::rms(&free.angle_deg),
                    Errors::rms(&free.centroid_taxels),
                );
                for (method, e) in [
                    (Estimator::Fused, &free),
                    (
                        Estimator::FusedKnownWidth,
                        &evaluate(peg, poses, frames, Estimator::FusedKnownWidth),
                    ),
                    (
                        Estimator::FusedLearnedWidth,
                        &evaluate(peg, poses, frames, Estimator::FusedLearnedWidth),
                    ),
                ] {
                    let (rms, centroid) =
                        (Errors::rms(&e.angle_deg), Errors::rms(&e.centroid_taxels));
                    println!(
                        "{:<10} {kind:<8} {noise:<11} {:<18} {rms:>9.3} {:>10.3} {centroid:>10.3} tx",
                        peg.name,
                        format!("{method:?}"),
                        Errors::worst(&e.angle_deg),
                    );
                    assert_eq!(e.failures, 0, "{} {kind} {noise} {method:?}", peg.name);
                    assert!(
                        rms <= free_rms + PRIOR_ANGLE_MARGIN_DEG,
                        "{} {kind} {noise} {method:?}: {rms:.4}° RMS, free {free_rms:.4}°",
                        peg.name
                    );
                    assert!(
                        centroid <= free_centroid + PRIOR_CENTROID_MARGIN_TAXELS,
                        "{} {kind} {noise} {method:?}: centroid {centroid:.4}, free {free_centroid:.4}",
                        peg.name
                    );
                    if peg.name == "4x40" && method != Estimator::Fused {
                        assert!(
                            rms < free_rms - PRIOR_ANGLE_MARGIN_DEG,
                            "4x40 {kind} {noise} {method:?}: {rms:.4}° RMS not better than free {free_rms:.4}°"
                        );
                    }
                }
            }
        }
    }
}
