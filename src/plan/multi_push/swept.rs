//! Exact tests of a point's path during one step against the plan's boxes: the point
//! turns on a circular arc about a fixed centre (a push about a rotation centre) or runs
//! along a straight segment (an axial push). No sampling: an arc is inside a box when its
//! bounding box is (its extremes are its ends or where it crosses an axis direction), and
//! it avoids an open box when its ends are outside and it crosses no edge inside the
//! edge's open span.

use crate::geometry::Vec2;
use crate::plan::Workspace;

/// Angular slack (rad) at the ends of an arc: a crossing this close to an end of the arc
/// is the end itself, which the end tests judge.
const END_SLACK: f64 = 1e-12;

/// Whether angle `a` lies on the arc from `a0` turning by `sweep` (either sense).
fn angle_on_arc(a: f64, a0: f64, sweep: f64) -> bool {
    let tau = std::f64::consts::TAU;
    let d = if sweep >= 0.0 {
        (a - a0).rem_euclid(tau)
    } else {
        (a0 - a).rem_euclid(tau)
    };
    d > END_SLACK && d < sweep.abs() - END_SLACK
}

/// Where `p0` ends after turning by `sweep` about `centre`.
fn arc_end(centre: Vec2, p0: Vec2, sweep: f64) -> Vec2 {
    centre + crate::geometry::rotation(sweep) * (p0 - centre)
}

/// The bounding box (min, max) of the arc traced by `p0` turning by `sweep` about `centre`.
pub fn arc_bounds(centre: Vec2, p0: Vec2, sweep: f64) -> (Vec2, Vec2) {
    arc_bounds_to(centre, p0, arc_end(centre, p0, sweep), sweep)
}

/// [`arc_bounds`] with the arc's end `p1` given (the planner knows it from the affine
/// formula, which saves the rotation).
pub fn arc_bounds_to(centre: Vec2, p0: Vec2, p1: Vec2, sweep: f64) -> (Vec2, Vec2) {
    let rel = p0 - centre;
    let r = rel.norm();
    let a0 = rel.y.atan2(rel.x);
    let mut lo = p0.inf(&p1);
    let mut hi = p0.sup(&p1);
    for (k, dir) in [
        Vec2::new(1.0, 0.0),
        Vec2::new(0.0, 1.0),
        Vec2::new(-1.0, 0.0),
        Vec2::new(0.0, -1.0),
    ]
    .iter()
    .enumerate()
    {
        let a = k as f64 * std::f64::consts::FRAC_PI_2;
        if sweep.abs() >= std::f64::consts::TAU || angle_on_arc(a, a0, sweep) {
            let p = centre + dir * r;
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        }
    }
    (lo, hi)
}

/// The arc stays inside the closed box.
pub fn arc_inside(centre: Vec2, p0: Vec2, sweep: f64, w: &Workspace) -> bool {
    arc_inside_to(centre, p0, arc_end(centre, p0, sweep), sweep, w)
}

/// [`arc_inside`] with the arc's end `p1` given.
pub fn arc_inside_to(centre: Vec2, p0: Vec2, p1: Vec2, sweep: f64, w: &Workspace) -> bool {
    let (lo, hi) = arc_bounds_to(centre, p0, p1, sweep);
    lo.x >= w.min.x && lo.y >= w.min.y && hi.x <= w.max.x && hi.y <= w.max.y
}

/// The arc never enters the open box.
pub fn arc_avoids(centre: Vec2, p0: Vec2, sweep: f64, k: &Workspace) -> bool {
    arc_avoids_to(centre, p0, arc_end(centre, p0, sweep), sweep, k)
}

