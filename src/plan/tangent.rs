//! Tangent arcs (thesis §5.2.2, Fig. 5.3, eqs. 5.1–5.8).
//!
//! The locus centre L travels on two circles: about C₁ on the start pose's locus line l₁
//! from L_A, then about C₂ on the target pose's locus line l₂ to L_B, the circles touching
//! at D. Eight unknowns (C₁, C₂, r₁, r₂, D) and eight equations: C₁ ∈ l₁, C₂ ∈ l₂
//! (5.1, 5.2), L_A and D on circle 1, L_B and D on circle 2 (5.3–5.6), tangency
//! |C₁C₂| = r₁ + r₂ (5.7, external; |r₁ − r₂| for internal tangency, also a solution), and
//! the radius rule r₁ = f(r₂) (5.8).
//!
//! Writing C₁ = L_A + s₁ n_A and C₂ = L_B + s₂ n_B makes 5.1–5.4 hold by construction
//! (r₁ = |s₁|, r₂ = |s₂|). With the rule r₁ = k r₂, s₁ = σ k s₂ (σ = ±1), and 5.7 becomes
//! a quadratic in s₂:
//!
//! ```text
//! (|w|² − m²) s₂² + 2 (Δ·w) s₂ + |Δ|² = 0,   Δ = L_A − L_B,  w = σ k n_A − n_B,
//! m = k + 1 (external) or |k − 1| (internal)
//! ```
//!
//! so every branch (σ, tangency, root) is a closed form. A geometric solution of the
//! equations fixes the final orientation only up to a half turn (a line has two
//! directions), so each is executed and kept only if it lands on the target pose. Each
//! arc turns the way a push turns about its centre (sweeps are taken in that sense).
//! The minimum-distance criterion scans k and refines the shortest branch.

use super::segment::{Segment, rotate_point, sweep_with_sense};
use super::{Plan, PlanError, PlanRequest, RadiusRule, Strategy};
use crate::geometry::Pose;
use crate::geometry::Vec2;

/// Every tangent-arc plan from `start` to `target` under the request's radius rule.
pub fn plan(start: &Pose, target: &Pose, request: &PlanRequest) -> Result<Vec<Plan>, PlanError> {
    let plans = match request.radius {
        RadiusRule::Ratio(k) => branches(start, target, request, k),
        RadiusRule::MinimumDistance => minimum_distance(start, target, request),
        RadiusRule::ShortestFeasible => shortest_feasible(start, target, request),
    };
    if plans.is_empty() {
        return Err(PlanError::NoSolution {
            strategy: Strategy::Tangent.name(),
            why: "no pair of tangent arcs reaches the target under the radius rule".into(),
        });
    }
    Ok(plans)
}

/// Which circle contact a branch uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Tangency {
    External,
    Internal,
}

/// The solutions for r₁ = k r₂, every branch that lands on the target.
fn branches(start: &Pose, target: &Pose, request: &PlanRequest, k: f64) -> Vec<Plan> {
    let g = request.geometry;
    let la = start.to_world(g.locus_centre());
    let lb = target.to_world(g.locus_centre());
    let na = start.direction_to_world(g.locus_direction());
    let nb = target.direction_to_world(g.locus_direction());
    let delta = la - lb;
    let scale = g.delta.max(delta.norm());
    let mut plans = Vec::new();
    for sigma in [1.0, -1.0] {
        for tangency in [Tangency::External, Tangency::Internal] {
            let w = na * (sigma * k) - nb;
            let m = match tangency {
                Tangency::External => k + 1.0,
                Tangency::Internal => (k - 1.0).abs(),
            };
            for (root_index, s2) in quadratic_roots(
                w.norm_squared() - m * m,
                2.0 * delta.dot(&w),
                delta.norm_squared(),
            )
            .into_iter()
            .enumerate()
            {
                if !(s2.is_finite() && s2.abs() > 1e-12 * scale) {
                    continue;
                }
                let s1 = sigma * k * s2;
                let c1 = la + na * s1;
                let c2 = lb + nb * s2;
                let Some(d) = touching_point(c1, s1.abs(), c2, s2.abs()) else {
                    continue;
                };
                let Some(plan) = execute(start, target, request, [(c1, s1), (c2, s2)], d) else {
                    continue;
                };
                let label = format!(
                    "σ={} {} root {} (k = {k:.4}, r₁ = {:.4}, r₂ = {:.4})",
                    if sigma > 0.0 { "+" } else { "−" },
                    match tangency {
                        Tangency::External => "external",
                        Tangency::Internal => "internal",
                    },
                    root_index + 1,
                    s1.abs(),
                    s2.abs()
                );
                plans.push(Plan {
                    branch: label,
                    ..plan
                });
            }
        }
    }
    plans
}

/// Real roots of a x² + b x + c = 0 (one root when a = 0).
fn quadratic_roots(a: f64, b: f64, c: f64) -> Vec<f64> {
    let scale = a.abs().max(b.abs()).max(c.abs());
    if a.abs() <= 1e-14 * scale {
        return if b != 0.0 { vec![-c / b] } else { vec![] };
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return vec![];
    }
    // The numerically stable pair (no cancellation between −b and √disc).
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    if q == 0.0 {
        return vec![0.0];
    }
    vec![q / a, c / q]
}

