//! Centring the footprint in its preimage: the posterior-mean angle of all footprints
//! that reproduce the image.
//!
//! A digitised straight edge does not determine its line: every line that separates the
//! on from the off taxel centres reproduces it, and that set of lines (the edge's
//! *preimage*, Dorst and Smeulders 1984) is a small convex region of line parameters. The
//! estimate with the least mean-square error under a uniform prior is the centroid of the
//! preimage, not a least-squares or maximum-margin line, which sit off-centre when the
//! edge is nearly axis-aligned (one step in 44 taxels), where the preimage is long and
//! thin in the slope direction.
//!
//! For the peg's footprint, given the axis angle θ every side and end constrains one
//! parameter (the position of the upper side b₊, of the lower side b₋, of each end) to an
//! interval fixed by its nearest on and off taxels, so the slice of the preimage at θ is a
//! box of volume V(θ) = Π interval lengths (with a known width w, b₋ = b₊ − w and the two
//! side intervals intersect). The posterior mean is θ̄ = ∫ θ V dθ / ∫ V dθ over the θ where
//! V > 0, found by bracketing outwards from the model fit and integrated by the midpoint
//! rule; the positions are then the middles of their intervals at θ̄. Taxels the model fit
//! misclassifies (noise) are left out, so the preimage is never empty at the fit.

use crate::mechanics::geometry::Vec2;

use super::footprint::Footprint;
use super::image::{
    ContactImage, PAD_PITCH_MM, boundary_band, pad_centre, set_taxels, taxel_centre,
};

/// Taxels closer than this (mm) to both a side and an end are corner taxels.
const CORNER_RADIUS: f64 = 0.75 * PAD_PITCH_MM;

/// Which footprint parameter a taxel constrains.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Group {
    Upper,
    Lower,
    Lo,
    Hi,
}

#[derive(Debug, Clone, Copy)]
struct Constraint {
    p: Vec2,
    on: bool,
    group: Group,
}

/// Feasible intervals (low, high) of b₊, b₋, lo, hi at one angle.
#[derive(Debug, Clone, Copy)]
struct Slice {
    upper: (f64, f64),
    lower: (f64, f64),
    lo: (f64, f64),
    hi: (f64, f64),
}

/// Settings of the centring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreimageConfig {
    /// Taxels within this distance (mm) of the fitted boundary constrain the preimage.
    pub band: f64,
    /// Bisection steps for each end of the angle bracket.
    pub bisections: usize,
    /// Midpoint-rule nodes over the bracket.
    pub nodes: usize,
    /// Widest bracket searched on either side of the fit (rad).
    pub max_half_width: f64,
}

impl Default for PreimageConfig {
    fn default() -> Self {
        Self {
            band: 1.5 * PAD_PITCH_MM,
            bisections: 6,
            nodes: 12,
            max_half_width: 4f64.to_radians(),
        }
    }
}

/// The footprint moved to the centroid of its preimage, or `None` if the preimage at the
/// fit is empty (then the fit stands).
pub fn centre_in_preimage(
    image: &ContactImage,
    fit: &Footprint,
    known_width: Option<f64>,
    config: &PreimageConfig,
) -> Option<Footprint> {
    let (constraints, explained) = constraints_near(image, fit, config.band);
    let all = Grouped::of(constraints.iter());
    let consistent = Grouped::of(
        constraints
            .iter()
            .zip(&explained)
            .filter(|(_, e)| **e)
            .map(|(c, _)| c),
    );
    let volume_of = |cs: &Grouped, theta: f64| slice_volume(&cs.slice_at(theta, fit), known_width);
    // Every taxel first (a clean frame's preimage holds the truth, maybe not the fit);
    // then, if no angle near the fit reproduces them all (noise), those the fit explains.
    let (constraints, theta0) =
        match feasible_angle_near(&|t| volume_of(&all, t), fit.axis_angle, config) {
            Some(theta) => (all, theta),
            None if volume_of(&consistent, fit.axis_angle) > 0.0 => (consistent, fit.axis_angle),
            None => return None,
        };
    let volume = |theta: f64| volume_of(&constraints, theta);
    let a = bracket_end(&volume, theta0, -1.0, config);
    let b = bracket_end(&volume, theta0, 1.0, config);
    let h = (b - a) / config.nodes as f64;
    let (mut mass, mut moment) = (0.0, 0.0);
    for k in 0..config.nodes {
        let theta = a + (k as f64 + 0.5) * h;
        let v = volume(theta);
        mass += v;
        moment += v * theta;
    }
    let theta = if mass > 0.0 { moment / mass } else { theta0 };
    Some(footprint_at(
        &constraints.slice_at(theta, fit),
        theta,
        fit,
        known_width,
    ))
}

