//! The share of a taxel square covered by a footprint, in closed form, with its
//! derivatives: the model the grey-level fit ([`super::grey_pose`]) compares to the
//! levels.
//!
//! Projected onto a unit direction at angle θ from an axis, a square of side p spreads
//! uniformly over two intervals of widths a = p·max(|cos θ|, |sin θ|) and
//! b = p·min(|cos θ|, |sin θ|); the share of the square on the low side of a line at
//! signed distance x from its centre is the distribution function of that projection,
//! the convolution of two uniform densities (a trapezoid):
//!
//! - 0 for x ≤ −(a + b)/2, 1 for x ≥ (a + b)/2;
//! - (x + (a + b)/2)² / (2ab) on the lower ramp −(a + b)/2 < x < −(a − b)/2;
//! - ½ + x/a on the flat part |x| ≤ (a − b)/2;
//! - and symmetrically F(x) = 1 − F(−x).
//!
//! It is C¹ in x, a and b, which the Gauss–Newton steps rely on. A strip between two
//! parallel lines covers F(x_hi) − F(x_lo) of the square exactly (its indicator is the
//! difference of two half-planes'). A footprint with ends is the strip cut by two lines
//! across it; the ends' shares multiply the strip's. That product is exact wherever a
//! taxel is cut by the sides only or the ends only. The few taxels (one or two per
//! corner) cut by both are clipped instead: the square clipped by the footprint's
//! half-planes, its area by the shoelace formula and its gradient from the lengths of the
//! piece's edges on each line (moving a line by δ adds δ times that length).

use super::footprint::AxisFrame;
use super::image::PAD_PITCH_MM;

/// The projection of a taxel square onto a direction at one angle: the two uniform
/// spreads a ≥ b (mm) and their derivatives with respect to the angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SquareProjection {
    a: f64,
    b: f64,
    da: f64,
    db: f64,
}

/// A share and its derivatives with respect to the line's distance and the angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Share {
    pub value: f64,
    /// ∂F/∂x: the projection's density at x (per mm).
    pub d_distance: f64,
    /// ∂F/∂θ at fixed x, through the spreads a and b (per rad).
    pub d_angle: f64,
}

impl SquareProjection {
    /// The projection onto the direction at `angle` from the x axis (or its normal: the
    /// square's spreads are the same for both).
    pub fn new(angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        // d|cos θ|/dθ = −sign(cos θ)·sin θ, d|sin θ|/dθ = sign(sin θ)·cos θ.
        let (ac, as_) = (c.abs() * PAD_PITCH_MM, s.abs() * PAD_PITCH_MM);
        let dac = -c.signum() * s * PAD_PITCH_MM;
        let das = s.signum() * c * PAD_PITCH_MM;
        if ac >= as_ {
            Self {
                a: ac,
                b: as_,
                da: dac,
                db: das,
            }
        } else {
            Self {
                a: as_,
                b: ac,
                da: das,
                db: dac,
            }
        }
    }

    /// How far (mm) the square's projection reaches either side of its centre:
    /// beyond it [`Self::share_below`] is exactly 0 or 1 with no derivative.
    #[inline]
    pub fn reach(&self) -> f64 {
        0.5 * (self.a + self.b)
    }

    /// The share of the square whose projection lies below `x` (mm from its centre).
    #[inline]
    pub fn share_below(&self, x: f64) -> Share {
        let (a, b) = (self.a, self.b);
        let outer = 0.5 * (a + b);
        let inner = 0.5 * (a - b);
        let ax = x.abs();
        // The share beyond |x| on the far side, L = F(−|x|), and its partials.
        let (lower, density, dl_da, dl_db) = if ax >= outer {
            (0.0, 0.0, 0.0, 0.0)
        } else if ax > inner {
            // Here b > 0 (else the ramp is empty) and a ≥ p/√2.
            let r = outer - ax;
            let k = r / (2.0 * a * b);
            (r * k, 2.0 * k, k * (1.0 - r / a), k * (1.0 - r / b))
        } else {
            (0.5 - ax / a, 1.0 / a, ax / (a * a), 0.0)
        };
        let dl = dl_da * self.da + dl_db * self.db;
        if x >= 0.0 {
            Share {
                value: 1.0 - lower,
                d_distance: density,
                d_angle: -dl,
            }
        } else {
            Share {
                value: lower,
                d_distance: density,
                d_angle: dl,
            }
        }
    }
}

