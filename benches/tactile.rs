//! Pose extraction per 44×44 frame (issue 6 target: under 20 µs for the full fusion):
//! cleanup + moments, cleanup + edges + Hough pairing, and the full fused estimate, on
//! synthetic frames of both pegs at random poses (the accuracy test's renderer); and the
//! fused estimate on the same frames with 1 % of the taxels flipped, where no footprint
//! reproduces the frame and the model fit runs; and the grey-level pose on raw frames
//! of the same poses, levels linear in coverage.

use criterion::{Criterion, criterion_group, criterion_main};
use reorient::tactile::{ContactImage, PoseConfig, PoseMethod, estimate_pose};
use std::hint::black_box;

use reorient::testkit::synthetic_frames;

use synthetic_frames::{SplitMix64, benchmark_poses, flip_taxels, render_frame, render_grey_frame};

fn frames() -> Vec<ContactImage> {
    benchmark_poses()
        .iter()
        .map(|(peg, pose)| render_frame(peg, pose))
        .collect()
}

fn bench_pose(c: &mut Criterion) {
    let frames = frames();
    let mut group = c.benchmark_group("tactile_pose_per_frame");
    for (name, method) in [
        ("moments", PoseMethod::Moments),
        ("hough", PoseMethod::Hough),
        ("fused", PoseMethod::Fused),
    ] {
        let config = PoseConfig {
            method,
            ..PoseConfig::default()
        };
        let mut k = 0;
        group.bench_function(name, |b| {
            b.iter(|| {
                k = (k + 1) % frames.len();
                black_box(estimate_pose(black_box(&frames[k]), &config).ok())
            })
        });
    }
    let mut rng = SplitMix64(0xF11B);
    let flipped: Vec<ContactImage> = frames
        .iter()
        .map(|f| flip_taxels(f, 19, &mut rng))
        .collect();
    let config = PoseConfig::default();
    let mut k = 0;
    group.bench_function("fused_1pct_flipped", |b| {
        b.iter(|| {
            k = (k + 1) % flipped.len();
            black_box(estimate_pose(black_box(&flipped[k]), &config).ok())
        })
    });
    // Raw frames with levels linear in coverage (16 to 200): the grey-level fit from the
    // binary pose.
    let grey: Vec<ContactImage> = benchmark_poses()
        .iter()
        .map(|(peg, pose)| render_grey_frame(peg, pose, 16, 200))
        .collect();
    let mut k = 0;
    group.bench_function("grey", |b| {
        b.iter(|| {
            k = (k + 1) % grey.len();
            black_box(estimate_pose(black_box(&grey[k]), &config).ok())
        })
    });
    group.finish();
}

criterion_group!(benches, bench_pose);
criterion_main!(benches);