/// The taxels within `band` of the fitted boundary but for its corners, each assigned to
/// the side or end that binds it, and whether the fit classifies each correctly.
fn constraints_near(
    image: &ContactImage,
    fit: &Footprint,
    band: f64,
) -> (Vec<Constraint>, Vec<bool>) {
    let origin = pad_centre();
    let frame = fit.axis_frame();
    let (mut out, mut explained) = (Vec::new(), Vec::new());
    let rows = image.row_masks();
    let radius = (band / PAD_PITCH_MM).ceil() as usize + 1;
    for (r, c) in set_taxels(&boundary_band(&rows, radius)) {
        let on = rows[r] >> c & 1 == 1;
        let p = taxel_centre(r, c);
        let (t, v) = frame.coordinates(p);
        let u = v - fit.offset;
        let side = 0.5 * fit.width - u.abs();
        let mut d = side;
        let mut group = if u >= 0.0 { Group::Upper } else { Group::Lower };
        // At a corner a taxel is cut by two edges and half coverage is no longer centre
        // sampling: such a taxel constrains no single parameter, so it is left out.
        let near_end = [fit.lo.map(|lo| t - lo), fit.hi.map(|hi| hi - t)]
            .iter()
            .flatten()
            .any(|e| e.abs() < CORNER_RADIUS);
        if near_end && side.abs() < CORNER_RADIUS {
            continue;
        }
        if let Some(lo) = fit.lo.filter(|&lo| t - lo < d) {
            d = t - lo;
            group = Group::Lo;
        }
        if let Some(hi) = fit.hi.filter(|&hi| hi - t < d) {
            d = hi - t;
            group = Group::Hi;
        }
        if d.abs() <= band {
            out.push(Constraint {
                p: p - origin,
                on,
                group,
            });
            explained.push((d > 0.0) == on);
        }
    }
    (out, explained)
}

/// The constraints' taxel positions sorted by what they bound: for each parameter, the
/// taxels bounding it from below and from above. Each slice then takes a plain max and
/// min over short arrays (the volume is evaluated ~50 times per frame).
struct Grouped {
    /// Indexed by `2·group + from_above`.
    lists: [Vec<Vec2>; 8],
}

impl Grouped {
    fn of<'a>(constraints: impl Iterator<Item = &'a Constraint>) -> Self {
        let mut lists: [Vec<Vec2>; 8] = Default::default();
        for c in constraints {
            // Inside means v < b₊, v > b₋, t > lo, t < hi: an inside-below value under
            // an on taxel bounds its parameter from below.
            let (index, inside_below) = match c.group {
                Group::Upper => (0, true),
                Group::Lower => (1, false),
                Group::Lo => (2, false),
                Group::Hi => (3, true),
            };
            let from_above = usize::from(c.on != inside_below);
            lists[2 * index + from_above].push(c.p);
        }
        Self { lists }
    }

    fn slice_at(&self, theta: f64, fit: &Footprint) -> Slice {
        let (sin, cos) = theta.sin_cos();
        let v = |p: &Vec2| -p.x * sin + p.y * cos;
        let t = |p: &Vec2| p.x * cos + p.y * sin;
        let max = |list: &[Vec2], f: &dyn Fn(&Vec2) -> f64| {
            list.iter().map(f).fold(f64::NEG_INFINITY, f64::max)
        };
        let min = |list: &[Vec2], f: &dyn Fn(&Vec2) -> f64| {
            list.iter().map(f).fold(f64::INFINITY, f64::min)
        };
        let l = &self.lists;
        let interval =
            |k: usize, f: &dyn Fn(&Vec2) -> f64| (max(&l[2 * k], f), min(&l[2 * k + 1], f));
        Slice {
            upper: interval(0, &v),
            lower: interval(1, &v),
            lo: if fit.lo.is_some() {
                interval(2, &t)
            } else {
                (0.0, 1.0)
            },
            hi: if fit.hi.is_some() {
                interval(3, &t)
            } else {
                (0.0, 1.0)
            },
        }
    }
}

fn length(i: (f64, f64)) -> f64 {
    let l = i.1 - i.0;
    if l.is_finite() {
        l.max(0.0)
    } else {
        2.0 * PAD_PITCH_MM
    }
}

fn slice_volume(s: &Slice, known_width: Option<f64>) -> f64 {
    let sides = match known_width {
        Some(w) => length((s.lower.0.max(s.upper.0 - w), s.lower.1.min(s.upper.1 - w))),
        None => length(s.upper) * length(s.lower),
    };
    sides * length(s.lo) * length(s.hi)
}

