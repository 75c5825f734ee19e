//! The contact pose: moments, Hough and the model fit fused into one estimate of the
//! peg's pose in the grasp, with the reason when there is none.
//!
//! The three estimates fail in different places, and the fusion follows from that:
//!
//! - the moments (appendix 2.4, Driels) always exist but are biased when the pad border
//!   clips the patch (the clipped ends are cut along the border, not across the peg) and
//!   are sensitive to boundary noise; they are the fallback and the seed;
//! - the Hough pairing needs two long sides with enough edge points, so it is weak on a
//!   short patch, but it is unbiased by clipping, and gives the width;
//! - the model fit ([`super::strip_fit`]) is the most accurate wherever its seed is
//!   within its basin, and its misclassification count says whether it explains the
//!   image.
//!
//! So: clean the image, take the moments; centre the moments' footprint in the preimage
//! of the boundary taxels ([`super::preimage`]: the posterior-mean footprint of all that
//! reproduce the frame), which on a clean frame is the estimate with no fit at all; on a
//! noisy frame (no footprint reproduces every taxel) first undo its isolated flips beside
//! the patch ([`super::boundary_flips`]) and centre in the preimage of that frame if
//! some footprint reproduces it, else fit the model from the moments and centre it in
//! the preimage of the taxels it explains. Only if neither explains the
//! frame, vote in a Hough window about the moments' axis when the patch is elongated
//! (else over all angles), pair the sides and model from the Hough footprint; use that
//! model if it explains the image, else the Hough pairing, else the moments. (With
//! [`PoseConfig::report_hough`] the Hough pairing runs on every frame, for its angle; the
//! fused pose is the same.) The confidence in [0, 1] multiplies the share of boundary
//! taxels the chosen footprint explains with a factor for how well the frame pins the
//! angle (the preimage's angular spread), and is lowered for moments on a clipped patch.
//!
//! The axis angle of a pose is modulo π; [`PoseEstimator`] unwraps it over successive
//! frames, taking the representative nearest the previous one.

use std::f64::consts::FRAC_PI_2;
#[cfg(test)]
use std::f64::consts::PI;

use crate::geometry::Vec2;

use super::boundary_flips::repair_boundary_flips;
use super::cleanup::clean_contact_image;
use super::edges::centre_difference_edges;
use super::footprint::Footprint;
use super::grey_pose::{GreyConfig, grey_pose};
use super::hough::{HoughConfig, hough_lines};
use super::image::{ContactImage, PAD_PITCH_MM, TAXEL_COUNT, band_radius, boundary_band};
use super::line_fit::{axis_angle_difference, wrap_axis_angle};
use super::moments::{ImageMoments, image_moments};
use super::preimage::{PreimageConfig, Reproduce, WidthPrior, centre_in_preimage};
use super::sides::{PairingConfig, PegSides, pair_peg_sides};
use super::strip_fit::{StripFitConfig, fit_strip, with_visible_ends};
use super::width::{WidthLearner, WidthLearnerConfig};

/// Why a frame gives no pose.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NoPose {
    #[error("no contact: no taxel is on (after removing isolated taxels)")]
    NoContact,
    #[error("all {0} taxels are in contact: the patch has no edge on the pad")]
    AllContact(usize),
    #[error("only {found} taxels in contact, at least {needed} are needed for an axis")]
    TooFewTaxels { found: usize, needed: usize },
}

/// Which estimate a pose comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PoseSource {
    Moments,
    Hough,
    EdgeModel,
    /// The footprint fitted to the raw levels ([`super::grey_pose`]).
    Grey,
}

/// Which estimators run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoseMethod {
    /// Moments, Hough and the model fit, fused.
    Fused,
    /// The moments only.
    Moments,
    /// The Hough pairing only, over all angles, unseeded.
    Hough,
}

