//! The model-based fit: the peg's footprint (two parallel long sides a width apart, and
//! its ends where they are on the pad) fitted jointly to the taxels near its boundary.
//!
//! Thresholding a taxel at half coverage is, for a straight edge crossing it, exactly
//! sampling the footprint at the taxel's centre (a line through a square's centre halves
//! it). So a bit image is the footprint sampled on the taxel grid, and the footprint's
//! parameters are constrained by every taxel near its boundary: on taxels must be inside,
//! off taxels outside. We fit those constraints softly, by minimising the logistic loss
//! Σ log(1 + exp(−y_i d_i / τ)) over the taxels near the boundary, with y_i = ±1 the bit,
//! d_i the signed distance of the taxel centre inside the footprint (the rectangle's
//! min(w/2 − |u − offset|, t − lo, hi − t)) and τ a softness of a fraction of a pitch.
//! As τ → 0 this tends to the maximum-margin footprint; at a finite τ it takes the middle
//! of the set of footprints that reproduce the image, and a flipped taxel costs only in
//! proportion to how far it is from the edge. The minimisation is Gauss–Newton with a
//! step limit and step halving, seeded by the Hough pairing or the moments.
//!
//! Fitting both long sides at once with a shared direction doubles the slope information
//! of one edge, and the parallel constraint is what carries the angle when each edge on
//! its own is nearly axis-aligned (a digital edge at slope below 1/length has a single
//! step and says little about its own slope). Taxels off the pad do not exist and so
//! constrain nothing: clipping by the pad border does not bias the fit.

use nalgebra::{SMatrix, SVector};

use crate::geometry::Vec2;

use super::footprint::Footprint;
use super::image::{
    ContactImage, PAD_PITCH_MM, PAD_TAXELS, band_radius, boundary_band, dilate, set_taxels,
    taxel_centre,
};

type Params = SVector<f64, 5>;
type Hessian = SMatrix<f64, 5, 5>;

const THETA: usize = 0;
const OFFSET: usize = 1;
const WIDTH: usize = 2;
const LO: usize = 3;
const HI: usize = 4;

/// Softness, band and iteration limits of the fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StripFitConfig {
    /// Softness τ of the logistic loss (mm).
    pub softness: f64,
    /// Taxels with |d| beyond this (mm) at the seed are left out (their loss is nil).
    pub band: f64,
    /// Iteration limit.
    pub max_iterations: usize,
    /// Convergence: the angle step (rad) below which the fit stops.
    pub angle_tolerance: f64,
}

impl Default for StripFitConfig {
    fn default() -> Self {
        Self {
            softness: 0.3 * PAD_PITCH_MM,
            band: 2.0 * PAD_PITCH_MM,
            max_iterations: 12,
            // 0.006°: the preimage centring moves the angle afterwards anyway.
            angle_tolerance: 1e-4,
        }
    }
}

/// The fitted footprint and how well it explains the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StripFit {
    pub footprint: Footprint,
    /// Gauss–Newton iterations taken.
    pub iterations: usize,
    /// Whether the angle step fell below the tolerance.
    pub converged: bool,
    /// Taxels within a pitch of the fitted boundary.
    pub boundary_taxels: usize,
    /// Taxels the fitted footprint classifies differently from the image.
    pub misclassified: usize,
    /// √(H⁻¹)_θθ of the loss at the optimum (rad): a relative measure of how well the
    /// boundary pins the angle, not a calibrated standard deviation.
    pub angle_spread: f64,
}

/// A taxel in the fit: centre relative to the pad centre, and its label ±1.
#[derive(Debug, Clone, Copy)]
struct Sample {
    p: Vec2,
    y: f64,
}

