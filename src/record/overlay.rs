//! The pose overlay: a [`PoseRecord`] drawn as `foxglove.ImageAnnotations` over the
//! tactile images, so Foxglove shows the estimate on the frame it came from.
//!
//! Image coordinates are pixels with the origin at the top-left corner of the top-left
//! pixel (Foxglove's convention). Pixel (col, row) is taxel (row, col), and the pad frame
//! S has its origin at the outer corner of taxel (0, 0) with x along columns, so a point
//! (x, y) mm of S is at (x / p, y / p) pixels, p the taxel pitch — no flip.

use serde_json::{Value, json};

use crate::tactile::{PAD_PITCH_MM, PAD_TAXELS};
use crate::telemetry::records::{LineRecord, PoseRecord};

/// Half the drawn axis, pixels: it spans most of the pad.
const AXIS_HALF_PX: f64 = 18.0;

const POINTS: u8 = 1;
const LINE_LIST: u8 = 4;

fn color(r: f64, g: f64, b: f64) -> Value {
    json!({"r": r, "g": g, "b": b, "a": 1.0})
}

fn px(x_mm: f64, y_mm: f64) -> Value {
    json!({"x": x_mm / PAD_PITCH_MM, "y": y_mm / PAD_PITCH_MM})
}

fn points_annotation(
    stamp: &Value,
    kind: u8,
    points: Vec<Value>,
    rgb: Value,
    thickness: f64,
) -> Value {
    json!({
        "timestamp": stamp,
        "type": kind,
        "points": points,
        "outline_color": rgb,
        "outline_colors": [],
        "fill_color": rgb,
        "thickness": thickness,
        "metadata": [],
    })
}

/// The annotations of one pose record: the centre of pressure (a point), the fused axis
/// (a line through it), the Hough lines clipped to the pad, and a label with the source
/// and confidence (or why the frame gave no pose). `stamp` (a Foxglove `time`) is the
/// message's log time, the same as the frame's images, so Foxglove pairs them.
pub fn pose_overlay(record: &PoseRecord, stamp: &Value) -> Value {
    let mut points = Vec::new();
    let label = match &record.pose {
        Some(pose) => {
            let [cx, cy] = pose.centre_mm;
            let half = AXIS_HALF_PX * PAD_PITCH_MM;
            let (dx, dy) = (half * pose.angle_rad.cos(), half * pose.angle_rad.sin());
            points.push(points_annotation(
                stamp,
                LINE_LIST,
                vec![px(cx - dx, cy - dy), px(cx + dx, cy + dy)],
                color(0.2, 0.8, 1.0),
                1.0,
            ));
            let edges: Vec<Value> = pose
                .lines
                .iter()
                .filter_map(clipped_to_pad)
                .flatten()
                .collect();
            if !edges.is_empty() {
                points.push(points_annotation(
                    stamp,
                    LINE_LIST,
                    edges,
                    color(1.0, 0.8, 0.0),
                    1.0,
                ));
            }
            points.push(points_annotation(
                stamp,
                POINTS,
                vec![px(cx, cy)],
                color(1.0, 0.1, 0.1),
                4.0,
            ));
            format!("{} {:.2}", pose.source, pose.confidence)
        }
        None => record.no_pose.clone().unwrap_or_else(|| "no pose".into()),
    };
    json!({
        "timestamp": stamp,
        "circles": [],
        "points": points,
        "texts": [{
            "timestamp": stamp,
            "position": {"x": 1.0, "y": 3.0},
            "text": label,
            "font_size": 3.0,
            "text_color": color(1.0, 1.0, 1.0),
            "background_color": {"r": 0.0, "g": 0.0, "b": 0.0, "a": 0.5},
            "metadata": [],
        }],
        "metadata": [{"key": "seq", "value": record.seq.to_string()}],
    })
}

/// The piece of the line x cos θ + y sin θ = ρ inside the pad, as two image points.
fn clipped_to_pad(line: &LineRecord) -> Option<[Value; 2]> {
    let side = PAD_TAXELS as f64 * PAD_PITCH_MM;
    let (n_x, n_y) = (line.theta_rad.cos(), line.theta_rad.sin());
    // A point on the line and its direction; clip the parameter to the box (Liang–Barsky).
    let (p_x, p_y) = (line.rho_mm * n_x, line.rho_mm * n_y);
    let (d_x, d_y) = (-n_y, n_x);
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for (p, d) in [(p_x, d_x), (p_y, d_y)] {
        if d.abs() < 1e-12 {
            if !(0.0..=side).contains(&p) {
                return None;
            }
            continue;
        }
        let (a, b) = ((0.0 - p) / d, (side - p) / d);
        lo = lo.max(a.min(b));
        hi = hi.min(a.max(b));
    }
    (lo.is_finite() && hi > lo).then(|| {
        [
            px(p_x + lo * d_x, p_y + lo * d_y),
            px(p_x + hi * d_x, p_y + hi * d_y),
        ]
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::channels::{Channel, conforms};
    use crate::telemetry::records::PoseSummary;

    fn record(lines: Vec<LineRecord>) -> PoseRecord {
        PoseRecord {
            t: 1.25,
            seq: 3,
            pose: Some(PoseSummary {
                centre_mm: [27.94, 12.7],
                angle_rad: 0.0,
                moments_angle_rad: 0.0,
                hough_angle_rad: None,
                width_mm: Some(6.35),
                source: "moments".into(),
                confidence: 0.9,
                clipped: false,
                area_mm2: 300.0,
                lines,
                footprint_lines: Vec::new(),
            }),
            no_pose: None,
        }
    }

    #[test]
    fn the_overlay_is_a_valid_image_annotation_in_pixels() {
        // A horizontal side at y = 10 mm: θ = 90°, ρ = 10.
        let side = LineRecord {
            rho_mm: 10.0,
            theta_rad: std::f64::consts::FRAC_PI_2,
        };
        let overlay = pose_overlay(&record(vec![side]), &json!({"sec": 1, "nsec": 250_000_000}));
        assert_eq!(
            conforms(&overlay, &Channel::PoseOverlay.schema()),
            Ok(()),
            "{overlay}"
        );
        let points = overlay["points"].as_array().unwrap();
        // axis, the one edge, the centre
        assert_eq!(points.len(), 3);
        let centre = &points[2]["points"][0];
        assert!((centre["x"].as_f64().unwrap() - 22.0).abs() < 1e-9);
        assert!((centre["y"].as_f64().unwrap() - 10.0).abs() < 1e-9);
        let edge = &points[1]["points"];
        let ys: Vec<f64> = (0..2).map(|k| edge[k]["y"].as_f64().unwrap()).collect();
        let xs: Vec<f64> = (0..2).map(|k| edge[k]["x"].as_f64().unwrap()).collect();
        assert!(ys.iter().all(|y| (y - 10.0 / PAD_PITCH_MM).abs() < 1e-9));
        let mut xs = xs;
        xs.sort_by(f64::total_cmp);
        assert!(xs[0].abs() < 1e-9 && (xs[1] - 44.0).abs() < 1e-9, "{xs:?}");
    }

    #[test]
    fn a_line_off_the_pad_is_not_drawn() {
        let off = LineRecord {
            rho_mm: -5.0,
            theta_rad: 0.0,
        };
        assert!(clipped_to_pad(&off).is_none());
    }
}