/// Settings of the pose estimator.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseConfig {
    pub method: PoseMethod,
    /// The peg's width (mm), if known: a prior on the free estimate's preimage
    /// ([`estimate_pose`]).
    pub peg_width: Option<f64>,
    /// How far (mm) the true width may be from [`Self::peg_width`], or from a learned
    /// width: the prior is uniform over that range.
    pub peg_width_tolerance: f64,
    pub hough: HoughConfig,
    pub pairing: PairingConfig,
    pub strip: StripFitConfig,
    pub preimage: PreimageConfig,
    /// Fewest contact taxels for a pose.
    pub min_taxels: usize,
    /// Eccentricity above which the moments' axis seeds the Hough windows.
    pub seed_eccentricity: f64,
    /// Half-width of those windows (rad).
    pub seed_window: f64,
    /// Largest share of misclassified boundary taxels for the model fit to be used.
    pub max_misfit_share: f64,
    /// Run the Hough pairing on every frame, to report its angle and sides beside the
    /// fused pose (the `pose` command does). Off, the fusion fits the model from the
    /// moments first and runs the Hough pairing only when that fit fails.
    pub report_hough: bool,
    /// The grey-level fit for frames that carry raw levels ([`super::grey_pose`]);
    /// `None`: such frames are thresholded and treated as binary.
    pub grey: Option<GreyConfig>,
}

/// The default [`PoseConfig::peg_width_tolerance`] (mm).
pub const WIDTH_TOLERANCE_MM: f64 = 0.02;

impl Default for PoseConfig {
    fn default() -> Self {
        Self {
            method: PoseMethod::Fused,
            peg_width: None,
            peg_width_tolerance: WIDTH_TOLERANCE_MM,
            hough: HoughConfig::default(),
            pairing: PairingConfig::default(),
            strip: StripFitConfig::default(),
            preimage: PreimageConfig::default(),
            min_taxels: 4,
            seed_eccentricity: 0.9,
            seed_window: 12f64.to_radians(),
            max_misfit_share: 0.15,
            report_hough: false,
            grey: Some(GreyConfig::default()),
        }
    }
}

/// The peg's pose in the grasp, in the pad frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactPose {
    /// Centre of pressure: the centroid of the contact region (mm), from the chosen
    /// footprint clipped to the pad, or the image centroid for moments.
    pub centre_of_pressure: Vec2,
    /// Axis angle from the x axis (rad): in [−π/2, π/2) from [`estimate_pose`],
    /// unwrapped over time by [`PoseEstimator`].
    pub axis_angle: f64,
    /// The peg's width across the axis (mm), when edges measured it.
    pub width: Option<f64>,
    /// Centres of the peg's ends seen on the pad (mm).
    pub visible_ends: Vec<Vec2>,
    pub source: PoseSource,
    /// How much to trust the pose, in [0, 1].
    pub confidence: f64,
    /// Whether the contact touches the pad border.
    pub clipped: bool,
    /// Whether the footprint reproduces the frame: some footprint near it classifies
    /// every boundary taxel (but the corners) as the frame does, and the estimate is the
    /// centroid of all such footprints. A clean frame of a rectangular contact is exact;
    /// a noisy one, or one the model explains only in part, is not.
    pub exact: bool,
    /// Contact area after cleanup (mm²).
    pub area: f64,
    /// The moments' estimate.
    pub moments: ImageMoments,
    /// The moments' axis angle, in [−π/2, π/2).
    pub moments_angle: f64,
    /// The Hough pairing's axis angle, in [−π/2, π/2), when it paired two sides.
    pub hough_angle: Option<f64>,
    /// The model fit's axis angle, in [−π/2, π/2), when it ran.
    pub model_angle: Option<f64>,
    /// The footprint of the chosen estimate, when edges gave one.
    pub footprint: Option<Footprint>,
    /// The Hough sides and ends, when paired.
    pub sides: Option<PegSides>,
}

/// The pose of the peg in one frame, without memory of earlier frames: from the raw
/// levels when the frame carries them and [`PoseConfig::grey`] is set, the fused method
/// chosen ([`super::grey_pose`], started from the binary pose), else (or when the grey
/// fit fails or is implausible) from the bits ([`estimate_binary_pose`]).
pub fn estimate_pose(image: &ContactImage, config: &PoseConfig) -> Result<ContactPose, NoPose> {
    let binary = estimate_binary_pose(image, config)?;
    Ok(refined_by_levels(image, config, binary, config.peg_width))
}