/// The same footprint with an end at each extreme of the contact taxels along its axis
/// where the pad shows the peg stopping: an off taxel inside the footprint's strip
/// (|u − offset| < w/2) within two pitches beyond the extreme. An end the pad border
/// clips only in part still has such taxels beside the border, so it is seen and fitted;
/// an end wholly off the pad has none and stays absent (the peg runs on past the border).
pub fn with_visible_ends(image: &ContactImage, footprint: &Footprint) -> Footprint {
    let (mut t_min, mut t_max) = (f64::INFINITY, f64::NEG_INFINITY);
    let frame = footprint.axis_frame();
    let rows = image.row_masks();
    // t is linear in the column along a row, so a row's extremes are at its first and
    // last contact taxel: two per row, not every contact taxel.
    for (r, &m) in rows.iter().enumerate().filter(|(_, m)| **m != 0) {
        for c in [m.trailing_zeros(), 63 - m.leading_zeros()] {
            let (t, _) = frame.coordinates(taxel_centre(r, c as usize));
            t_min = t_min.min(t);
            t_max = t_max.max(t);
        }
    }
    if !t_min.is_finite() {
        return Footprint {
            lo: None,
            hi: None,
            ..*footprint
        };
    }
    // The end's off taxels lie within three taxels of the patch's last row across it.
    let reach = 2.0 * PAD_PITCH_MM;
    // The off taxels of the boundary band: an off taxel is near an off taxel (itself),
    // so only the dilation of the on taxels is needed.
    let near_on = dilate(&rows, 3);
    let off_near: [u64; PAD_TAXELS] = std::array::from_fn(|r| near_on[r] & !rows[r]);
    let (mut stops_lo, mut stops_hi) = (false, false);
    for (r, c) in set_taxels(&off_near) {
        let (t, u) = frame.coordinates(taxel_centre(r, c));
        if (u - footprint.offset).abs() < 0.5 * footprint.width {
            stops_lo |= t < t_min && t >= t_min - reach;
            stops_hi |= t > t_max && t <= t_max + reach;
            // Both ends seen: no further taxel can change either.
            if stops_lo && stops_hi {
                break;
            }
        }
    }
    let half = 0.5 * PAD_PITCH_MM;
    Footprint {
        lo: stops_lo.then_some(t_min - half),
        hi: stops_hi.then_some(t_max + half),
        ..*footprint
    }
}

/// Fit the footprint to the image from `seed` (whose present ends are fitted, absent ones
/// stay absent); the width is held at `known_width` when given. `None` when no taxel
/// lies near the seed's boundary.
pub fn fit_strip(
    image: &ContactImage,
    seed: &Footprint,
    known_width: Option<f64>,
    config: &StripFitConfig,
) -> Option<StripFit> {
    let mut beta = to_params(seed, known_width);
    let active = [
        true,
        true,
        known_width.is_none(),
        seed.lo.is_some(),
        seed.hi.is_some(),
    ];
    let samples = samples_near_boundary(image, seed, config.band);
    if samples.is_empty() {
        return None;
    }
    let tau = config.softness;
    let mut step_scale = 1.0;
    let (mut g, mut h) = gradient_hessian(&samples, &beta, seed, tau);
    let (mut iterations, mut converged) = (0, false);
    while iterations < config.max_iterations {
        iterations += 1;
        let step = newton_step(&g, &h, &active) * step_scale;
        let trial = beta + step;
        let (tg, th) = gradient_hessian(&samples, &trial, seed, tau);
        // The step is a descent direction (H is positive definite); where the loss is
        // still falling along it at the trial point, the loss, convex along the step
        // near the optimum, is lower there. This derivative test needs no loss value,
        // so no logarithm per taxel and iteration (it was a fifth of the pose's time).
        if step.dot(&tg) <= 0.0 {
            beta = trial;
            (g, h) = (tg, th);
            step_scale = (step_scale * 2.0).min(1.0);
            if step[THETA].abs() < config.angle_tolerance {
                converged = true;
                break;
            }
        } else {
            step_scale *= 0.5;
            if step_scale < 1e-4 {
                converged = true;
                break;
            }
        }
    }
    let footprint = from_params(&beta, seed);
    let (boundary_taxels, misclassified) = classification(&samples, &beta, seed);
    Some(StripFit {
        footprint,
        iterations,
        converged,
        boundary_taxels,
        misclassified,
        angle_spread: angle_spread(&h, &active),
    })
}

fn to_params(seed: &Footprint, known_width: Option<f64>) -> Params {
    Params::from([
        seed.axis_angle,
        seed.offset,
        known_width.unwrap_or(seed.width),
        seed.lo.unwrap_or(0.0),
        seed.hi.unwrap_or(0.0),
    ])
}