/// [`arc_avoids`] with the arc's end `p1` given.
pub fn arc_avoids_to(centre: Vec2, p0: Vec2, p1: Vec2, sweep: f64, k: &Workspace) -> bool {
    let rel = p0 - centre;
    if k.contains_strictly(p0) || k.contains_strictly(p1) {
        return false;
    }
    let r2 = rel.norm_squared();
    let a0 = rel.y.atan2(rel.x);
    // Each edge: the line (axis `i` = value), the open span along the other axis.
    for (i, value) in [(0, k.min.x), (0, k.max.x), (1, k.min.y), (1, k.max.y)] {
        let j = 1 - i;
        let off = value - centre[i];
        let disc = r2 - off * off;
        if disc <= 0.0 {
            continue;
        }
        let root = disc.sqrt();
        for other in [centre[j] - root, centre[j] + root] {
            if other <= k.min[j] || other >= k.max[j] {
                continue;
            }
            let mut q = Vec2::zeros();
            q[i] = off;
            q[j] = other - centre[j];
            if angle_on_arc(q.y.atan2(q.x), a0, sweep) {
                return false;
            }
        }
    }
    true
}

/// The segment p0 → p0 + offset stays inside the closed box (a box is convex).
pub fn segment_inside(p0: Vec2, offset: Vec2, w: &Workspace) -> bool {
    w.contains(p0) && w.contains(p0 + offset)
}

/// The segment p0 → p0 + offset never enters the open box: the open parameter intervals
/// where each coordinate is strictly inside have no common point in [0, 1].
pub fn segment_avoids(p0: Vec2, offset: Vec2, k: &Workspace) -> bool {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for i in 0..2 {
        let (lo, hi, x, d) = (k.min[i], k.max[i], p0[i], offset[i]);
        if d == 0.0 {
            if x <= lo || x >= hi {
                return true;
            }
        } else {
            let (a, b) = ((lo - x) / d, (hi - x) / d);
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
        }
    }
    t0 >= t1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::rotation;

    fn unit_box() -> Workspace {
        Workspace {
            min: Vec2::new(0.0, 0.0),
            max: Vec2::new(1.0, 1.0),
        }
    }

    /// A dense sampling of the arc: the reference the exact tests are checked against.
    fn sampled(centre: Vec2, p0: Vec2, sweep: f64) -> Vec<Vec2> {
        (0..=20_000)
            .map(|k| centre + rotation(sweep * k as f64 / 20_000.0) * (p0 - centre))
            .collect()
    }

    #[test]
    fn arc_tests_agree_with_dense_sampling() {
        let k = unit_box();
        // A deterministic spread of arcs near the box.
        let mut n_disagree = 0;
        for i in 0..400 {
            let f = |m: f64| ((i as f64 * m).sin() * 1.7) + 0.5;
            let centre = Vec2::new(f(1.3), f(2.9));
            let p0 = Vec2::new(f(4.1), f(5.3));
            let sweep = (i as f64 * 0.77).sin() * 3.0;
            let pts = sampled(centre, p0, sweep);
            let enters = pts.iter().any(|p| k.contains_strictly(*p));
            let inside = pts.iter().all(|p| k.contains(*p));
            // Sampling can miss an entry shallower than its spacing; count disagreements.
            if arc_avoids(centre, p0, sweep, &k) == enters {
                n_disagree += 1;
            }
            if arc_inside(centre, p0, sweep, &k) != inside {
                n_disagree += 1;
            }
        }
        assert_eq!(n_disagree, 0);
    }

    #[test]
    fn segment_tests_agree_with_dense_sampling() {
        let k = unit_box();
        for i in 0..400 {
            let f = |m: f64| ((i as f64 * m).sin() * 1.7) + 0.5;
            let p0 = Vec2::new(f(1.1), f(2.3));
            let off = Vec2::new(f(3.7) - 0.5, f(4.9) - 0.5) * 2.0;
            let pts: Vec<Vec2> = (0..=20_000)
                .map(|s| p0 + off * (s as f64 / 20_000.0))
                .collect();
            let enters = pts.iter().any(|p| k.contains_strictly(*p));
            assert_eq!(segment_avoids(p0, off, &k), !enters, "segment {i}");
            let inside = pts.iter().all(|p| k.contains(*p));
            assert_eq!(segment_inside(p0, off, &k), inside, "segment {i}");
        }
    }
}