/// `binary` refined from the frame's raw levels when there are levels, the grey path is
/// on and the method is fused; else `binary` itself (also when the grey fit fails).
fn refined_by_levels(
    image: &ContactImage,
    config: &PoseConfig,
    binary: ContactPose,
    peg_width: Option<f64>,
) -> ContactPose {
    let grey = match (&config.grey, image.raw(), config.method) {
        (Some(grey), Some(_), PoseMethod::Fused) => {
            let widths = config.pairing.min_width..=config.pairing.max_width;
            grey_pose(image, &binary, peg_width, widths, grey).ok()
        }
        _ => None,
    };
    grey.unwrap_or(binary)
}

/// The pose of the peg in one frame from its bits alone (raw levels, if any, weight
/// the moments only).
///
/// With [`PoseConfig::peg_width`] given (and the fused method), the width is a prior: the
/// frame is estimated with the width free and that estimate's preimage is then
/// conditioned on the width where the frame allows it ([`condition_on_width`]).
pub fn estimate_binary_pose(
    image: &ContactImage,
    config: &PoseConfig,
) -> Result<ContactPose, NoPose> {
    let prior = config.peg_width.map(|centre| WidthPrior {
        centre,
        tolerance: config.peg_width_tolerance,
    });
    let poses = estimate_pose_with_prior(image, config, prior)?;
    Ok(poses.with_prior.unwrap_or(poses.free))
}

/// A frame's pose with the width free, and conditioned on a width prior when there is
/// one and the frame is consistent with it.
#[derive(Debug, Clone, PartialEq)]
struct PriorPoses {
    free: ContactPose,
    with_prior: Option<ContactPose>,
}

/// The frame's pose with the width free and, when `prior` is given and the method is
/// fused, the same preimage conditioned on the width `prior`.
///
/// Why the prior is applied after the free estimate and not through it: estimated
/// through the prior (seeded at the prior's width, the fit holding it fixed, the
/// preimage cut at it), a frame whose taxels the prior's footprint does not reproduce
/// exactly — a corner taxel the seed's ends misplace, a flipped taxel beside a side —
/// is forced to that width by the fit, and the posterior is taken over a different set
/// of taxels, grouped about a different seed, than the free estimate's. The prior then
/// moved the angle of frames it said nothing about (docs/tactile.md, "Width prior").
/// Conditioning the free estimate's own preimage on the width is the Bayes update: it
/// changes nothing where the frame contradicts the width (the conditioned preimage is
/// empty) and otherwise only narrows a posterior that already holds the truth.
fn estimate_pose_with_prior(
    image: &ContactImage,
    config: &PoseConfig,
    prior: Option<WidthPrior>,
) -> Result<PriorPoses, NoPose> {
    let cleaned = clean_contact_image(image).image;
    check_contact(&cleaned, config)?;
    let moments = image_moments(&cleaned).ok_or(NoPose::NoContact)?;
    let clipped = cleaned.touches_border();
    let moments_pose = pose_from_moments(&moments, clipped);
    let hough_pose = || {
        hough_sides(&cleaned, &moments, config)
            .and_then(|s| pose_from_sides(&cleaned, &s, &moments_pose))
    };
    let alone = |pose: ContactPose| PriorPoses {
        free: pose,
        with_prior: None,
    };
    match config.method {
        PoseMethod::Moments => return Ok(alone(moments_pose)),
        PoseMethod::Hough => return Ok(alone(hough_pose().unwrap_or(moments_pose))),
        PoseMethod::Fused => {}
    }
    // The free estimate needs no width; the Hough fallback's pairing does not get one
    // either, so that without a consistent prior the pose is the free one exactly.
    let free_config;
    let config = if config.peg_width.is_some() {
        free_config = PoseConfig {
            peg_width: None,
            ..config.clone()
        };
        &free_config
    } else {
        config
    };
    // The model from the moments' footprint first: on an elongated patch the moments'
    // axis is within a few degrees even when clipped, which the preimage search and the
    // fit both reach, and then the Hough transform (a third of the pose's time) is not
    // needed. Failing that (a short or odd patch), the model from the Hough footprint.
    let from_moments = centred_model_fit(&cleaned, &moments, &moments_footprint(&moments), config);
    let hough = (from_moments.is_none() || config.report_hough)
        .then(hough_pose)
        .flatten();
    let model = from_moments.or_else(|| {
        let seed = hough.as_ref().and_then(|p| p.footprint)?;
        centred_model_fit(&cleaned, &moments, &seed, config)
    });
    let hough_angle = hough.as_ref().and_then(|h| h.hough_angle);
    let hough_sides = hough.as_ref().and_then(|h| h.sides.clone());
    let conditioned = model
        .zip(prior)
        .and_then(|(m, width)| condition_on_width(&cleaned, &m, width, config));
    let fused = match (&model, hough) {
        (Some(m), _) => pose_from_model(m, moments_pose.clone()),
        (None, Some(h)) => h,
        (None, None) => moments_pose,
    };
    let free = ContactPose {
        model_angle: model.map(|m| wrap_axis_angle(m.footprint.axis_angle)),
        hough_angle,
        sides: hough_sides,
        ..fused
    };
    let with_prior = conditioned.map(|c| ContactPose {
        model_angle: Some(wrap_axis_angle(c.footprint.axis_angle)),
        ..pose_from_model(&c, free.clone())
    });
    Ok(PriorPoses { free, with_prior })
}

