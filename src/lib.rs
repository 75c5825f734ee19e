//! `reorient`: reorient a peg inside a parallel-jaw gripper by pushing it, with a 44×44
//! tactile array in the loop.
//!
//! The theory is the thesis on the control of sliding objects (`../shared/seed/`); the
//! shared design is `ARCHITECTURE.md`. Each module below is a room that owns its types and
//! its errors; the computing rooms do no I/O and know nothing about threads.
//!
//! - [`mechanics`]: quasi-static Coulomb sliding (thesis ch. 2 and appendix 1): contact
//!   regions with a pressure distribution, the frictional force and moment for a given
//!   centre of rotation (eqs. 2.8, 2.9), the fixed-contact (eq. 2.10) and sliding-contact
//!   (eqs. 2.14–2.18) rotation-centre solvers, and loci of rotation centres.
//! - [`arm`]: the 2-DOF pushing arm (thesis ch. 3, appendix 3): kinematics and Jacobians
//!   (eqs. 3.2, 3.3), the joint-based cartesian velocity controller (Fig. 3.5) with its
//!   unit conversions and limits, and the LM628-style motion-control board behind the
//!   `Board` trait: a simulated board, a serial backend and the board emulator.
//! - [`plant`]: the pushed object as a control plant (thesis §2.3): the straight-line
//!   (eqs. 2.19, 2.20) and curvilinear (eqs. 2.24, 2.25) state equations, nonlinear and
//!   linearized (eqs. 2.23, 2.28 corrected), with the integral state h (eq. 4.7); RK4 on the
//!   coupled system with the input held over each control step; the contact point and the
//!   object's outline placed in the plane at every step.
//! - [`control`]: the push laws of chapters 4 and 6 (eqs. 4.6, 4.11, 6.5–6.7) with
//!   saturation, the integrator dead band and an optional anti-windup; controllability,
//!   observability and eigenvalue analysis (eqs. 4.2–4.9, 6.2–6.8); pole placement by
//!   Bass–Gura (eq. 4.10) and Ackermann; the sampled loop with its input held; closed-loop
//!   simulation.
//! - [`plan`]: the reorientation strategies of chapter 5 — one-step feasibility, arc
//!   bisection, tangent arcs (eqs. 5.1–5.8, every branch), the peg 3-step, multi-step via
//!   waypoints — with a band on usable pushing angles and the workspace checked per step.
//! - [`record`]: telemetry sessions in MCAP (docs/recording.md): JSON-schema channels
//!   (Foxglove's for the tactile images and the pose overlay), a recorder thread, a reader
//!   that recovers what a crash left, and the pipeline re-run on recorded frames.
//! - [`runtime`]: the closed loop's clocks (real and virtual lockstep), the telemetry
//!   stream that observers read without ever blocking the loop, and the safety supervisor
//!   with its stated stop reasons.
//! - [`world`]: the simulated truth — the in-grasp peg (footprint clipped by the pad) and
//!   the block on a table with its flange encoder — moved by the exact fixed-contact
//!   mechanics, with a non-uniform pressure and a pusher above the plane as options.
//! - [`scan`]: host acquisition of tactile frames behind one [`scan::Scanner`] trait with
//!   a ros2_control-style lifecycle (configure, activate, deactivate, error with a
//!   reconnect): the `sim` backend (the sensor crate's array model, appendix A2), `serial`
//!   (the wire protocol of docs/protocol.md), `parallel` (the scanning electronics of
//!   appendix A2.3 driven from the host through a digital port), `replay` (recordings in
//!   MCAP, docs/fixtures.md); a runner thread delivering [`scan::ScanEvent`]s on a
//!   channel that never blocks the scanner.

//! - [`tui`]: the ratatui terminal dashboard (live reorientation, calibration of the
//!   threshold and the creep, replay): app state applying every telemetry record, one
//!   widget per file, and a crossbeam `select!` event loop that never blocks the loop.
//! - [`tactile`]: tactile image processing (appendix 2.4): the 44×44 contact image in
//!   the pad frame, noise cleanup, image moments and the principal-axis angle, the
//!   centre-difference edge mask, a (ρ, θ) Hough transform with least-squares refined
//!   lines, the pairing of edges into the peg's sides and end, a model-based fit of the
//!   peg's footprint, and their fusion into a [`tactile::ContactPose`] with a confidence.

pub mod arm;
pub mod control;
pub mod live;
pub mod mechanics;
pub mod plan;
pub mod plant;
pub mod record;
pub mod runtime;
pub mod scan;
pub mod tactile;
pub mod tui;
pub mod world;
