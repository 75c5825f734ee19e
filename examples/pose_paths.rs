//! The fused pose over the tactile benchmark's frames (`benches/tactile.rs`: 32 random
//! poses of each peg, clean, with 19 taxels flipped, or grey: raw levels 16 + 184·share),
//! for a profiler: how many
//! reproduce their frame (`ContactPose::exact`) and how many needed the Hough fallback,
//! then PASSES more passes over the frames, e.g.
//!
//! valgrind --tool=callgrind target/debug/examples/pose_paths flipped 3
//!
//! (callgrind's call counts of `strip_fit::fit_strip` and `preimage::centre_in_preimage`
//! then say how many frames ran the model fit).
//!
//! Usage: cargo run --example pose_paths -- clean|flipped|grey [PASSES]

use reorient::tactile::{ContactImage, PoseConfig, PoseSource, estimate_pose};
use reorient::testkit::synthetic_frames::{
    SplitMix64, benchmark_poses, flip_taxels, render_frame, render_grey_frame,
};

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let set = args.next().unwrap_or_else(|| "flipped".to_owned());
    let passes: usize = args.next().map_or(Ok(0), |s| s.parse())?;
    // The benchmark's frames and seeds.
    let clean: Vec<ContactImage> = benchmark_poses()
        .iter()
        .map(|(peg, pose)| render_frame(peg, pose))
        .collect();
    let frames = match set.as_str() {
        "clean" => clean,
        "flipped" => {
            let mut rng = SplitMix64(0xF11B);
            clean.iter().map(|f| flip_taxels(f, 19, &mut rng)).collect()
        }
        "grey" => benchmark_poses()
            .iter()
            .map(|(peg, pose)| render_grey_frame(peg, pose, 16, 200))
            .collect(),
        other => anyhow::bail!("unknown frame set {other:?}: clean, flipped or grey"),
    };
    let config = PoseConfig::default();
    let (mut exact, mut hough, mut grey) = (0, 0, 0);
    for frame in &frames {
        let pose = estimate_pose(frame, &config)?;
        exact += usize::from(pose.exact);
        hough += usize::from(pose.hough_angle.is_some());
        grey += usize::from(pose.source == PoseSource::Grey);
    }
    println!(
        "{set}: {} frames, {exact} reproduced exactly, {hough} through the Hough fallback, \
         {grey} from the grey levels",
        frames.len()
    );
    for _ in 0..passes {
        for frame in &frames {
            std::hint::black_box(estimate_pose(std::hint::black_box(frame), &config).ok());
        }
    }
    Ok(())
}
