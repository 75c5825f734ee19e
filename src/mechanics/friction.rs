//! The support's frictional force and moment on a sliding object for a given centre of
//! rotation (thesis eqs. 2.8 and 2.9).
//!
//! With the object rotating at ω about the centre c, the friction at x opposes the local
//! velocity ω k̂ × (x − c), so with e(x) = (x − c)/|x − c|
//!
//! ```text
//! f_f = −μ sgn(ω) k̂ × ∫ p e dA                    (eq. 2.8)
//! m_f(o) = −μ sgn(ω) ∫ (x − o) × (k̂ × e) p dA = −μ sgn(ω) ∫ (x − o)·e p dA   (eq. 2.9)
//! ```
//!
//! Everything reduces to three integrals about c, the [`FanIntegrals`]:
//! G = ∫ p e dA, D = ∫ p |x − c| dA, and K = ∫ p (I − e eᵀ)/|x − c| dA, since
//! ∫ (x − o)·e p dA = (c − o)·G + D, and ∂G/∂c = −K (which gives the Newton steps their
//! derivatives).
//!
//! They are evaluated in polar coordinates about c, as fans from c over the region's
//! boundary: ∫_R g dA = ∮ (∫₀^ρ(α) g ρ′ dρ′) dα, signed by the boundary's orientation, so
//! c may lie inside, on the edge of, or outside the region and the integrands stay
//! bounded. For a straight edge the fan integrals are closed forms in the edge's end
//! points (derived in `docs/mechanics.md`); an ellipse's boundary is integrated by
//! Gauss–Legendre panels graded toward the boundary point nearest c, where the integrand
//! loses smoothness.

use nalgebra::Matrix2;

use super::quadrature::GaussLegendre;
use super::region::{ContactRegion, WeightedEllipse, WeightedSegment};
use crate::geometry::{Vec2, cross, perp};

mod far_field;

/// The fan integrals of a pressure distribution about a centre c.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FanIntegrals {
    /// H = ∫ p (x − o)·(x − c)/|x − c| dA for the moment point o: the frictional moment
    /// about o per unit −μ sgn(ω) (eq. 2.9).
    pub moment_sum: f64,
    /// G = ∫ p (x − c)/|x − c| dA.
    pub direction_sum: Vec2,
    /// D = ∫ p |x − c| dA.
    pub distance_sum: f64,
    /// K = ∫ p (I − e eᵀ)/|x − c| dA = −∂G/∂c.
    pub curvature: Matrix2<f64>,
}

impl FanIntegrals {
    pub(crate) const ZERO: FanIntegrals = FanIntegrals {
        moment_sum: 0.0,
        direction_sum: Vec2::new(0.0, 0.0),
        distance_sum: 0.0,
        curvature: Matrix2::new(0.0, 0.0, 0.0, 0.0),
    };

    pub(crate) fn add_scaled(&mut self, other: &FanIntegrals, weight: f64) {
        self.moment_sum += other.moment_sum * weight;
        self.direction_sum += other.direction_sum * weight;
        self.distance_sum += other.distance_sum * weight;
        self.curvature += other.curvature * weight;
    }
}

/// How far (in region sizes) the centre must be from the centre of pressure before the
/// integrals switch from the fans about c to Gauss quadrature over the region (see
/// [`fan_integrals`]).
const FAR_FIELD_RADII: f64 = 3.0;

/// The fan integrals of `region` about `centre`, with the moment taken about
/// `moment_point`.
///
/// Near the region the fans about c are exact but their pieces grow with |c|: each fan
/// triangle is as long as c is far, and H = (c − o)·G + D cancels between terms of size
/// |c|·L² down to L³. Farther than [`FAR_FIELD_RADII`] region sizes from the centre of
/// pressure, where the integrands are analytic over the region, they are instead summed by
/// a tensor Gauss rule over fans from the centre of pressure (and over each ellipse in
/// polar coordinates), which keeps full precision up to pure translation.
pub fn fan_integrals(region: &ContactRegion, centre: Vec2, moment_point: Vec2) -> FanIntegrals {
    if (centre - region.centre_of_pressure()).norm() > FAR_FIELD_RADII * region.size() {
        return far_field::integrals(region, centre, moment_point);
    }
    near_field_integrals(region, centre, moment_point)
}

