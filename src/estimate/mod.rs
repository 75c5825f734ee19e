//! State estimation: from what the sensors report to the states the sequencer and the push
//! law act on.
//!
//! - [`peg`]: the in-grasp peg's pose and pure translation line from a tactile frame's
//!   [`crate::tactile::ContactPose`] and the contact (the arm's tip), and the heading's rate
//!   for carrying the scan delay forward ([`HeadingTracker`]);
//! - [`path`]: the plant states φ and d (thesis §2.3, Figs. 2.7 and 2.10) of the observed
//!   object relative to the path segment it should follow.
//!
//! Shared by the lockstep simulation, the real-time pipeline, the table testbed and the
//! replay's re-processing.

pub mod path;
pub mod peg;

pub use path::{Observation, PathReference, PathState, path_state};
pub use peg::{HeadingTracker, PegObservation, peg_pose_from_axis, peg_pose_from_tactile};
