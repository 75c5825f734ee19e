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
//! V > 0, reached from the given footprint (the moments', or the model fit's) by a
//! golden-section search on the tightest interval, bracketed outwards from there and
//! integrated by the midpoint rule; the positions are then the middles of their intervals
//! at θ̄. On a noisy frame no footprint reproduces every taxel; then, from the model fit,
//! the taxels it misclassifies are left out ([`Reproduce::AllElseExplained`]), so the
//! preimage is never empty at the fit.

use crate::geometry::Vec2;

use super::footprint::Footprint;
use super::hull::{Taxel, hull_of_raster_ordered_into};
use super::image::{
    ContactImage, PAD_PITCH_MM, band_radius, boundary_band, pad_centre, set_taxels, taxel_centre,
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
    /// The taxel (row, column).
    taxel: (usize, usize),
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

/// A prior on the footprint's width: uniform over [centre − tolerance, centre +
/// tolerance] (mm). A tolerance of zero holds the width at `centre`.
///
/// A width told or learned is never exact (a peg's manufacturing tolerance; a learned
/// width's own sampling error), and near an axis the preimage is long and thin, its
/// width changing fast along it: there a width held exactly but a few hundredths of a
/// millimetre off selects a slice of the preimage a few tenths of a degree from the
/// truth. Over the range, the slice at θ is the part of the (b₊, b₋) box in the band
/// w − δ ≤ b₊ − b₋ ≤ w + δ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WidthPrior {
    pub centre: f64,
    pub tolerance: f64,
}

impl WidthPrior {
    /// The width held at `width`.
    pub fn exact(width: f64) -> Self {
        Self {
            centre: width,
            tolerance: 0.0,
        }
    }

    fn range(&self) -> (f64, f64) {
        let t = self.tolerance.max(0.0);
        (self.centre - t, self.centre + t)
    }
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
            band: 1.25 * PAD_PITCH_MM,
            bisections: 6,
            nodes: 12,
            max_half_width: 4f64.to_radians(),
        }
    }
}

/// Which taxels the footprints of the preimage must reproduce.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reproduce {
    /// Every taxel near the boundary but the corners: `None` when no footprint near the
    /// given one does (a noisy frame). For a rough footprint, such as the moments'.
    All,
    /// Every such taxel if a footprint near the given one does, else those the given
    /// footprint classifies correctly: for the model fit's footprint, whose
    /// misclassified taxels are the noise.
    AllElseExplained,
    /// Only those the given footprint classifies correctly: for the model fit's
    /// footprint when every taxel was already found irreproducible near its seed.
    Explained,
}

/// A footprint centred in its preimage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Centred {
    /// The footprint at the preimage's mean angle, each position in the middle of its
    /// interval there.
    pub footprint: Footprint,
    /// The standard deviation of the angle over the preimage (rad): the posterior spread
    /// of the axis angle under a uniform prior, how well the frame pins it.
    pub angle_spread: f64,
    /// Whether the preimage reproduces every taxel near the boundary but the corners
    /// (else only those the given footprint explained, [`Reproduce::AllElseExplained`]).
    pub reproduces_all: bool,
}

