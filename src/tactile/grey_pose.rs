//! The pose from grey levels: each taxel's raw level mapped to the share of it the peg
//! covers, and the footprint fitted to those shares with its edges inside the taxels.
//!
//! A binary frame says only on which side of an edge each taxel centre lies; a raw level
//! says how much of the taxel the peg covers, so the edge's position inside the taxel
//! is measured rather than bounded. The steps:
//!
//! 1. **Response.** A level maps to a covered share s = (level − b)/(f − b), linear
//!    between the background level b and the full-contact level f: from the
//!    calibration when one is given ([`GreyConfig::response`]), else from the frame
//!    itself: b is the median level of the off taxels with no on taxel among their 8
//!    neighbours, f the median level of the on taxels whose 8 neighbours (on the pad)
//!    are all on. A taxel whose 8 neighbours' centres lie inside a straight-sided strip
//!    is covered whole (its square reaches at most p·(|cos θ| + |sin θ|)/2 across the
//!    edge, its neighbours' centres at least p·max(|cos θ|, |sin θ|) beyond it), so f
//!    is the full-contact level, not a partial one; the medians ignore the few taxels at
//!    an end or a pad corner where that reasoning does not hold.
//! 2. **Fit.** The footprint (angle, centre-line offset, width unless known, the ends
//!    the binary estimate saw) minimises Σ (c_k(footprint) − s_k)² over the taxels
//!    within two taxels of the binary patch's boundary, c_k the closed-form share of
//!    taxel k the footprint covers ([`super::coverage`]), by Levenberg–Marquardt from
//!    the binary estimate's footprint (equal noise on every level: least squares is the
//!    maximum-likelihood fit). An end the bits do not show may still lie inside the
//!    last taxels (covering less than half of them): it is tried from the patch's
//!    extreme taxel centre along the axis and kept if it lowers the cost by more than 9σ² (a 3σ change for
//!    one parameter, σ² the residual variance without it); an end no level depends on
//!    has left the pad and is dropped. The shares are not clamped to [0, 1], which would bias
//!    the noise at the background and the full level.
//! 3. **Check.** The fit is kept only if it converged, its RMS share residual is at
//!    most [`GreyConfig::max_rms_share`], its width plausible, and it moved the axis and
//!    the centre line less than [`GreyConfig::max_angle_change`] and
//!    [`GreyConfig::max_shift`] from the binary estimate (the binary estimate is within
//!    a pitch of the truth on any frame it explains). Otherwise the binary pose stands.
//!
//! The centre of pressure is the centroid of the fitted footprint clipped to the pad.

use std::ops::RangeInclusive;

use nalgebra::{SMatrix, SVector};

use crate::geometry::Vec2;

use super::cleanup::clean_contact_image;
use super::coverage::{ANGLE, CoverageEvaluator, CoverageModel, HI, LO, PARAMETERS, WIDTH};
use super::footprint::Footprint;
use super::image::{
    ContactImage, PAD_PITCH_MM, PAD_TAXELS, ROW_MASK, boundary_band, dilate, set_taxels,
    taxel_centre,
};
use super::line_fit::{axis_angle_difference, wrap_axis_angle};
use super::pose::{ContactPose, PoseSource};

/// A linear response: the level of an uncovered taxel and of a fully covered one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevelResponse {
    pub background: f64,
    pub full: f64,
}

impl LevelResponse {
    /// The covered share a level says (not clamped: noise spreads both ways).
    #[inline]
    pub fn share(&self, level: u8) -> f64 {
        (f64::from(level) - self.background) / (self.full - self.background)
    }
}

/// Settings of the grey-level fit.
#[derive(Debug, Clone, PartialEq)]
pub struct GreyConfig {
    /// The response from a calibration; `None`: from each frame's own levels.
    pub response: Option<LevelResponse>,
    /// Fewest background and full-contact taxels for the frame's own response.
    pub min_reference_taxels: usize,
    /// Smallest full-minus-background contrast (levels).
    pub min_contrast: f64,
    /// Taxels within this many taxels of the binary boundary enter the fit. Two, not
    /// one: an end inside the pad's last row is found only with the taxels beyond the
    /// patch's extreme (with one, the clipped 4 × 40 centroid was 0.0137 taxel RMS
    /// against 0.0008).
    pub band_radius: usize,
    /// Levenberg–Marquardt iterations at most.
    pub max_iterations: usize,
    /// Largest RMS share residual for the fit to be kept.
    pub max_rms_share: f64,
    /// Largest change of the axis from the binary estimate (rad).
    pub max_angle_change: f64,
    /// Largest move of the centre line from the binary estimate (mm); an end may move
    /// twice as far.
    pub max_shift: f64,
}

