//! `reorient pose`: the peg's pose in the grasp from tactile images.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use reorient::tactile::image_file::{RawThreshold, decode_contact_image};
use reorient::tactile::line_fit::wrap_axis_angle;
use reorient::tactile::{ContactPose, PAD_PITCH_MM, PoseConfig, PoseEstimator, estimate_pose};
use serde_json::{Value, json};

use super::output::outln;
use super::parse::point;
use super::pose_overlay::write_overlay;

/// Estimate the peg's pose in the grasp from 44×44 tactile images.
///
/// Each image is cleaned (isolated taxels, main component), then the pose is estimated
/// from the image moments (thesis appendix 2.4), from the centre-difference edges and a
/// (ρ, θ) Hough transform, and from a fit of the peg's footprint to its boundary; the
/// fusion picks the estimate that explains the image. Everything is in the pad frame:
/// origin at the outer corner of taxel (0, 0), x along columns, y along rows, 1.27 mm
/// pitch; the axis angle is measured from the x axis, in [−90°, 90°).
///
/// Input: PBM (a 1 bit, black, is contact), PGM or PNG (non-zero is contact in a bit
/// image; in a raw image the grey level is the raw level, thresholded at --threshold or
/// Otsu's level). Row 0 of the image is pad row 0.
///
/// A raw image's levels also place the edges inside the taxels: each level is mapped to
/// the share of its taxel the peg covers (linear between the frame's background and
/// full-contact levels) and the footprint is fitted to those shares from the binary
/// estimate; the binary estimate stands where that fit fails. The output's `source` says
/// which path a frame took (`grey` for the levels; --binary forces the bits).
///
/// Example:
///   reorient pose frame.pbm --json
///   reorient pose a.pgm b.png --peg 6.35,76.2 --overlay pose.png
///   reorient pose frames/*.pbm --one-grasp --json
#[derive(Debug, Args)]
#[command(verbatim_doc_comment)]
pub struct PoseArgs {
    /// The image files.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// The peg's width and length W,L (mm): the width is a prior for the edge pairing
    /// and is held in the model fit; with a visible end, the length places the peg's
    /// centre. Without it the width is measured.
    #[arg(long, value_name = "W,L", allow_hyphen_values = true)]
    pub peg: Option<String>,
    /// Threshold level for raw grey-level images (default: Otsu's level per frame).
    #[arg(long, value_name = "LEVEL", allow_hyphen_values = true)]
    pub threshold: Option<u8>,
    /// Treat raw images as binary: threshold them and estimate from the bits only (the
    /// grey levels then weight the moments only).
    #[arg(long)]
    pub binary: bool,
    /// Print one JSON document (an array, one object per file) instead of a table.
    #[arg(long)]
    pub json: bool,
    /// The files are successive frames of one grasp, in the order given: estimate them
    /// as the live loop does, learning the peg's width from the frames that show it
    /// well and using it as the prior once eight agree (on clean frames of the short
    /// 4 × 40 mm peg: 0.19° RMS, 0.94° worst, against 0.27° and 1.71° frame by frame).
    /// Ignored with --peg.
    #[arg(long)]
    pub one_grasp: bool,
    /// Draw each image enlarged with the centroid, axis and edge lines into OUT.png
    /// (with several files: OUT-1.png, OUT-2.png, …).
    #[arg(long, value_name = "OUT.png")]
    pub overlay: Option<PathBuf>,
}

/// The peg's size from `--peg`.
#[derive(Debug, Clone, Copy)]
struct PegSize {
    width: f64,
    length: f64,
}

pub fn run(args: &PoseArgs) -> Result<()> {
    let peg = args.peg.as_deref().map(parse_peg).transpose()?;
    let config = PoseConfig {
        peg_width: peg.map(|p| p.width),
        // The output has a `hough_angle_deg` for every frame; the fused pose is the same.
        report_hough: true,
        grey: if args.binary {
            None
        } else {
            PoseConfig::default().grey
        },
        ..PoseConfig::default()
    };
    let threshold = args
        .threshold
        .map_or(RawThreshold::Otsu, RawThreshold::Level);
    let mut frames = Vec::with_capacity(args.files.len());
    for path in &args.files {
        let bytes =
            std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
        let frame = decode_contact_image(&bytes, threshold)
            .with_context(|| format!("{}: not a usable tactile frame", path.display()))?;
        frames.push(frame);
    }
    let mut records = Vec::with_capacity(frames.len());
    let mut grasp = args.one_grasp.then(|| PoseEstimator::new(config.clone()));
    for (k, (path, frame)) in args.files.iter().zip(&frames).enumerate() {
        let pose = match grasp.as_mut() {
            // The output angle stays in [−90°, 90°), not unwrapped over the files.
            Some(estimator) => estimator.estimate(&frame.image).map(|p| ContactPose {
                axis_angle: wrap_axis_angle(p.axis_angle),
                ..p
            }),
            None => estimate_pose(&frame.image, &config),
        };
        if let Some(out) = &args.overlay {
            let target = overlay_path(out, k, args.files.len());
            write_overlay(&target, &frame.image, pose.as_ref().ok())
                .with_context(|| format!("cannot write the overlay {}", target.display()))?;
        }
        records.push(record(path, &pose, peg, frame.raw_threshold));
    }
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&Value::Array(records))?);
    } else {
        print_table(&records);
    }
    Ok(())
}