fn from_params(beta: &Params, seed: &Footprint) -> Footprint {
    Footprint {
        axis_angle: beta[THETA],
        offset: beta[OFFSET],
        width: beta[WIDTH].abs(),
        lo: seed.lo.map(|_| beta[LO]),
        hi: seed.hi.map(|_| beta[HI]),
    }
}

/// The taxels within `band` of the seed footprint's boundary (searched in the image's
/// boundary band: a seed within a pitch of the patch has its band inside it).
fn samples_near_boundary(image: &ContactImage, seed: &Footprint, band: f64) -> Vec<Sample> {
    let beta = to_params(seed, None);
    let sin_cos = beta[THETA].sin_cos();
    let origin = super::image::pad_centre();
    let rows = image.row_masks();
    let radius = band_radius(band);
    set_taxels(&boundary_band(&rows, radius))
        .map(|(r, c)| Sample {
            p: taxel_centre(r, c) - origin,
            y: if rows[r] >> c & 1 == 1 { 1.0 } else { -1.0 },
        })
        .filter(|s| inside_distance(s.p, &beta, sin_cos, seed).0.abs() <= band)
        .collect()
}

/// The signed distance d of `p` inside the footprint and its gradient ∂d/∂β, with
/// `(s, c)` the sine and cosine of β_θ.
#[inline]
fn inside_distance(p: Vec2, beta: &Params, (s, c): (f64, f64), seed: &Footprint) -> (f64, Params) {
    let t = p.x * c + p.y * s;
    let v = -p.x * s + p.y * c;
    let u = v - beta[OFFSET];
    let sign = if u >= 0.0 { 1.0 } else { -1.0 };
    let mut d = 0.5 * beta[WIDTH] - u.abs();
    let mut grad = Params::from([sign * t, sign, 0.5, 0.0, 0.0]);
    if seed.lo.is_some() && t - beta[LO] < d {
        d = t - beta[LO];
        grad = Params::from([v, 0.0, 0.0, -1.0, 0.0]);
    }
    if seed.hi.is_some() && beta[HI] - t < d {
        d = beta[HI] - t;
        grad = Params::from([-v, 0.0, 0.0, 0.0, 1.0]);
    }
    (d, grad)
}

/// The gradient of the logistic loss and its Gauss–Newton Hessian at β.
///
/// Each taxel's ∂d/∂β has at most three non-zero entries (θ, offset and width for a
/// side; θ and its end for an end), so the Hessian is accumulated entry by entry from
/// those, not as 25-entry outer products: the per-taxel work is a third.
fn gradient_hessian(
    samples: &[Sample],
    beta: &Params,
    seed: &Footprint,
    tau: f64,
) -> (Params, Hessian) {
    let sin_cos = beta[THETA].sin_cos();
    // Sums of the side taxels' and each end's terms.
    let [mut g0, mut g1, mut g2, mut g3, mut g4] = [0.0; 5];
    let [mut h00, mut h01, mut h02, mut h03, mut h04] = [0.0; 5];
    let [mut h11, mut h12, mut h22, mut h33, mut h44] = [0.0; 5];
    for s in samples {
        let (d, j) = inside_distance(s.p, beta, sin_cos, seed);
        let m = s.y * d / tau;
        let e = (-m.abs()).exp();
        // σ(−m) and σ(m)σ(−m), computed without overflow.
        let sig_neg = if m >= 0.0 {
            e / (1.0 + e)
        } else {
            1.0 / (1.0 + e)
        };
        let w = sig_neg * (1.0 - sig_neg) / (tau * tau);
        let gs = sig_neg * s.y / tau;
        let j0 = j[THETA];
        g0 -= j0 * gs;
        h00 += j0 * j0 * w;
        if j[LO] != 0.0 {
            g3 -= j[LO] * gs;
            h03 += j0 * j[LO] * w;
            h33 += w;
        } else if j[HI] != 0.0 {
            g4 -= j[HI] * gs;
            h04 += j0 * j[HI] * w;
            h44 += w;
        } else {
            let (j1, j2) = (j[OFFSET], j[WIDTH]);
            g1 -= j1 * gs;
            g2 -= j2 * gs;
            h01 += j0 * j1 * w;
            h02 += j0 * j2 * w;
            h11 += j1 * j1 * w;
            h12 += j1 * j2 * w;
            h22 += j2 * j2 * w;
        }
    }
    let g = Params::from([g0, g1, g2, g3, g4]);
    let h = Hessian::from_row_slice(&[
        h00, h01, h02, h03, h04, //
        h01, h11, h12, 0.0, 0.0, //
        h02, h12, h22, 0.0, 0.0, //
        h03, 0.0, 0.0, h33, 0.0, //
        h04, 0.0, 0.0, 0.0, h44,
    ]);
    (g, h)
}

