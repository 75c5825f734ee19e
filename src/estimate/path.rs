//! State estimation: the plant states φ and d (thesis §2.3, Figs. 2.7 and 2.10) of an
//! observed object relative to the path segment it should follow.
//!
//! The observation is the contact point (from the arm's joints through its kinematics, or
//! the tactile image) and the heading of the pure translation line (contact → centre of
//! pressure, from the tactile image or the flange encoder), in the workspace frame. The
//! tactile scan is older than the arm reading by the scan delay; the heading is carried
//! forward over that delay at its observed rate.
//!
//! Conventions follow [`crate::plant`]: d is the contact's offset to the left of the
//! direction of travel, φ the heading of the pure translation line from the path's
//! tangent, both counter-clockwise positive, and the curvilinear model's arc is travelled
//! clockwise with d > 0 outside it. A counter-clockwise arc is its mirror image: its states
//! are reported in the mirrored frame (`mirrored`), where the plant and the push law apply
//! unchanged, and the law's pushing angle is negated back ([`PathState::world_pushing_angle`]).

use crate::geometry::wrap_angle;
use crate::geometry::{Vec2, perp};

/// The path the contact point should follow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PathReference {
    /// From `origin` along the unit `direction`, for `length`.
    Line {
        origin: Vec2,
        direction: Vec2,
        length: f64,
    },
    /// An arc of radius `rho` about `centre`, from the polar angle `start_angle`, sweeping
    /// `sweep` (rad; negative = clockwise, the plant's own sense).
    Arc {
        centre: Vec2,
        rho: f64,
        start_angle: f64,
        sweep: f64,
    },
}

/// What is observed of the object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// The contact point, workspace frame (mm).
    pub contact: Vec2,
    /// The heading of the pure translation line (rad), workspace frame, as observed.
    pub heading: f64,
    /// How old the heading observation is when the contact was read (s): the scan delay.
    pub heading_age: f64,
    /// The heading's rate of change (rad/s), from recent observations.
    pub heading_rate: f64,
}

/// The plant states relative to a path, in the plant's convention.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathState {
    /// φ (rad).
    pub phi: f64,
    /// d (mm).
    pub d: f64,
    /// Fraction of the path covered (0 at the start, 1 at the end; may exceed both).
    pub progress: f64,
    /// ρ for an arc, `None` for a line.
    pub rho: Option<f64>,
    /// The states are those of the mirror image (a counter-clockwise arc).
    pub mirrored: bool,
}

impl PathState {
    /// The push law's pushing angle (computed in the plant's frame) in the world's sense.
    pub fn world_pushing_angle(&self, theta: f64) -> f64 {
        if self.mirrored { -theta } else { theta }
    }
}

/// φ, d and progress of `observation` relative to `path`.
pub fn path_state(path: &PathReference, observation: &Observation) -> PathState {
    let heading = observation.heading + observation.heading_rate * observation.heading_age;
    let c = observation.contact;
    match *path {
        PathReference::Line {
            origin,
            direction,
            length,
        } => {
            let t = direction.normalize();
            let rel = c - origin;
            PathState {
                phi: wrap_angle(heading - t.y.atan2(t.x)),
                d: rel.dot(&perp(t)),
                progress: if length > 0.0 {
                    rel.dot(&t) / length
                } else {
                    1.0
                },
                rho: None,
                mirrored: false,
            }
        }
        PathReference::Arc {
            centre,
            rho,
            start_angle,
            sweep,
        } => {
            let rel = c - centre;
            let psi = rel.y.atan2(rel.x);
            let clockwise = sweep <= 0.0;
            // The tangent of travel at the contact's polar angle.
            let tangent = if clockwise {
                psi - std::f64::consts::FRAC_PI_2
            } else {
                psi + std::f64::consts::FRAC_PI_2
            };
            let phi_left = wrap_angle(heading - tangent);
            let travelled = wrap_angle(psi - start_angle);
            PathState {
                phi: if clockwise { phi_left } else { -phi_left },
                // Outward positive in both senses: the mirror keeps outside outside.
                d: rel.norm() - rho,
                progress: if sweep != 0.0 { travelled / sweep } else { 1.0 },
                rho: Some(rho),
                mirrored: !clockwise,
            }
        }
    }
}

/// The heading of the pure translation line of a peg seen on the pad: the direction from
/// the contact toward the observed centre of pressure.
pub fn heading_from_centre(contact: Vec2, centre_of_pressure: Vec2) -> f64 {
    let d = centre_of_pressure - contact;
    d.y.atan2(d.x)
}