/// The footprint moved to the centroid of its preimage, or `None` if that preimage is
/// empty near `fit` (then `fit` stands).
pub fn centre_in_preimage(
    image: &ContactImage,
    fit: &Footprint,
    known_width: Option<WidthPrior>,
    reproduce: Reproduce,
    config: &PreimageConfig,
) -> Option<Centred> {
    let (constraints, explained) = constraints_near(image, fit, config.band);
    let consistent = || {
        Grouped::of(
            constraints
                .iter()
                .zip(&explained)
                .filter(|(_, e)| **e)
                .map(|(c, _)| c),
        )
    };
    let volume_of = |cs: &Grouped, theta: f64| slice_volume(&cs.slice_at(theta, fit), known_width);
    let margin_of = |cs: &Grouped, theta: f64| slice_margin(&cs.slice_at(theta, fit), known_width);
    // Every taxel first (a clean frame's preimage holds the truth, maybe not the fit);
    // then, if no angle near the fit reproduces them all (noise), those the fit explains.
    let exact = (reproduce != Reproduce::Explained)
        .then(|| {
            let all = Grouped::of(constraints.iter());
            let theta = feasible_angle_near(&|t| margin_of(&all, t), fit.axis_angle, config)?;
            Some((all, theta))
        })
        .flatten();
    let (constraints, theta0, reproduces_all) = match exact {
        Some((all, theta)) => (all, theta, true),
        None if reproduce != Reproduce::All => {
            // The taxels `fit` explains are reproduced by `fit` itself, so with the width
            // free the slice at its angle is not empty; with a known width other than
            // `fit`'s it may be, and the feasible angle is searched for as above.
            let consistent = consistent();
            let theta =
                feasible_angle_near(&|t| margin_of(&consistent, t), fit.axis_angle, config)?;
            (consistent, theta, false)
        }
        None => return None,
    };
    let volume = |theta: f64| volume_of(&constraints, theta);
    let a = bracket_end(&volume, theta0, -1.0, config);
    let b = bracket_end(&volume, theta0, 1.0, config);
    let h = (b - a) / config.nodes as f64;
    // Moments of V about θ0 (the angles differ from it by degrees at most, so the
    // variance loses no precision).
    let (mut mass, mut first, mut second) = (0.0, 0.0, 0.0);
    for k in 0..config.nodes {
        let offset = a + (k as f64 + 0.5) * h - theta0;
        let v = volume(theta0 + offset);
        mass += v;
        first += v * offset;
        second += v * offset * offset;
    }
    let (mean, variance) = if mass > 0.0 {
        let mean = first / mass;
        (mean, (second / mass - mean * mean).max(0.0))
    } else {
        (0.0, 0.0)
    };
    let theta = theta0 + mean;
    Some(Centred {
        footprint: footprint_at(&constraints.slice_at(theta, fit), theta, fit, known_width),
        angle_spread: variance.sqrt(),
        reproduces_all,
    })
}

/// The taxels within `band` of the fitted boundary but for its corners, each assigned to
/// the side or end that binds it, and whether the fit classifies each correctly.
fn constraints_near(
    image: &ContactImage,
    fit: &Footprint,
    band: f64,
) -> (Vec<Constraint>, Vec<bool>) {
    let frame = fit.axis_frame();
    let (mut out, mut explained) = (Vec::with_capacity(256), Vec::with_capacity(256));
    let rows = image.row_masks();
    let radius = band_radius(band);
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
        let near_end = fit.lo.is_some_and(|lo| (t - lo).abs() < CORNER_RADIUS)
            || fit.hi.is_some_and(|hi| (hi - t).abs() < CORNER_RADIUS);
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
                taxel: (r, c),
                on,
                group,
            });
            explained.push((d > 0.0) == on);
        }
    }
    (out, explained)
}

/// The constraints' taxel positions sorted by what they bound: for each parameter, the
/// taxels bounding it from below and from above, reduced to their convex hull.
///
/// A slice's interval ends are the max and min of a linear function (the coordinate
/// across or along the axis at θ) over a list, i.e. the list's support function, which
/// only the vertices of its convex hull can attain. So each list is cut to its hull
/// once ([`super::hull`], on the integer taxel indices, where the hull is the
/// same as in millimetres) and each of the ~50 slices per frame takes its max and min
/// over a handful of vertices, not over the whole band.
struct Grouped {
    /// The hull vertices (mm, from the pad centre) of every list, list k (indexed by
    /// `2·group + from_above`) at `vertices[starts[k]..starts[k + 1]]`: one allocation,
    /// not sixteen.
    vertices: Vec<Vec2>,
    starts: [usize; 9],
}

