//! Ellipses as boundary pieces for the fan integrals.

use nalgebra::Matrix2;

use crate::geometry::{Vec2, rotation};

/// A whole ellipse x(s) = q + R(γ) (A cos s, B sin s), counter-clockwise, with its
/// pressure as weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WeightedEllipse {
    pub centre: Vec2,
    pub semi_a: f64,
    pub semi_b: f64,
    pub angle: f64,
    pub weight: f64,
    rotation: Matrix2<f64>,
}

impl WeightedEllipse {
    pub fn new(centre: Vec2, semi_a: f64, semi_b: f64, angle: f64, weight: f64) -> Self {
        Self {
            centre,
            semi_a,
            semi_b,
            angle,
            weight,
            rotation: rotation(angle),
        }
    }

    /// x(s) and x′(s).
    #[inline]
    pub fn point_and_tangent(&self, s: f64) -> (Vec2, Vec2) {
        let (sin, cos) = s.sin_cos();
        let p = self.rotation * Vec2::new(self.semi_a * cos, self.semi_b * sin);
        let t = self.rotation * Vec2::new(-self.semi_a * sin, self.semi_b * cos);
        (self.centre + p, t)
    }

    /// The parameter of the boundary point nearest `c`, and its distance: a start from the
    /// eccentric angle of c, refined by Newton steps on (x(s) − c)·x′(s) = 0.
    pub fn nearest_parameter(&self, c: Vec2) -> (f64, f64) {
        let local = self.rotation.transpose() * (c - self.centre);
        let mut s = (local.y / self.semi_b).atan2(local.x / self.semi_a);
        for _ in 0..8 {
            let (sin, cos) = s.sin_cos();
            let d = Vec2::new(self.semi_a * cos - local.x, self.semi_b * sin - local.y);
            let t = Vec2::new(-self.semi_a * sin, self.semi_b * cos);
            let tt = Vec2::new(-self.semi_a * cos, -self.semi_b * sin);
            let g = d.dot(&t);
            let dg = t.dot(&t) + d.dot(&tt);
            if dg <= 0.0 {
                break;
            }
            let step = g / dg;
            s -= step;
            if step.abs() < 1e-14 {
                break;
            }
        }
        let (x, _) = self.point_and_tangent(s);
        (s, (x - c).norm())
    }
}
