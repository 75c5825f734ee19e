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
//! noisy frame (no footprint reproduces every taxel) fit the model from the moments and
//! centre it in the preimage of the taxels it explains. Only if neither explains the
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

use super::cleanup::clean_contact_image;
use super::edges::centre_difference_edges;
use super::footprint::Footprint;
use super::grey_pose::{GreyConfig, grey_pose};
use super::hough::{HoughConfig, hough_lines};
use super::image::{ContactImage, PAD_PITCH_MM, TAXEL_COUNT};
use super::line_fit::{axis_angle_difference, wrap_axis_angle};
use super::moments::{ImageMoments, image_moments};
use super::preimage::{PreimageConfig, Reproduce, centre_in_preimage};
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
    /// The peg's width (mm), if known: a prior for the pairing, held fixed in the fit.
    pub peg_width: Option<f64>,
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

impl Default for PoseConfig {
    fn default() -> Self {
        Self {
            method: PoseMethod::Fused,
            peg_width: None,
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
/// fit fails or is implausible) from the bits.
pub fn estimate_pose(image: &ContactImage, config: &PoseConfig) -> Result<ContactPose, NoPose> {
    let binary = estimate_binary_pose(image, config)?;
    let grey = match (&config.grey, image.raw(), config.method) {
        (Some(grey), Some(_), PoseMethod::Fused) => {
            let widths = config.pairing.min_width..=config.pairing.max_width;
            grey_pose(image, &binary, config.peg_width, widths, grey).ok()
        }
        _ => None,
    };
    Ok(grey.unwrap_or(binary))
}

/// The pose of the peg in one frame from its bits alone (raw levels, if any, weight
/// the moments only).
pub fn estimate_binary_pose(
    image: &ContactImage,
    config: &PoseConfig,
) -> Result<ContactPose, NoPose> {
    let cleaned = clean_contact_image(image).image;
    check_contact(&cleaned, config)?;
    let moments = image_moments(&cleaned).ok_or(NoPose::NoContact)?;
    let clipped = cleaned.touches_border();
    let moments_pose = pose_from_moments(&moments, clipped);
    let hough_pose = || {
        hough_sides(&cleaned, &moments, config)
            .and_then(|s| pose_from_sides(&cleaned, &s, &moments_pose))
    };
    match config.method {
        PoseMethod::Moments => return Ok(moments_pose),
        PoseMethod::Hough => return Ok(hough_pose().unwrap_or(moments_pose)),
        PoseMethod::Fused => {}
    }
    // The model from the moments' footprint first: on an elongated patch the moments'
    // axis is within a few degrees even when clipped, which the preimage search and the
    // fit both reach, and then the Hough transform (a third of the pose's time) is not
    // needed. Failing that (a short or odd patch), the model from the Hough footprint.
    let from_moments = centred_model_fit(
        &cleaned,
        &moments,
        &moments_footprint(&moments, config.peg_width),
        config,
    );
    let hough = (from_moments.is_none() || config.report_hough)
        .then(hough_pose)
        .flatten();
    let model = from_moments.or_else(|| {
        let seed = hough.as_ref().and_then(|p| p.footprint)?;
        centred_model_fit(&cleaned, &moments, &seed, config)
    });
    let hough_angle = hough.as_ref().and_then(|h| h.hough_angle);
    let hough_sides = hough.as_ref().and_then(|h| h.sides.clone());
    let fused = match (&model, hough) {
        (Some(m), _) => pose_from_model(m, moments_pose.clone()),
        (None, Some(h)) => h,
        (None, None) => moments_pose,
    };
    Ok(ContactPose {
        model_angle: model.map(|m| wrap_axis_angle(m.footprint.axis_angle)),
        hough_angle,
        sides: hough_sides,
        ..fused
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
    let seed = with_visible_ends(cleaned, seed);
    let centre = |footprint: &Footprint, reproduce| {
        centre_in_preimage(
            cleaned,
            footprint,
            config.peg_width,
            reproduce,
            &config.preimage,
        )
    };
    let exact = centre(&seed, Reproduce::All);
    if let Some(exact) = exact.filter(|c| plausible_footprint(&c.footprint, moments, config)) {
        // Every taxel but the corners is reproduced: nothing is misclassified there.
        return Some(ModelEstimate {
            footprint: exact.footprint,
            misfit_share: 0.0,
            angle_spread: exact.angle_spread,
            exact: true,
        });
    }
    // No footprint near the seed reproduced every taxel: a noisy frame, whose preimage
    // about the fit is then taken over the taxels the fit explains only.
    let about_fit = if exact.is_none() {
        Reproduce::Explained
    } else {
        Reproduce::AllElseExplained
    };
    let fit = fit_strip(cleaned, &seed, config.peg_width, &config.strip)?;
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

/// A footprint from the moments: centroid, principal axis, equivalent width (or the
/// known one), ends to be set from the patch.
fn moments_footprint(moments: &ImageMoments, known_width: Option<f64>) -> Footprint {
    let mut f = Footprint {
        axis_angle: moments.axis_angle(),
        offset: 0.0,
        width: known_width.unwrap_or_else(|| moments.equivalent_rectangle().0),
        lo: None,
        hi: None,
    };
    f.offset = f.axis_coordinates(moments.centroid).1;
    f
}

/// Whether a model footprint is plausible: a width in the pairing's range (or the known
/// one), and (on an elongated patch, whose moments axis is good to a few degrees even
/// when clipped) an axis near the moments' axis.
fn plausible_footprint(footprint: &Footprint, moments: &ImageMoments, config: &PoseConfig) -> bool {
    let off_axis = axis_angle_difference(footprint.axis_angle, moments.axis_angle()).abs();
    let agrees =
        moments.eccentricity() < config.seed_eccentricity || off_axis <= config.seed_window;
    let plausible = (config.pairing.min_width..=config.pairing.max_width)
        .contains(&footprint.width)
        || config.peg_width.is_some();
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
    /// With a learned width the frame is estimated with it as the prior, and that pose
    /// is kept only if it reproduces the frame ([`ContactPose::exact`]); else (another
    /// peg, a patch grown by creep, noise) the frame is estimated with the width free,
    /// and that estimate, when exact, is a new width sample.
    pub fn estimate(&mut self, image: &ContactImage) -> Result<ContactPose, NoPose> {
        let mut pose = self.estimate_with_width(image).inspect_err(|reason| {
            if *reason == NoPose::NoContact {
                self.width.reset();
            }
        })?;
        pose.axis_angle = unwrap_axis_angle(pose.axis_angle, self.last_angle);
        self.last_angle = Some(pose.axis_angle);
        Ok(pose)
    }

    /// The width the estimator uses as its prior: the configured one, else the learned
    /// one once learned.
    pub fn width_prior(&self) -> Option<f64> {
        self.config.peg_width.or_else(|| self.width.width())
    }

    fn estimate_with_width(&mut self, image: &ContactImage) -> Result<ContactPose, NoPose> {
        if self.config.peg_width.is_some() || self.config.method != PoseMethod::Fused {
            return estimate_pose(image, &self.config);
        }
        if let Some(width) = self.width.width() {
            let prior = PoseConfig {
                peg_width: Some(width),
                ..self.config.clone()
            };
            let pose = estimate_pose(image, &prior)?;
            if pose.exact {
                return Ok(pose);
            }
        }
        let pose = estimate_pose(image, &self.config)?;
        self.width.observe(&pose);
        Ok(pose)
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