/// The damped Gauss–Newton step on the active parameters, limited to a few degrees and
/// a pitch.
fn newton_step(g: &Params, h: &Hessian, active: &[bool; 5]) -> Params {
    let mut hm = *h;
    let mut gm = *g;
    for i in 0..5 {
        if !active[i] {
            hm.row_mut(i).fill(0.0);
            hm.column_mut(i).fill(0.0);
            hm[(i, i)] = 1.0;
            gm[i] = 0.0;
        } else {
            hm[(i, i)] += 1e-9 + 1e-6 * h[(i, i)];
        }
    }
    let mut step = hm.lu().solve(&(-gm)).unwrap_or_else(Params::zeros);
    let limits = [0.05, PAD_PITCH_MM, PAD_PITCH_MM, PAD_PITCH_MM, PAD_PITCH_MM];
    let worst = (0..5)
        .map(|i| step[i].abs() / limits[i])
        .fold(0.0_f64, f64::max);
    if worst > 1.0 {
        step /= worst;
    }
    step
}

/// (taxels within a pitch of the boundary, taxels misclassified).
fn classification(samples: &[Sample], beta: &Params, seed: &Footprint) -> (usize, usize) {
    let (mut near, mut wrong) = (0, 0);
    let sin_cos = beta[THETA].sin_cos();
    for s in samples {
        let (d, _) = inside_distance(s.p, beta, sin_cos, seed);
        near += usize::from(d.abs() <= PAD_PITCH_MM);
        wrong += usize::from(s.y * d < 0.0);
    }
    (near, wrong)
}

fn angle_spread(h: &Hessian, active: &[bool; 5]) -> f64 {
    let mut hm = *h;
    for i in (0..5).filter(|&i| !active[i]) {
        hm.row_mut(i).fill(0.0);
        hm.column_mut(i).fill(0.0);
        hm[(i, i)] = 1.0;
    }
    hm.try_inverse()
        .map_or(f64::INFINITY, |inv| inv[(THETA, THETA)].max(0.0).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tactile::line_fit::axis_angle_difference;

    #[test]
    fn fit_recovers_a_sampled_strip_from_a_rough_seed() {
        let truth = Footprint {
            axis_angle: 0.6,
            offset: 3.1,
            width: 6.35,
            lo: Some(-9.0),
            hi: None,
        };
        let img = ContactImage::from_fn(|r, c| {
            let (t, u) = truth.axis_coordinates(taxel_centre(r, c));
            (u - truth.offset).abs() < 0.5 * truth.width && t > -9.0
        });
        let seed = with_visible_ends(
            &img,
            &Footprint {
                axis_angle: 0.65,
                offset: 2.5,
                width: 5.0,
                lo: None,
                hi: None,
            },
        );
        assert!(seed.lo.is_some() && seed.hi.is_none());
        let fit = fit_strip(&img, &seed, None, &StripFitConfig::default()).unwrap();
        let f = fit.footprint;
        assert!(fit.converged && fit.misclassified <= 2, "{fit:?}");
        assert!(axis_angle_difference(f.axis_angle, 0.6).abs() < 0.1f64.to_radians());
        assert!(
            (f.offset - 3.1).abs() < 0.1 && (f.width - 6.35).abs() < 0.2,
            "{f:?}"
        );
        assert!((f.lo.unwrap() + 9.0).abs() < 0.5);
    }
}