/// The point where circles (c1, r1) and (c2, r2) touch, if they do.
fn touching_point(c1: Vec2, r1: f64, c2: Vec2, r2: f64) -> Option<Vec2> {
    let gap = c2 - c1;
    let dist = gap.norm();
    if dist == 0.0 {
        return None;
    }
    let u = gap / dist;
    [c1 + u * r1, c1 - u * r1]
        .into_iter()
        .find(|d| ((d - c2).norm() - r2).abs() <= 1e-9 * (r1 + r2 + dist))
}

/// Run the two arcs (each turning the way a push turns about its centre) and keep the
/// plan if it lands on the target.
fn execute(
    start: &Pose,
    target: &Pose,
    request: &PlanRequest,
    arcs: [(Vec2, f64); 2],
    touch: Vec2,
) -> Option<Plan> {
    let g = request.geometry;
    let la = start.to_world(g.locus_centre());
    let [(c1, s1), (c2, _)] = arcs;
    let sweep1 = sweep_with_sense(la - c1, touch - c1, s1.signum());
    let first = request.step(
        *start,
        Segment::Arc {
            centre: c1,
            sweep: sweep1,
        },
        g,
    );
    // The second centre's side of the locus at the intermediate pose sets its sense.
    let mid = first.end;
    let s2_mid =
        (c2 - mid.to_world(g.locus_centre())).dot(&mid.direction_to_world(g.locus_direction()));
    let lb = target.to_world(g.locus_centre());
    let sweep2 = sweep_with_sense(touch - c2, lb - c2, s2_mid.signum());
    let second = request.step(
        mid,
        Segment::Arc {
            centre: c2,
            sweep: sweep2,
        },
        g,
    );
    let (dp, da) = second.end.error_to(target);
    let scale = g.delta.max((target.position - start.position).norm());
    if dp > 1e-7 * scale || da.abs() > 1e-7 {
        return None;
    }
    // Guard against a rounding drift of the touching point.
    debug_assert!((rotate_point(la, c1, sweep1) - touch).norm() <= 1e-6 * scale);
    Some(Plan {
        strategy: Strategy::Tangent,
        start: *start,
        target: *target,
        steps: vec![first, second],
        branch: String::new(),
    })
}

/// The shortest feasible branch over k = r₁/r₂ on a log scan from 10⁻³ to 10³ (241
/// ratios), or none. Only branches whose arcs each turn less than a half turn count: the
/// locus centre's travel is a poor measure of an arc about a centre near the locus centre
/// (it travels little however far the object turns), and a branch turning most of a full
/// circle one way and back the other is the same pair of circles run the long way round,
/// never a reorientation of the object.
fn shortest_feasible(start: &Pose, target: &Pose, request: &PlanRequest) -> Vec<Plan> {
    let tolerance = super::LOCUS_TOLERANCE * request.geometry.delta;
    let within_half_turns = |p: &Plan| {
        p.steps.iter().all(|s| match s.segment {
            Segment::Arc { sweep, .. } => sweep.abs() < std::f64::consts::PI,
            Segment::Translation { .. } => true,
        })
    };
    (0..=240)
        .map(|i| 10f64.powf(-3.0 + 6.0 * i as f64 / 240.0))
        .flat_map(|k| branches(start, target, request, k))
        .filter(|p| p.is_feasible(tolerance) && within_half_turns(p))
        .min_by(|a, b| a.locus_centre_travel().total_cmp(&b.locus_centre_travel()))
        .map(|p| Plan {
            branch: format!("shortest feasible: {}", p.branch),
            ..p
        })
        .into_iter()
        .collect()
}

/// The minimum-distance criterion: the branch whose locus centre travels least, over
/// k = r₁/r₂ on a log scan from 10⁻³ to 10³, refined by golden-section search.
fn minimum_distance(start: &Pose, target: &Pose, request: &PlanRequest) -> Vec<Plan> {
    let tolerance = super::LOCUS_TOLERANCE * request.geometry.delta;
    let best_at = |k: f64| -> Option<Plan> {
        branches(start, target, request, k)
            .into_iter()
            .filter(|p| p.steps.iter().all(|s| s.push.pushable))
            .min_by(|a, b| {
                (!a.is_feasible(tolerance))
                    .cmp(&!b.is_feasible(tolerance))
                    .then(a.locus_centre_travel().total_cmp(&b.locus_centre_travel()))
            })
    };
    let cost = |k: f64| best_at(k).map_or(f64::INFINITY, |p| p.locus_centre_travel());
    let ks: Vec<f64> = (0..=120)
        .map(|i| 10f64.powf(-3.0 + 6.0 * i as f64 / 120.0))
        .collect();
    let Some((i, _)) = ks
        .iter()
        .map(|&k| cost(k))
        .enumerate()
        .filter(|(_, c)| c.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
    else {
        return vec![];
    };
    let (mut lo, mut hi) = (
        ks[i.saturating_sub(1)].ln(),
        ks[(i + 1).min(ks.len() - 1)].ln(),
    );
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let a = hi - phi * (hi - lo);
        let b = lo + phi * (hi - lo);
        if cost(a.exp()) <= cost(b.exp()) {
            hi = b;
        } else {
            lo = a;
        }
    }
    best_at((0.5 * (lo + hi)).exp())
        .map(|p| Plan {
            branch: format!("minimum distance: {}", p.branch),
            ..p
        })
        .into_iter()
        .collect()
}