/// The free model estimate's preimage conditioned on the width `width`: the same taxels
/// (every boundary taxel when the estimate reproduces the frame, else those its fit
/// explains), grouped about the same footprint, with b₋ = b₊ − `width`. `None` where no
/// footprint of that width within the preimage's search window reproduces those taxels:
/// the frame contradicts the prior, and the free estimate stands.
fn condition_on_width(
    cleaned: &ContactImage,
    free: &ModelEstimate,
    width: WidthPrior,
    config: &PoseConfig,
) -> Option<ModelEstimate> {
    let reproduce = if free.exact {
        Reproduce::All
    } else {
        Reproduce::Explained
    };
    let centred = centre_in_preimage(
        cleaned,
        &free.basis,
        Some(width),
        reproduce,
        &config.preimage,
    )?;
    Some(ModelEstimate {
        footprint: centred.footprint,
        angle_spread: centred.angle_spread,
        exact: free.exact && centred.reproduces_all,
        ..*free
    })
}

/// Refuse a frame with no contact, all contact or too few taxels for an axis.
fn check_contact(cleaned: &ContactImage, config: &PoseConfig) -> Result<(), NoPose> {
    let found = cleaned.contact_count();
    if found == 0 {
        return Err(NoPose::NoContact);
    }
    if found == TAXEL_COUNT {
        return Err(NoPose::AllContact(found));
    }
    if found < config.min_taxels {
        return Err(NoPose::TooFewTaxels {
            found,
            needed: config.min_taxels,
        });
    }
    Ok(())
}

/// The model's footprint for a frame, and how well it explains it.
#[derive(Debug, Clone, Copy)]
struct ModelEstimate {
    footprint: Footprint,
    /// Share of the boundary taxels the footprint misclassifies.
    misfit_share: f64,
    /// How loosely the frame pins the angle (rad): the preimage's spread when centred,
    /// else the fit's √(H⁻¹)_θθ.
    angle_spread: f64,
    /// Whether the footprint is the centroid of a preimage of every boundary taxel.
    exact: bool,
    /// The footprint the preimage's taxels were grouped about (and, when not exact,
    /// classified by): the one a width prior conditions the same preimage from.
    basis: Footprint,
}