/// An angle with V > 0 near `theta0`: `theta0` itself, else the nearest on a fine scan
/// of ±0.1°, else on a coarse scan of ±`max_half_width`.
fn feasible_angle_near(
    volume: &impl Fn(f64) -> f64,
    theta0: f64,
    config: &PreimageConfig,
) -> Option<f64> {
    let fine = 0.005f64.to_radians();
    let coarse = 0.05f64.to_radians();
    let scan = |step: f64, count: usize| {
        (0..=count)
            .flat_map(move |k| [theta0 + k as f64 * step, theta0 - k as f64 * step])
            .find(|&theta| volume(theta) > 0.0)
    };
    scan(fine, 20).or_else(|| scan(coarse, (config.max_half_width / coarse) as usize))
}

/// The last angle from `theta0` in `direction` with V > 0 (to the bisection's precision).
fn bracket_end(
    volume: &impl Fn(f64) -> f64,
    theta0: f64,
    direction: f64,
    config: &PreimageConfig,
) -> f64 {
    let mut inside = 0.0;
    let mut step = 0.002f64.to_radians();
    let outside = loop {
        let trial = inside + step;
        if trial >= config.max_half_width {
            break config.max_half_width;
        }
        if volume(theta0 + direction * trial) > 0.0 {
            inside = trial;
            step *= 2.0;
        } else {
            break trial;
        }
    };
    let (mut lo, mut hi) = (inside, outside);
    for _ in 0..config.bisections {
        let mid = 0.5 * (lo + hi);
        if volume(theta0 + direction * mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    theta0 + direction * 0.5 * (lo + hi)
}

/// The footprint at angle θ with every position at the middle of its interval.
fn footprint_at(s: &Slice, theta: f64, fit: &Footprint, known_width: Option<f64>) -> Footprint {
    let mid = |i: (f64, f64), fallback: f64| {
        if i.0.is_finite() && i.1.is_finite() && i.1 >= i.0 {
            0.5 * (i.0 + i.1)
        } else if i.0.is_finite() {
            i.0.max(fallback)
        } else if i.1.is_finite() {
            i.1.min(fallback)
        } else {
            fallback
        }
    };
    let half = 0.5 * fit.width;
    let (upper, lower) = match known_width {
        Some(w) => {
            let b = mid(
                (s.lower.0.max(s.upper.0 - w), s.lower.1.min(s.upper.1 - w)),
                fit.offset - 0.5 * w,
            );
            (b + w, b)
        }
        None => (
            mid(s.upper, fit.offset + half),
            mid(s.lower, fit.offset - half),
        ),
    };
    Footprint {
        axis_angle: theta,
        offset: 0.5 * (upper + lower),
        width: upper - lower,
        lo: fit.lo.map(|lo| mid(s.lo, lo)),
        hi: fit.hi.map(|hi| mid(s.hi, hi)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tactile::line_fit::axis_angle_difference;

    /// A strip at `angle` sampled at taxel centres, and the model fit to it.
    fn strip(angle: f64) -> (ContactImage, Footprint) {
        let truth = Footprint {
            axis_angle: angle,
            offset: 1.3,
            width: 4.0,
            lo: None,
            hi: None,
        };
        let img = ContactImage::from_fn(|r, c| {
            let (_, v) = truth.axis_coordinates(taxel_centre(r, c));
            (v - truth.offset).abs() < 0.5 * truth.width
        });
        let rough = Footprint {
            axis_angle: angle + 0.02,
            offset: 1.0,
            ..truth
        };
        let fit = crate::tactile::strip_fit::fit_strip(&img, &rough, None, &Default::default());
        (img, fit.expect("a strip fits").footprint)
    }

    /// Far from the axes an edge of 44 taxels pins its angle to hundredths of a degree;
    /// near an axis an edge without a step pins it only to about ±1/44 rad, and the
    /// centred footprint must still reproduce every taxel.
    #[test]
    fn centring_lands_inside_the_preimage_near_the_truth() {
        for (deg, tolerance) in [(0.7, 1.3), (13.0, 0.05), (44.0, 0.05), (89.3, 1.3)] {
            let angle = f64::to_radians(deg);
            let (img, rough) = strip(angle);
            let centred =
                centre_in_preimage(&img, &rough, None, &PreimageConfig::default()).unwrap();
            let err = axis_angle_difference(centred.axis_angle, angle).to_degrees();
            assert!(err.abs() < tolerance, "{deg}°: {err}");
            let reproduced = ContactImage::from_fn(|r, c| {
                let (_, v) = centred.axis_coordinates(taxel_centre(r, c));
                (v - centred.offset).abs() < 0.5 * centred.width
            });
            let differ = (reproduced.bits().iter().zip(img.bits()))
                .filter(|(a, b)| a != b)
                .count();
            assert!(differ <= 1, "{deg}°: {differ} taxels differ");
        }
    }
}