/// The fan integrals by the fans about `centre` (exact at any distance, but see
/// [`fan_integrals`] on their cancellation far away).
fn near_field_integrals(region: &ContactRegion, centre: Vec2, moment_point: Vec2) -> FanIntegrals {
    let mut total = FanIntegrals::ZERO;
    for segment in region.weighted_segments() {
        total.add_scaled(&segment_fan(segment, centre), segment.weight);
    }
    for ellipse in region.weighted_ellipses() {
        total.add_scaled(&ellipse_fan(ellipse, centre), ellipse.weight);
    }
    total.moment_sum = (centre - moment_point).dot(&total.direction_sum) + total.distance_sum;
    total
}

/// The fan of one directed edge a → b seen from c, in closed form.
///
/// With τ the edge's unit direction, ν = −k̂ × τ, h = (a − c)·ν the signed distance of the
/// edge's line, s_i = (P_i)·τ and ψ the ray angle from ν, the ray meets the line at
/// ρ = h sec ψ and
///
/// ```text
/// G = (h²/2) ν Λ + (h/2) τ (|P₂| − |P₁|)
/// D = (h/6) (|P₂| s₂ − |P₁| s₁) + (h³/6) Λ
/// K = h [ (Λ − Δsin) ν νᵀ + Δcos (ν τᵀ + τ νᵀ) + Δsin τ τᵀ ]
/// ```
///
/// with Λ = ln((|P₂| + s₂)/(|P₁| + s₁)), Δsin = s₂/|P₂| − s₁/|P₁|, Δcos = h/|P₂| − h/|P₁|.
/// The same expressions hold for either sign of h (the fan is then traversed clockwise
/// and counts negatively). A fan of zero width (c on the edge's line) contributes nothing.
fn segment_fan(segment: &WeightedSegment, c: Vec2) -> FanIntegrals {
    let p1 = segment.a - c;
    let p2 = segment.b - c;
    let edge = segment.b - segment.a;
    let length = edge.norm();
    let tau = edge / length;
    let nu = Vec2::new(tau.y, -tau.x);
    let h = cross(p1, p2) / length;
    let (r1, r2) = (p1.norm(), p2.norm());
    let (s1, s2) = (p1.dot(&tau), p2.dot(&tau));
    let a1 = log_argument(r1, s1, h);
    let a2 = log_argument(r2, s2, h);
    if h == 0.0 || a1 <= 0.0 || a2 <= 0.0 || r1 == 0.0 || r2 == 0.0 {
        return FanIntegrals::ZERO;
    }
    let lambda = (a2 / a1).ln();
    let direction_sum = nu * (0.5 * h * h * lambda) + tau * (0.5 * h * (r2 - r1));
    let distance_sum = h / 6.0 * (r2 * s2 - r1 * s1) + h * h * h / 6.0 * lambda;
    let d_sin = s2 / r2 - s1 / r1;
    let d_cos = h / r2 - h / r1;
    let nn = nu * nu.transpose();
    let nt = nu * tau.transpose() + tau * nu.transpose();
    let tt = tau * tau.transpose();
    let curvature = (nn * (lambda - d_sin) + nt * d_cos + tt * d_sin) * h;
    FanIntegrals {
        moment_sum: 0.0,
        direction_sum,
        distance_sum,
        curvature,
    }
}

/// |P| + s without cancellation: when s < 0 it equals h²/(|P| − s).
fn log_argument(r: f64, s: f64, h: f64) -> f64 {
    if s >= 0.0 { r + s } else { h * h / (r - s) }
}

/// The fan of a whole ellipse (counter-clockwise) seen from c, by graded Gauss–Legendre
/// panels in the boundary parameter s, with x(s) = q + R(γ)(A cos s, B sin s):
///
/// ```text
/// G = ∮ (d/|d|) (d × x′)/2 ds,   D = ∮ |d| (d × x′)/3 ds,
/// K = ∮ (I − d dᵀ/|d|²) (d × x′)/|d| ds,   d = x(s) − c.
/// ```
///
/// The integrands are analytic except near the boundary point nearest c; panels halve in
/// width toward it on both sides, down to the scale of c's distance from the boundary, so
/// each 16-point panel sees its nearest singularity at least two half-widths away.
fn ellipse_fan(ellipse: &WeightedEllipse, c: Vec2) -> FanIntegrals {
    let (s0, distance) = ellipse.nearest_parameter(c);
    let size = ellipse.semi_a.max(ellipse.semi_b);
    let levels = if distance > 0.0 {
        ((std::f64::consts::PI * size / distance).log2().ceil() as i64 + 2).clamp(2, 56) as i32
    } else {
        56
    };
    let rule = GaussLegendre::sixteen();
    let pi = std::f64::consts::PI;
    let mut breaks = Vec::with_capacity(2 * levels as usize + 3);
    breaks.push(0.0);
    for k in (1..=levels).rev() {
        breaks.push(pi * 0.5_f64.powi(k));
    }
    breaks.push(pi);
    for k in 1..=levels {
        breaks.push(2.0 * pi - pi * 0.5_f64.powi(k));
    }
    breaks.push(2.0 * pi);

    let mut total = FanIntegrals::ZERO;
    for window in breaks.windows(2) {
        let (lo, hi) = (s0 + window[0], s0 + window[1]);
        let half = 0.5 * (hi - lo);
        let mid = 0.5 * (hi + lo);
        for (node, weight) in rule.nodes.iter().zip(&rule.weights) {
            let s = mid + half * node;
            let (x, dx) = ellipse.point_and_tangent(s);
            let d = x - c;
            let rho = d.norm();
            if rho == 0.0 {
                continue;
            }
            let w = weight * half * cross(d, dx);
            let e = d / rho;
            total.direction_sum += e * (0.5 * w);
            total.distance_sum += rho * w / 3.0;
            total.curvature += (Matrix2::identity() - e * e.transpose()) * (w / rho);
        }
    }
    total
}

