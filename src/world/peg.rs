//! The in-grasp peg (thesis §5.4, §7.3.4): a peg held across the tactile pad of one jaw,
//! pushed at a protruding end by a V-notch (the rig has one pusher at each end). The contact region is the peg's
//! footprint clipped to the pad, so it shrinks and shifts as the peg slides; the grip
//! load spreads uniformly over it (or as the pressure model says).

use super::pressure::PressureModel;
use super::{SlidingBody, WorldError};
use crate::geometry::Pose;
use crate::geometry::pad::pad_side;
use crate::geometry::{Vec2, clip_to_box, rotation, twice_signed_area};
use crate::mechanics::ContactRegion;
use crate::mechanics::PushGeometry;
use crate::mechanics::fixed_contact::FixedContactTolerance;
use crate::mechanics::locus::{LocusSpec, fixed_contact_locus};

/// Where the V-notch holds the peg.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PegContact {
    /// The middle of the peg's −x end.
    End,
    /// A corner of the −x end: +1 the +y corner, −1 the −y corner.
    Corner(i8),
}

/// Which end of the peg the pusher pushes: the −x end (today's contact, pushing moves the
/// peg along +x, into the grasp from that side) or the +x end (the mirror image: pushing
/// moves it along −x).
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum PegEnd {
    #[default]
    Minus,
    Plus,
}

impl PegEnd {
    /// −1 for the −x end, +1 for the +x end.
    pub fn sign(self) -> f64 {
        match self {
            PegEnd::Minus => -1.0,
            PegEnd::Plus => 1.0,
        }
    }

    pub fn other(self) -> Self {
        match self {
            PegEnd::Minus => PegEnd::Plus,
            PegEnd::Plus => PegEnd::Minus,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            PegEnd::Minus => "-x end",
            PegEnd::Plus => "+x end",
        }
    }
}

/// The peg: body frame at its centre, axis along x.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InGraspPeg {
    pub width_mm: f64,
    pub length_mm: f64,
    /// The grip's normal load on the pad (N), spread over the footprint on the pad.
    pub grip_load_n: f64,
    pub contact: PegContact,
    /// The end the pusher is at: [`Self::contact`] is on this end (the −x end's contact
    /// mirrored through the peg's mid-plane for the +x end). The rig has a pusher at each
    /// end (docs/arm.md); the world switches this when the other one takes over.
    pub end: PegEnd,
    pub pressure: PressureModel,
}

impl Default for InGraspPeg {
    /// The ¼" × 3" peg of ARCHITECTURE.md's default scenario, pushed at the middle of its
    /// end, gripped at 10 psi over a 6.35 mm × 55.88 mm footprint (24.5 N).
    fn default() -> Self {
        Self {
            width_mm: 6.35,
            length_mm: 76.2,
            grip_load_n: 68.947_572_9e-3 * 6.35 * pad_side(),
            contact: PegContact::End,
            end: PegEnd::Minus,
            pressure: PressureModel::default(),
        }
    }
}

impl InGraspPeg {
    /// The peg's outline at `pose`.
    pub fn outline(&self, pose: &Pose) -> Vec<Vec2> {
        let (hl, hw) = (0.5 * self.length_mm, 0.5 * self.width_mm);
        [(-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw)]
            .iter()
            .map(|&(x, y)| pose.to_world(Vec2::new(x, y)))
            .collect()
    }

    /// The footprint on the pad, or `None` when the peg is off it.
    pub fn footprint_on_pad(&self, pose: &Pose) -> Option<Vec<Vec2>> {
        let side = pad_side();
        let piece = clip_to_box(&self.outline(pose), 0.0, side, 0.0, side);
        let area = if piece.len() < 3 {
            0.0
        } else {
            0.5 * twice_signed_area(&piece).abs()
        };
        (area > 1e-9 * self.width_mm * self.length_mm).then_some(piece)
    }

    /// The regions the tactile array model renders: the whole peg outline (the array
    /// clips it to the pad) with the grip load.
    pub fn sensor_regions(
        &self,
        pose: &Pose,
    ) -> Result<Vec<reorient_sensor::array::ContactRegion>, WorldError> {
        let polygon = reorient_sensor::array::Polygon::new(
            self.outline(pose).iter().map(|p| [p.x, p.y]).collect(),
        )
        .map_err(|e| WorldError::BadConfig(e.to_string()))?;
        let region = reorient_sensor::array::ContactRegion::new(polygon, self.grip_load_n)
            .map_err(|e| WorldError::BadConfig(e.to_string()))?;
        Ok(vec![region])
    }

    /// The push geometry the planner and the push law assume for the peg at `pose`: the
    /// pure translation line from the contact to the centre of pressure of the footprint
    /// on the pad, and δ from the straight-line fit of the exact fixed-contact locus over
    /// `band` (rad) (thesis §2.2.2; `delta` overrides it).
    pub fn push_geometry(
        &self,
        pose: &Pose,
        band: (f64, f64),
        delta: Option<f64>,
    ) -> Result<PushGeometry, WorldError> {
        self.push_geometry_of(self.end, pose, band, delta)
    }