/// The footprint parameters the grey-level fit varies, in the footprint's axis frame
/// (see [`super::footprint::Footprint`]): angle (rad), centre-line offset, width, and
/// the ends (mm) where seen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoverageModel {
    pub axis_angle: f64,
    pub offset: f64,
    pub width: f64,
    pub lo: Option<f64>,
    pub hi: Option<f64>,
}

impl CoverageModel {
    /// The footprint these parameters describe.
    pub fn footprint(&self) -> super::footprint::Footprint {
        super::footprint::Footprint {
            axis_angle: self.axis_angle,
            offset: self.offset,
            width: self.width,
            lo: self.lo,
            hi: self.hi,
        }
    }
}

/// Index of each parameter in a gradient.
pub const ANGLE: usize = 0;
pub const OFFSET: usize = 1;
pub const WIDTH: usize = 2;
pub const LO: usize = 3;
pub const HI: usize = 4;
/// Number of parameters.
pub const PARAMETERS: usize = 5;

/// A taxel's modelled coverage and its gradient with respect to the parameters
/// (entries of absent ends are zero).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coverage {
    pub value: f64,
    pub gradient: [f64; PARAMETERS],
}

/// The model at one set of parameters, with the angle's trigonometry done once.
#[derive(Debug, Clone, Copy)]
pub struct CoverageEvaluator {
    model: CoverageModel,
    frame: AxisFrame,
    projection: SquareProjection,
}

impl CoverageEvaluator {
    pub fn new(model: CoverageModel, frame: AxisFrame) -> Self {
        Self {
            model,
            frame,
            projection: SquareProjection::new(model.axis_angle),
        }
    }

    /// The share of the taxel square centred at `centre` (pad frame, mm) the footprint
    /// covers, and its gradient.
    #[inline]
    pub fn coverage(&self, centre: crate::geometry::Vec2) -> Coverage {
        let m = &self.model;
        let (t, u) = self.frame.coordinates(centre);
        let half = 0.5 * m.width;
        if let Some(value) = self.saturated(t, u, half) {
            return Coverage {
                value,
                gradient: [0.0; PARAMETERS],
            };
        }
        // Distances from the centre to the sides and ends along n and a; with
        // ∂u/∂θ = −t and ∂t/∂θ = u (the frame turns with θ about the pad centre).
        let side_hi = self.projection.share_below(m.offset + half - u);
        let side_lo = self.projection.share_below(m.offset - half - u);
        let strip = side_hi.value - side_lo.value;
        let d_strip_angle =
            (side_hi.d_angle - side_lo.d_angle) + (side_hi.d_distance - side_lo.d_distance) * t;
        // The ends: the share beyond lo is 1 − F(lo − t), below hi is F(hi − t).
        let (end_lo, d_lo, d_lo_angle) = match m.lo {
            Some(lo) => {
                let s = self.projection.share_below(lo - t);
                (
                    1.0 - s.value,
                    -s.d_distance,
                    -(s.d_angle - s.d_distance * u),
                )
            }
            None => (1.0, 0.0, 0.0),
        };
        let (end_hi, d_hi, d_hi_angle) = match m.hi {
            Some(hi) => {
                let s = self.projection.share_below(hi - t);
                (s.value, s.d_distance, s.d_angle - s.d_distance * u)
            }
            None => (1.0, 0.0, 0.0),
        };
        let ends = end_lo * end_hi;
        if strip > 0.0 && strip < 1.0 && ends > 0.0 && ends < 1.0 {
            // Cut by a side and an end: the product of the shares is not the corner's
            // area, which the clipped square gives exactly.
            return self.clipped_coverage(t, u);
        }
        let mut gradient = [0.0; PARAMETERS];
        gradient[ANGLE] =
            d_strip_angle * ends + strip * (d_lo_angle * end_hi + end_lo * d_hi_angle);
        gradient[OFFSET] = (side_hi.d_distance - side_lo.d_distance) * ends;
        gradient[WIDTH] = 0.5 * (side_hi.d_distance + side_lo.d_distance) * ends;
        gradient[LO] = strip * d_lo * end_hi;
        gradient[HI] = strip * end_lo * d_hi;
        Coverage {
            value: strip * ends,
            gradient,
        }
    }
}

