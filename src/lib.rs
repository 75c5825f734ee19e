//! `reorient`: reorient a peg inside a parallel-jaw gripper by pushing it, with a 44×44
//! tactile array in the loop.
//!
//! The theory is the thesis on the control of sliding objects (`../shared/seed/`); the
//! shared design is `ARCHITECTURE.md`. Each module below is a room that owns its types and
//! its errors; the computing rooms do no I/O and know nothing about threads.
//!
//! The rooms, from the bottom floor up (each uses only rooms below it; the test
//! `layers` in tests/integration checks every import, and docs/architecture.md draws it):
//!
//! - [`geometry`]: the shared kernel — `Vec2`, rotations, polygon measures, clipping,
//!   [`geometry::Pose`] and angle wrapping, the pad frame S and its constants.
//! - [`mechanics`]: quasi-static Coulomb sliding (thesis ch. 2 and appendix 1): contact
//!   regions with a pressure distribution, the frictional force and moment for a given
//!   centre of rotation (eqs. 2.8, 2.9), the fixed-contact (eq. 2.10) and sliding-contact
//!   (eqs. 2.14–2.18) rotation-centre solvers, loci of rotation centres, and the push
//!   geometry of the straight-line locus approximation ([`mechanics::PushGeometry`], §2.3).
//! - [`plant`]: the pushed object as a control plant (thesis §2.3): the straight-line
//!   (eqs. 2.19, 2.20) and curvilinear (eqs. 2.24, 2.25) state equations, nonlinear and
//!   linearized (eqs. 2.23, 2.28 corrected), with the integral state h (eq. 4.7); RK4 on the
//!   coupled system with the input held over each control step.
//! - [`control`]: the push laws of chapters 4 and 6 (eqs. 4.6, 4.11, 6.5–6.7) with
//!   saturation, the integrator dead band and an optional anti-windup; controllability,
//!   observability and eigenvalue analysis (eqs. 4.2–4.9, 6.2–6.8); pole placement by
//!   Bass–Gura (eq. 4.10) and Ackermann; the sampled loop; closed-loop simulation.
//! - [`tactile`]: tactile image processing (appendix 2.4): the 44×44 contact image in the
//!   pad frame, noise cleanup, moments, edges, a (ρ, θ) Hough transform, the footprint fit
//!   and their fusion into a [`tactile::ContactPose`]; the sensor's calibration (threshold,
//!   creep).
//! - [`world`]: the simulated truth — the in-grasp peg (footprint clipped by the pad) and
//!   the block on a table with its flange encoder — moved by the exact fixed-contact
//!   mechanics.
//! - [`estimate`]: state estimation — the peg's pose and pure translation line from the
//!   tactile pose and the arm's tip, the heading's rate, the plant states φ, d relative to
//!   a path segment.
//! - [`arm`]: the 2-DOF pushing arm (thesis ch. 3, appendix 3): kinematics and Jacobians
//!   (eqs. 3.2, 3.3), the cartesian velocity controller (Fig. 3.5), and the LM628-style
//!   board behind the `Board` trait (sim, serial, emulator).
//! - [`scan`]: host acquisition of tactile frames behind one [`scan::Scanner`] trait with a
//!   ros2_control-style lifecycle: the `sim`, `serial` and `parallel` backends, the clocks,
//!   a runner thread, the calibration procedures. It knows nothing of recordings.
//! - [`plan`]: the reorientation strategies of chapter 5 (one-step, arc bisection, tangent
//!   arcs, the peg 3-step, waypoints) checked against a band of pushing angles and the
//!   workspace; the sequencer that tracks a plan with the push law and replans (§7.2); the
//!   seeded target generator.
//! - [`telemetry`]: the records every stage publishes, the operator's commands, the stop
//!   reasons, and the bus that never blocks the loop.
//! - [`runtime`]: the closed loop — the scenario's configuration, what both runners share,
//!   the lockstep simulation and the real-time pipeline (threads, clocks), the table
//!   testbed's runner, the safety supervisor, the TOML settings.
//! - [`record`]: telemetry sessions in MCAP (docs/recording.md), the reader that recovers
//!   what a crash left, the replay scanner, and the pipeline re-run on recorded frames.
//! - [`tui`]: the ratatui dashboard (live reorientation, calibration, replay).
//! - `testkit` (feature `testkit`): references and frame renderers the tests and the
//!   benchmarks share.

pub mod arm;
pub mod control;
pub mod estimate;
pub mod geometry;
pub mod live;
pub mod mechanics;
pub mod plan;
pub mod plant;
pub mod record;
pub mod runtime;
pub mod scan;
pub mod tactile;
pub mod telemetry;
#[cfg(feature = "testkit")]
pub mod testkit;
pub mod tui;
pub mod world;
