//! The fixed-contact rotation centre (thesis §2.2.1, eqs. 2.10 and 2.11).
//!
//! The pusher imposes the velocity v̂ of the contact point x_c. The centre of rotation then
//! lies on the line through x_c perpendicular to v̂, and since the contact force has no
//! moment about x_c, quasi-static equilibrium asks that the frictional moment about x_c
//! vanish: m_f(x_c) = 0 (eq. 2.10).
//!
//! # Parametrisation and why the root is unique
//! Write the rotation rate per unit contact speed as ω, so the centre is
//! c(ω) = x_c + (k̂ × v̂)/ω and ω = 0 is pure translation. The frictional power
//! Π(ω) = ∫ p |v̂ + ω k̂ × (x − x_c)| dA is strictly convex in ω, and Π′(ω) = sgn(ω)·H(c(ω))
//! with H(c) = ∫ p (x − x_c)·(x − c)/|x − c| dA, the moment integral of eq. 2.9. So the
//! quasi-static equation has exactly one root, found on one side of ω = 0 decided by
//! Π′(0) = P (x̄ − x_c) × v̂: a push along the pure translation line (x̄ the centre of
//! pressure) translates the object, and is reported as [`CentreOfRotation::Translation`],
//! never as a huge number.
//!
//! On the root's side, with m = |ω| (the inverse of the distance from the contact to the
//! centre), g(m) = H(x_c + σ k̂×v̂/m) rises monotonically from −|Π′(0)| at m = 0 to
//! ∫ p |x − x_c| dA > 0 as m → ∞, and g′(m) = (k̂×v̂)ᵀ K (k̂×v̂)/m³ from the fan integral K.
//! Newton's iteration (eq. 2.11) on g(m) is safeguarded by a bracket [lo, hi] with
//! g(lo) < 0 < g(hi): a step that would leave it is replaced by bisection, so it never
//! diverges, whether the centre lies outside, on the edge of, or inside the region.

use super::MechanicsError;
use super::friction::{
    FrictionLoad, fan_integrals, friction_load_rotation, friction_load_translation,
};
use super::region::ContactRegion;
use crate::geometry::{Vec2, cross, perp};

/// Where the object turns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CentreOfRotation {
    /// A finite centre of rotation (region coordinates).
    Finite(Vec2),
    /// Pure translation: the centre at infinity.
    Translation,
}

impl CentreOfRotation {
    /// The finite centre, if any.
    pub fn point(&self) -> Option<Vec2> {
        match self {
            CentreOfRotation::Finite(p) => Some(*p),
            CentreOfRotation::Translation => None,
        }
    }
}

/// The solution of the fixed-contact quasi-static equation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedContactSolution {
    pub centre: CentreOfRotation,
    /// The object's angular velocity per unit contact speed (rad per unit length),
    /// counter-clockwise positive; 0 for translation.
    pub omega_per_speed: f64,
    /// The support's friction on the object for μ = 1 at unit contact speed, moment about
    /// the contact (zero at the solution, to the tolerance). Scale the force by μ.
    pub friction: FrictionLoad,
    /// Newton and bisection steps taken.
    pub iterations: usize,
}

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedContactTolerance {
    /// Relative tolerance on the rotation rate, hence on the distance from the contact to
    /// the centre.
    pub relative: f64,
    pub max_iterations: usize,
}

impl Default for FixedContactTolerance {
    fn default() -> Self {
        Self {
            relative: 1e-12,
            max_iterations: 200,
        }
    }
}

/// Pushing directions closer than this (relative) to the pure translation line are
/// translations: below it Π′(0) is rounding noise.
const TRANSLATION_EPSILON: f64 = 8.0 * f64::EPSILON;

/// The centre of rotation for the pushing velocity direction `push` at `contact` (eq. 2.10).
pub fn rotation_centre_fixed_contact(
    region: &ContactRegion,
    contact: Vec2,
    push: Vec2,
    tolerance: FixedContactTolerance,
) -> Result<FixedContactSolution, MechanicsError> {
    rotation_centre_fixed_contact_from(region, contact, push, tolerance, None)
}