impl Default for GreyConfig {
    fn default() -> Self {
        Self {
            response: None,
            min_reference_taxels: 4,
            min_contrast: 8.0,
            band_radius: 2,
            max_iterations: 20,
            max_rms_share: 0.15,
            max_angle_change: 3f64.to_radians(),
            max_shift: PAD_PITCH_MM,
        }
    }
}

/// Why the grey-level fit gave no footprint (the binary pose is then used).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GreyFailure {
    #[error("the frame carries no raw levels")]
    NoLevels,
    #[error("the binary estimate has no footprint to start from")]
    NoSeed,
    #[error("{found} {what} taxels for the response, at least {needed} needed")]
    FewReferenceTaxels {
        what: &'static str,
        found: usize,
        needed: usize,
    },
    #[error("full-contact level {full:.1} is within {min:.1} of the background {background:.1}")]
    NoContrast {
        background: f64,
        full: f64,
        min: f64,
    },
    #[error("too few taxels near the boundary ({0})")]
    FewTaxels(usize),
    #[error("the fit did not converge")]
    NoConvergence,
    #[error("the fit is implausible: {0}")]
    Implausible(&'static str),
}

/// The fitted footprint and how well it explains the levels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GreyFit {
    pub footprint: Footprint,
    pub response: LevelResponse,
    /// RMS of the share residuals.
    pub rms_share: f64,
    /// The angle's standard error (rad): √(σ² (JᵀJ)⁻¹_θθ), σ² the residual variance.
    pub angle_spread: f64,
    /// Taxels in the fit.
    pub taxels: usize,
    pub iterations: usize,
}

/// The response from the frame's own levels (see the module text): the medians of the
/// clear background and of the full-contact interior of the patch `rows`.
pub fn response_from_frame(
    levels: &[u8],
    rows: &[u64; PAD_TAXELS],
    config: &GreyConfig,
) -> Result<LevelResponse, GreyFailure> {
    let off = rows.map(|m| !m & ROW_MASK);
    let near_on = dilate(rows, 1);
    let near_off = dilate(&off, 1);
    let background: [u64; PAD_TAXELS] = std::array::from_fn(|r| off[r] & !near_on[r]);
    let interior: [u64; PAD_TAXELS] = std::array::from_fn(|r| rows[r] & !near_off[r]);
    let median = |mask: &[u64; PAD_TAXELS], what| {
        let mut histogram = [0usize; 256];
        let mut count = 0;
        for (r, c) in set_taxels(mask) {
            histogram[usize::from(levels[r * PAD_TAXELS + c])] += 1;
            count += 1;
        }
        if count < config.min_reference_taxels.max(1) {
            return Err(GreyFailure::FewReferenceTaxels {
                what,
                found: count,
                needed: config.min_reference_taxels.max(1),
            });
        }
        Ok(histogram_median(&histogram, count))
    };
    let background = median(&background, "background")?;
    let full = median(&interior, "full-contact")?;
    if full - background < config.min_contrast {
        return Err(GreyFailure::NoContrast {
            background,
            full,
            min: config.min_contrast,
        });
    }
    Ok(LevelResponse { background, full })
}

/// The median of `count` levels held as a histogram (the mean of the two middle ones
/// for an even count).
fn histogram_median(histogram: &[usize; 256], count: usize) -> f64 {
    let nth = |n: usize| {
        let mut seen = 0;
        for (level, &k) in histogram.iter().enumerate() {
            seen += k;
            if seen > n {
                return level as f64;
            }
        }
        255.0
    };
    0.5 * (nth((count - 1) / 2) + nth(count / 2))
}