/// The model's footprint from `seed` (ends set from the patch), if it explains the
/// image: the preimage of every boundary taxel about the seed when there is one (a clean
/// frame: no fit needed, the preimage's centroid is the estimate), else the model fit
/// from the seed centred in the preimage of the taxels it explains (noise).
fn centred_model_fit(
    cleaned: &ContactImage,
    moments: &ImageMoments,
    seed: &Footprint,
    config: &PoseConfig,
) -> Option<ModelEstimate> {
    let rough_seed = *seed;
    let seed = with_visible_ends(cleaned, seed);
    // The width is free here: a prior is applied afterwards (`condition_on_width`).
    let centre = |footprint: &Footprint, reproduce| {
        centre_in_preimage(cleaned, footprint, None, reproduce, &config.preimage)
    };
    // A noisy frame whose flips beside the patch are isolated (`boundary_flips`) is the
    // frame with those taxels undone: when some footprint reproduces all of that one,
    // its preimage's centroid is the estimate, at the cost of a clean frame and with no
    // fit. Its footprint misclassifies the flips, so a width prior conditions the
    // preimage of the taxels it explains (`Reproduce::Explained`): the flips left out.
    if let Some((repaired, flips)) = repair_boundary_flips(cleaned, &seed) {
        let seed = with_visible_ends(&repaired, &rough_seed);
        let centred = centre_in_preimage(&repaired, &seed, None, Reproduce::All, &config.preimage)
            .filter(|c| plausible_footprint(&c.footprint, moments, config));
        if let Some(c) = centred {
            let band = boundary_band(&repaired.row_masks(), band_radius(config.preimage.band));
            let band_taxels: u32 = band.iter().map(|m| m.count_ones()).sum();
            return Some(ModelEstimate {
                footprint: c.footprint,
                misfit_share: flips as f64 / f64::from(band_taxels.max(1)),
                angle_spread: c.angle_spread,
                exact: false,
                basis: c.footprint,
            });
        }
    }
    let exact = centre(&seed, Reproduce::All);
    if let Some(exact) = exact.filter(|c| plausible_footprint(&c.footprint, moments, config)) {
        // Every taxel but the corners is reproduced: nothing is misclassified there.
        return Some(ModelEstimate {
            footprint: exact.footprint,
            misfit_share: 0.0,
            angle_spread: exact.angle_spread,
            exact: true,
            basis: seed,
        });
    }
    // No footprint near the seed reproduced every taxel: a noisy frame, whose preimage
    // about the fit is then taken over the taxels the fit explains only.
    let about_fit = if exact.is_none() {
        Reproduce::Explained
    } else {
        Reproduce::AllElseExplained
    };
    let fit = fit_strip(cleaned, &seed, None, &config.strip)?;
    let misfit_share = fit.misclassified as f64 / fit.boundary_taxels.max(1) as f64;
    let explains = fit.boundary_taxels > 0
        && misfit_share <= config.max_misfit_share
        && plausible_footprint(&fit.footprint, moments, config);
    if !explains {
        return None;
    }
    let (footprint, angle_spread, exact) = match centre(&fit.footprint, about_fit) {
        Some(c) => (c.footprint, c.angle_spread, c.reproduces_all),
        None => (fit.footprint, fit.angle_spread, false),
    };
    Some(ModelEstimate {
        footprint,
        misfit_share,
        angle_spread,
        exact,
        basis: fit.footprint,
    })
}

/// The moments' pose: image centroid, principal axis, lower confidence when clipped.
fn pose_from_moments(moments: &ImageMoments, clipped: bool) -> ContactPose {
    let angle = wrap_axis_angle(moments.axis_angle());
    let elongation = moments.eccentricity().powi(4);
    let clip_factor = if clipped { 0.5 } else { 1.0 };
    ContactPose {
        centre_of_pressure: moments.centroid,
        axis_angle: angle,
        width: None,
        visible_ends: Vec::new(),
        source: PoseSource::Moments,
        confidence: (0.5 * elongation * clip_factor).clamp(0.0, 1.0),
        clipped,
        exact: false,
        area: moments.area,
        moments: *moments,
        moments_angle: angle,
        hough_angle: None,
        model_angle: None,
        footprint: None,
        sides: None,
    }
}

