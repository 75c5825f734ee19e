//! Contact regions: where an object touches its support, and with what pressure.
//!
//! A [`ContactRegion`] is a union of parts, each a simple polygon or an ellipse with a
//! uniform non-negative pressure, or a [`PressureGrid`] with one pressure per cell (the
//! 44×44, 1.27 mm tactile pad, so a measured tactile pressure can be used directly, as the
//! thesis's §7.3.1 asks). Any other non-uniform pressure is expressed as a grid
//! ([`PressureGrid::from_fn`]) or as several parts.
//!
//! Internally every part becomes boundary pieces with a weight: a polygon's directed edges
//! weighted by its pressure, a grid's cell edges weighted by the pressure jump across them
//! (edges between equal pressures cancel and vanish, collinear runs merge), an ellipse
//! whole. The friction integrals ([`super::friction`]) and the load moments below are sums
//! over these pieces.

mod ellipse;
pub mod grid;
mod polygon;

use nalgebra::Matrix2;

pub(crate) use ellipse::WeightedEllipse;
pub use grid::PressureGrid;

use super::MechanicsError;
use crate::geometry::{Vec2, cross, rotation};

/// A directed boundary edge a → b carrying `weight` (the pressure on its left minus the
/// pressure on its right).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WeightedSegment {
    pub a: Vec2,
    pub b: Vec2,
    pub weight: f64,
}

/// One part of a contact region.
#[derive(Debug, Clone, PartialEq)]
pub enum RegionPart {
    /// A simple polygon, counter-clockwise, with uniform pressure.
    Polygon { vertices: Vec<Vec2>, pressure: f64 },
    /// An ellipse with uniform pressure.
    Ellipse(EllipsePart),
    /// A pressure grid.
    Grid(PressureGrid),
}

/// An ellipse centred at `centre` with semi-axes `semi_a` along the direction `angle` (rad
/// from x) and `semi_b` across it, with uniform `pressure`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EllipsePart {
    pub centre: Vec2,
    pub semi_a: f64,
    pub semi_b: f64,
    pub angle: f64,
    pub pressure: f64,
}

impl EllipsePart {
    /// Whether `point` is inside, farther than `tolerance` from the boundary (tested
    /// against the ellipse shrunk by `tolerance`).
    fn contains_strictly(&self, point: Vec2, tolerance: f64) -> bool {
        let local = rotation(-self.angle) * (point - self.centre);
        let (a, b) = (self.semi_a - tolerance, self.semi_b - tolerance);
        self.pressure > 0.0
            && a > 0.0
            && b > 0.0
            && (local.x / a).powi(2) + (local.y / b).powi(2) < 1.0
    }
}

/// A contact region with its pressure distribution, ready for the friction integrals.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactRegion {
    parts: Vec<RegionPart>,
    /// Polygon edges first, then grid edges.
    segments: Vec<WeightedSegment>,
    polygon_segments: usize,
    ellipses: Vec<WeightedEllipse>,
    load: f64,
    centre: Vec2,
    central_second_moment: Matrix2<f64>,
    size: f64,
}

impl ContactRegion {
    /// A simple polygon (any orientation) with uniform `pressure`.
    pub fn polygon(vertices: &[Vec2], pressure: f64) -> Result<Self, MechanicsError> {
        let vertices = polygon::validated_ccw(vertices)?;
        Self::from_parts(vec![RegionPart::Polygon { vertices, pressure }])
    }

    /// The rectangle [0, width] × [0, height] (corner at the origin, sides along the
    /// axes) with uniform `pressure`.
    pub fn rectangle(width: f64, height: f64, pressure: f64) -> Result<Self, MechanicsError> {
        let v = |x, y| Vec2::new(x, y);
        Self::polygon(
            &[v(0.0, 0.0), v(width, 0.0), v(width, height), v(0.0, height)],
            pressure,
        )
    }

