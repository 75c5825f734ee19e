//! The sliding-contact rotation centre (thesis §2.2.2, eqs. 2.12–2.18).
//!
//! At a contact with friction coefficient μ_c the pusher's force lies inside the friction
//! cone about the contact normal n̂ (half-angle α = atan μ_c, eq. 2.13). If the force that
//! the fixed-contact motion needs lies inside the cone, the contact sticks and that motion
//! is the answer: the pushing direction is inside the motion cone. Otherwise the contact
//! slides, the force lies on the cone edge on the side the fixed-contact force fell, and
//! the centre c and the force magnitude f_c solve force and moment balance:
//!
//! ```text
//! f_c (cos φ, sin φ) + f_f(c) = 0     (eq. 2.16, φ the edge direction)
//! m_f(c) about x_c = 0                (eq. 2.17)
//! ```
//!
//! solved by vector Newton with the analytic Jacobian (eq. 2.18) from the fan integral
//! K = −∂G/∂c (see [`super::friction`]). Newton starts from the motion-cone edge located
//! by bisection on the contact-velocity direction (the map from contact velocity to
//! contact force direction is monotone, Mason 1985), so it starts inside its basin.

use nalgebra::{Matrix2, Matrix3, Vector3};

use super::MechanicsError;
use super::fixed_contact::{
    CentreOfRotation, FixedContactSolution, FixedContactTolerance, check_contact,
    rotation_centre_fixed_contact,
};
use super::friction::fan_integrals;
use super::region::ContactRegion;
use crate::geometry::{Vec2, cross, perp, rotation};

/// Which edge of the friction cone carries the contact force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ConeEdge {
    /// The edge counter-clockwise from the normal.
    Left,
    /// The edge clockwise from the normal.
    Right,
}

/// Whether the contact sticks or slides.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactMode {
    /// The pushing direction lies inside the motion cone: fixed-contact motion.
    Sticking,
    /// The contact slides with the force on this cone edge.
    Sliding(ConeEdge),
}

/// The solution of the sliding-contact problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlidingContactSolution {
    pub mode: ContactMode,
    pub centre: CentreOfRotation,
    /// The pusher's force on the object, for a support friction coefficient μ = 1
    /// (scale by μ): pressure × area units.
    pub force: Vec2,
    /// The direction the object's contact point moves.
    pub contact_velocity: Vec2,
    /// Newton (and bisection) steps taken.
    pub iterations: usize,
}

impl SlidingContactSolution {
    /// |f_c|, the contact force magnitude (for μ = 1).
    pub fn force_magnitude(&self) -> f64 {
        self.force.norm()
    }
}