/// The Hough lines of the cleaned image paired into sides, voting in windows about the
/// moments' axis when the patch is elongated and the method is fused.
fn hough_sides(
    cleaned: &ContactImage,
    moments: &ImageMoments,
    config: &PoseConfig,
) -> Option<PegSides> {
    let mut hough = config.hough.clone();
    if config.method == PoseMethod::Fused && moments.eccentricity() >= config.seed_eccentricity {
        let axis = moments.axis_angle();
        // Only the long sides' normals: the ends come from the patch's extent. Two sides
        // are wanted, so a few lines are enough (each refined line costs three passes
        // over the edge points).
        hough.theta_windows = vec![(axis + FRAC_PI_2, config.seed_window)];
        hough.max_lines = hough.max_lines.min(4);
        // 1° bins in the window: the refinement fits each peak's points, so the bin only
        // locates the line, and half the bins are half the votes.
        hough.theta_bins = hough.theta_bins.min(180);
    }
    let lines = hough_lines(&centre_difference_edges(cleaned), &hough);
    let sides = pair_peg_sides(&lines, config.peg_width, &config.pairing)?;
    let off_axis = axis_angle_difference(sides.footprint.axis_angle, moments.axis_angle()).abs();
    let elongated = moments.eccentricity() >= config.seed_eccentricity;
    (!elongated || off_axis <= config.seed_window).then_some(sides)
}

/// The Hough pairing's pose: the sides' footprint with the ends at the patch's extent
/// on the pad (the end lines are short, their fits rough; they are reported in `sides`).
fn pose_from_sides(
    cleaned: &ContactImage,
    sides: &PegSides,
    moments_pose: &ContactPose,
) -> Option<ContactPose> {
    let footprint = with_visible_ends(cleaned, &sides.footprint);
    let (_, centroid) = footprint.contact_region()?;
    let angle = wrap_axis_angle(footprint.axis_angle);
    let rms = sides.sides.iter().map(|s| s.fit.rms).fold(0.0, f64::max);
    let points = sides.sides.iter().map(|s| s.fit.count).min().unwrap_or(0) as f64;
    let length = sides
        .sides
        .iter()
        .map(|s| s.fit.length())
        .fold(f64::INFINITY, f64::min);
    let confidence =
        (points / (points + 10.0)) * (-rms / PAD_PITCH_MM).exp() * (length / (length + 5.0));
    Some(ContactPose {
        centre_of_pressure: centroid,
        axis_angle: angle,
        width: Some(footprint.width),
        visible_ends: footprint.end_points(),
        source: PoseSource::Hough,
        confidence: confidence.clamp(0.0, 1.0),
        hough_angle: Some(angle),
        footprint: Some(footprint),
        sides: Some(sides.clone()),
        ..moments_pose.clone()
    })
}

/// A footprint from the moments: centroid, principal axis, equivalent width, ends to be
/// set from the patch.
fn moments_footprint(moments: &ImageMoments) -> Footprint {
    let mut f = Footprint {
        axis_angle: moments.axis_angle(),
        offset: 0.0,
        width: moments.equivalent_rectangle().0,
        lo: None,
        hi: None,
    };
    f.offset = f.axis_coordinates(moments.centroid).1;
    f
}

/// Whether a (free-width) model footprint is plausible: a width in the pairing's range,
/// and (on an elongated patch, whose moments axis is good to a few degrees even when
/// clipped) an axis near the moments' axis.
fn plausible_footprint(footprint: &Footprint, moments: &ImageMoments, config: &PoseConfig) -> bool {
    let off_axis = axis_angle_difference(footprint.axis_angle, moments.axis_angle()).abs();
    let agrees =
        moments.eccentricity() < config.seed_eccentricity || off_axis <= config.seed_window;
    let plausible =
        (config.pairing.min_width..=config.pairing.max_width).contains(&footprint.width);
    plausible && agrees
}