    /// An ellipse centred at `centre` with semi-axes `semi_a` along the direction `angle`
    /// (rad from x) and `semi_b` across it, with uniform `pressure`.
    pub fn ellipse(
        centre: Vec2,
        semi_a: f64,
        semi_b: f64,
        angle: f64,
        pressure: f64,
    ) -> Result<Self, MechanicsError> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !ok(semi_a) || !ok(semi_b) || !centre.iter().all(|v| v.is_finite()) || !angle.is_finite()
        {
            return Err(MechanicsError::BadEllipse(semi_a, semi_b));
        }
        Self::from_parts(vec![RegionPart::Ellipse(EllipsePart {
            centre,
            semi_a,
            semi_b,
            angle,
            pressure,
        })])
    }

    /// A pressure grid as a region.
    pub fn grid(grid: PressureGrid) -> Result<Self, MechanicsError> {
        Self::from_parts(vec![RegionPart::Grid(grid)])
    }

    /// The union of several parts; pressures of overlapping parts add.
    pub fn from_parts(parts: Vec<RegionPart>) -> Result<Self, MechanicsError> {
        let mut segments = Vec::new();
        let mut grid_segments = Vec::new();
        let mut ellipses = Vec::new();
        for part in &parts {
            match part {
                RegionPart::Polygon { vertices, pressure } => {
                    check_pressure(*pressure)?;
                    let n = vertices.len();
                    segments.extend((0..n).map(|i| WeightedSegment {
                        a: vertices[i],
                        b: vertices[(i + 1) % n],
                        weight: *pressure,
                    }));
                }
                RegionPart::Ellipse(e) => {
                    check_pressure(e.pressure)?;
                    ellipses.push(WeightedEllipse::new(
                        e.centre, e.semi_a, e.semi_b, e.angle, e.pressure,
                    ));
                }
                RegionPart::Grid(grid) => grid_segments.extend(grid.weighted_edges()),
            }
        }
        segments.retain(|s| s.weight != 0.0 && s.a != s.b);
        let polygon_segments = segments.len();
        segments.extend(grid_segments);
        ellipses.retain(|e| e.weight != 0.0);
        let moments = LoadMoments::of(&segments, &ellipses);
        if moments.load.is_nan() || moments.load <= 0.0 || moments.load.is_infinite() {
            return Err(MechanicsError::NoLoad);
        }
        let centre = moments.origin + moments.first / moments.load;
        let offset = centre - moments.origin;
        let central_second_moment = moments.second - offset * offset.transpose() * moments.load;
        let size = segments
            .iter()
            .flat_map(|s| [s.a, s.b])
            .map(|p| (p - centre).norm())
            .chain(
                ellipses
                    .iter()
                    .map(|e| (e.centre - centre).norm() + e.semi_a.max(e.semi_b)),
            )
            .fold(0.0, f64::max);
        Ok(Self {
            parts,
            segments,
            polygon_segments,
            ellipses,
            load: moments.load,
            centre,
            central_second_moment,
            size,
        })
    }

    /// The parts this region was built from.
    pub fn parts(&self) -> &[RegionPart] {
        &self.parts
    }

    /// The total normal load P = ∫ p dA.
    pub fn load(&self) -> f64 {
        self.load
    }

    /// The centre of pressure ∫ p x dA / P.
    pub fn centre_of_pressure(&self) -> Vec2 {
        self.centre
    }

    /// ∫ p (x − x̄)(x − x̄)ᵀ dA about the centre of pressure.
    pub fn central_second_moment(&self) -> Matrix2<f64> {
        self.central_second_moment
    }

    /// The pressure-weighted variance of the region along the unit direction `dir`.
    pub fn variance_along(&self, dir: Vec2) -> f64 {
        let d = dir.normalize();
        (d.transpose() * self.central_second_moment * d)[(0, 0)] / self.load
    }

    /// The largest distance from the centre of pressure to the region's boundary: the
    /// region's length scale.
    pub fn size(&self) -> f64 {
        self.size
    }

    /// The same region with every pressure multiplied by `factor` (> 0).
    pub fn scaled_pressure(&self, factor: f64) -> Result<Self, MechanicsError> {
        let parts = self
            .parts
            .iter()
            .map(|part| match part {
                RegionPart::Polygon { vertices, pressure } => RegionPart::Polygon {
                    vertices: vertices.clone(),
                    pressure: pressure * factor,
                },
                RegionPart::Ellipse(e) => RegionPart::Ellipse(EllipsePart {
                    pressure: e.pressure * factor,
                    ..*e
                }),
                RegionPart::Grid(grid) => RegionPart::Grid(grid.scaled(factor)),
            })
            .collect();
        Self::from_parts(parts)
    }

    /// Whether `point` lies strictly inside a loaded part, farther than `tolerance` from
    /// its boundary. A pusher cannot touch the object there.
    pub fn contains_strictly(&self, point: Vec2, tolerance: f64) -> bool {
        self.parts.iter().any(|part| match part {
            RegionPart::Polygon { vertices, pressure } => {
                *pressure > 0.0 && polygon::contains_strictly(vertices, point, tolerance)
            }
            RegionPart::Ellipse(e) => e.contains_strictly(point, tolerance),
            RegionPart::Grid(grid) => grid.contains_strictly(point, tolerance),
        })
    }

    /// The region's boundary as line segments for drawing: polygon and grid edges as they
    /// are, each ellipse as `ellipse_steps` chords.
    pub fn outline_segments(&self, ellipse_steps: usize) -> Vec<(Vec2, Vec2)> {
        let mut out: Vec<(Vec2, Vec2)> = self.segments.iter().map(|s| (s.a, s.b)).collect();
        for e in &self.ellipses {
            let steps = ellipse_steps.max(3);
            let at = |k: usize| {
                e.point_and_tangent(std::f64::consts::TAU * k as f64 / steps as f64)
                    .0
            };
            out.extend((0..steps).map(|k| (at(k), at(k + 1))));
        }
        out
    }

    pub(crate) fn weighted_segments(&self) -> &[WeightedSegment] {
        &self.segments
    }

    /// The polygons' edges alone (without the grids').
    pub(crate) fn polygon_segments(&self) -> &[WeightedSegment] {
        &self.segments[..self.polygon_segments]
    }

    /// The grid parts.
    pub(crate) fn grids(&self) -> impl Iterator<Item = &PressureGrid> {
        self.parts.iter().filter_map(|p| match p {
            RegionPart::Grid(g) => Some(g),
            _ => None,
        })
    }

    pub(crate) fn weighted_ellipses(&self) -> &[WeightedEllipse] {
        &self.ellipses
    }
}

