//! The simulated physical truth: a body sliding quasi-statically under a pusher in fixed
//! contact, moved by the exact fixed-contact mechanics of [`crate::mechanics`] (not the
//! straight-line approximation the controller assumes).
//!
//! Two bodies: the in-grasp peg ([`peg`]) — its footprint clipped by the tactile pad is
//! the contact region, so the region changes as the peg slides — and the 50 mm block on
//! a table ([`block`]), the thesis's testbed, with its flange encoder.
//!
//! [`SlidingWorld::step`] advances the body for a pusher velocity held over the step: at
//! each evaluation the contact region and contact point follow from the body's pose, the
//! rotation centre from [`crate::mechanics::rotation_centre_fixed_contact`], and the pose
//! is integrated by the midpoint rule on the body twist (a rigid motion, so the body
//! stays rigid), with the contact point kept on the pusher.
//!
//! The thesis's sources of error (§7.1.2) are options of the bodies: a non-uniform
//! pressure distribution (a linear gradient across the support) and a pusher above the
//! plane (whose tipping moment loads the leading side). Sensor noise and creep belong to
//! the tactile array model.

pub mod block;
pub mod net_push;
pub mod peg;
pub mod pressure;

use crate::geometry::Pose;
use crate::geometry::{Vec2, rotation};
use crate::mechanics::fixed_contact::{FixedContactTolerance, rotation_centre_fixed_contact};
use crate::mechanics::{CentreOfRotation, ContactRegion, MechanicsError};

/// Why the world cannot advance.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WorldError {
    #[error("the body has left its support (no contact region)")]
    OffSupport,
    #[error("the pusher moves away from the body (velocity {0:.3} mm/s into it): contact lost")]
    ContactLost(f64),
    #[error("pusher velocity or time step is not finite")]
    NonFinite,
    #[error("the pusher has entered the grasp: the contact point is on the pad")]
    PusherInGrasp,
    #[error("collision: {0}")]
    PusherCollision(String),
    #[error("body configuration: {0}")]
    BadConfig(String),
    #[error("mechanics: {0}")]
    Mechanics(#[from] MechanicsError),
}

/// A body that slides on a support and is pushed at a point.
pub trait SlidingBody {
    /// The contact region with its pressure at `pose`, for a push along `push_dir`
    /// (a pusher above the plane shifts the pressure toward the leading side).
    fn contact_region(&self, pose: &Pose, push_dir: Vec2) -> Result<ContactRegion, WorldError>;
    /// The pushed point, in the body frame.
    fn contact_local(&self) -> Vec2;
    /// The body-frame direction into the body at the contact: a push must have a
    /// positive component along it (a V-notch pushes, it does not pull).
    fn push_normal_local(&self) -> Vec2;
    /// Checks on a pose beyond having a contact region (the peg: the pusher must stay off
    /// the pad).
    fn check_pose(&self, _pose: &Pose) -> Result<(), WorldError> {
        Ok(())
    }
    /// Where the contact sits relative to the pusher's driven point, body frame: zero when
    /// the pusher's tip is the contact; the block's flange holds the corner a little ahead
    /// of its encoder shaft (thesis §6.6).
    fn contact_offset_local(&self) -> Vec2 {
        Vec2::zeros()
    }
}

/// The instantaneous motion of the body: rotation rate and centre (or a translation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Twist {
    /// Angular velocity (rad/s), counter-clockwise positive.
    pub omega: f64,
    /// The centre of rotation, body frame; `None` for translation.
    pub centre_local: Option<Vec2>,
    /// The contact's velocity (world, mm/s): the pusher's.
    pub contact_velocity: Vec2,
}

/// A step's outcome: the new pose and the motion that produced it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    pub pose: Pose,
    /// The twist at the step's midpoint (what moved the body).
    pub twist: Twist,
    /// The centre of rotation at the step's midpoint, world frame.
    pub centre: CentreOfRotation,
}

/// A body and its pose, advanced in time.
#[derive(Debug, Clone)]
pub struct SlidingWorld<B: SlidingBody> {
    pub body: B,
    pub pose: Pose,
    pub time: f64,
    tolerance: FixedContactTolerance,
}

impl<B: SlidingBody> SlidingWorld<B> {
    pub fn new(body: B, pose: Pose) -> Result<Self, WorldError> {
        body.check_pose(&pose)?;
        Ok(Self {
            body,
            pose,
            time: 0.0,
            tolerance: FixedContactTolerance {
                relative: 1e-10,
                ..FixedContactTolerance::default()
            },
        })
    }

    /// The pushed point in the world.
    pub fn contact_point(&self) -> Vec2 {
        self.pose.to_world(self.body.contact_local())
    }