/// Friction on the object from its support: force and moment about a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionLoad {
    /// The frictional force f_f (eq. 2.8), in pressure × area units.
    pub force: Vec2,
    /// The frictional moment m_f about the chosen point (eq. 2.9), counter-clockwise
    /// positive.
    pub moment: f64,
}

/// The friction load for a rotation about `centre` with angular velocity of sign
/// `omega_sign` (eqs. 2.8, 2.9, with sgn(ω) of eq. 2.7), moment taken about `about`.
pub fn friction_load_rotation(
    region: &ContactRegion,
    centre: Vec2,
    omega_sign: f64,
    mu: f64,
    about: Vec2,
) -> FrictionLoad {
    let fan = fan_integrals(region, centre, about);
    let sign = if omega_sign > 0.0 { 1.0 } else { -1.0 };
    FrictionLoad {
        force: perp(fan.direction_sum) * (-mu * sign),
        moment: -mu * sign * fan.moment_sum,
    }
}

/// The friction load for a pure translation with unit velocity direction `velocity_dir`:
/// a force −μ P v̂ through the centre of pressure.
pub fn friction_load_translation(
    region: &ContactRegion,
    velocity_dir: Vec2,
    mu: f64,
    about: Vec2,
) -> FrictionLoad {
    let force = velocity_dir.normalize() * (-mu * region.load());
    FrictionLoad {
        force,
        moment: cross(region.centre_of_pressure() - about, force),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec2;

    /// The fans about c and the far-field quadrature agree where both are accurate, just
    /// beyond the switch: this checks the quadrature rule's order and the switch distance.
    #[test]
    fn far_field_matches_fans_beyond_the_switch() {
        let blob =
            crate::mechanics::PressureGrid::from_fn(12, 10, 1.27, Vec2::new(3.0, -1.0), |r, c| {
                if (2..9).contains(&r) && (1..8).contains(&c) {
                    1.0 + 0.1 * (r * c) as f64
                } else {
                    0.0
                }
            })
            .unwrap();
        let regions = [
            ContactRegion::grid(blob).unwrap(),
            ContactRegion::rectangle(2.0, 1.0, 1.0).unwrap(),
            ContactRegion::ellipse(Vec2::new(0.3, -0.2), 1.0, 0.4, 0.5, 2.0).unwrap(),
            ContactRegion::polygon(
                &[(0.0, 0.0), (4.0, 0.0), (4.0, 3.0), (2.0, 1.0), (0.0, 3.0)]
                    .map(|(x, y)| Vec2::new(x, y)),
                1.0,
            )
            .unwrap(),
        ];
        for region in &regions {
            let o = region.centre_of_pressure();
            for (k, radii) in [3.2, 4.0, 6.0, 12.0].iter().enumerate() {
                let dir = crate::geometry::unit(0.7 + k as f64);
                let c = o + dir * (radii * region.size());
                let contact = o + Vec2::new(-0.9, 0.3) * region.size();
                let far = far_field::integrals(region, c, contact);
                let near = near_field_integrals(region, c, contact);
                let scale = region.load() * region.size();
                assert!((far.moment_sum - near.moment_sum).abs() < 1e-12 * scale);
                assert!((far.direction_sum - near.direction_sum).norm() < 1e-12 * region.load());
                assert!((far.distance_sum - near.distance_sum).abs() < 1e-12 * scale * radii);
                assert!(
                    (far.curvature - near.curvature).norm() < 1e-12 * region.load() / region.size()
                );
            }
        }
    }
}
