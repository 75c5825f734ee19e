//! The friction integrals for a centre of rotation far from the region, by Gauss
//! quadrature over the region itself.
//!
//! There the integrands p (x − c)/|x − c| and their kin are analytic over the region, so a
//! tensor Gauss–Legendre rule converges geometrically. The region is covered by the signed
//! fans (o, a, b) of its weighted edges from its centre of pressure o, each mapped from the
//! unit square by the collapsed (Duffy) map x = o + s((1 − t)(a − o) + t(b − o)),
//! dA = s |(a − o) × (b − o)| ds dt; ellipses by x = q + R (A r cos φ, B r sin φ),
//! dA = A B r dr dφ. The rule's order follows the centre's distance: an n-point rule on a
//! piece of half-width h whose integrand's nearest singularity lies a distance d away
//! converges like ρ^(−2n), ρ = r + √(r² − 1), r = d/h (the Bernstein ellipse through the
//! singularity), so n = ⌈ln(10¹⁶)/(2 ln ρ)⌉ reaches rounding: 10 points at three region
//! sizes, 4 at thirty.

use std::sync::OnceLock;

use nalgebra::Matrix2;

use super::FanIntegrals;
use crate::geometry::{Vec2, cross};
use crate::mechanics::quadrature::GaussLegendre;
use crate::mechanics::region::ContactRegion;

/// The largest rule order used (enough from three region sizes out).
const MAX_ORDER: usize = 12;

/// The `n`-point Gauss–Legendre rule on [0, 1] as `(node, weight)` pairs, 1 ≤ n ≤ 12.
fn unit_rule(n: usize) -> &'static [(f64, f64)] {
    static RULES: OnceLock<Vec<Vec<(f64, f64)>>> = OnceLock::new();
    let rules = RULES.get_or_init(|| {
        (0..=MAX_ORDER)
            .map(|n| {
                let rule = GaussLegendre::new(n.max(1));
                rule.nodes
                    .iter()
                    .zip(&rule.weights)
                    .map(|(x, w)| (0.5 * (x + 1.0), 0.5 * w))
                    .collect()
            })
            .collect()
    });
    &rules[n.clamp(1, MAX_ORDER)]
}

/// The rule order for a centre `distance` from the centre of pressure of a region of
/// size `size` (every piece lies within `size` of it, so its half-width is at most
/// size/2 and its singularity at least distance − size away).
fn order_for(distance: f64, size: f64) -> usize {
    order_for_piece(distance - size, 0.5 * size)
}

/// The rule order for a piece of half-width `half_width` whose nearest singularity lies
/// `gap` away.
fn order_for_piece(gap: f64, half_width: f64) -> usize {
    let r = (gap / half_width).max(1.0 + 1e-9);
    let rho = r + (r * r - 1.0).sqrt();
    let n = (16.0 * std::f64::consts::LN_10 / (2.0 * rho.ln())).ceil();
    (n as usize).clamp(3, MAX_ORDER)
}

/// Adds one sample of weight `w` at `x` to the integrals about `c`.
#[inline]
fn accumulate(total: &mut FanIntegrals, x: Vec2, w: f64, c: Vec2, moment_point: Vec2) {
    let d = x - c;
    let rho = d.norm();
    let e = d / rho;
    total.direction_sum += e * w;
    total.distance_sum += rho * w;
    total.moment_sum += (x - moment_point).dot(&e) * w;
    total.curvature += (Matrix2::identity() - e * e.transpose()) * (w / rho);
}

/// The integrals of `region` about the far centre `c`, moment about `moment_point`.
pub(super) fn integrals(region: &ContactRegion, c: Vec2, moment_point: Vec2) -> FanIntegrals {
    let o = region.centre_of_pressure();
    let order = order_for((c - o).norm(), region.size());
    let rule = unit_rule(order);
    let mut total = FanIntegrals::ZERO;
    for segment in region.polygon_segments() {
        let (a, b) = (segment.a - o, segment.b - o);
        let jacobian = cross(a, b) * segment.weight;
        for &(s, ws) in rule {
            for &(t, wt) in rule {
                let x = o + (a * (1.0 - t) + b * t) * s;
                accumulate(&mut total, x, jacobian * s * ws * wt, c, moment_point);
            }
        }
    }
    // Grids cell by cell: a cell is far smaller than the region, so a low order does.
    for grid in region.grids() {
        let pitch = grid.pitch();
        let cell_order = order_for_piece((c - o).norm() - region.size(), 0.5 * pitch);
        let cell_rule = unit_rule(cell_order);
        for r in 0..grid.rows() {
            for col in 0..grid.cols() {
                let p = grid.value(r as isize, col as isize);
                if p == 0.0 {
                    continue;
                }
                let corner = grid.origin() + Vec2::new(col as f64, r as f64) * pitch;
                for &(u, wu) in cell_rule {
                    for &(v, wv) in cell_rule {
                        let x = corner + Vec2::new(u, v) * pitch;
                        accumulate(&mut total, x, p * pitch * pitch * wu * wv, c, moment_point);
                    }
                }
            }
        }
    }
    let tau = std::f64::consts::TAU;
    for ellipse in region.weighted_ellipses() {
        let jacobian = ellipse.semi_a * ellipse.semi_b * ellipse.weight;
        // The angle is periodic: the trapezoidal rule converges geometrically too, at a
        // rate set by the same distance; three points per Gauss point is ample.
        let steps = (3 * order).max(12);
        for k in 0..steps {
            let phi = tau * k as f64 / steps as f64;
            let (boundary, _) = ellipse.point_and_tangent(phi);
            let radial = boundary - ellipse.centre;
            for &(r, wr) in rule {
                let x = ellipse.centre + radial * r;
                accumulate(
                    &mut total,
                    x,
                    jacobian * r * wr * tau / steps as f64,
                    c,
                    moment_point,
                );
            }
        }
    }
    total
}