/// As [`rotation_centre_fixed_contact`], starting Newton from the rotation rate of a
/// nearby solution (`guess`, per unit speed) when it turns the same way: a sweep along a
/// locus converges in two or three steps instead of five to eight.
pub fn rotation_centre_fixed_contact_from(
    region: &ContactRegion,
    contact: Vec2,
    push: Vec2,
    tolerance: FixedContactTolerance,
    guess: Option<f64>,
) -> Result<FixedContactSolution, MechanicsError> {
    check_contact(region, contact)?;
    let norm = push.norm();
    if !(norm.is_finite() && norm > 0.0) {
        return Err(MechanicsError::BadPushDirection);
    }
    let u = push / norm;
    let lever = region.centre_of_pressure() - contact;
    let slope_at_translation = cross(lever, u) * region.load();
    if slope_at_translation.abs() <= TRANSLATION_EPSILON * region.load() * lever.norm() {
        return Ok(FixedContactSolution {
            centre: CentreOfRotation::Translation,
            omega_per_speed: 0.0,
            friction: friction_load_translation(region, u, 1.0, contact),
            iterations: 0,
        });
    }
    let side = -slope_at_translation.signum();
    let normal = perp(u) * side;
    let centre_at = |m: f64| contact + normal / m;
    // g(m) and g'(m) as in the module docs.
    let moment_and_slope = |m: f64| {
        let centre = centre_at(m);
        let fan = fan_integrals(region, centre, contact);
        let g = fan.moment_sum;
        let dg = (normal.transpose() * fan.curvature * normal)[(0, 0)] / (m * m * m);
        (g, dg)
    };

    // A first guess from the linearisation at translation, g(m) ≈ −|Π′(0)| + Π″(0) m,
    // with Π″(0) = ∫ p (v̂·(x − x_c))² dA.
    let second = region.central_second_moment();
    let along = (u.transpose() * second * u)[(0, 0)] + region.load() * lever.dot(&u).powi(2);
    let first_guess = match guess {
        Some(omega) if omega.is_finite() && omega != 0.0 && omega.signum() == side => omega.abs(),
        _ => slope_at_translation.abs() / along.max(f64::MIN_POSITIVE),
    };
    let (m, iterations) = safeguarded_newton(moment_and_slope, first_guess, tolerance)?;
    let centre = centre_at(m);
    let omega = side * m;
    Ok(FixedContactSolution {
        centre: CentreOfRotation::Finite(centre),
        omega_per_speed: omega,
        friction: friction_load_rotation(region, centre, omega, 1.0, contact),
        iterations,
    })
}

/// The root m > 0 of an increasing g with g(0⁺) < 0 < g(∞): Newton's iteration (eq. 2.11)
/// inside a bracket that it never leaves (a step that would is replaced by doubling while
/// no upper bound is known, then by bisection, geometric while the bracket spans more than
/// a factor of four). Converged when the Newton step is below `relative`·m or the bracket
/// has closed to rounding.
fn safeguarded_newton(
    mut g_and_slope: impl FnMut(f64) -> (f64, f64),
    first_guess: f64,
    tolerance: FixedContactTolerance,
) -> Result<(f64, usize), MechanicsError> {
    let mut m = first_guess;
    let (mut lo, mut hi) = (0.0_f64, f64::INFINITY);
    let mut last_step = f64::INFINITY;
    for iteration in 1..=tolerance.max_iterations {
        let (g, dg) = g_and_slope(m);
        if !g.is_finite() {
            break;
        }
        if g == 0.0 {
            return Ok((m, iteration));
        }
        if g < 0.0 {
            lo = m;
        } else {
            hi = m;
        }
        let newton = m - g / dg;
        if dg > 0.0 && (g / dg).abs() <= tolerance.relative * m {
            return Ok((newton, iteration));
        }
        let next = if dg > 0.0 && newton > lo && newton < hi {
            newton
        } else if hi.is_infinite() {
            2.0 * m.max(lo)
        } else if lo > 0.0 && hi / lo > 4.0 {
            (lo * hi).sqrt()
        } else {
            0.5 * (lo + hi)
        };
        last_step = (next - m).abs();
        m = next;
        if hi - lo <= 4.0 * f64::EPSILON * m {
            return Ok((m, iteration));
        }
    }
    Err(MechanicsError::NoConvergence {
        what: "fixed-contact rotation centre",
        iterations: tolerance.max_iterations,
        last_step,
    })
}

/// Refuse a non-finite contact or one strictly inside the region.
pub(crate) fn check_contact(region: &ContactRegion, contact: Vec2) -> Result<(), MechanicsError> {
    if !contact.iter().all(|v| v.is_finite()) {
        return Err(MechanicsError::NonFiniteContact(contact.x, contact.y));
    }
    if region.contains_strictly(contact, 1e-9 * region.size()) {
        return Err(MechanicsError::ContactInside(contact.x, contact.y));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn push_through_centre_translates() {
        let square = ContactRegion::rectangle(1.0, 1.0, 1.0).unwrap();
        let s = rotation_centre_fixed_contact(
            &square,
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 1.0),
            FixedContactTolerance::default(),
        )
        .unwrap();
        assert_eq!(s.centre, CentreOfRotation::Translation);
    }

    #[test]
    fn contact_inside_is_refused() {
        let square = ContactRegion::rectangle(1.0, 1.0, 1.0).unwrap();
        let r = rotation_centre_fixed_contact(
            &square,
            Vec2::new(0.5, 0.5),
            Vec2::new(1.0, 0.0),
            FixedContactTolerance::default(),
        );
        assert_eq!(r, Err(MechanicsError::ContactInside(0.5, 0.5)));
    }
}