impl CoverageEvaluator {
    /// The share when the square at axis coordinates (t, u) is wholly outside the
    /// footprint (0) or wholly inside it (1), where every line is at least the
    /// projection's reach from the centre: then the closed form of
    /// [`Self::coverage`] gives exactly that value and a zero gradient (each share is
    /// exactly 0 or 1 with zero derivatives there), so it is not evaluated. Most of the
    /// taxels within two of the boundary are such (a fit evaluates them every
    /// iteration); `None` for the others.
    #[inline]
    fn saturated(&self, t: f64, u: f64, half: f64) -> Option<f64> {
        let m = &self.model;
        let reach = self.projection.reach();
        // Below a line at signed distance x: 1 for x ≥ reach, 0 for x ≤ −reach.
        let below = |x: f64| {
            if x >= reach {
                Some(1.0)
            } else if x <= -reach {
                Some(0.0)
            } else {
                None
            }
        };
        // The ends' shares: beyond lo is 1 − F(lo − t), below hi is F(hi − t).
        let end_lo = m.lo.map(|lo| below(lo - t).map(|f| 1.0 - f));
        let end_hi = m.hi.map(|hi| below(hi - t));
        // An end the square lies wholly beyond: nothing is covered.
        if end_lo == Some(Some(0.0)) || end_hi == Some(Some(0.0)) {
            return Some(0.0);
        }
        let strip = below(m.offset + half - u).zip(below(m.offset - half - u));
        match strip.map(|(hi, lo)| hi - lo) {
            Some(0.0) => Some(0.0),
            Some(1.0) if end_lo.is_none_or(|e| e.is_some()) => {
                end_hi.is_none_or(|e| e.is_some()).then_some(1.0)
            }
            _ => None,
        }
    }