/// One evaluation of the least-squares problem at some parameters.
struct Normal {
    cost: f64,
    jtj: SMatrix<f64, PARAMETERS, PARAMETERS>,
    jtr: SVector<f64, PARAMETERS>,
}

/// The cost, JᵀJ and Jᵀr at `model`. A taxel the footprint covers wholly or not at all
/// has a zero gradient ([`CoverageEvaluator::coverage`] tells it from its distances to
/// the lines alone): it adds its residual to the cost and nothing to JᵀJ or Jᵀr, so its
/// products are skipped (adding them added exact zeros).
fn normal_equations(model: &CoverageModel, taxels: &[(Vec2, f64)]) -> Normal {
    let eval = CoverageEvaluator::new(*model, model.footprint().axis_frame());
    // The upper triangle row by row, then Jᵀr, as plain arrays.
    let mut upper = [0.0; PARAMETERS * (PARAMETERS + 1) / 2];
    let mut jtr = [0.0; PARAMETERS];
    let mut cost = 0.0;
    for &(centre, share) in taxels {
        let c = eval.coverage(centre);
        let residual = c.value - share;
        cost += residual * residual;
        let g = c.gradient;
        if g.iter().all(|&v| v == 0.0) {
            continue;
        }
        let mut k = 0;
        for i in 0..PARAMETERS {
            jtr[i] += g[i] * residual;
            for j in i..PARAMETERS {
                upper[k] += g[i] * g[j];
                k += 1;
            }
        }
    }
    let mut jtj = SMatrix::<f64, PARAMETERS, PARAMETERS>::zeros();
    let mut k = 0;
    for i in 0..PARAMETERS {
        for j in i..PARAMETERS {
            jtj[(i, j)] = upper[k];
            jtj[(j, i)] = upper[k];
            k += 1;
        }
    }
    Normal {
        cost,
        jtj,
        jtr: SVector::<f64, PARAMETERS>::from(jtr),
    }
}

fn stepped(model: &CoverageModel, step: &SVector<f64, PARAMETERS>) -> CoverageModel {
    CoverageModel {
        axis_angle: model.axis_angle + step[ANGLE],
        offset: model.offset + step[super::coverage::OFFSET],
        width: model.width + step[WIDTH],
        lo: model.lo.map(|v| v + step[LO]),
        hi: model.hi.map(|v| v + step[HI]),
    }
}

/// An end that no taxel's share depends on has left the pad: it is not seen, and no
/// longer fitted.
fn drop_unseen_ends(model: &mut CoverageModel, active: &mut [bool; PARAMETERS], at: &Normal) {
    for (k, end) in [(LO, &mut model.lo), (HI, &mut model.hi)] {
        if active[k] && at.jtj[(k, k)] < 1e-9 {
            active[k] = false;
            *end = None;
        }
    }
}

/// A converged least-squares fit.
struct Solved {
    model: CoverageModel,
    active: [bool; PARAMETERS],
    normal: Normal,
    iterations: usize,
}