/// The model's pose, carrying the other estimates from `base`.
fn pose_from_model(model: &ModelEstimate, base: ContactPose) -> ContactPose {
    let f = model.footprint;
    let centroid = f
        .contact_region()
        .map_or(base.centre_of_pressure, |(_, c)| c);
    let pinned = 1.0 / (1.0 + (model.angle_spread / 1f64.to_radians()).powi(2));
    ContactPose {
        centre_of_pressure: centroid,
        axis_angle: wrap_axis_angle(f.axis_angle),
        width: Some(f.width),
        visible_ends: f.end_points(),
        source: PoseSource::EdgeModel,
        confidence: ((1.0 - model.misfit_share) * pinned).clamp(0.0, 1.0),
        exact: model.exact,
        footprint: Some(f),
        ..base
    }
}

/// A pose estimator over successive frames of one grasp: it unwraps the axis angle and,
/// when the peg's width is not given, learns it ([`WidthLearner`]) and uses it as the
/// prior once learned.
#[derive(Debug, Clone)]
pub struct PoseEstimator {
    config: PoseConfig,
    last_angle: Option<f64>,
    width: WidthLearner,
}

impl PoseEstimator {
    pub fn new(config: PoseConfig) -> Self {
        Self {
            config,
            last_angle: None,
            width: WidthLearner::new(WidthLearnerConfig::default()),
        }
    }

    /// The pose in this frame, its axis angle the representative (mod π) nearest the
    /// previous frame's. A frame without a pose keeps the previous angle; a frame without
    /// contact forgets the learned width.
    ///
    /// The frame is estimated with the width free, and that estimate is conditioned on
    /// the width prior (the configured width, else the learned one once learned) where
    /// the frame is consistent with it (see [`estimate_pose`]). Not told the width, the
    /// free estimate, when it reproduces its frame, is a width sample: a patch grown by
    /// creep or another peg moves the learned width, and a frame that contradicts it
    /// keeps its free estimate.
    pub fn estimate(&mut self, image: &ContactImage) -> Result<ContactPose, NoPose> {
        let prior = self.width_prior().map(|centre| WidthPrior {
            centre,
            tolerance: self.config.peg_width_tolerance,
        });
        let poses = estimate_pose_with_prior(image, &self.config, prior).inspect_err(|reason| {
            if *reason == NoPose::NoContact {
                self.width.reset();
            }
        })?;
        if self.config.peg_width.is_none() && self.config.method == PoseMethod::Fused {
            self.width.observe(&poses.free);
        }
        let binary = poses.with_prior.unwrap_or(poses.free);
        let mut pose = refined_by_levels(image, &self.config, binary, self.width_prior());
        pose.axis_angle = unwrap_axis_angle(pose.axis_angle, self.last_angle);
        self.last_angle = Some(pose.axis_angle);
        Ok(pose)
    }

    /// The width the estimator uses as its prior: the configured one, else the learned
    /// one once learned.
    pub fn width_prior(&self) -> Option<f64> {
        self.config.peg_width.or_else(|| self.width.width())
    }
}

