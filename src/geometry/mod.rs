//! The shared planar-geometry kernel: vectors, rotations, polygon measures and clipping
//! ([`mod@self`]), poses and angle wrapping ([`pose`]), and the tactile pad's frame and
//! constants ([`pad`]). Every room above uses these; this room uses only nalgebra and the
//! sensor crate's exact clip (which the firmware-side crate owns, being `no_std`: the host
//! re-exports it here rather than a physics room borrowing it from a device crate).

pub mod pad;
pub mod pose;

pub use pose::{Pose, wrap_angle};

use nalgebra::{Matrix2, Vector2};

/// A point or vector in the plane (mm).
pub type Vec2 = Vector2<f64>;

/// The z component of the cross product a × b.
#[inline]
pub fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// k̂ × a: `a` turned a quarter turn counter-clockwise.
#[inline]
pub fn perp(a: Vec2) -> Vec2 {
    Vec2::new(-a.y, a.x)
}

/// The unit vector at angle `angle` (rad) from the x axis.
#[inline]
pub fn unit(angle: f64) -> Vec2 {
    Vec2::new(angle.cos(), angle.sin())
}

/// The rotation matrix by `angle` (rad).
pub fn rotation(angle: f64) -> Matrix2<f64> {
    let (s, c) = angle.sin_cos();
    Matrix2::new(c, -s, s, c)
}

/// Twice the signed area of a closed polygon (positive when counter-clockwise).
pub fn twice_signed_area(vertices: &[Vec2]) -> f64 {
    let n = vertices.len();
    (0..n)
        .map(|i| cross(vertices[i], vertices[(i + 1) % n]))
        .sum()
}

/// Whether the closed segments p1–p2 and q1–q2 share a point.
pub fn segments_intersect(p1: Vec2, p2: Vec2, q1: Vec2, q2: Vec2) -> bool {
    let d1 = cross(q2 - q1, p1 - q1);
    let d2 = cross(q2 - q1, p2 - q1);
    let d3 = cross(p2 - p1, q1 - p1);
    let d4 = cross(p2 - p1, q2 - p1);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |a: Vec2, b: Vec2, p: Vec2, d: f64| {
        d == 0.0
            && p.x >= a.x.min(b.x)
            && p.x <= a.x.max(b.x)
            && p.y >= a.y.min(b.y)
            && p.y <= a.y.max(b.y)
    };
    on(q1, q2, p1, d1) || on(q1, q2, p2, d2) || on(p1, p2, q1, d3) || on(p1, p2, q2, d4)
}

/// Distance from `p` to the closed segment a–b.
pub fn distance_to_segment(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t - p).norm()
}

/// Winding number of the closed polygon around `p` (non-zero: inside).
pub fn winding_number(vertices: &[Vec2], p: Vec2) -> i32 {
    let n = vertices.len();
    let mut winding = 0;
    for i in 0..n {
        let a = vertices[i];
        let b = vertices[(i + 1) % n];
        if a.y <= p.y {
            if b.y > p.y && cross(b - a, p - a) > 0.0 {
                winding += 1;
            }
        } else if b.y <= p.y && cross(b - a, p - a) < 0.0 {
            winding -= 1;
        }
    }
    winding
}

/// The part of a polygon inside the axis-aligned box [x0, x1] × [y0, y1]: the tactile
/// array model's exact Sutherland–Hodgman clip (`reorient_sensor::array::geometry`), whose
/// signed area is exactly the area of the intersection even for a non-convex polygon.
pub fn clip_to_box(vertices: &[Vec2], x0: f64, x1: f64, y0: f64, y1: f64) -> Vec<Vec2> {
    let points: Vec<[f64; 2]> = vertices.iter().map(|v| [v.x, v.y]).collect();
    let rect = reorient_sensor::array::Rect { x0, y0, x1, y1 };
    reorient_sensor::array::geometry::clip_to_rect(&points, &rect)
        .into_iter()
        .map(|[x, y]| Vec2::new(x, y))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clip_of_square_by_half_box_has_half_area() {
        let square = [
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 2.0),
            Vec2::new(0.0, 2.0),
        ];
        let clipped = clip_to_box(&square, 1.0, 5.0, -1.0, 5.0);
        assert!((twice_signed_area(&clipped) / 2.0 - 2.0).abs() < 1e-15);
    }

    #[test]
    fn crossing_and_touching_segments() {
        let o = Vec2::new(0.0, 0.0);
        assert!(segments_intersect(
            o,
            Vec2::new(2.0, 2.0),
            Vec2::new(0.0, 2.0),
            Vec2::new(2.0, 0.0)
        ));
        assert!(segments_intersect(
            o,
            Vec2::new(2.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0)
        ));
        assert!(!segments_intersect(
            o,
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0)
        ));
    }
}