    /// This peg pushed at `end`.
    pub fn at_end(self, end: PegEnd) -> Self {
        Self { end, ..self }
    }

    /// The −x end's contact (peg frame): the middle of the end or a corner of it.
    fn minus_contact_local(&self) -> Vec2 {
        let x = -0.5 * self.length_mm;
        match self.contact {
            PegContact::End => Vec2::new(x, 0.0),
            PegContact::Corner(side) => {
                Vec2::new(x, 0.5 * self.width_mm * f64::from(side.signum()))
            }
        }
    }

    /// Where the pusher touches `end` (peg frame): the −x end's contact, or its mirror
    /// image through the peg's mid-plane x = 0 for the +x end.
    pub fn end_contact_local(&self, end: PegEnd) -> Vec2 {
        let c = self.minus_contact_local();
        Vec2::new(end.sign() * c.x.abs(), c.y)
    }

    /// The push geometry of `end` at `pose`, as [`Self::push_geometry`] computes it for
    /// the −x end: the pure translation line from that end's contact to the footprint's
    /// centre of pressure (along −x in the peg frame for the +x end), δ from the
    /// straight-line fit of that contact's exact fixed-contact locus. The pushed end must
    /// protrude beyond the pad ([`WorldError::PusherInGrasp`] otherwise).
    pub fn push_geometry_of(
        &self,
        end: PegEnd,
        pose: &Pose,
        band: (f64, f64),
        delta: Option<f64>,
    ) -> Result<PushGeometry, WorldError> {
        let contact_local = self.end_contact_local(end);
        let c = pose.to_world(contact_local);
        let side = pad_side();
        if c.x > 0.0 && c.x < side && c.y > 0.0 && c.y < side {
            return Err(WorldError::PusherInGrasp);
        }
        let footprint = self.footprint_on_pad(pose).ok_or(WorldError::OffSupport)?;
        let region = ContactRegion::polygon(&footprint, 1.0)?;
        let contact = pose.to_world(contact_local);
        let step = 0.5f64.to_radians();
        let spec = LocusSpec::sweep(band.0.max(step), band.1, step, band)?;
        let locus = fixed_contact_locus(&region, contact, &spec, FixedContactTolerance::default())?;
        let fit = locus.fit.ok_or_else(|| {
            WorldError::BadConfig("the band holds too few angles to fit the locus".into())
        })?;
        let cop_local = rotation(-pose.angle) * (region.centre_of_pressure() - pose.position);
        let ptl = cop_local - contact_local;
        Ok(PushGeometry {
            contact: contact_local,
            ptl_angle: ptl.y.atan2(ptl.x),
            cop_distance: ptl.norm(),
            delta: delta.unwrap_or(fit.delta),
        })
    }

    /// The heading of the pure translation line at `pose` (rad): contact → centre of
    /// pressure of the footprint on the pad.
    pub fn ptl_heading(&self, pose: &Pose) -> Result<f64, WorldError> {
        let footprint = self.footprint_on_pad(pose).ok_or(WorldError::OffSupport)?;
        let cop = ContactRegion::polygon(&footprint, 1.0)?.centre_of_pressure();
        let d = cop - pose.to_world(self.contact_local());
        Ok(d.y.atan2(d.x))
    }

    fn validate(&self) -> Result<(), WorldError> {
        let ok = [self.width_mm, self.length_mm, self.grip_load_n]
            .iter()
            .all(|v| v.is_finite() && *v > 0.0);
        if !ok {
            return Err(WorldError::BadConfig(format!(
                "peg {} × {} mm with {} N",
                self.width_mm, self.length_mm, self.grip_load_n
            )));
        }
        self.pressure.validate()
    }
}

impl SlidingBody for InGraspPeg {
    fn contact_region(&self, pose: &Pose, push_dir: Vec2) -> Result<ContactRegion, WorldError> {
        self.validate()?;
        let footprint = self.footprint_on_pad(pose).ok_or(WorldError::OffSupport)?;
        self.pressure.region(&footprint, push_dir)
    }

    fn contact_local(&self) -> Vec2 {
        self.end_contact_local(self.end)
    }

    /// Into the peg from the pushed end: +x at the −x end, −x at the +x end.
    fn push_normal_local(&self) -> Vec2 {
        Vec2::new(-self.end.sign(), 0.0)
    }

    /// The pusher cannot enter the jaw: the contact must stay off the open pad.
    fn check_pose(&self, pose: &Pose) -> Result<(), WorldError> {
        let c = pose.to_world(self.contact_local());
        let side = pad_side();
        if c.x > 0.0 && c.x < side && c.y > 0.0 && c.y < side {
            return Err(WorldError::PusherInGrasp);
        }
        if self.footprint_on_pad(pose).is_none() {
            return Err(WorldError::OffSupport);
        }
        Ok(())
    }
}
