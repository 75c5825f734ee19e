//! Quasi-static Coulomb sliding of a planar object under a pusher (thesis ch. 2 and
//! appendix 1).
//!
//! The object slides on a support (the table, or the tactile pad of the gripper) over a
//! [`ContactRegion`] that carries a pressure distribution. Its instantaneous motion is a
//! rotation about a centre of rotation (COR); for a given COR the support's friction on
//! the object is the force and moment of eqs. 2.8 and 2.9 ([`friction`]). A pusher at a
//! contact point fixes the COR:
//!
//! - with a fixed (captured) contact the pushing velocity is imposed, the COR lies on the
//!   line through the contact perpendicular to it, and the frictional moment about the
//!   contact vanishes (eq. 2.10) — [`fixed_contact`];
//! - with a sliding contact the contact force lies on an edge of the contact's friction
//!   cone and force and moment balance both hold (eqs. 2.14–2.18) — [`sliding_contact`];
//!   if the pushing direction lies inside the motion cone the contact sticks and the fixed
//!   case applies.
//!
//! [`locus`] sweeps the pushing angle and reports the loci of Figs. 2.3–2.5 and appendix 1
//! in the thesis frame (origin at the contact, x along the pure translation line).
//!
//! Units are the caller's (millimetres in the rest of `reorient`); angles are radians.
//! Every result is independent of the support's friction coefficient μ and of a uniform
//! scaling of the pressure, except forces, which scale with both.

pub mod fixed_contact;
pub mod friction;
pub mod locus;
pub mod push_geometry;
pub mod quadrature;
pub mod region;
pub mod sliding_contact;

pub use fixed_contact::{CentreOfRotation, FixedContactSolution, rotation_centre_fixed_contact};
pub use friction::{FanIntegrals, FrictionLoad};
pub use locus::{LineFit, Locus, LocusPoint, LocusSpec};
pub use push_geometry::PushGeometry;
pub use region::{ContactRegion, PressureGrid};
pub use sliding_contact::{
    ConeEdge, ContactMode, SlidingContactSolution, rotation_centre_sliding_contact,
};

/// Why a mechanics computation refused its input or could not finish.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MechanicsError {
    #[error("polygon needs at least 3 distinct vertices, got {0}")]
    TooFewVertices(usize),
    #[error("polygon vertex {index} is not finite: ({x}, {y})")]
    NonFiniteVertex { index: usize, x: f64, y: f64 },
    #[error("polygon is degenerate: its area is zero (all vertices on one line?)")]
    DegeneratePolygon,
    #[error("polygon is not simple: edge {0} crosses edge {1}")]
    SelfIntersecting(usize, usize),
    #[error("ellipse semi-axes must be positive and finite, got {0} and {1}")]
    BadEllipse(f64, f64),
    #[error("pressure must be finite and non-negative, got {0}")]
    BadPressure(f64),
    #[error("pressure grid must be {rows}×{cols} = {expected} values, got {got}")]
    GridSize {
        rows: usize,
        cols: usize,
        expected: usize,
        got: usize,
    },
    #[error("pressure grid pitch must be positive and finite, got {0}")]
    BadPitch(f64),
    #[error("the region carries no load (zero total pressure)")]
    NoLoad,
    #[error("the contact point ({0}, {1}) is not finite")]
    NonFiniteContact(f64, f64),
    #[error(
        "the contact point ({0}, {1}) lies strictly inside the contact region; a pusher \
         touches the object on or outside its support"
    )]
    ContactInside(f64, f64),
    #[error(
        "the contact point coincides with the centre of pressure, so there is no pure \
         translation line to measure angles from"
    )]
    ContactAtCentreOfPressure,
    #[error("angle is not finite: {0}")]
    NonFiniteAngle(f64),
    #[error("the pushing direction must be a finite non-zero vector")]
    BadPushDirection,
    #[error("friction coefficient must be finite and non-negative, got {0}")]
    BadFriction(f64),
    #[error("contact normal must be a finite non-zero vector")]
    BadNormal,
    #[error(
        "the pushing direction points away from the contact normal by {0:.3} rad: the pusher \
         would leave the object"
    )]
    PushingAway(f64),
    #[error("angle range {0}")]
    BadAngleRange(String),
    #[error("{what} did not converge in {iterations} iterations (last step {last_step:e})")]
    NoConvergence {
        what: &'static str,
        iterations: usize,
        last_step: f64,
    },
}