    /// The exact covered share of the square centred at axis coordinates (t, u), by
    /// clipping it with the footprint's half-planes (Sutherland–Hodgman, each edge of
    /// the result labelled with the line it lies on), and its exact gradient: moving a
    /// line outward by δ along its normal adds ∫ δ dl over the piece's edge on it, and
    /// turning the frame by δθ about the pad centre moves a point of a side by −t δθ
    /// across it (u by −t) and a point of an end by u δθ (t by u).
    fn clipped_coverage(&self, t: f64, u: f64) -> Coverage {
        let m = &self.model;
        let (ca, sa) = (self.frame_axis_cos_sin().0, self.frame_axis_cos_sin().1);
        let half = 0.5 * PAD_PITCH_MM;
        // The square's corners in axis coordinates, counter-clockwise (the pad frame's
        // x and y axes map to (cos θ, −sin θ) and (sin θ, cos θ) in (t, u)).
        let corner = |dx: f64, dy: f64| (t + dx * ca + dy * sa, u - dx * sa + dy * ca);
        // On the stack: a convex polygon clipped by a half-plane gains at most one
        // vertex, so the square clipped by four has at most eight (this runs for the
        // corner taxels of every fit iteration, where a heap polygon per plane was a
        // third of the grey fit's time).
        let mut poly = ClipPolygon::default();
        for p in [
            corner(-half, -half),
            corner(half, -half),
            corner(half, half),
            corner(-half, half),
        ] {
            poly.push((p, None));
        }
        // Half-planes as (label, inside(t, u) ≥ 0 as a·t + b·u + c).
        let hw = 0.5 * m.width;
        let planes = [
            Some((SIDE_HI, [0.0, -1.0, m.offset + hw])),
            Some((SIDE_LO, [0.0, 1.0, -(m.offset - hw)])),
            m.lo.map(|lo| (END_LO, [1.0, 0.0, -lo])),
            m.hi.map(|hi| (END_HI, [-1.0, 0.0, hi])),
        ];
        for (label, [a, b, c]) in planes.into_iter().flatten() {
            let side = |q: (f64, f64)| a * q.0 + b * q.1 + c;
            let mut out = ClipPolygon::default();
            let vertices = poly.vertices();
            for i in 0..vertices.len() {
                let (p, l) = vertices[i];
                let q = vertices[(i + 1) % vertices.len()].0;
                let (sp, sq) = (side(p), side(q));
                let cross = || {
                    let k = sp / (sp - sq);
                    (p.0 + k * (q.0 - p.0), p.1 + k * (q.1 - p.1))
                };
                if sp >= 0.0 {
                    out.push((p, l));
                    if sq < 0.0 {
                        out.push((cross(), Some(label)));
                    }
                } else if sq >= 0.0 {
                    out.push((cross(), l));
                }
            }
            poly = out;
            if poly.vertices().is_empty() {
                break;
            }
        }
        let poly = poly.vertices();
        let area = PAD_PITCH_MM * PAD_PITCH_MM;
        let mut twice = 0.0;
        let mut gradient = [0.0; PARAMETERS];
        for i in 0..poly.len() {
            let (p, label) = poly[i];
            let q = poly[(i + 1) % poly.len()].0;
            twice += p.0 * q.1 - q.0 * p.1;
            let Some(label) = label else { continue };
            let length = ((q.0 - p.0).powi(2) + (q.1 - p.1).powi(2)).sqrt() / area;
            let (tm, um) = (0.5 * (p.0 + q.0), 0.5 * (p.1 + q.1));
            match label {
                SIDE_HI => {
                    gradient[ANGLE] += length * tm;
                    gradient[OFFSET] += length;
                    gradient[WIDTH] += 0.5 * length;
                }
                SIDE_LO => {
                    gradient[ANGLE] -= length * tm;
                    gradient[OFFSET] -= length;
                    gradient[WIDTH] += 0.5 * length;
                }
                END_LO => {
                    gradient[ANGLE] += length * um;
                    gradient[LO] -= length;
                }
                _ => {
                    gradient[ANGLE] -= length * um;
                    gradient[HI] += length;
                }
            }
        }
        Coverage {
            value: (0.5 * twice.abs() / area).clamp(0.0, 1.0),
            gradient,
        }
    }

    fn frame_axis_cos_sin(&self) -> (f64, f64) {
        let (s, c) = self.model.axis_angle.sin_cos();
        (c, s)
    }
}

/// A vertex of the clipped square in axis coordinates (t, u), with the label of the
/// line the edge from it lies on (`None`: the square's own edge).
type ClipVertex = ((f64, f64), Option<usize>);

/// The square clipped by up to four half-planes: at most eight vertices.
#[derive(Clone, Copy, Default)]
struct ClipPolygon {
    vertices: [ClipVertex; 8],
    len: usize,
}

impl ClipPolygon {
    /// Append a vertex (a ninth cannot occur: see [`CoverageEvaluator::clipped_coverage`];
    /// it would be dropped, not overrun the array).
    fn push(&mut self, vertex: ClipVertex) {
        if let Some(slot) = self.vertices.get_mut(self.len) {
            *slot = vertex;
            self.len += 1;
        }
    }

    fn vertices(&self) -> &[ClipVertex] {
        &self.vertices[..self.len]
    }
}

