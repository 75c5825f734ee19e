//! Loci of rotation centres as the pushing angle sweeps (thesis Figs. 2.3–2.5, app. 1).
//!
//! Everything is reported in the thesis frame: origin at the contact, x along the pure
//! translation line (contact → centre of pressure, at distance b), the pushing angle θ
//! measured right-handedly from that line. For a uniformly loaded region the locus tends,
//! as θ → 0, to the line x = b + σ²/b (σ² the region's variance along the pure translation
//! line); the thesis approximates it by a straight line at distance δ from the contact
//! (eq. 2.20), which [`LineFit`] measures over a chosen band of angles.

use super::MechanicsError;
use super::fixed_contact::{
    CentreOfRotation, FixedContactTolerance, check_contact, rotation_centre_fixed_contact_from,
};
use super::region::ContactRegion;
use super::sliding_contact::{ContactMode, rotation_centre_sliding_contact};
use crate::geometry::{Vec2, rotation, unit};

/// A sweep of pushing angles, in radians from the pure translation line.
#[derive(Debug, Clone, PartialEq)]
pub struct LocusSpec {
    pub angles: Vec<f64>,
    /// The band (rad, inclusive) over which to fit the straight line.
    pub band: (f64, f64),
}

impl LocusSpec {
    /// Angles start, start + step, … up to end inclusive (within a hundredth of a step);
    /// a negative step sweeps downward. All in radians.
    pub fn sweep(
        start: f64,
        end: f64,
        step: f64,
        band: (f64, f64),
    ) -> Result<Self, MechanicsError> {
        for v in [start, end, step, band.0, band.1] {
            if !v.is_finite() {
                return Err(MechanicsError::NonFiniteAngle(v));
            }
        }
        if step == 0.0 || (end - start) * step < 0.0 {
            return Err(MechanicsError::BadAngleRange(format!(
                "step {step} does not lead from {start} to {end}"
            )));
        }
        // Counted in f64 first: a tiny step (1e-300) gives a count beyond usize, and the
        // saturating cast plus one overflowed.
        let span = ((end - start) / step + 0.01).floor();
        if span.is_nan() || span >= 1_000_000.0 {
            return Err(MechanicsError::BadAngleRange(format!(
                "has {:e} angles, more than 1000000",
                span + 1.0
            )));
        }
        let count = span as usize + 1;
        Ok(Self {
            angles: (0..count).map(|i| start + step * i as f64).collect(),
            band: (band.0.min(band.1), band.0.max(band.1)),
        })
    }
}

/// The contact's own geometry in the thesis frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThesisFrame {
    pub contact: Vec2,
    /// The angle of the pure translation line in region coordinates.
    pub axis_angle: f64,
    /// b: the distance from the contact to the centre of pressure.
    pub b: f64,
}

impl ThesisFrame {
    /// The frame of a contact on `region`; refuses a contact strictly inside the region or
    /// at its centre of pressure.
    pub fn new(region: &ContactRegion, contact: Vec2) -> Result<Self, MechanicsError> {
        check_contact(region, contact)?;
        let lever = region.centre_of_pressure() - contact;
        let b = lever.norm();
        if b <= 1e-12 * region.size() {
            return Err(MechanicsError::ContactAtCentreOfPressure);
        }
        Ok(Self {
            contact,
            axis_angle: lever.y.atan2(lever.x),
            b,
        })
    }

    /// A region point in the thesis frame.
    pub fn to_thesis(&self, p: Vec2) -> Vec2 {
        rotation(-self.axis_angle) * (p - self.contact)
    }

    /// A thesis-frame direction at angle `theta` in region coordinates.
    pub fn direction(&self, theta: f64) -> Vec2 {
        unit(self.axis_angle + theta)
    }
}

/// One point of a locus.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocusPoint {
    /// Pushing angle from the pure translation line (rad).
    pub angle: f64,
    /// The centre in the thesis frame, `None` for pure translation.
    pub centre: Option<Vec2>,
    /// Sliding-contact extras: contact force magnitude (μ = 1) and the mode.
    pub sliding: Option<(f64, ContactMode)>,
}

impl LocusPoint {
    /// The distance from the contact to the centre (infinite for translation).
    pub fn radius(&self) -> f64 {
        self.centre.map_or(f64::INFINITY, |c| c.norm())
    }
}

/// A total-least-squares straight line through locus points, in the thesis frame:
/// the points x with n̂·x = δ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineFit {
    pub normal: Vec2,
    /// The distance from the contact to the line.
    pub delta: f64,
    /// Angle of the line from the thesis y axis (rad): 0 for a line perpendicular to the
    /// pure translation line.
    pub tilt: f64,
    pub count: usize,
    pub max_deviation: f64,
    pub rms_deviation: f64,
}