fn parse_peg(text: &str) -> Result<PegSize> {
    let [width, length] = point(text).map_err(|e| anyhow::anyhow!("--peg: {e}"))?;
    if !(width > 0.0 && length > width) {
        bail!("--peg: width and length must be positive with the length the larger, got {text}");
    }
    Ok(PegSize { width, length })
}

fn overlay_path(out: &Path, index: usize, count: usize) -> PathBuf {
    if count == 1 {
        return out.to_path_buf();
    }
    let stem = out
        .file_stem()
        .map_or("overlay".into(), |s| s.to_string_lossy());
    let ext = out
        .extension()
        .map_or("png".into(), |e| e.to_string_lossy());
    out.with_file_name(format!("{stem}-{}.{ext}", index + 1))
}

/// The JSON object of one file: the pose, or `pose: null` with the reason.
fn record(
    path: &Path,
    pose: &Result<ContactPose, reorient::tactile::NoPose>,
    peg: Option<PegSize>,
    raw_threshold: Option<u8>,
) -> Value {
    let file = path.display().to_string();
    let p = match pose {
        Ok(p) => p,
        Err(reason) => {
            return json!({
                "file": file, "pose": null, "reason": reason.to_string(),
                "raw_threshold": raw_threshold,
            });
        }
    };
    let deg = |a: f64| a.to_degrees();
    let peg_centre = peg.zip(p.footprint).and_then(|(size, f)| {
        let t =
            f.lo.map(|lo| lo + 0.5 * size.length)
                .or(f.hi.map(|hi| hi - 0.5 * size.length))?;
        let c = f.centre_line_point(t);
        Some([c.x, c.y])
    });
    json!({
        "file": file,
        "pose": "found",
        "area": p.area,
        "taxels": (p.area / (PAD_PITCH_MM * PAD_PITCH_MM)).round(),
        "centroid_mm": [p.centre_of_pressure.x, p.centre_of_pressure.y],
        "angle_deg": deg(p.axis_angle),
        "moments_angle_deg": deg(p.moments_angle),
        "hough_angle_deg": p.hough_angle.map(deg),
        "model_angle_deg": p.model_angle.map(deg),
        "width_mm": p.width,
        "confidence": p.confidence,
        "clipped": p.clipped,
        "source": p.source,
        "visible_ends_mm": p.visible_ends.iter().map(|e| [e.x, e.y]).collect::<Vec<_>>(),
        "peg_centre_mm": peg_centre,
        "raw_threshold": raw_threshold,
    })
}

fn print_table(records: &[Value]) {
    outln!(
        "{:<24} {:>8} {:>16} {:>9} {:>9} {:>9} {:>7} {:>5} {:>8} source",
        "file",
        "area mm²",
        "centroid mm",
        "angle°",
        "moments°",
        "hough°",
        "width",
        "conf",
        "clipped"
    );
    let num = |v: &Value, digits: usize| {
        v.as_f64()
            .map_or("-".to_string(), |x| format!("{x:.digits$}"))
    };
    for r in records {
        let file = r["file"].as_str().unwrap_or("?");
        if r["pose"].is_null() {
            outln!(
                "{file:<24} no pose: {}",
                r["reason"].as_str().unwrap_or("?")
            );
            continue;
        }
        let c = &r["centroid_mm"];
        outln!(
            "{:<24} {:>8} {:>16} {:>9} {:>9} {:>9} {:>7} {:>5} {:>8} {}",
            file,
            num(&r["area"], 1),
            format!("{}, {}", num(&c[0], 2), num(&c[1], 2)),
            num(&r["angle_deg"], 2),
            num(&r["moments_angle_deg"], 2),
            num(&r["hough_angle_deg"], 2),
            num(&r["width_mm"], 2),
            num(&r["confidence"], 2),
            r["clipped"],
            r["source"].as_str().unwrap_or("?"),
        );
    }
}