fn check_pressure(pressure: f64) -> Result<(), MechanicsError> {
    if pressure.is_finite() && pressure >= 0.0 {
        Ok(())
    } else {
        Err(MechanicsError::BadPressure(pressure))
    }
}

/// Zeroth, first and second load moments about a local origin (near the region, to keep
/// the sums free of cancellation).
struct LoadMoments {
    origin: Vec2,
    load: f64,
    first: Vec2,
    second: Matrix2<f64>,
}

impl LoadMoments {
    /// Sums over the fan triangles (o, a, b) of the weighted edges (their signed area
    /// A = (a × b)/2, first moment A (a + b)/3, second moments A/6 (aₓ² + aₓbₓ + bₓ²) and
    /// A/12 (2aₓa_y + aₓb_y + bₓa_y + 2bₓb_y)), plus the ellipses' closed forms.
    fn of(segments: &[WeightedSegment], ellipses: &[WeightedEllipse]) -> Self {
        let origin = segments
            .first()
            .map(|s| s.a)
            .or_else(|| ellipses.first().map(|e| e.centre))
            .unwrap_or_else(|| Vec2::new(0.0, 0.0));
        let mut load = 0.0;
        let mut first = Vec2::new(0.0, 0.0);
        let mut second = Matrix2::zeros();
        for s in segments {
            let (a, b) = (s.a - origin, s.b - origin);
            let area = 0.5 * cross(a, b) * s.weight;
            load += area;
            first += (a + b) * (area / 3.0);
            let xx = area / 6.0 * (a.x * a.x + a.x * b.x + b.x * b.x);
            let yy = area / 6.0 * (a.y * a.y + a.y * b.y + b.y * b.y);
            let xy = area / 12.0 * (2.0 * a.x * a.y + a.x * b.y + b.x * a.y + 2.0 * b.x * b.y);
            second += Matrix2::new(xx, xy, xy, yy);
        }
        for e in ellipses {
            let area = std::f64::consts::PI * e.semi_a * e.semi_b * e.weight;
            let q = e.centre - origin;
            let r = rotation(e.angle);
            let local =
                Matrix2::new(e.semi_a * e.semi_a, 0.0, 0.0, e.semi_b * e.semi_b) * (area / 4.0);
            load += area;
            first += q * area;
            second += r * local * r.transpose() + q * q.transpose() * area;
        }
        Self {
            origin,
            load,
            first,
            second,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangle_moments_match_closed_form() {
        let r = ContactRegion::rectangle(2.0, 1.0, 3.0).unwrap();
        assert!((r.load() - 6.0).abs() < 1e-14);
        assert!((r.centre_of_pressure() - Vec2::new(1.0, 0.5)).norm() < 1e-14);
        // Variance of a uniform interval of length L is L²/12.
        assert!((r.variance_along(Vec2::new(1.0, 0.0)) - 4.0 / 12.0).abs() < 1e-14);
        assert!((r.variance_along(Vec2::new(0.0, 1.0)) - 1.0 / 12.0).abs() < 1e-14);
        assert!(r.central_second_moment()[(0, 1)].abs() < 1e-14);
    }

    #[test]
    fn ellipse_moments_match_closed_form() {
        let e = ContactRegion::ellipse(Vec2::new(1.0, 2.0), 2.0, 0.5, 0.3, 1.0).unwrap();
        assert!((e.load() - std::f64::consts::PI).abs() < 1e-14);
        assert!((e.variance_along(crate::geometry::unit(0.3)) - 1.0).abs() < 1e-14);
    }

    #[test]
    fn bad_pressure_and_no_load_are_refused() {
        assert_eq!(
            ContactRegion::rectangle(1.0, 1.0, -1.0),
            Err(MechanicsError::BadPressure(-1.0))
        );
        assert_eq!(
            ContactRegion::rectangle(1.0, 1.0, 0.0),
            Err(MechanicsError::NoLoad)
        );
        assert!(ContactRegion::rectangle(1.0, 1.0, f64::NAN).is_err());
    }
}