/// Solve the sliding-contact problem for a pusher moving along `push` at `contact`, whose
/// surface normal into the object is `normal`, with contact friction `mu_contact`.
pub fn rotation_centre_sliding_contact(
    region: &ContactRegion,
    contact: Vec2,
    normal: Vec2,
    mu_contact: f64,
    push: Vec2,
    tolerance: FixedContactTolerance,
) -> Result<SlidingContactSolution, MechanicsError> {
    check_contact(region, contact)?;
    if !(mu_contact.is_finite() && mu_contact >= 0.0) {
        return Err(MechanicsError::BadFriction(mu_contact));
    }
    let n_norm = normal.norm();
    if !(n_norm.is_finite() && n_norm > 0.0) {
        return Err(MechanicsError::BadNormal);
    }
    let n = normal / n_norm;
    let u = push.normalize();
    if !u.iter().all(|v| v.is_finite()) {
        return Err(MechanicsError::BadPushDirection);
    }
    if u.dot(&n) <= 0.0 {
        return Err(MechanicsError::PushingAway(angle_from(n, u)));
    }
    let half_angle = mu_contact.atan();
    let fixed = rotation_centre_fixed_contact(region, contact, u, tolerance)?;
    let force = pusher_force(&fixed);
    let beta = angle_from(n, force);
    if beta.abs() <= half_angle {
        return Ok(SlidingContactSolution {
            mode: ContactMode::Sticking,
            centre: fixed.centre,
            force,
            contact_velocity: u,
            iterations: fixed.iterations,
        });
    }
    let edge = if beta > 0.0 {
        ConeEdge::Left
    } else {
        ConeEdge::Right
    };
    let edge_angle = beta.signum() * half_angle;
    let edge_dir = rotation(edge_angle) * n;

    let lever = region.centre_of_pressure() - contact;
    if cross(lever, edge_dir).abs() <= 8.0 * f64::EPSILON * lever.norm() {
        // The edge force acts through the centre of pressure: the object translates along
        // it, and f_c = P (eq. 2.14 with f_f = −μ P v̂).
        return Ok(SlidingContactSolution {
            mode: ContactMode::Sliding(edge),
            centre: CentreOfRotation::Translation,
            force: edge_dir * region.load(),
            contact_velocity: edge_dir,
            iterations: fixed.iterations,
        });
    }
    // A coarse start by bisection, then vector Newton; where Newton cannot work (a centre
    // near infinity, or a step that leaves the neighbourhood of the region) the bisection
    // is carried on to full precision instead.
    let search = ConeEdgeSearch {
        region,
        contact,
        n,
        u,
        beta,
        edge_angle,
        tolerance,
    };
    let coarse = motion_cone_edge(&search, 1e-4)?;
    let polished = newton_on_cone_edge(region, contact, edge_dir, &coarse.solution, tolerance);
    let (centre, force, omega, iterations) = match polished {
        Some((centre, f, it)) => (
            CentreOfRotation::Finite(centre),
            edge_dir * f,
            coarse.solution.omega_per_speed,
            coarse.iterations + it,
        ),
        None => {
            let fine = motion_cone_edge(&search, 1e-13)?;
            (
                fine.solution.centre,
                pusher_force(&fine.solution),
                fine.solution.omega_per_speed,
                coarse.iterations + fine.iterations,
            )
        }
    };
    let velocity = match centre {
        CentreOfRotation::Finite(c) => {
            let v = perp(contact - c) * omega.signum();
            v / v.norm()
        }
        CentreOfRotation::Translation => edge_dir,
    };
    Ok(SlidingContactSolution {
        mode: ContactMode::Sliding(edge),
        centre,
        force,
        contact_velocity: velocity,
        iterations,
    })
}

/// The signed angle from `from` to `to` (rad, in (−π, π]).
fn angle_from(from: Vec2, to: Vec2) -> f64 {
    cross(from, to).atan2(from.dot(&to))
}

/// The pusher's force that balances the support's friction (eq. 2.14): −f_f.
fn pusher_force(solution: &FixedContactSolution) -> Vec2 {
    -solution.friction.force
}

/// What the motion-cone edge search needs: the contact, its normal n̂, the pushing
/// direction, the angle β of the fixed-contact force from n̂ and the edge's angle.
#[derive(Clone, Copy)]
struct ConeEdgeSearch<'a> {
    region: &'a ContactRegion,
    contact: Vec2,
    n: Vec2,
    u: Vec2,
    beta: f64,
    edge_angle: f64,
    tolerance: FixedContactTolerance,
}

struct ConeEdgeStart {
    solution: FixedContactSolution,
    iterations: usize,
}