/// Labels of the footprint's lines in the clipped square.
const SIDE_HI: usize = 0;
const SIDE_LO: usize = 1;
const END_LO: usize = 2;
const END_HI: usize = 3;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Vec2, clip_to_box};
    use crate::tactile::footprint::{Footprint, polygon_area_centroid};
    use crate::tactile::image::taxel_centre;

    /// The covered share by clipping the footprint's polygon to the taxel square (the
    /// shoelace area): an independent reference for the closed form.
    fn clipped_share(f: &Footprint, r: usize, c: usize) -> f64 {
        let p = PAD_PITCH_MM;
        let (x0, y0) = (c as f64 * p, r as f64 * p);
        let piece = clip_to_box(&f.polygon(), x0, x0 + p, y0, y0 + p);
        polygon_area_centroid(&piece).map_or(0.0, |(a, _)| a / (p * p))
    }

    fn model_of(f: &Footprint) -> CoverageModel {
        CoverageModel {
            axis_angle: f.axis_angle,
            offset: f.offset,
            width: f.width,
            lo: f.lo,
            hi: f.hi,
        }
    }

    #[test]
    fn strip_coverage_is_exact_and_ends_exact_off_the_corners() {
        // Shares are exact to rounding (1e-12) on every taxel, corners included.
        for (k, deg) in [0.0, 7.3, 26.565, 45.0, -63.0, 89.9, 90.0]
            .iter()
            .enumerate()
        {
            let f = Footprint {
                axis_angle: f64::to_radians(*deg),
                offset: 0.37 * k as f64 - 1.0,
                width: 4.0 + 0.3 * k as f64,
                lo: Some(-9.1),
                hi: (k % 2 == 0).then_some(12.4),
            };
            let eval = CoverageEvaluator::new(model_of(&f), f.axis_frame());
            let strip_only = Footprint {
                lo: None,
                hi: None,
                ..f
            };
            let strip_eval = CoverageEvaluator::new(model_of(&strip_only), f.axis_frame());
            for r in 0..44 {
                for c in 0..44 {
                    let centre = taxel_centre(r, c);
                    let got = eval.coverage(centre).value;
                    let want = clipped_share(&f, r, c);
                    let strip = strip_eval.coverage(centre).value;
                    let strip_want = clipped_share(&strip_only, r, c);
                    assert!((strip - strip_want).abs() < 1e-12, "{deg} {r} {c}");
                    assert!((got - want).abs() < 1e-12, "{deg} {r} {c} {got} {want}");
                }
            }
        }
    }

    #[test]
    fn gradients_match_central_differences() {
        let model = CoverageModel {
            axis_angle: 0.41,
            offset: 1.3,
            width: 5.1,
            lo: Some(-6.0),
            hi: Some(8.5),
        };
        let frame = |m: &CoverageModel| m.footprint().axis_frame();
        let value = |m: CoverageModel, p: Vec2| CoverageEvaluator::new(m, frame(&m)).coverage(p);
        let h = 1e-6;
        let mut checked = 0;
        for r in 10..34 {
            for c in 10..34 {
                let p = taxel_centre(r, c);
                let g = value(model, p);
                if g.value <= 0.0 || g.value >= 1.0 {
                    continue;
                }
                let bump = |k: usize, d: f64| {
                    let mut m = model;
                    match k {
                        ANGLE => m.axis_angle += d,
                        OFFSET => m.offset += d,
                        WIDTH => m.width += d,
                        LO => m.lo = m.lo.map(|v| v + d),
                        _ => m.hi = m.hi.map(|v| v + d),
                    }
                    value(m, p).value
                };
                for k in 0..PARAMETERS {
                    let fd = (bump(k, h) - bump(k, -h)) / (2.0 * h);
                    // Central differences of a C¹ piecewise quadratic: error O(h) at a
                    // kink of the second derivative, ≤ 1e-5 here.
                    assert!((fd - g.gradient[k]).abs() < 1e-5, "{r} {c} {k} {fd} {g:?}");
                }
                checked += 1;
            }
        }
        assert!(checked >= 30, "{checked}");
    }
}
