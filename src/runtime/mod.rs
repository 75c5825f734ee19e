//! The closed loop's machinery: clocks, the telemetry stream and the safety supervisor.
//!
//! - clocks: real time, and the virtual lockstep clock of tests and fast simulation (the
//!   scanners' [`crate::scan::clock`], re-exported);
//! - [`stream`]: the records every stage publishes, and the operator's commands;
//! - [`telemetry`]: publish every stage's output to observers that never block the loop
//!   (a lagging observer loses its oldest records, and counts them);
//! - [`supervisor`]: the stop conditions — lost contact, low pose confidence, sensor
//!   silence or error, board error, workspace limit, time limit, emergency stop, target
//!   reached — each a stated [`StopReason`].

pub mod arm_rig;
pub mod live;
pub mod lockstep;
pub mod pipeline;
pub mod scenario;
pub mod settings;
pub mod step;
pub mod supervisor;
pub mod table_sim;

/// The clocks are the scanners' (`scan::clock`): one notion of time for the whole loop.
pub use crate::scan::clock::{Clock, RealClock, VirtualClock};
pub use supervisor::{Observations, Supervisor, SupervisorConfig};