impl Grouped {
    fn of<'a>(constraints: impl Iterator<Item = &'a Constraint>) -> Self {
        let keyed: Vec<(usize, Taxel)> = constraints
            .map(|c| {
                // Inside means v < b₊, v > b₋, t > lo, t < hi: an inside-below value
                // under an on taxel bounds its parameter from below.
                let (index, inside_below) = match c.group {
                    Group::Upper => (0, true),
                    Group::Lower => (1, false),
                    Group::Lo => (2, false),
                    Group::Hi => (3, true),
                };
                let from_above = usize::from(c.on != inside_below);
                (2 * index + from_above, (c.taxel.0 as i32, c.taxel.1 as i32))
            })
            .collect();
        // A counting sort by list, stable, so each list keeps the raster order.
        let mut bounds = [0usize; 9];
        for &(k, _) in &keyed {
            bounds[k + 1] += 1;
        }
        for k in 0..8 {
            bounds[k + 1] += bounds[k];
        }
        let mut next = bounds;
        let mut sorted = vec![(0, 0); keyed.len()];
        for &(k, taxel) in &keyed {
            sorted[next[k]] = taxel;
            next[k] += 1;
        }
        let origin = pad_centre();
        let (mut vertices, mut starts) = (Vec::with_capacity(64), [0usize; 9]);
        let mut hull = Vec::with_capacity(keyed.len() + 1);
        for k in 0..8 {
            hull_of_raster_ordered_into(&sorted[bounds[k]..bounds[k + 1]], &mut hull);
            vertices.extend(
                hull.iter()
                    .map(|&(r, c)| taxel_centre(r as usize, c as usize) - origin),
            );
            starts[k + 1] = vertices.len();
        }
        Self { vertices, starts }
    }

    fn list(&self, k: usize) -> &[Vec2] {
        &self.vertices[self.starts[k]..self.starts[k + 1]]
    }

    fn slice_at(&self, theta: f64, fit: &Footprint) -> Slice {
        let (sin, cos) = theta.sin_cos();
        // v (across the axis) and t (along it) are projections on these directions.
        let (across, along) = ((-sin, cos), (cos, sin));
        let project = |p: &Vec2, (dx, dy): (f64, f64)| p.x * dx + p.y * dy;
        let interval = |k: usize, direction: (f64, f64)| {
            let (below, above) = (self.list(2 * k), self.list(2 * k + 1));
            let low = below
                .iter()
                .fold(f64::NEG_INFINITY, |m, p| m.max(project(p, direction)));
            let high = above
                .iter()
                .fold(f64::INFINITY, |m, p| m.min(project(p, direction)));
            (low, high)
        };
        let absent = (0.0, 1.0);
        Slice {
            upper: interval(0, across),
            lower: interval(1, across),
            lo: fit.lo.map_or(absent, |_| interval(2, along)),
            hi: fit.hi.map_or(absent, |_| interval(3, along)),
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

/// An interval with an unbounded end given the length [`length`] takes for it.
fn bounded(i: (f64, f64)) -> (f64, f64) {
    match (i.0.is_finite(), i.1.is_finite()) {
        (true, true) => i,
        (true, false) => (i.0, i.0 + 2.0 * PAD_PITCH_MM),
        (false, true) => (i.1 - 2.0 * PAD_PITCH_MM, i.1),
        (false, false) => (0.0, 2.0 * PAD_PITCH_MM),
    }
}

/// Area of {(x, y) ∈ X × Y : y ≥ x − c}: the integral over x of the length of Y above
/// x − c, with Q(z) = max(z, 0)²/2 the antiderivative of the ramp.
fn area_above_diagonal(x: (f64, f64), y: (f64, f64), c: f64) -> f64 {
    let q = |z: f64| 0.5 * z.max(0.0).powi(2);
    q(y.1 - x.0 + c) - q(y.1 - x.1 + c) - q(y.0 - x.0 + c) + q(y.0 - x.1 + c)
}

/// The measure of the sides' positions at one angle: the box's area with the width
/// free; with a width prior, the length of b₋'s feasible interval at the width held, or
/// the box's area in the prior's band (divided by the band's width, so that the two
/// agree as the tolerance goes to zero).
fn sides_measure(s: &Slice, known_width: Option<WidthPrior>) -> f64 {
    match known_width {
        None => length(s.upper) * length(s.lower),
        Some(w) if w.tolerance <= 0.0 => length((
            s.lower.0.max(s.upper.0 - w.centre),
            s.lower.1.min(s.upper.1 - w.centre),
        )),
        Some(w) => {
            if length(s.upper) <= 0.0 || length(s.lower) <= 0.0 {
                return 0.0;
            }
            let (upper, lower) = (bounded(s.upper), bounded(s.lower));
            let (narrow, wide) = w.range();
            let band =
                area_above_diagonal(upper, lower, wide) - area_above_diagonal(upper, lower, narrow);
            (band / (wide - narrow)).max(0.0)
        }
    }
}

fn slice_volume(s: &Slice, known_width: Option<WidthPrior>) -> f64 {
    sides_measure(s, known_width) * length(s.lo) * length(s.hi)
}

/// The length of the tightest feasible interval of a slice, negative where the slice is
/// empty: V > 0 exactly where this is positive. An absent end, or a parameter with no
/// bound on one side, does not bind. With a width prior, the widths b₊ − b₋ the box
/// allows must meet the prior's range.
fn slice_margin(s: &Slice, known_width: Option<WidthPrior>) -> f64 {
    let length = |i: (f64, f64)| {
        let l = i.1 - i.0;
        if l.is_nan() { f64::INFINITY } else { l }
    };
    let sides = match known_width {
        Some(w) if w.tolerance <= 0.0 => length((
            s.lower.0.max(s.upper.0 - w.centre),
            s.lower.1.min(s.upper.1 - w.centre),
        )),
        Some(w) => {
            let (narrow, wide) = w.range();
            let widths = (
                (s.upper.0 - s.lower.1).max(narrow),
                (s.upper.1 - s.lower.0).min(wide),
            );
            length(widths).min(length(s.upper)).min(length(s.lower))
        }
        None => length(s.upper).min(length(s.lower)),
    };
    sides.min(length(s.lo)).min(length(s.hi))
}

/// An angle within `max_half_width` of `theta0` where the slice is not empty, if any.
///
/// Each interval end is a max or min of sinusoids r cos(θ − φ), nearly linear over a
/// few degrees, so the tightest interval's length (`margin`) is nearly concave in θ:
/// a golden-section search for its maximum reaches the feasible set, when there is
/// one, in a few dozen evaluations (it stops at the first feasible angle), where a scan
/// at the set's own width (a few hundredths of a degree) took hundreds.
fn feasible_angle_near(
    margin: &impl Fn(f64) -> f64,
    theta0: f64,
    config: &PreimageConfig,
) -> Option<f64> {
    if margin(theta0) > 0.0 {
        return Some(theta0);
    }
    const INVERSE_PHI: f64 = 0.618_033_988_749_895;
    let (mut a, mut b) = (
        theta0 - config.max_half_width,
        theta0 + config.max_half_width,
    );
    let mut c = b - INVERSE_PHI * (b - a);
    let mut d = a + INVERSE_PHI * (b - a);
    let (mut mc, mut md) = (margin(c), margin(d));
    // 0.618³⁰ of an 8° window is below 1e-5°.
    for _ in 0..30 {
        if mc > 0.0 {
            return Some(c);
        }
        if md > 0.0 {
            return Some(d);
        }
        if mc > md {
            (b, d, md) = (d, c, mc);
            c = b - INVERSE_PHI * (b - a);
            mc = margin(c);
        } else {
            (a, c, mc) = (c, d, md);
            d = a + INVERSE_PHI * (b - a);
            md = margin(d);
        }
    }
    None
}

/// The last angle from `theta0` in `direction` with V > 0 (to the bisection's precision).
fn bracket_end(
    volume: &impl Fn(f64) -> f64,
    theta0: f64,
    direction: f64,
    config: &PreimageConfig,
) -> f64 {
    let mut inside = 0.0;
    let mut step = 0.01f64.to_radians();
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
///
/// With a width prior the width is the free middles' width brought into the prior's
/// range and the widths the slice allows, and the sides are then placed as for that
/// width held.
fn footprint_at(
    s: &Slice,
    theta: f64,
    fit: &Footprint,
    known_width: Option<WidthPrior>,
) -> Footprint {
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
        Some(prior) => {
            let (narrow, wide) = prior.range();
            let free = mid(s.upper, fit.offset + half) - mid(s.lower, fit.offset - half);
            let least = (s.upper.0 - s.lower.1).max(narrow);
            let most = (s.upper.1 - s.lower.0).min(wide);
            let w = if least <= most {
                free.clamp(least, most)
            } else {
                prior.centre
            };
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
            let centred = centre_in_preimage(
                &img,
                &rough,
                None,
                Reproduce::AllElseExplained,
                &PreimageConfig::default(),
            )
            .unwrap();
            assert!(centred.reproduces_all, "a clean strip");
            let (spread, centred) = (centred.angle_spread, centred.footprint);
            let err = axis_angle_difference(centred.axis_angle, angle).to_degrees();
            assert!(err.abs() < tolerance, "{deg}°: {err}");
            // The truth lies in the preimage, within a few of its spreads of the mean.
            assert!(
                err.abs().to_radians() <= 3.0 * spread + 1e-4,
                "{deg}°: {err}° with a spread of {:.3}°",
                spread.to_degrees()
            );
            let reproduced = ContactImage::from_fn(|r, c| {
                let (_, v) = centred.axis_coordinates(taxel_centre(r, c));
                (v - centred.offset).abs() < 0.5 * centred.width
            });
            let differ = (reproduced.bits().into_iter().zip(img.bits()))
                .filter(|(a, b)| a != b)
                .count();
            assert!(differ <= 1, "{deg}°: {differ} taxels differ");
        }
    }
}