    /// Where the pusher's driven point (the arm's tip) is for the body at `pose`.
    pub fn pusher_point(&self, pose: &Pose) -> Vec2 {
        pose.to_world(self.body.contact_local())
            - pose.direction_to_world(self.body.contact_offset_local())
    }

    /// The twist at `pose` for the pusher tip velocity `v` (world). With a contact offset
    /// e from the tip, the contact moves at v + ω k̂ × e, which depends on the ω it causes:
    /// a fixed-point iteration, contracting while |e| is small beside the distance to the
    /// centre of rotation.
    pub fn twist_at(&self, pose: &Pose, v: Vec2) -> Result<Twist, WorldError> {
        let offset = pose.direction_to_world(self.body.contact_offset_local());
        let mut contact_velocity = v;
        let mut twist = self.twist_for_contact(pose, contact_velocity)?;
        if offset != Vec2::zeros() {
            for _ in 0..50 {
                let next = v + crate::geometry::perp(offset) * twist.omega;
                let change = (next - contact_velocity).norm();
                contact_velocity = next;
                twist = self.twist_for_contact(pose, contact_velocity)?;
                if change <= 1e-12 * v.norm() {
                    break;
                }
            }
        }
        Ok(twist)
    }

    /// The twist for the contact point moving at `v`.
    fn twist_for_contact(&self, pose: &Pose, v: Vec2) -> Result<Twist, WorldError> {
        let speed = v.norm();
        if speed == 0.0 {
            return Ok(Twist {
                omega: 0.0,
                centre_local: None,
                contact_velocity: v,
            });
        }
        let into = pose
            .direction_to_world(self.body.push_normal_local())
            .dot(&v);
        if into <= 0.0 {
            return Err(WorldError::ContactLost(into));
        }
        let dir = v / speed;
        let region = self.body.contact_region(pose, dir)?;
        let contact = pose.to_world(self.body.contact_local());
        let s = rotation_centre_fixed_contact(&region, contact, dir, self.tolerance)?;
        let centre_local = s
            .centre
            .point()
            .map(|c| rotation(-pose.angle) * (c - pose.position));
        Ok(Twist {
            omega: s.omega_per_speed * speed,
            centre_local,
            contact_velocity: v,
        })
    }

    /// Advance by `dt` with the pusher velocity `v` (world, mm/s) held: the midpoint rule
    /// on the twist, then the pose nudged so the contact stays exactly on the pusher's
    /// path (the contact is captured).
    pub fn step(&mut self, v: Vec2, dt: f64) -> Result<StepReport, WorldError> {
        if !(dt.is_finite() && dt >= 0.0 && v.iter().all(|c| c.is_finite())) {
            return Err(WorldError::NonFinite);
        }
        let start = self.pose;
        let first = self.twist_at(&start, v)?;
        let mid = advance(&start, &first, 0.5 * dt);
        self.body.check_pose(&mid)?;
        let twist = self.twist_at(&mid, v)?;
        let mut end = advance(&start, &twist, dt);
        // The pusher moved exactly v·dt: keep the captured contact on it.
        let target = self.pusher_point(&start) + v * dt;
        end.position += target - self.pusher_point(&end);
        self.body.check_pose(&end)?;
        self.pose = end;
        self.time += dt;
        let centre = match twist.centre_local {
            Some(c) => CentreOfRotation::Finite(mid.to_world(c)),
            None => CentreOfRotation::Translation,
        };
        Ok(StepReport {
            pose: end,
            twist,
            centre,
        })
    }
}

/// The pose after applying `twist` (its centre fixed in the body) for time `h`.
fn advance(pose: &Pose, twist: &Twist, h: f64) -> Pose {
    match twist.centre_local {
        Some(c) => pose.rotated_about(pose.to_world(c), twist.omega * h),
        None => pose.translated(twist.contact_velocity * h),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::unit;

    /// A body pushed at a constant local angle turns about a constant centre (Fig. 2.9):
    /// the midpoint integration keeps the centre fixed and the body rigid.
    #[test]
    fn constant_local_push_turns_about_a_fixed_centre() {
        let block = block::TableBlock::default();
        let mut world = SlidingWorld::new(block, Pose::new(0.0, 0.0, 0.0)).unwrap();
        let mut centres = Vec::new();
        for _ in 0..200 {
            // 20° from the pure translation line (the block's diagonal), in the body frame.
            let dir = world
                .pose
                .direction_to_world(unit(std::f64::consts::FRAC_PI_4 + 20f64.to_radians()));
            let report = world.step(dir * 5.0, 0.05).unwrap();
            centres.push(report.centre.point().unwrap());
        }
        let first = centres[0];
        for c in &centres {
            assert!(
                (c - first).norm() < 1e-6 * 100.0,
                "centre moved to {c:?} from {first:?}"
            );
        }
    }
}