/// The contact velocity whose fixed-contact force lies on the cone edge, by bisection on
/// the velocity direction γ (measured from n̂): F(γ), the force's angle, is continuous and
/// increasing, and over [γ_u − π, γ_u] (or [γ_u, γ_u + π]) it passes the edge angle.
fn motion_cone_edge(
    problem: &ConeEdgeSearch<'_>,
    angle_tolerance: f64,
) -> Result<ConeEdgeStart, MechanicsError> {
    let ConeEdgeSearch {
        region,
        contact,
        n,
        u,
        beta,
        edge_angle,
        tolerance,
    } = *problem;
    let gamma_u = angle_from(n, u);
    let (mut lo, mut hi) = if beta > 0.0 {
        (gamma_u - std::f64::consts::PI, gamma_u)
    } else {
        (gamma_u, gamma_u + std::f64::consts::PI)
    };
    let unwrap = |raw: f64| beta - (beta - raw).rem_euclid(std::f64::consts::TAU);
    let unwrap_low = |raw: f64| beta + (raw - beta).rem_euclid(std::f64::consts::TAU);
    let mut iterations = 0;
    let mut best = None;
    for _ in 0..80 {
        iterations += 1;
        let mid = 0.5 * (lo + hi);
        let velocity = rotation(mid) * n;
        let solution = rotation_centre_fixed_contact(region, contact, velocity, tolerance)?;
        let raw = angle_from(n, pusher_force(&solution));
        let angle = if beta > 0.0 {
            unwrap(raw)
        } else {
            unwrap_low(raw)
        };
        if angle > edge_angle {
            hi = mid;
        } else {
            lo = mid;
        }
        best = Some(solution);
        if hi - lo < angle_tolerance {
            break;
        }
    }
    let solution = best.ok_or(MechanicsError::NoConvergence {
        what: "motion-cone edge",
        iterations,
        last_step: hi - lo,
    })?;
    Ok(ConeEdgeStart {
        solution,
        iterations,
    })
}

/// How far from the centre of pressure (in region sizes) vector Newton may move the
/// centre; beyond it the centre is treated as near-translation and left to bisection.
const NEWTON_REACH: f64 = 50.0;

/// Vector Newton (eq. 2.18) on the unknowns (c_x, c_y, f_c) with the residual
/// g = (f_c d̂ − sgn(ω) k̂ × G(c), H(c)/L) and Jacobian
/// ∂(k̂ × G)/∂c = −R₉₀ K, ∂H/∂c = −K (c − x_c), L the region's size.
/// `None` when the start is a translation or Newton fails to converge.
fn newton_on_cone_edge(
    region: &ContactRegion,
    contact: Vec2,
    edge_dir: Vec2,
    start: &FixedContactSolution,
    tolerance: FixedContactTolerance,
) -> Option<(Vec2, f64, usize)> {
    let mut centre = start.centre.point()?;
    if (centre - region.centre_of_pressure()).norm() > NEWTON_REACH * region.size() {
        return None;
    }
    let sign = start.omega_per_speed.signum();
    let mut f = pusher_force(start).dot(&edge_dir);
    let scale = region.size();
    let quarter_turn = Matrix2::new(0.0, -1.0, 1.0, 0.0);
    let residual = |c: Vec2, f: f64| {
        let fan = fan_integrals(region, c, contact);
        let balance = edge_dir * f - perp(fan.direction_sum) * sign;
        let moment = fan.moment_sum / scale;
        (Vector3::new(balance.x, balance.y, moment), fan)
    };
    for iteration in 1..=50 {
        let (g, fan) = residual(centre, f);
        let dbal = quarter_turn * fan.curvature * sign;
        let dmom = -(fan.curvature * (centre - contact)) / scale;
        let jacobian = Matrix3::new(
            dbal[(0, 0)],
            dbal[(0, 1)],
            edge_dir.x,
            dbal[(1, 0)],
            dbal[(1, 1)],
            edge_dir.y,
            dmom.x,
            dmom.y,
            0.0,
        );
        let step = jacobian.lu().solve(&(-g))?;
        let dc = Vec2::new(step.x, step.y);
        // Halve the step until the residual falls (a damped Newton step).
        let mut t = 1.0;
        let norm0 = g.norm();
        let (mut next_c, mut next_f) = (centre + dc, f + step.z);
        while t > 1e-4 && residual(next_c, next_f).0.norm() > norm0 && norm0 > 0.0 {
            t *= 0.5;
            next_c = centre + dc * t;
            next_f = f + step.z * t;
        }
        if (next_c - region.centre_of_pressure()).norm() > NEWTON_REACH * scale
            || !next_f.is_finite()
        {
            return None;
        }
        centre = next_c;
        f = next_f;
        let small_c = (dc * t).norm() <= tolerance.relative * (centre - contact).norm();
        let small_f = (step.z * t).abs() <= tolerance.relative * f.abs();
        if (small_c && small_f) || g.norm() == 0.0 {
            return Some((centre, f, iteration));
        }
    }
    None
}
