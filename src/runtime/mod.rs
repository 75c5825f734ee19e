//! The closed loop: the scenario a run is set up from, what every runner shares, the
//! runners, and the safety supervisor. The computing rooms below know nothing of threads
//! or clocks; this room does.
//!
//! - [`scenario`]: the [`scenario::Scenario`] (peg, start, target, sensing, the sequencer's,
//!   the supervisor's and the arm's settings) and the seeded target; [`settings`]: its TOML
//!   form (`--config`).
//! - [`step`]: what the runners share — the operator's commands applied, each plan
//!   published once, the pushes counted, the run's summary.
//! - [`lockstep`]: the in-grasp peg simulated in lockstep on a virtual clock (scanner,
//!   estimator, sequencer, arm and world in one thread); [`live`]: that simulation on its
//!   own thread, paced to the wall clock, obeying the operator (the dashboard's and
//!   `reorient run`'s).
//! - [`pipeline`]: the real-time loop on devices (sim, emulated or serial scanner and
//!   board), one thread per stage.
//! - [`table_sim`]: the table testbed's block pushed along a path (thesis ch. 4, 6).
//! - [`arm_rig`]: the arm placed in the workspace with its board.
//! - [`supervisor`]: the stop conditions — lost contact, low pose confidence, sensor
//!   silence or error, board error, workspace limit, time limit, emergency stop, target
//!   reached — each a stated [`crate::telemetry::StopReason`].
//! - clocks: real time, and the virtual lockstep clock of tests and fast simulation (the
//!   scanners' [`crate::scan::clock`], re-exported: one notion of time for the loop).

pub mod arm_rig;
pub mod live;
pub mod lockstep;
pub mod pipeline;
pub mod pushers;
pub mod scenario;
pub mod settings;
pub mod step;
pub mod supervisor;
pub mod table_sim;

/// The clocks are the scanners' (`scan::clock`): one notion of time for the whole loop.
pub use crate::scan::clock::{Clock, RealClock, VirtualClock};
pub use supervisor::{Observations, Supervisor, SupervisorConfig};
