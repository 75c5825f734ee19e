//! The simplest correct method for the fixed-contact rotation centre, written apart from
//! the production code: the moment integral of eq. 2.10 summed over a dense grid of
//! midpoints, and its root found by bisection on the distance from the contact.
//!
//! Used by tests as an independent reference (at its own, stated, accuracy) and by the
//! benchmarks as the peer to beat.

/// A region given by an inside test over a bounding box, with a pressure function.
pub struct Sampled<'a> {
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    pub pressure: &'a dyn Fn(f64, f64) -> f64,
}

/// The midpoints and weights (p·dA) of an n × n grid over the box, keeping loaded cells.
pub fn midpoints(region: &Sampled, n: usize) -> Vec<(f64, f64, f64)> {
    let dx = (region.x_range.1 - region.x_range.0) / n as f64;
    let dy = (region.y_range.1 - region.y_range.0) / n as f64;
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let x = region.x_range.0 + (i as f64 + 0.5) * dx;
            let y = region.y_range.0 + (j as f64 + 0.5) * dy;
            let p = (region.pressure)(x, y);
            if p > 0.0 {
                out.push((x, y, p * dx * dy));
            }
        }
    }
    out
}

/// Σ w (x − x_c)·(x − c)/|x − c|: the frictional moment about the contact for centre c.
pub fn moment_about_contact(cells: &[(f64, f64, f64)], contact: (f64, f64), c: (f64, f64)) -> f64 {
    cells
        .iter()
        .map(|&(x, y, w)| {
            let (ex, ey) = (x - c.0, y - c.1);
            let r = (ex * ex + ey * ey).sqrt();
            if r == 0.0 {
                0.0
            } else {
                w * ((x - contact.0) * ex + (y - contact.1) * ey) / r
            }
        })
        .sum()
}

/// The centre of rotation for the unit pushing direction `u` at `contact`: bisection on
/// the distance t along the side of n = (u_y, −u_x) where the moment changes sign.
/// Returns the centre, or None when no sign change is found below `t_max`.
pub fn rotation_centre(
    cells: &[(f64, f64, f64)],
    contact: (f64, f64),
    u: (f64, f64),
    t_max: f64,
) -> Option<(f64, f64)> {
    for side in [1.0, -1.0] {
        let n = (side * u.1, -side * u.0);
        let at = |t: f64| (contact.0 + t * n.0, contact.1 + t * n.1);
        let far = moment_about_contact(cells, contact, at(t_max));
        if far >= 0.0 {
            continue;
        }
        let (mut lo, mut hi) = (0.0, t_max);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if moment_about_contact(cells, contact, at(mid)) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        return Some(at(0.5 * (lo + hi)));
    }
    None
}

/// Inside test for a polygon (even-odd rule).
pub fn inside_polygon(vertices: &[(f64, f64)], x: f64, y: f64) -> bool {
    let mut inside = false;
    let n = vertices.len();
    for i in 0..n {
        let (x1, y1) = vertices[i];
        let (x2, y2) = vertices[(i + 1) % n];
        if (y1 > y) != (y2 > y) && x < x1 + (y - y1) * (x2 - x1) / (y2 - y1) {
            inside = !inside;
        }
    }
    inside
}