impl LineFit {
    /// Fit by orthogonal regression (the principal axis of the points' scatter); `None`
    /// with fewer than two points.
    pub fn through(points: &[Vec2]) -> Option<Self> {
        if points.len() < 2 {
            return None;
        }
        let n = points.len() as f64;
        let mean = points.iter().sum::<Vec2>() / n;
        let scatter = points
            .iter()
            .map(|p| (p - mean) * (p - mean).transpose())
            .sum::<nalgebra::Matrix2<f64>>();
        let eigen = scatter.symmetric_eigen();
        let smallest = if eigen.eigenvalues[0] <= eigen.eigenvalues[1] {
            0
        } else {
            1
        };
        let mut normal = eigen.eigenvectors.column(smallest).into_owned();
        if normal.dot(&mean) < 0.0 {
            normal = -normal;
        }
        let delta = normal.dot(&mean);
        let deviations: Vec<f64> = points.iter().map(|p| normal.dot(p) - delta).collect();
        let max_deviation = deviations.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
        let rms_deviation = (deviations.iter().map(|d| d * d).sum::<f64>() / n).sqrt();
        Some(Self {
            normal,
            delta,
            tilt: normal.y.atan2(normal.x),
            count: points.len(),
            max_deviation,
            rms_deviation,
        })
    }

    /// Signed distance of a point from the line.
    pub fn deviation(&self, p: Vec2) -> f64 {
        self.normal.dot(&p) - self.delta
    }
}

/// A computed locus.
#[derive(Debug, Clone, PartialEq)]
pub struct Locus {
    pub frame: ThesisFrame,
    /// σ²: the region's variance along the pure translation line.
    pub sigma2: f64,
    pub points: Vec<LocusPoint>,
    /// The straight-line fit over the spec's band, if it holds two finite points.
    pub fit: Option<LineFit>,
}

impl Locus {
    /// b + σ²/b: the x coordinate of the locus's asymptote as θ → 0.
    pub fn asymptote(&self) -> f64 {
        self.frame.b + self.sigma2 / self.frame.b
    }

    fn assemble(
        region: &ContactRegion,
        frame: ThesisFrame,
        spec: &LocusSpec,
        points: Vec<LocusPoint>,
    ) -> Self {
        let in_band: Vec<Vec2> = points
            .iter()
            .filter(|p| p.angle >= spec.band.0 && p.angle <= spec.band.1)
            .filter_map(|p| p.centre)
            .collect();
        Self {
            frame,
            sigma2: region.variance_along(frame.direction(0.0)),
            fit: LineFit::through(&in_band),
            points,
        }
    }
}

/// The fixed-contact locus (eq. 2.10 at each angle).
pub fn fixed_contact_locus(
    region: &ContactRegion,
    contact: Vec2,
    spec: &LocusSpec,
    tolerance: FixedContactTolerance,
) -> Result<Locus, MechanicsError> {
    let frame = ThesisFrame::new(region, contact)?;
    let mut previous = None;
    let points = spec
        .angles
        .iter()
        .map(|&angle| {
            let push = frame.direction(angle);
            let s = rotation_centre_fixed_contact_from(region, contact, push, tolerance, previous)?;
            previous = Some(s.omega_per_speed);
            Ok(LocusPoint {
                angle,
                centre: thesis_point(&frame, s.centre),
                sliding: None,
            })
        })
        .collect::<Result<Vec<_>, MechanicsError>>()?;
    Ok(Locus::assemble(region, frame, spec, points))
}

/// The sliding-contact locus, with the contact normal at `normal_angle` (rad) from the
/// pure translation line and contact friction `mu_contact`.
pub fn sliding_contact_locus(
    region: &ContactRegion,
    contact: Vec2,
    normal_angle: f64,
    mu_contact: f64,
    spec: &LocusSpec,
    tolerance: FixedContactTolerance,
) -> Result<Locus, MechanicsError> {
    let frame = ThesisFrame::new(region, contact)?;
    let normal = frame.direction(normal_angle);
    let points = spec
        .angles
        .iter()
        .map(|&angle| {
            let s = rotation_centre_sliding_contact(
                region,
                contact,
                normal,
                mu_contact,
                frame.direction(angle),
                tolerance,
            )?;
            Ok(LocusPoint {
                angle,
                centre: thesis_point(&frame, s.centre),
                sliding: Some((s.force_magnitude(), s.mode)),
            })
        })
        .collect::<Result<Vec<_>, MechanicsError>>()?;
    Ok(Locus::assemble(region, frame, spec, points))
}

fn thesis_point(frame: &ThesisFrame, centre: CentreOfRotation) -> Option<Vec2> {
    centre.point().map(|p| frame.to_thesis(p))
}

#[cfg(test)]
mod sweep_tests {
    use super::*;

    #[test]
    fn a_sweep_with_too_many_angles_is_refused_not_overflowed() {
        // 90° in steps of 1e-300 rad: ~1.6e300 angles, beyond usize; the count once
        // overflowed in the cast. A million and one is refused, a million accepted.
        let band = (0.0, 1.0);
        assert!(matches!(
            LocusSpec::sweep(0.0, 1.5, 1e-300, band),
            Err(MechanicsError::BadAngleRange(_))
        ));
        assert!(LocusSpec::sweep(0.0, 1.0, 1e-6, band).is_err());
        assert!(LocusSpec::sweep(0.0, 1.0, 1.0 / 999_998.0, band).is_ok());
    }
}
