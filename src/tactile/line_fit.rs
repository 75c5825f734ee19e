//! Orthogonal (total) least-squares line fits: one line, or several parallel lines
//! sharing one direction.
//!
//! The direction is the principal axis of the points' scatter matrix (Pearson 1901); for
//! parallel lines the scatter matrices of the sets, each about its own centroid, are
//! added before the principal axis is taken, which is the least-squares fit of lines
//! constrained to be parallel with free offsets.

use crate::geometry::{Vec2, perp, unit};

/// Running sums for the centroid and the central scatter matrix of a point set.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Scatter {
    n: usize,
    sum: Vec2,
    sxx: f64,
    syy: f64,
    sxy: f64,
}

impl Scatter {
    /// The scatter of `points`.
    pub fn of(points: impl IntoIterator<Item = Vec2>) -> Self {
        let mut s = Self::default();
        for p in points {
            s.add(p);
        }
        s
    }

    pub fn add(&mut self, p: Vec2) {
        self.n += 1;
        self.sum += p;
        self.sxx += p.x * p.x;
        self.syy += p.y * p.y;
        self.sxy += p.x * p.y;
    }

    pub fn count(&self) -> usize {
        self.n
    }

    pub fn centroid(&self) -> Vec2 {
        self.sum / self.n.max(1) as f64
    }

    /// Σ (p − c)(p − c)ᵀ as (xx, yy, xy).
    fn central(&self) -> (f64, f64, f64) {
        let c = self.centroid();
        let n = self.n as f64;
        (
            self.sxx - n * c.x * c.x,
            self.syy - n * c.y * c.y,
            self.sxy - n * c.x * c.y,
        )
    }
}

/// The direction angle in [0, π) of the principal axis of summed central scatters, or
/// `None` when they have no spread.
pub fn principal_direction(scatters: &[Scatter]) -> Option<f64> {
    let (mut xx, mut yy, mut xy) = (0.0, 0.0, 0.0);
    for s in scatters.iter().filter(|s| s.n > 0) {
        let (a, b, c) = s.central();
        xx += a;
        yy += b;
        xy += c;
    }
    if xx + yy <= f64::EPSILON * 1e3 {
        return None;
    }
    Some(wrap_half_turn(0.5 * (2.0 * xy).atan2(xx - yy)))
}

/// `angle` reduced to [0, π).
pub fn wrap_half_turn(angle: f64) -> f64 {
    let a = angle.rem_euclid(std::f64::consts::PI);
    if a >= std::f64::consts::PI { 0.0 } else { a }
}

/// `angle` reduced to [−π/2, π/2).
pub fn wrap_axis_angle(angle: f64) -> f64 {
    let half = std::f64::consts::FRAC_PI_2;
    wrap_half_turn(angle + half) - half
}

/// The difference a − b of two axis angles (mod π), in [−π/2, π/2).
pub fn axis_angle_difference(a: f64, b: f64) -> f64 {
    wrap_axis_angle(a - b)
}

/// A line fitted to points: a point on it, its direction and how well it fits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FittedLine {
    /// The centroid of the fitted points, on the line (mm).
    pub centroid: Vec2,
    /// Direction angle of the line from the x axis, in [0, π).
    pub direction: f64,
    /// Number of points fitted.
    pub count: usize,
    /// Root-mean-square orthogonal residual (mm).
    pub rms: f64,
    /// Extent of the points along the line, from the centroid (mm): (min, max).
    pub extent: (f64, f64),
}

impl FittedLine {
    /// The line through `centroid` along `direction`, with the residual and extent of
    /// `points` about it.
    pub fn through(centroid: Vec2, direction: f64, points: &[Vec2]) -> Self {
        let (a, n) = (unit(direction), perp(unit(direction)));
        let mut extent = (f64::INFINITY, f64::NEG_INFINITY);
        let mut sq = 0.0;
        for p in points {
            let d = p - centroid;
            let t = d.dot(&a);
            extent = (extent.0.min(t), extent.1.max(t));
            sq += d.dot(&n).powi(2);
        }
        Self {
            centroid,
            direction,
            count: points.len(),
            rms: (sq / points.len().max(1) as f64).sqrt(),
            extent,
        }
    }

    /// Unit normal, a quarter turn counter-clockwise from the direction.
    pub fn normal(&self) -> Vec2 {
        perp(unit(self.direction))
    }

    /// Signed distance of `p` from the line, positive on the normal's side.
    pub fn signed_distance(&self, p: Vec2) -> f64 {
        (p - self.centroid).dot(&self.normal())
    }

    /// Length of the fitted points' extent along the line (mm).
    pub fn length(&self) -> f64 {
        (self.extent.1 - self.extent.0).max(0.0)
    }
}

/// The orthogonal least-squares line through `points`; `None` for fewer than two
/// distinct points.
pub fn fit_line(points: &[Vec2]) -> Option<FittedLine> {
    let scatter = Scatter::of(points.iter().copied());
    let direction = principal_direction(&[scatter])?;
    Some(FittedLine::through(scatter.centroid(), direction, points))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_recover_a_line_and_a_parallel_pair() {
        let dir = 0.3_f64;
        let a = unit(dir);
        let n = perp(a);
        let line: Vec<Vec2> = (0..20)
            .map(|i| Vec2::new(2.0, 1.0) + a * i as f64 + n * if i % 2 == 0 { 0.1 } else { -0.1 })
            .collect();
        let fit = fit_line(&line).unwrap();
        assert!((fit.direction - dir).abs() < 3e-3, "{}", fit.direction);
        assert!((fit.rms - 0.1).abs() < 1e-2);
        // Two short parallel sets 5 apart: each alone is too short to say much, jointly
        // their common direction is exact.
        let other: Vec<Vec2> = (0..3).map(|i| n * 5.0 + a * i as f64).collect();
        let first: Vec<Vec2> = (0..3).map(|i| a * (i as f64 + 7.0)).collect();
        let both = [
            Scatter::of(first.iter().copied()),
            Scatter::of(other.iter().copied()),
        ];
        assert!((principal_direction(&both).unwrap() - dir).abs() < 1e-12);
        assert!(fit_line(&[Vec2::new(1.0, 1.0)]).is_none());
    }

    #[test]
    fn angle_wrapping() {
        use std::f64::consts::PI;
        assert!((wrap_half_turn(-0.1) - (PI - 0.1)).abs() < 1e-12);
        assert!((wrap_axis_angle(PI / 2.0 + 0.1) - (-PI / 2.0 + 0.1)).abs() < 1e-12);
        assert!((axis_angle_difference(0.05, PI - 0.05) - 0.1).abs() < 1e-12);
    }
}