/// The angle congruent to `angle` mod π nearest `previous` (`angle` itself with none).
pub fn unwrap_axis_angle(angle: f64, previous: Option<f64>) -> f64 {
    match previous {
        Some(prev) => prev + axis_angle_difference(angle, prev),
        None => angle,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tactile::image::taxel_centre;

    /// A 6.35 mm peg at `angle` through (x, y), ends off the pad, sampled at centres.
    fn peg_image(angle: f64, x: f64, y: f64) -> ContactImage {
        let (s, c) = angle.sin_cos();
        ContactImage::from_fn(|r, col| {
            let d = taxel_centre(r, col) - Vec2::new(x, y);
            (-d.x * s + d.y * c).abs() < 3.175
        })
    }

    #[test]
    fn bad_frames_give_reasons() {
        let config = PoseConfig::default();
        let empty = ContactImage::from_fn(|_, _| false);
        assert_eq!(estimate_pose(&empty, &config), Err(NoPose::NoContact));
        let full = ContactImage::from_fn(|_, _| true);
        assert_eq!(
            estimate_pose(&full, &config),
            Err(NoPose::AllContact(TAXEL_COUNT))
        );
        let tiny = ContactImage::from_fn(|r, c| r == 5 && (5..7).contains(&c));
        assert_eq!(
            estimate_pose(&tiny, &config),
            Err(NoPose::TooFewTaxels {
                found: 2,
                needed: 4
            })
        );
    }

    #[test]
    fn a_clipped_peg_is_found_by_the_model_and_angles_unwrap() {
        let angle = 31f64.to_radians();
        let pose = estimate_pose(&peg_image(angle, 25.0, 30.0), &PoseConfig::default()).unwrap();
        assert_eq!(pose.source, PoseSource::EdgeModel);
        assert!(pose.clipped && pose.visible_ends.is_empty());
        assert!(
            (pose.axis_angle - angle).abs() < 0.1f64.to_radians(),
            "{pose:?}"
        );
        assert!((pose.width.unwrap() - 6.35).abs() < 0.3);
        assert!(pose.confidence > 0.5);
        // The Hough pairing runs on every frame only when asked to report itself, and
        // the fused pose does not depend on it.
        assert!(pose.hough_angle.is_none());
        let reporting = PoseConfig {
            report_hough: true,
            ..PoseConfig::default()
        };
        let reported = estimate_pose(&peg_image(angle, 25.0, 30.0), &reporting).unwrap();
        let hough = reported.hough_angle.expect("the Hough angle is reported");
        assert!((hough - angle).abs() < 1f64.to_radians(), "{reported:?}");
        assert_eq!(reported.axis_angle, pose.axis_angle);
        // A peg turning through the ±90° wrap keeps a continuous angle.
        let mut tracker = PoseEstimator::new(PoseConfig::default());
        let angles: Vec<f64> = [80.0, 85.0, 95.0, 100.0]
            .iter()
            .map(|deg: &f64| tracker.estimate(&peg_image(deg.to_radians(), 28.0, 28.0)))
            .map(|p| p.map(|p| p.axis_angle.to_degrees()).unwrap_or(f64::NAN))
            .collect();
        for (got, want) in angles.iter().zip([80.0, 85.0, 95.0, 100.0]) {
            assert!((got - want).abs() < 0.2, "{angles:?}");
        }
        assert!((unwrap_axis_angle(-1.5, Some(1.5)) - (PI - 1.5)).abs() < 1e-12);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// Any frame (random blobs and rectangles of random density) gives a pose with
        /// finite numbers and a confidence in [0, 1], or a reason; never a panic.
        #[test]
        fn any_frame_gives_a_sane_pose_or_a_reason(
            bits in proptest::collection::vec(proptest::prelude::any::<bool>(), TAXEL_COUNT),
            rect in (0usize..44, 0usize..44, 0usize..44, 0usize..44),
            density in 0u8..4,
        ) {
            let (r0, r1, c0, c1) = rect;
            let image = ContactImage::from_fn(|r, c| {
                let in_rect = (r0.min(r1)..=r0.max(r1)).contains(&r) && (c0.min(c1)..=c0.max(c1)).contains(&c);
                let noise = bits[r * 44 + c] && (r * 7 + c * 13) % 4 < density as usize;
                in_rect ^ noise
            });
            match estimate_pose(&image, &PoseConfig::default()) {
                Ok(p) => {
                    proptest::prop_assert!(p.axis_angle.is_finite() && p.centre_of_pressure.iter().all(|v| v.is_finite()));
                    proptest::prop_assert!((0.0..=1.0).contains(&p.confidence));
                    proptest::prop_assert!((-FRAC_PI_2..FRAC_PI_2).contains(&p.axis_angle));
                    proptest::prop_assert!(p.width.is_none_or(|w| w.is_finite() && w > 0.0));
                }
                Err(reason) => proptest::prop_assert!(!reason.to_string().is_empty()),
            }
        }
    }
}
