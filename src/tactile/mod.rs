//! Tactile image processing: from a thresholded 44×44 frame to the peg's pose in the
//! grasp (thesis appendix 2.4).
//!
//! The pipeline, one module each:
//!
//! 1. [`image`]: the [`ContactImage`] (contact bits and optional raw levels, row-major, in
//!    the pad frame S of ARCHITECTURE.md);
//! 2. [`cleanup`]: isolated taxels removed, pinholes filled, the main component kept;
//! 3. [`moments`]: area, centroid, second moments and the principal-axis angle (Driels'
//!    method as quoted in appendix 2.4, quadrant resolved with `atan2`);
//! 4. [`edges`]: the centre-difference edge mask of appendix 2.4;
//! 5. [`hough`]: a (ρ, θ) Hough transform with wrap-around peak finding and a
//!    least-squares refinement of each peak ([`line_fit`]);
//! 6. [`sides`]: the Hough lines paired into the peg's two long sides and its end;
//! 7. [`strip_fit`]: a model-based fit of the peg's footprint (two parallel long sides,
//!    visible ends) to the taxels near its boundary, for noisy frames, after
//!    [`boundary_flips`] has undone the isolated flips next to the patch;
//! 8. [`preimage`]: the footprint centred in the set of all footprints that reproduce
//!    the frame (its posterior mean), over the taxels' convex hulls ([`hull`]);
//! 9. [`pose`]: the fusion of the estimates into a [`ContactPose`] with a confidence,
//!    aware of clipping by the pad border and of short patches; over a grasp, the
//!    [`PoseEstimator`] unwraps the angle and learns the peg's width ([`width`]).
//!
//! On a frame that carries raw levels, [`grey_pose`] refines the binary pose: each
//! level mapped to the share of its taxel the peg covers, the footprint fitted to those
//! shares through their closed form ([`coverage`]).
//!
//! Before the pipeline, [`calibration`] chooses the threshold and compensates creep;
//! [`image_file`] decodes a PBM, PGM or PNG file's bytes into a [`ContactImage`].
//!
//! Units: millimetres and radians; no I/O (file reading lives in `cli/`: the modules here
//! take bytes and text).

pub mod boundary_flips;
pub mod calibration;
pub mod cleanup;
pub mod coverage;
pub mod edges;
pub mod footprint;
pub mod grey_pose;
pub mod hough;
pub mod hull;
pub mod image;
pub mod image_file;
pub mod line_fit;
pub mod moments;
pub mod pose;
pub mod preimage;
pub mod sides;
pub mod strip_fit;
pub mod width;

pub use image::{ContactImage, ImageError, PAD_PITCH_MM, PAD_SIZE_MM, PAD_TAXELS, TAXEL_COUNT};
pub use pose::{
    ContactPose, NoPose, PoseConfig, PoseEstimator, PoseMethod, PoseSource, estimate_pose,
};