/// Levenberg–Marquardt from `start` over the taxels' (centre, share) pairs, the width
/// held unless `width_free`, the ends fitted where present (and dropped when no share
/// depends on them).
fn least_squares(
    start: CoverageModel,
    width_free: bool,
    taxels: &[(Vec2, f64)],
    max_iterations: usize,
) -> Result<Solved, GreyFailure> {
    let mut model = start;
    let mut active = [
        true,
        true,
        width_free,
        model.lo.is_some(),
        model.hi.is_some(),
    ];
    let mut current = normal_equations(&model, taxels);
    // Nearly Gauss–Newton from the start: the seed is within a pitch, in the basin.
    let mut lambda = 1e-6;
    let mut converged = false;
    let mut iterations = 0;
    while iterations < max_iterations && !converged {
        iterations += 1;
        drop_unseen_ends(&mut model, &mut active, &current);
        let mut a = current.jtj;
        let mut rhs = -current.jtr;
        for (i, &on) in active.iter().enumerate() {
            if on {
                a[(i, i)] += lambda * a[(i, i)].max(1e-9);
            } else {
                // A held parameter: its row and column cleared, its step zero.
                for j in 0..PARAMETERS {
                    a[(i, j)] = 0.0;
                    a[(j, i)] = 0.0;
                }
                a[(i, i)] = 1.0;
                rhs[i] = 0.0;
            }
        }
        let Some(step) = a.cholesky().map(|ch| ch.solve(&rhs)) else {
            lambda *= 10.0;
            continue;
        };
        if !step.iter().all(|v| v.is_finite()) {
            return Err(GreyFailure::NoConvergence);
        }
        // A step below 10⁻⁶ rad (6·10⁻⁵°) and 10⁻⁵ mm is far below the accuracy the
        // levels give: the fit has converged, whether the step lowers the cost or, at
        // the rounding floor, not.
        let shift = (1..PARAMETERS).map(|k| step[k].abs()).fold(0.0, f64::max);
        let small = step[ANGLE].abs() < 1e-6 && shift < 1e-5;
        let trial = stepped(&model, &step);
        let next = normal_equations(&trial, taxels);
        if next.cost <= current.cost {
            let settled = current.cost - next.cost <= 1e-12 * current.cost.max(1e-300);
            model = trial;
            current = next;
            lambda = (lambda * 0.3).max(1e-9);
            converged = small || settled;
        } else {
            lambda *= 10.0;
            // A step that cannot lower the cost even when tiny: at the minimum.
            converged = small || lambda > 1e6;
        }
    }
    if !converged {
        return Err(GreyFailure::NoConvergence);
    }
    drop_unseen_ends(&mut model, &mut active, &current);
    Ok(Solved {
        model,
        active,
        normal: current,
        iterations,
    })
}

/// Fit the footprint to the frame's levels from `seed` (the binary estimate's), the
/// width held at `known_width` when given.
pub fn fit_grey_footprint(
    image: &ContactImage,
    seed: &Footprint,
    known_width: Option<f64>,
    config: &GreyConfig,
) -> Result<GreyFit, GreyFailure> {
    let levels = image.raw().ok_or(GreyFailure::NoLevels)?;
    let rows = clean_contact_image(image).image.row_masks();
    let response = match config.response {
        Some(r) if r.full - r.background >= config.min_contrast => r,
        Some(r) => {
            return Err(GreyFailure::NoContrast {
                background: r.background,
                full: r.full,
                min: config.min_contrast,
            });
        }
        None => response_from_frame(levels, &rows, config)?,
    };
    let band = boundary_band(&rows, config.band_radius.max(1));
    let taxels: Vec<(Vec2, f64)> = set_taxels(&band)
        .map(|(r, c)| {
            (
                taxel_centre(r, c),
                response.share(levels[r * PAD_TAXELS + c]),
            )
        })
        .collect();
    // An end the bits do not show may still lie inside the last taxels (covering less
    // than half of them): the patch's extremes along the axis, to start it from.
    let frame = seed.axis_frame();
    let (t_min, t_max) = set_taxels(&rows)
        .map(|(r, c)| frame.coordinates(taxel_centre(r, c)))
        .filter(|&(_, u)| (u - seed.offset).abs() < 0.5 * seed.width)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (t, _)| {
            (lo.min(t), hi.max(t))
        });
    if !(t_min.is_finite() && t_max.is_finite()) {
        return Err(GreyFailure::NoSeed);
    }
    let width_free = known_width.is_none();
    let start = CoverageModel {
        axis_angle: seed.axis_angle,
        offset: seed.offset,
        width: known_width.unwrap_or(seed.width),
        lo: seed.lo,
        hi: seed.hi,
    };
    if taxels.len() < 2 * PARAMETERS + 4 {
        return Err(GreyFailure::FewTaxels(taxels.len()));
    }
    let mut best = least_squares(start, width_free, &taxels, config.max_iterations)?;
    if seed.lo.is_none() || seed.hi.is_none() {
        // The ends the bits do not show, tried from the patch's extreme taxel centres
        // (where the shares depend on them; an end the peg does not have moves out),
        // kept when they lower the cost by more than a 3σ change of one parameter
        // (Δcost > 9σ², σ² the residual variance without them).
        let with_ends = CoverageModel {
            lo: best.model.lo.or(Some(t_min)),
            hi: best.model.hi.or(Some(t_max)),
            ..best.model
        };
        let variance = best.normal.cost / taxels.len().saturating_sub(PARAMETERS).max(1) as f64;
        if let Ok(trial) = least_squares(with_ends, width_free, &taxels, config.max_iterations) {
            let gains_an_end = (trial.model.lo.is_some() && seed.lo.is_none())
                || (trial.model.hi.is_some() && seed.hi.is_none());
            if gains_an_end && best.normal.cost - trial.normal.cost > 9.0 * variance {
                best = trial;
            }
        }
    }
    let Solved {
        model,
        mut active,
        normal: current,
        iterations,
    } = best;
    let mut model = model;
    drop_unseen_ends(&mut model, &mut active, &current);
    let free = active.iter().filter(|&&a| a).count();
    let dof = (taxels.len() - free).max(1) as f64;
    let variance = current.cost / dof;
    let mut held = current.jtj;
    for (i, &on) in active.iter().enumerate() {
        if !on {
            for j in 0..PARAMETERS {
                held[(i, j)] = 0.0;
                held[(j, i)] = 0.0;
            }
            held[(i, i)] = 1.0;
        }
    }
    let angle_spread = held.try_inverse().map_or(f64::INFINITY, |inv| {
        (variance * inv[(ANGLE, ANGLE)]).max(0.0).sqrt()
    });
    Ok(GreyFit {
        footprint: model.footprint(),
        response,
        rms_share: (current.cost / taxels.len() as f64).sqrt(),
        angle_spread,
        taxels: taxels.len(),
        iterations,
    })
}

