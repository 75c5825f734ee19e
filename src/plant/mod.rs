//! Plant models of a pushed sliding object (thesis §2.3).
//!
//! - [`Plant`]: the pushing speed V0, the distance δ from the contact to the
//!   rotation-centre locus line, and the desired path (a straight line, or an arc of radius
//!   ρ about a centre).
//! - [`derivative`]: the nonlinear state equations (eqs. 2.19, 2.20 for the line,
//!   2.24, 2.25 for the arc) and their linearizations (eqs. 2.23, 2.28 as corrected in
//!   `ARCHITECTURE.md`), with the integral state h of eq. 4.7 and the along-path coordinate
//!   used to draw the motion.
//! - [`LinearModel`]: the matrices of eqs. 2.23 / 2.28 and of eq. 4.8 (with h).
//! - [`rk4_step`], [`advance_held`]: classical fourth-order Runge–Kutta on the coupled
//!   system, with the input held over each control step and an integration step that may
//!   be a fraction of it.
//! - [`simulate`]: a sampled-data run against any controller closure, giving a
//!   [`Trajectory`] of states, inputs and poses.
//! - [`Outline`], [`pose_of`]: the object's outline placed in the plane at each step.

mod equations;
mod linear;
mod params;
mod placement;
mod rk4;
mod trajectory;

pub use equations::{HeldInput, PlantState, derivative};
pub use linear::LinearModel;
pub use params::{Dynamics, Path, Plant};
pub use placement::{ContactHeading, Outline, pose_of};
pub use rk4::{advance_held, rk4_step};
pub use trajectory::{Sample, StepConfig, Trajectory, simulate};

/// What can go wrong when building or running a plant model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlantError {
    #[error("pushing speed V0 must be a finite number > 0 mm/s, got {0}")]
    BadSpeed(f64),
    #[error("δ (contact to rotation-centre locus) must be a finite number > 0 mm, got {0}")]
    BadDelta(f64),
    #[error("ρ (radius of the desired arc) must be a finite number > 0 mm, got {0}")]
    BadRadius(f64),
    #[error("the centre of the desired arc must be finite, got ({0}, {1})")]
    BadCentre(f64, f64),
    #[error("{name} must be a finite number > 0 s, got {value}")]
    BadTime { name: &'static str, value: f64 },
    #[error("the number of integration steps per control step must be at least 1")]
    NoSubsteps,
    #[error(
        "the run would take {0} control steps of {1} RK4 steps each; at most {max_steps} control steps and {max_rk4} RK4 steps in all are allowed",
        max_steps = trajectory::MAX_STEPS,
        max_rk4 = trajectory::MAX_RK4_STEPS
    )]
    TooManySteps(f64, usize),
    #[error("initial state must be finite (φ = {phi} rad, d = {d} mm, h = {h} mm·s)")]
    BadInitialState { phi: f64, d: f64, h: f64 },
    #[error("the controller returned a non-finite input {theta} rad at t = {t} s")]
    BadInput { t: f64, theta: f64 },
    #[error("the state became non-finite at t = {t} s (the run diverged)")]
    Diverged { t: f64 },
    #[error("the contact point reached the centre of the desired arc (ρ + d ≤ 0) at t = {t} s")]
    CrossedCentre { t: f64 },
    #[error("the side of the square outline must be a finite number > 0 mm, got {0}")]
    BadSide(f64),
    #[error("an outline needs at least 3 finite vertices, got {0}")]
    BadOutline(usize),
}
