//! The peg's footprint on the pad as a rectangle in axis coordinates: the model that the
//! Hough pairing and the strip fit produce, and the contact region it implies.
//!
//! A point p of the pad frame has axis coordinates t = a·(p − o) along the axis and
//! u = n·(p − o) across it, with o the pad centre, a = (cos θ, sin θ) and n = (−sin θ,
//! cos θ). The footprint is |u − offset| ≤ width/2 and lo ≤ t ≤ hi, where an end that is
//! not seen on the pad is absent (the peg runs on past the border).

use crate::geometry::{Vec2, clip_to_box, perp, twice_signed_area, unit};

use super::image::{PAD_SIZE_MM, pad_centre};

/// A rectangle footprint: axis angle, centre-line offset, width and the visible ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    /// Direction of the peg axis from the x axis (rad).
    pub axis_angle: f64,
    /// Offset of the centre line from the pad centre along the normal n (mm).
    pub offset: f64,
    /// Width across the axis (mm).
    pub width: f64,
    /// The end at the low-t side (mm along the axis from the pad centre), if seen.
    pub lo: Option<f64>,
    /// The end at the high-t side, if seen.
    pub hi: Option<f64>,
}

impl Footprint {
    /// Unit vector along the axis.
    pub fn axis(&self) -> Vec2 {
        unit(self.axis_angle)
    }

    /// Unit normal, a quarter turn counter-clockwise from the axis.
    pub fn normal(&self) -> Vec2 {
        perp(self.axis())
    }

    /// The point of the centre line at axis coordinate `t`.
    pub fn centre_line_point(&self, t: f64) -> Vec2 {
        pad_centre() + self.axis() * t + self.normal() * self.offset
    }

    /// Axis coordinates (t, u) of a pad-frame point.
    pub fn axis_coordinates(&self, p: Vec2) -> (f64, f64) {
        self.axis_frame().coordinates(p)
    }

    /// The axis frame, for computing the axis coordinates of many points.
    pub fn axis_frame(&self) -> AxisFrame {
        AxisFrame {
            origin: pad_centre(),
            axis: self.axis(),
            normal: self.normal(),
        }
    }

    /// Whether `p` lies inside the footprint (an absent end does not bound it).
    pub fn contains(&self, p: Vec2) -> bool {
        let (t, u) = self.axis_coordinates(p);
        (u - self.offset).abs() < 0.5 * self.width
            && self.lo.is_none_or(|lo| t > lo)
            && self.hi.is_none_or(|hi| t < hi)
    }

    /// The centres of the visible ends on the centre line.
    pub fn end_points(&self) -> Vec<Vec2> {
        [self.lo, self.hi]
            .iter()
            .flatten()
            .map(|&t| self.centre_line_point(t))
            .collect()
    }

    /// The footprint as a counter-clockwise polygon; an absent end is placed beyond the
    /// pad.
    pub fn polygon(&self) -> [Vec2; 4] {
        let far = 2.0 * PAD_SIZE_MM;
        let (lo, hi) = (self.lo.unwrap_or(-far), self.hi.unwrap_or(far));
        let half = self.normal() * (0.5 * self.width);
        let (a, b) = (self.centre_line_point(lo), self.centre_line_point(hi));
        [a - half, b - half, b + half, a + half]
    }

    /// The footprint clipped to the pad, and its area and centroid: the contact region of
    /// a peg with this footprint. `None` when it misses the pad.
    pub fn contact_region(&self) -> Option<(f64, Vec2)> {
        let piece = clip_to_box(&self.polygon(), 0.0, PAD_SIZE_MM, 0.0, PAD_SIZE_MM);
        polygon_area_centroid(&piece)
    }
}

/// The pad centre and the footprint's axis and normal, computed once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisFrame {
    origin: Vec2,
    axis: Vec2,
    normal: Vec2,
}

impl AxisFrame {
    /// Axis coordinates (t, u) of a pad-frame point.
    #[inline]
    pub fn coordinates(&self, p: Vec2) -> (f64, f64) {
        let d = p - self.origin;
        (d.dot(&self.axis), d.dot(&self.normal))
    }
}

/// Area and centroid of a simple polygon (the shoelace formulas); `None` if degenerate.
pub fn polygon_area_centroid(vertices: &[Vec2]) -> Option<(f64, Vec2)> {
    let twice = twice_signed_area(vertices);
    if vertices.len() < 3 || twice.abs() < 1e-12 {
        return None;
    }
    let n = vertices.len();
    let mut sum = Vec2::zeros();
    for i in 0..n {
        let (p, q) = (vertices[i], vertices[(i + 1) % n]);
        sum += (p + q) * (p.x * q.y - q.x * p.y);
    }
    Some((0.5 * twice.abs(), sum / (3.0 * twice)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipped_footprint_area_and_centroid() {
        // A horizontal strip 4 mm wide through the pad centre, ends unseen: clipped to the
        // pad it is 55.88 × 4 centred on the pad.
        let strip = Footprint {
            axis_angle: 0.0,
            offset: 0.0,
            width: 4.0,
            lo: None,
            hi: None,
        };
        let (area, centroid) = strip.contact_region().unwrap();
        assert!((area - 4.0 * PAD_SIZE_MM).abs() < 1e-9);
        assert!((centroid - pad_centre()).norm() < 1e-9);
        // With an end at t = 0 only the half at t ≥ 0 remains.
        let half = Footprint {
            lo: Some(0.0),
            ..strip
        };
        let (area, centroid) = half.contact_region().unwrap();
        assert!((area - 2.0 * PAD_SIZE_MM).abs() < 1e-9);
        assert!((centroid.x - 0.75 * PAD_SIZE_MM).abs() < 1e-9);
        assert_eq!(half.end_points().len(), 1);
        assert!(half.contains(Vec2::new(40.0, 28.0)) && !half.contains(Vec2::new(20.0, 28.0)));
        let (t, u) = half.axis_coordinates(Vec2::new(30.0, 29.0));
        assert!((t - (30.0 - 27.94)).abs() < 1e-9 && (u - (29.0 - 27.94)).abs() < 1e-9);
    }
}