/// The grey-level pose of a frame from its binary pose, or why there is none: the fit
/// from the binary footprint, checked against it (see the module text). `width_range`
/// is the plausible widths when `known_width` is not given.
pub fn grey_pose(
    image: &ContactImage,
    binary: &ContactPose,
    known_width: Option<f64>,
    width_range: RangeInclusive<f64>,
    config: &GreyConfig,
) -> Result<ContactPose, GreyFailure> {
    if image.raw().is_none() {
        return Err(GreyFailure::NoLevels);
    }
    let seed = binary.footprint.ok_or(GreyFailure::NoSeed)?;
    let fit = fit_grey_footprint(image, &seed, known_width, config)?;
    let f = fit.footprint;
    if fit.rms_share > config.max_rms_share {
        return Err(GreyFailure::Implausible("the levels are not explained"));
    }
    if known_width.is_none() && !width_range.contains(&f.width) {
        return Err(GreyFailure::Implausible("the width is out of range"));
    }
    if axis_angle_difference(f.axis_angle, seed.axis_angle).abs() > config.max_angle_change {
        return Err(GreyFailure::Implausible("the axis turned too far"));
    }
    let moved = |a: Option<f64>, b: Option<f64>| a.zip(b).map_or(0.0, |(a, b)| (a - b).abs());
    // The binary estimate places an end cut in part by the pad border more loosely than
    // a side: the ends may move twice as far.
    let end_shift = moved(f.lo, seed.lo).max(moved(f.hi, seed.hi));
    if (f.offset - seed.offset).abs() > config.max_shift || end_shift > 2.0 * config.max_shift {
        return Err(GreyFailure::Implausible("the footprint moved too far"));
    }
    let (_, centroid) = f
        .contact_region()
        .ok_or(GreyFailure::Implausible("the footprint misses the pad"))?;
    let explained = (1.0 - fit.rms_share / config.max_rms_share).clamp(0.0, 1.0);
    let pinned = 1.0 / (1.0 + (fit.angle_spread / 1f64.to_radians()).powi(2));
    Ok(ContactPose {
        centre_of_pressure: centroid,
        axis_angle: wrap_axis_angle(f.axis_angle),
        width: Some(f.width),
        visible_ends: f.end_points(),
        source: PoseSource::Grey,
        confidence: (explained * pinned).clamp(0.0, 1.0),
        // `exact` is the binary preimage's notion (every boundary bit reproduced).
        exact: false,
        footprint: Some(f),
        ..binary.clone()
    })
}
